// libFuzzer target for the PX4 ULog reader (host_sim/flightlog/ulog_reader.hpp: definitions with nested
// types, subscriptions, data, info, parameters, appended data, the stepping over damage). Built and run by
// tests/fuzz/run_fuzz_ulog.sh (ctest host_sim.ulog_fuzz) with -fsanitize=fuzzer,address,undefined. Besides
// memory safety it checks the reader's contract: it never reads past the input, a refused or damaged input
// names its first damage with a byte offset inside the input, records carry finite instance numbers, and the
// same bytes read twice give the same result (no state survives a call).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "host_sim/flightlog/ulog_reader.hpp"

namespace fl = tn::flightlog;

namespace {

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

class CountingSink : public fl::FlightLogSink {
 public:
  std::uint64_t records = 0, data = 0, infos = 0, params = 0;
  void OnImu(const fl::ImuRecord& r) override { Record(r.instance, r.source); }
  void OnGps(const fl::GpsRecord& r) override {
    Record(r.instance, r.source);
    Check(r.fix_type >= 0 && r.fix_type <= 255 && r.num_sats >= 0 && r.num_sats <= 255);
  }
  void OnMag(const fl::MagRecord& r) override { Record(r.instance, r.source); }
  void OnBaro(const fl::BaroRecord& r) override { Record(r.instance, r.source); }
  void OnAirspeed(const fl::AirspeedRecord& r) override { Record(r.instance, r.source); }
  void OnOnboard(const fl::OnboardRecord& r) override {
    Record(r.instance, r.source);
    Check(std::isnan(r.roll_rad) || std::fabs(r.roll_rad) <= 3.15);
    Check(std::isnan(r.pitch_rad) || std::fabs(r.pitch_rad) <= 1.58);
  }
  void OnParam(double, const std::string& name, double) override {
    Check(!name.empty());
    ++params;
  }
  void OnInfo(const std::string& key, const std::string& value) override {
    Check(value.size() <= fl::kMaxInfoBytes && !key.empty());
    ++infos;
  }
  void OnMessage(const std::string& type, int instance, double) override {
    Check(!type.empty() && instance >= 0 && instance <= 255);
    ++data;
  }

 private:
  void Record(int instance, const char* source) {
    Check(instance >= 0 && instance <= 255 && source != nullptr && source[0] != '\0');
    ++records;
  }
};

bool Run(const std::uint8_t* data, std::size_t size, CountingSink* sink, fl::ReadReport* report) {
  // fmemopen needs a non-empty buffer on some C libraries: an empty input is one byte with a size of 0.
  static std::uint8_t empty = 0;
  std::FILE* f = ::fmemopen(size ? const_cast<std::uint8_t*>(data) : &empty, size, "rb");
  if (f == nullptr) return false;
  const bool ok = fl::ReadULog(f, *sink, *report);
  std::fclose(f);
  return ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CountingSink a, b;
  fl::ReadReport ra, rb;
  const bool ok = Run(data, size, &a, &ra);
  Check(ra.bytes <= size);
  Check(ok == ra.ok);
  if (!ok) Check(!ra.first_error.empty());
  if (!ra.first_error.empty()) {
    Check(ra.first_error_offset <= size);
    Check(ra.first_error.find("at byte " + std::to_string(ra.first_error_offset)) != std::string::npos);
  }
  Check(ra.messages >= a.data);
  Check(Run(data, size, &b, &rb) == ok);
  Check(a.records == b.records && a.data == b.data && a.infos == b.infos && a.params == b.params);
  Check(ra.first_error == rb.first_error && ra.bad_messages == rb.bad_messages && ra.bytes == rb.bytes);
  return 0;
}
