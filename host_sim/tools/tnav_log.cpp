// tnav log info|convert: inspect recordings and convert between the binary format and CSV (docs/formats.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "host_sim/recording_io.hpp"
#include "host_sim/synth_recording.hpp"
#include "host_sim/tools/tnav_command.hpp"

namespace {

constexpr const char* kUsage =
    "usage: tnav log info FILE.tnr [--json]\n"
    "       tnav log convert IN OUT      (IN .tnr -> OUT .csv, or IN .csv -> OUT .tnr)\n"
    "       tnav log synth OUT.tnr [--duration-s S] [--seed N] [--truth TRUTH.csv] [--gps-noise-m M]\n"
    "                      [--gps-outage-s START END]\n"
    "                                    (synthetic demo recording from a closed-form trajectory; no GPS\n"
    "                                    sentences from START to END s: an outage)\n"
    "Reads tetranav recordings (docs/formats.md); damaged frames are skipped and counted.\n";

bool EndsWith(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

int Error(const std::string& msg, int code) {
  std::fprintf(stderr, "tnav log: error: %s\n", msg.c_str());
  return code;
}

int Info(const std::string& path, bool json) {
  tn::host::Recording rec;
  std::string err;
  if (!tn::host::ReadRecordingFile(path, rec, err)) return Error(path + ": " + err, 1);
  std::map<std::string, std::size_t> counts;
  for (const auto& f : rec.frames) ++counts[tn::recording::TypeName(f.type)];
  const double t0 = rec.frames.empty() ? 0.0 : static_cast<double>(rec.frames.front().t_us) * 1e-6;
  const double t1 = rec.frames.empty() ? 0.0 : static_cast<double>(rec.frames.back().t_us) * 1e-6;
  const auto& h = rec.header;
  const auto& s = rec.stats;
  const std::string desc(h.description, strnlen(h.description, sizeof h.description));
  if (json) {
    std::printf("{\"version\":%u,\"sensor_set\":%u,\"array_sensor_count\":%u,\"array_cube_side_m\":%.6g,"
                "\"accel_rate_hz\":%u,\"gyro_rate_hz\":%u,\"mag_rate_hz\":%u,\"air_rate_hz\":%u,\"gps_baud\":%u,"
                "\"calibration_id\":%u,\"description\":\"%s\",\"t_start_s\":%.6f,\"t_end_s\":%.6f,\"frames\":{",
                h.version, h.sensor_set, h.array_sensor_count, static_cast<double>(h.array_cube_side_m),
                h.accel_rate_hz, h.gyro_rate_hz, h.mag_rate_hz, h.air_rate_hz, h.gps_baud, h.calibration_id,
                desc.c_str(), t0, t1);
    bool first = true;
    for (const auto& [name, n] : counts) {
      std::printf("%s\"%s\":%zu", first ? "" : ",", name.c_str(), n);
      first = false;
    }
    std::printf("},\"frames_ok\":%u,\"crc_errors\":%u,\"bad_length\":%u,\"unknown_type\":%u,\"truncated\":%u,"
                "\"time_reversals\":%u,\"bytes_skipped\":%llu}\n",
                s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated, s.time_reversals,
                static_cast<unsigned long long>(s.bytes_skipped));
    return 0;
  }
  std::printf("recording %s: format v%u, \"%s\"\n", path.c_str(), h.version, desc.c_str());
  std::printf("  array: %u accelerometers, cube side %.4g m, %u Hz; gyro %u Hz; mag %u Hz; air %u Hz; GPS %u baud\n",
              h.array_sensor_count, static_cast<double>(h.array_cube_side_m), h.accel_rate_hz, h.gyro_rate_hz,
              h.mag_rate_hz, h.air_rate_hz, h.gps_baud);
  std::printf("  calibration id 0x%08x; time %.6f s .. %.6f s\n", h.calibration_id, t0, t1);
  for (const auto& [name, n] : counts) std::printf("  %-12s %zu frames\n", name.c_str(), n);
  std::printf("  valid %u, CRC errors %u, bad length %u, unknown type %u, truncated %u, time reversals %u, "
              "bytes skipped %llu\n",
              s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated, s.time_reversals,
              static_cast<unsigned long long>(s.bytes_skipped));
  return 0;
}

int Convert(const std::string& in, const std::string& out) {
  tn::host::Recording rec;
  std::string err;
  if (EndsWith(in, ".csv")) {
    std::ifstream f(in);
    if (!f) return Error("cannot open '" + in + "'", 1);
    std::stringstream ss;
    ss << f.rdbuf();
    if (!tn::host::CsvToRecording(ss.str(), rec, err)) return Error(in + ": " + err, 1);
    if (!tn::host::WriteRecordingFile(out, rec, err)) return Error(err, 1);
    std::fprintf(stderr, "tnav log: wrote %zu frames to %s\n", rec.frames.size(), out.c_str());
    return 0;
  }
  if (!tn::host::ReadRecordingFile(in, rec, err)) return Error(in + ": " + err, 1);
  std::ofstream f(out, std::ios::trunc);
  if (!f) return Error("cannot create '" + out + "'", 1);
  f << tn::host::RecordingToCsv(rec);
  if (!f) return Error("write error on '" + out + "'", 1);
  const auto& s = rec.stats;
  std::fprintf(stderr, "tnav log: wrote %zu frames to %s (skipped: %u CRC errors, %u bad length, %u truncated)\n",
               rec.frames.size(), out.c_str(), s.crc_errors, s.bad_length, s.truncated);
  return 0;
}

bool ParseNumber(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

int Synth(int argc, char** argv) {
  tn::host::SynthParams p;
  std::string out, truth_path;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    double v = 0;
    if (a == "--duration-s" || a == "--seed" || a == "--gps-noise-m") {
      if (!has_value || !ParseNumber(argv[i + 1], v)) return Error(a + " needs a number", 2);
      ++i;
      if (a == "--duration-s") p.duration_s = v;
      else if (a == "--gps-noise-m") p.gps_noise_m = v;
      else {
        if (v < 0 || v > 4294967295.0 || v != std::floor(v)) return Error("--seed must be a non-negative integer", 2);
        p.seed = static_cast<std::uint32_t>(v);
      }
    } else if (a == "--gps-outage-s") {
      double b = 0;
      if (i + 2 >= argc || !ParseNumber(argv[i + 1], v) || !ParseNumber(argv[i + 2], b) || v < 0 || b <= v) {
        return Error("--gps-outage-s needs START END seconds with 0 <= START < END", 2);
      }
      p.gps_outage_start_s = v;
      p.gps_outage_end_s = b;
      i += 2;
    } else if (a == "--truth") {
      if (!has_value) return Error("--truth needs a file", 2);
      truth_path = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      return Error("unknown option " + a, 2);
    } else if (out.empty()) {
      out = a;
    } else {
      return Error("synth takes one output file", 2);
    }
  }
  if (out.empty()) return Error("synth needs an OUT file", 2);
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  if (!tn::host::GenerateSynthRecording(p, rec, truth, err)) return Error(err, 2);
  if (!tn::host::WriteRecordingFile(out, rec, err)) return Error(err, 1);
  if (!truth_path.empty()) {
    std::ofstream f(truth_path, std::ios::trunc);
    if (!f) return Error("cannot create '" + truth_path + "'", 1);
    f << "t_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg\n";
    char line[256];
    constexpr double kDeg = 57.29577951308232;
    for (const auto& t : truth) {
      std::snprintf(line, sizeof line, "%.3f,%.9f,%.9f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t.t_s, t.lat_deg,
                    t.lon_deg, t.h_m, t.vel_ned_mps[0], t.vel_ned_mps[1], t.vel_ned_mps[2], t.roll_rad * kDeg,
                    t.pitch_rad * kDeg, t.yaw_rad * kDeg);
      f << line;
    }
    if (!f) return Error("write error on '" + truth_path + "'", 1);
  }
  std::fprintf(stderr, "tnav log: wrote %zu frames (%.1f s) to %s\n", rec.frames.size(), p.duration_s, out.c_str());
  return 0;
}

int RunLog(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string sub = argv[1];
  if (sub == "info") {
    bool json = false;
    std::string path;
    for (int i = 2; i < argc; ++i) {
      if (std::strcmp(argv[i], "--json") == 0) json = true;
      else if (argv[i][0] == '-') return Error(std::string("unknown option ") + argv[i], 2);
      else if (path.empty()) path = argv[i];
      else return Error("info takes one file", 2);
    }
    if (path.empty()) return Error("info needs a FILE", 2);
    return Info(path, json);
  }
  if (sub == "convert") {
    if (argc != 4) return Error("convert needs IN and OUT", 2);
    const std::string in = argv[2], out = argv[3];
    const bool ok = (EndsWith(in, ".csv") && !EndsWith(out, ".csv")) || (!EndsWith(in, ".csv") && EndsWith(out, ".csv"));
    if (!ok) return Error("one of IN and OUT must end in .csv and the other not", 2);
    return Convert(in, out);
  }
  if (sub == "synth") return Synth(argc, argv);
  return Error("unknown subcommand '" + sub + "' (info, convert, synth)", 2);
}

}  // namespace

TNAV_COMMAND(log, "recordings: info, convert between binary and CSV", RunLog);
