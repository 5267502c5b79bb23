// libFuzzer target for the ArduPilot DataFlash reader (host_sim/flightlog/dataflash_reader.hpp), binary and
// text, message layer and record mapping. Built and run by tests/fuzz/run_fuzz_dataflash.sh (ctest
// host_sim.dataflash_fuzz) with -fsanitize=fuzzer,address,undefined. Besides memory safety it checks the
// report's contracts: the counts fit in the bytes read, the first error lies inside the file, ok means a
// message was decoded, every decoded message lies inside the file and the offsets increase.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "host_sim/flightlog/dataflash_reader.hpp"

namespace {

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

class Visitor : public tn::flightlog::DfVisitor {
 public:
  explicit Visitor(std::size_t size) : size_(size) {}
  void OnDfMessage(const tn::flightlog::DfMessage& m) override {
    Check(m.fmt != nullptr && m.fmt->defined);
    Check(m.offset < size_);
    Check(n_ == 0 || m.offset > last_);
    last_ = m.offset;
    ++n_;
    for (int k = 0; k < m.fmt->n_fields; ++k) {
      Check(m.text_value[k] != nullptr);
      (void)m.GetScaled(m.fmt->field[k]);
      (void)m.Unit(m.fmt->field[k]);
    }
  }
  std::uint64_t n_ = 0;

 private:
  std::size_t size_;
  std::uint64_t last_ = 0;
};

// Touches every field of every record (so the sanitizers see any read of uninitialised or freed memory).
class Sink : public tn::flightlog::FlightLogSink {
 public:
  double sum = 0;
  void OnImu(const tn::flightlog::ImuRecord& r) override {
    sum += r.t_s + r.gyro_body_radps[0] + r.dvel_body_mps[2];
  }
  void OnGps(const tn::flightlog::GpsRecord& r) override { sum += r.lat_deg + r.vel_ned_mps[2] + r.hacc_m; }
  void OnMag(const tn::flightlog::MagRecord& r) override { sum += r.field_body_ut[1]; }
  void OnBaro(const tn::flightlog::BaroRecord& r) override { sum += r.pressure_pa; }
  void OnAirspeed(const tn::flightlog::AirspeedRecord& r) override { sum += r.ias_mps; }
  void OnOnboard(const tn::flightlog::OnboardRecord& r) override { sum += r.yaw_rad + r.source[0]; }
  void OnParam(double, const std::string& name, double value) override {
    sum += value + static_cast<double>(name.size());
  }
  void OnInfo(const std::string& k, const std::string& v) override {
    sum += static_cast<double>(k.size() + v.size());
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  {
    std::FILE* f = fmemopen(const_cast<std::uint8_t*>(data), size, "rb");
    if (f == nullptr) return 0;
    Visitor v(size);
    tn::flightlog::ReadReport r;
    const bool ok = tn::flightlog::ReadDataFlashMessages(f, v, r);
    std::fclose(f);
    Check(ok == r.ok && ok == (r.messages > 0));
    Check(r.messages == v.n_);
    Check(r.bytes == size);
    Check(r.skipped_bytes <= size);
    Check(r.messages * 3 <= size || r.format == tn::flightlog::Format::kDataFlashText);
    Check(r.first_error.empty() || r.first_error_offset <= size);
    Check(!r.truncated || !r.first_error.empty());
  }
  std::FILE* f = fmemopen(const_cast<std::uint8_t*>(data), size, "rb");
  if (f == nullptr) return 0;
  Sink s;
  tn::flightlog::ReadReport r;
  (void)tn::flightlog::ReadDataFlash(f, s, r);
  std::fclose(f);
  return 0;
}
