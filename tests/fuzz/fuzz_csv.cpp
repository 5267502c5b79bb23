// libFuzzer target for the CSV readers of tnav: the bounded line reader (host_sim/host_io.hpp), the number and
// cell rules every tool shares (host_sim/tools/csv_util.hpp) and the recording CSV parser behind
// `tnav log convert IN.csv OUT.tnr` (host_sim/recording_io.hpp). Built and run by tests/fuzz/run_fuzz_csv.sh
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
  while (lines.Next(line) == tn::host::LineReader::kLine) {
    Check(line.size() <= 4096);
    Check(++n == lines.line_no());
    // Shared cell rules.
    for (const std::string& cell : tn::host::tools::csv::SplitCsv(line)) {
      double v = 0.0;
      if (tn::host::tools::csv::ParseNumber(cell, &v)) {
        Check(std::isfinite(v));
        Check(cell.find('x') == std::string::npos && cell.find('X') == std::string::npos);
      }
      if (tn::host::tools::csv::ParseDecimal(cell.c_str(), &v)) Check(v == std::strtod(cell.c_str(), nullptr));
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
