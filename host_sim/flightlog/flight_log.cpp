// Flight logs by their content (flight_log.hpp): format detection and the dispatch to each reader.
#include "host_sim/flightlog/flight_log.hpp"

#include <cstdio>
#include <cstring>

#include "host_sim/flightlog/dataflash_reader.hpp"
#include "host_sim/flightlog/ulog_reader.hpp"
#include "host_sim/host_io.hpp"

namespace tn::flightlog {

Format DetectFormat(const unsigned char* head, std::size_t n) {
  static const unsigned char kULogMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
  if (n >= sizeof kULogMagic && std::memcmp(head, kULogMagic, sizeof kULogMagic) == 0) return Format::kULog;
  if (n >= 2 && head[0] == 0xA3 && head[1] == 0x95) return Format::kDataFlashBinary;
  std::size_t k = 0;
  if (n >= 3 && head[0] == 0xEF && head[1] == 0xBB && head[2] == 0xBF) k = 3;  // UTF-8 byte-order mark
  if (n >= k + 4 && std::memcmp(head + k, "FMT,", 4) == 0) return Format::kDataFlashText;
  return Format::kUnknown;
}

const char* FormatName(Format f) {
  switch (f) {
    case Format::kDataFlashBinary:
      return "DataFlash binary";
    case Format::kDataFlashText:
      return "DataFlash text";
    case Format::kULog:
      return "ULog";
    case Format::kUnknown:
      break;
  }
  return "unknown";
}

bool ReadFlightLog(const std::string& path, FlightLogSink& sink, ReadReport& report) {
  report = ReadReport{};
  std::string err;
  std::FILE* f = tn::host::OpenRegularInput(path, err);
  if (f == nullptr) {
    report.first_error = err;
    return false;
  }
  unsigned char head[8] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  const Format format = DetectFormat(head, n);
  bool ok = false;
  if (std::fseek(f, 0, SEEK_SET) != 0) {
    report.first_error = "cannot read '" + path + "': " + std::strerror(errno);
  } else if (format == Format::kDataFlashBinary || format == Format::kDataFlashText) {
    ok = ReadDataFlash(f, sink, report);
  } else if (format == Format::kULog) {
    ok = ReadULog(f, sink, report);
  } else {
    report.first_error =
        "'" + path +
        "' is not a flight log (neither DataFlash, which starts 0xA3 0x95 or \"FMT,\", nor ULog)";
  }
  tn::host::CloseInput(f);
  return ok;
}

}  // namespace tn::flightlog
