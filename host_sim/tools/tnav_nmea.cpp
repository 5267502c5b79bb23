// tnav nmea FILE [--json]: decodes an NMEA 0183 capture with the firmware's parser (drivers/nmea) and prints
// one fix per reporting cycle, then a summary of the sentences read and rejected.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/nmea/nmea.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"

namespace {

namespace nmea = tn::drivers::nmea;

constexpr const char* kUsage =
    "usage: tnav nmea FILE [--json]\n"
    "  Decodes an NMEA 0183 capture (GGA, RMC, GSA, VTG, GSV, GLL from any talker) with the firmware's "
    "parser.\n"
    "  Sentences sharing one UTC time of day are merged into one fix, as gpsd does.\n"
    "  --json  one JSON object per fix: time (UTC ISO 8601, null before a date is known), tod (time of "
    "day),\n"
    "          lat_deg, lon_deg, alt_msl_m, geoid_sep_m, speed_mps, track_deg, mode (1 no fix, 2 2D, 3 3D),\n"
    "          quality, sats, sats_in_view, hdop, pdop, vdop (null when the cycle did not report it);\n"
    "          then one {\"class\":\"SUMMARY\",...} object with sentences read, rejected and why.\n"
    "  Exit status: 0 ok, 1 unreadable file or no NMEA sentence in it, 2 bad arguments.\n";

void FormatTod(std::uint32_t ms, char* out, std::size_t n) {
  std::snprintf(out, n, "%02u:%02u:%02u.%03u", static_cast<unsigned>(ms / 3600000u),
                static_cast<unsigned>(ms / 60000u % 60u), static_cast<unsigned>(ms / 1000u % 60u),
                static_cast<unsigned>(ms % 1000u));
}

void Num(std::string& s, const char* key, bool has, double v, const char* fmt) {
  s += ",\"";
  s += key;
  s += "\":";
  if (!has) {
    s += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  s += buf;
}

void PrintJson(const nmea::Fix& f) {
  char tod[32];
  FormatTod(f.time.ms, tod, sizeof tod);
  std::string s = "{\"class\":\"FIX\",\"time\":";
  if (f.date.valid) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "\"%04u-%02u-%02uT%sZ\"", static_cast<unsigned>(f.date.year),
                  static_cast<unsigned>(f.date.month), static_cast<unsigned>(f.date.day), tod);
    s += buf;
  } else {
    s += "null";
  }
  s += ",\"tod\":\"";
  s += tod;
  s += "\"";
  Num(s, "lat_deg", f.has_position, f.lat_deg, "%.9f");
  Num(s, "lon_deg", f.has_position, f.lon_deg, "%.9f");
  Num(s, "alt_msl_m", f.has_alt, static_cast<double>(f.alt_msl_m), "%.4f");
  Num(s, "geoid_sep_m", f.has_geoid_sep, static_cast<double>(f.geoid_sep_m), "%.3f");
  Num(s, "speed_mps", f.has_speed, static_cast<double>(f.speed_mps), "%.4f");
  Num(s, "track_deg", f.has_track, static_cast<double>(f.track_deg), "%.4f");
  Num(s, "mode", true, static_cast<double>(static_cast<int>(f.mode)), "%.0f");
  Num(s, "quality", f.has_quality, static_cast<double>(f.quality), "%.0f");
  Num(s, "sats", f.has_sats_used, static_cast<double>(f.sats_used), "%.0f");
  Num(s, "sats_in_view", f.sats_in_view != 0, static_cast<double>(f.sats_in_view), "%.0f");
  Num(s, "hdop", f.has_hdop, static_cast<double>(f.hdop), "%.2f");
  Num(s, "pdop", f.has_pdop, static_cast<double>(f.pdop), "%.2f");
  Num(s, "vdop", f.has_vdop, static_cast<double>(f.vdop), "%.2f");
  s += "}\n";
  std::fputs(s.c_str(), stdout);
}

void PrintText(const nmea::Fix& f) {
  char tod[32];
  FormatTod(f.time.ms, tod, sizeof tod);
  std::printf("%s mode %d", tod, static_cast<int>(f.mode));
  if (f.has_position) std::printf("  lat %.9f lon %.9f", f.lat_deg, f.lon_deg);
  if (f.has_alt) std::printf("  alt %.2f m", static_cast<double>(f.alt_msl_m));
  if (f.has_speed) std::printf("  speed %.3f m/s", static_cast<double>(f.speed_mps));
  if (f.has_track) std::printf("  track %.2f deg", static_cast<double>(f.track_deg));
  if (f.has_sats_used) std::printf("  sats %u", static_cast<unsigned>(f.sats_used));
  if (f.has_hdop) std::printf("  hdop %.2f", static_cast<double>(f.hdop));
  std::printf("\n");
}

// What the decoder saw in one capture.
struct NmeaCounts {
  std::uint32_t read = 0, decoded = 0, unsupported = 0, rejected = 0, fix_count = 0;
  std::uint32_t by_type[7] = {};
  std::uint32_t by_error[nmea::kParseErrorCount] = {};
};

