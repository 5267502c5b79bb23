// libFuzzer target for the CSV readers of tnav: the bounded line reader (host_sim/host_io.hpp), the number
// and cell rules every tool shares (host_sim/tools/csv_util.hpp), the recording CSV parser behind `tnav log
// convert IN.csv OUT.tnr` (host_sim/recording_io.hpp), and `tnav ins`'s text inputs
// (host_sim/tools/tnav_ins_input.hpp: the IMU/GNSS/mag/baro/outage/solution row parser and the strict JSON of
// --config, the whole input taken as one config file). Built and run by tests/fuzz/run_fuzz_csv.sh
// (ctest host_sim.csv_fuzz) with -fsanitize=fuzzer,address,undefined. Besides memory safety it checks the
// contracts: an accepted number is finite and what strtod reads; an accepted row is a frame that encodes, and
// writing it back as CSV and parsing that again gives the same frame bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "drivers/recording/format.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/recording_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_ins_input.hpp"

namespace {

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

bool SameFrame(const tn::drivers::recording::Frame& a, const tn::drivers::recording::Frame& b) {
  return a.type == b.type && a.t_us == b.t_us && a.value_count == b.value_count && a.text_len == b.text_len &&
         std::memcmp(a.values, b.values, sizeof(float) * a.value_count) == 0 &&
         std::memcmp(a.text, b.text, a.text_len) == 0;
}

// Writes `f` as CSV under `h` and parses it back with a fresh parser.
void CheckRoundTrip(const tn::drivers::recording::FileHeader& h, const tn::drivers::recording::Frame& f) {
  tn::host::CsvRecordingParser back;
  std::istringstream is(tn::host::CsvHead(h) + tn::host::CsvRow(f, h.array_sensor_count));
  std::string line, err;
  tn::drivers::recording::Frame g;
  bool have = false, got = false;
  while (std::getline(is, line)) {
    Check(back.Line(line, g, &have, err));
    if (have) {
      Check(!got);
      got = true;
      Check(SameFrame(f, g));
    }
  }
  Check(got);
}

namespace ins_input = tn::host::tools::ins_input;

// A --config text: whatever the parser accepts is a set of known, distinct keys, each holding its kind.
void CheckConfig(const std::string& text) {
  std::vector<ins_input::ConfigEntry> entries;
  std::string err;
  if (!ins_input::ParseConfig(text, "fuzz.json", &entries, &err)) {
    Check(err.rfind("fuzz.json:", 0) == 0);
    return;
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ins_input::OptionSpec* spec = ins_input::FindOption(entries[i].flag);
    Check(spec != nullptr && entries[i].flag != "config");
    for (std::size_t j = 0; j < i; ++j) Check(entries[j].flag != entries[i].flag);
    const std::string& v = entries[i].value;
    std::vector<double> nums;
    std::size_t b = 0;
    bool numbers_ok = true;
    for (;;) {
      const std::size_t c = v.find(',', b);
      double x = 0;
      numbers_ok = numbers_ok && tn::host::tools::csv::ParseDecimal(v.substr(b, c - b).c_str(), &x);
      nums.push_back(x);
      if (c == std::string::npos) break;
      b = c + 1;
    }
    switch (spec->kind) {
      case ins_input::Kind::kSwitch:
        Check(v == "true" || v == "false");
        break;
      case ins_input::Kind::kNumber:
        Check(numbers_ok && nums.size() == 1);
        break;
      case ins_input::Kind::kNumbers:
        Check(numbers_ok && (nums.size() == 1 || nums.size() == 3));
        break;
      case ins_input::Kind::kTriple:
        Check(numbers_ok && nums.size() == 3);
        break;
      case ins_input::Kind::kText:
        Check(!v.empty());
        break;
    }
  }
}

// One line of tnav ins's numeric inputs, as data and as a solution row (NaN allowed there only).
void CheckInsRow(const std::string& line) {
  std::vector<double> v;
  std::string why;
  if (ins_input::ParseRow(line, &v, &why) == ins_input::RowStatus::kData) {
    for (double x : v) Check(std::isfinite(x));
    if (!v.empty()) {
      (void)ins_input::CheckTime(v[0]);
      if (v.size() > 1) (void)ins_input::CheckImuStep(v[0], v[1]);
    }
  }
  if (ins_input::ParseRow(line, &v, &why, true) == ins_input::RowStatus::kData) {
    for (double x : v) Check(std::isfinite(x) || std::isnan(x));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = fmemopen(const_cast<std::uint8_t*>(data), size, "rb");
  if (f == nullptr) return 0;
  tn::host::LineReader lines(f, 4096);
  tn::host::CsvRecordingParser parser;
  std::string line, err;
  tn::drivers::recording::Frame frame;
  bool have_frame = false, parser_ok = true;
  long n = 0;
  CheckConfig(std::string(reinterpret_cast<const char*>(data), size));
  while (lines.Next(line) == tn::host::LineReader::kLine) {
    Check(line.size() <= 4096);
    Check(++n == lines.line_no());
    CheckInsRow(line);
    // Shared cell rules.
    for (const std::string& cell : tn::host::tools::csv::SplitCsv(line)) {
      double v = 0.0;
      if (tn::host::tools::csv::ParseNumber(cell, &v)) {
        Check(std::isfinite(v));
        Check(cell.find('x') == std::string::npos && cell.find('X') == std::string::npos);
      }
      if (tn::host::tools::csv::ParseDecimal(cell.c_str(), &v))
        Check(v == std::strtod(cell.c_str(), nullptr));
    }
    // The recording CSV parser stops at its first error, as tnav log convert does.
    if (!parser_ok) continue;
    parser_ok = parser.Line(line, frame, &have_frame, err);
    if (!parser_ok) {
      Check(err.rfind("line ", 0) == 0);
      continue;
    }
    if (have_frame) {
      Check(parser.have_names());
      std::uint8_t buf[tn::drivers::recording::kMaxFrameSize];
      Check(tn::drivers::recording::EncodeFrame(frame, buf, sizeof buf) > 0);
      for (std::size_t i = 0; i < frame.value_count; ++i) Check(std::isfinite(frame.values[i]));
      CheckRoundTrip(parser.header(), frame);
    }
  }
  std::fclose(f);
  return 0;
}