// Decodes the whole stream, printing each fix as it completes. False on a read error (errno in *read_errno).
bool DecodeCapture(std::FILE* in, bool json, nmea::LineAssembler& lines, NmeaCounts& c, int* read_errno) {
  nmea::FixAssembler fixes;
  nmea::Sentence sentence;
  nmea::Fix fix;
  auto emit = [&](const nmea::Fix& f) {
    ++c.fix_count;
    if (json) {
      PrintJson(f);
    } else {
      PrintText(f);
    }
  };
  std::uint8_t buf[4096];
  bool read_error = false;
  for (;;) {
    errno = 0;
    const std::size_t n = std::fread(buf, 1, sizeof buf, in);
    *read_errno = errno;
    for (std::size_t i = 0; i < n; ++i) {
      if (!lines.Push(buf[i])) continue;
      ++c.read;
      const nmea::ParseError e = nmea::ParseSentence(lines.Line(), lines.Length(), sentence);
      if (e == nmea::ParseError::kOk) {
        ++c.decoded;
        ++c.by_type[static_cast<int>(sentence.type)];
        if (fixes.Add(sentence, fix)) emit(fix);
      } else if (e == nmea::ParseError::kUnsupported) {
        ++c.unsupported;
      } else {
        ++c.rejected;
        ++c.by_error[static_cast<int>(e)];
      }
    }
    if (n < sizeof buf) {
      read_error = std::ferror(in) != 0;
      break;
    }
  }
  if (read_error) return false;
  if (fixes.Flush(fix)) emit(fix);
  return true;
}

void PrintSummaryJson(const NmeaCounts& c, const nmea::LineAssembler& lines) {
  std::printf(
      "{\"class\":\"SUMMARY\",\"lines\":%u,\"decoded\":%u,\"unsupported\":%u,\"rejected\":%u,\"fixes\":%u",
      c.read, c.decoded, c.unsupported, c.rejected, c.fix_count);
  std::printf(",\"by_type\":{");
  for (int t = 0; t < 6; ++t) {
    std::printf("%s\"%s\":%u", t ? "," : "", nmea::ToString(static_cast<nmea::SentenceType>(t)),
                c.by_type[t]);
  }
  std::printf("},\"rejected_by_reason\":{");
  bool first = true;
  for (std::size_t e = 2; e < nmea::kParseErrorCount; ++e) {
    if (c.by_error[e] == 0) continue;
    std::printf("%s\"%s\":%u", first ? "" : ",", nmea::ToString(static_cast<nmea::ParseError>(e)),
                c.by_error[e]);
    first = false;
  }
  std::printf("},\"garbage_bytes\":%u,\"overlong_lines\":%u,\"truncated_lines\":%u}\n", lines.GarbageBytes(),
              lines.OverlongLines(), lines.TruncatedLines());
}

void PrintSummaryText(const NmeaCounts& c, const nmea::LineAssembler& lines) {
  std::printf("summary: %u lines, %u decoded, %u unsupported, %u rejected, %u fixes\n", c.read, c.decoded,
              c.unsupported, c.rejected, c.fix_count);
  for (std::size_t e = 2; e < nmea::kParseErrorCount; ++e) {
    if (c.by_error[e] != 0) {
      std::printf("  rejected %u: %s\n", c.by_error[e], nmea::ToString(static_cast<nmea::ParseError>(e)));
    }
  }
  std::printf("  garbage bytes %u, overlong lines %u, truncated lines %u\n", lines.GarbageBytes(),
              lines.OverlongLines(), lines.TruncatedLines());
}

int RunNmea(int argc, char** argv) {
  bool json = false;
  std::vector<std::string> files;
  tn::host::tools::args::Parser args("tnav nmea");
  args.Flag("--json", &json).Positional(&files, 1);
  if (const int rc = args.Run(argc, argv, 1, [](std::FILE* out) { std::fputs(kUsage, out); }); rc >= 0)
    return rc;
  if (files.empty()) {
    std::fprintf(stderr, "tnav nmea: error: no FILE given (see tnav nmea --help)\n");
    return 2;
  }
  const char* path = files[0].c_str();
  std::string open_error;
  std::FILE* in = tn::host::OpenInput(files[0], open_error);
  if (in == nullptr) {
    std::fprintf(stderr, "tnav nmea: error: %s\n", open_error.c_str());
    return 1;
  }
  nmea::LineAssembler lines;
  NmeaCounts c;
  int read_errno = 0;
  const bool read_ok = DecodeCapture(in, json, lines, c, &read_errno);
  tn::host::CloseInput(in);
  if (!read_ok) {
    std::fprintf(stderr, "tnav nmea: error: cannot read '%s': %s\n", path,
                 std::strerror(read_errno ? read_errno : EIO));
    return 1;
  }
  if (json) {
    PrintSummaryJson(c, lines);
  } else {
    PrintSummaryText(c, lines);
  }
  if (c.decoded == 0) {
    std::fprintf(stderr, "tnav nmea: error: '%s' holds no valid NMEA sentence (%u lines, %u rejected)\n",
                 path, c.read, c.rejected);
    return 1;
  }
  return 0;
}

}  // namespace

TNAV_COMMAND(nmea, "NMEA 0183 capture: fixes as text or JSON, sentence statistics", RunNmea);
