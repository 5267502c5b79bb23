// tnav log info|convert|synth|import: inspect recordings and convert between the binary format and CSV
// (docs/formats.md); summarise and import autopilot flight logs (docs/flight_logs.md).
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "host_sim/flightlog/flight_import.hpp"
#include "host_sim/flightlog/flight_tnr.hpp"
#include "host_sim/json_text.hpp"
#include "host_sim/recording_io.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/synth_recording.hpp"
#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/units.hpp"

namespace {

constexpr const char* kUsage =
    "usage: tnav log info FILE.tnr|FLIGHT [--json]\n"
    "       tnav log import FLIGHT OUTDIR [--imu N] [--mag N] [--baro N]\n"
    "       tnav log import FLIGHT --tnr OUT.tnr [--imu N] [--mag N] [--baro N] [--duration-s S]\n"
    "                                    (the flight re-encoded as the unit's recording: docs/formats.md)\n"
    "                                    (an ArduPilot DataFlash .bin/.log -> the text set of tnav ins:\n"
    "                                    imu.txt gnss.txt mag.txt baro.txt airspeed.txt reference.nav "
    "meta.json)\n"
    "       tnav log convert IN OUT      (IN .tnr -> OUT .csv, or IN .csv -> OUT .tnr)\n"
    "       tnav log synth OUT.tnr [--duration-s S (0 < S <= 3600)] [--seed N] [--truth TRUTH.csv]\n"
    "                      [--gps-noise-m M]\n"
    "                      [--gps-outage-s START END] [--wind-ned-mps N E] [--pitot-scale K]\n"
    "                      [--gyro-bias-dps X,Y,Z [--gyro-bias-from-s T]] [--turn-rate-dps R]\n"
    "                                    (synthetic demo recording from a closed-form trajectory; no GPS\n"
    "                                    sentences from START to END s: an outage; a steady wind N, E\n"
    "                                    m/s (the air mass velocity) and a pitot reading K x the true\n"
    "                                    airspeed in the air-data frames; a constant offset of each\n"
    "                                    LISY300 (deg/s, each within +-10), from T s on (default 0);\n"
    "                                    the last phase's turn rate (deg/s, default 5.73, within +-90))\n"
    "Reads tetranav recordings (docs/formats.md) as a stream; damaged frames are skipped and counted, a "
    "header\n"
    "with one or two flipped bits is repaired, a file holding several recordings is shown (info) and "
    "refused\n"
    "by tetranav-sim --replay (as is one whose time runs beyond 30 days or stops for over an hour: info\n"
    "warns). A bad CSV is rejected at its first bad line (the output is not written).\n"
    "A flight log (FLIGHT) is told by its content, not its name; damaged parts are skipped, counted and the\n"
    "first named by its byte offset (docs/flight_logs.md).\n"
    "Exit status: 0 ok, 1 unreadable or bad input (or a write error), 2 bad arguments.\n";

bool EndsWith(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

int Error(const std::string& msg, int code) {
  std::fprintf(stderr, "tnav log: error: %s\n", msg.c_str());
  return code;
}

using tn::host::JsonString;

// Where one recording in the file ends and the next begins (a further header, or a sensor's time going back).
struct Boundary {
  std::uint64_t offset;
  std::uint64_t t_us;
  bool header;
};

// What one pass over a recording finds: frames per type, time span, where further recordings begin.
struct RecordingScan {
  std::map<std::string, std::size_t> counts;
  std::uint64_t t_min = UINT64_MAX, t_max = 0;
  std::vector<Boundary> boundaries;  // the first kMaxListed only (memory stays bounded)
  tn::host::ReplayTimeCheck times;
  double T0_s() const { return static_cast<double>(t_min) * 1e-6; }
  double T1_s() const { return static_cast<double>(t_max) * 1e-6; }
};

// Reads every frame. False with the reader's error.
bool ScanRecording(tn::host::RecordingReader& reader, RecordingScan& scan) {
  constexpr std::size_t kMaxListed = 20;
  std::uint32_t segments = 0, headers = 0;
  tn::drivers::recording::Frame f;
  tn::host::RecordingReader::Status st;
  while ((st = reader.Next(f)) == tn::host::RecordingReader::kFrame) {
    ++scan.counts[tn::drivers::recording::TypeName(f.type)];
    if (f.type != tn::drivers::recording::FrameType::kEvent) scan.times.Add(f.t_us);
    scan.t_min = std::min(scan.t_min, f.t_us);
    scan.t_max = std::max(scan.t_max, f.t_us);
    const auto& s = reader.stats();
    if (s.segments > 1 && s.segments != segments && scan.boundaries.size() < kMaxListed) {
      scan.boundaries.push_back({reader.frame_offset(), f.t_us, s.headers != headers});
    }
    segments = s.segments;
    headers = s.headers;
  }
  if (scan.t_min == UINT64_MAX) scan.t_min = 0;
  return st != tn::host::RecordingReader::kError;
}

void PrintRecordingJson(const tn::host::RecordingReader& reader, const RecordingScan& scan) {
  const auto& h = reader.header();
  const auto& s = reader.stats();
  const double t0 = scan.T0_s(), t1 = scan.T1_s();
  const std::string desc(h.description, strnlen(h.description, sizeof h.description));
  std::printf(
      "{\"version\":%u,\"sensor_set\":%u,\"array_sensor_count\":%u,\"array_cube_side_m\":%.6g,"
      "\"accel_rate_hz\":%u,\"gyro_rate_hz\":%u,\"mag_rate_hz\":%u,\"air_rate_hz\":%u,\"gps_baud\":%u,"
      "\"calibration_id\":%u,\"description\":%s,\"header_bits_repaired\":%d,\"t_start_s\":%.6f,"
      "\"t_end_s\":%.6f,\"frames\":{",
      h.version, h.sensor_set, h.array_sensor_count, static_cast<double>(h.array_cube_side_m),
      h.accel_rate_hz, h.gyro_rate_hz, h.mag_rate_hz, h.air_rate_hz, h.gps_baud, h.calibration_id,
      JsonString(desc).c_str(), reader.header_bits_repaired(), t0, t1);
  bool first = true;
  for (const auto& [name, n] : scan.counts) {
    std::printf("%s\"%s\":%zu", first ? "" : ",", name.c_str(), n);
    first = false;
  }
  std::printf(
      "},\"frames_ok\":%u,\"crc_errors\":%u,\"bad_length\":%u,\"unknown_type\":%u,\"truncated\":%u,"
      "\"time_reversals\":%u,\"stream_reversals\":%u,\"headers\":%u,\"segments\":%u,"
      "\"bytes_skipped\":%llu,\"boundaries\":[",
      s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated, s.time_reversals,
      s.stream_reversals, s.headers, s.segments, static_cast<unsigned long long>(s.bytes_skipped));
  for (std::size_t i = 0; i < scan.boundaries.size(); ++i) {
    std::printf("%s{\"byte\":%llu,\"t_s\":%.6f,\"cause\":\"%s\"}", i ? "," : "",
                static_cast<unsigned long long>(scan.boundaries[i].offset),
                static_cast<double>(scan.boundaries[i].t_us) * 1e-6,
                scan.boundaries[i].header ? "header" : "time_back");
  }
  const std::string why = scan.times.Problem();
  std::printf("],\"replay_time_problem\":%s}\n", why.empty() ? "null" : JsonString(why).c_str());
}

void PrintRecordingText(const std::string& path, const tn::host::RecordingReader& reader,
                        const RecordingScan& scan) {
  const auto& h = reader.header();
  const auto& s = reader.stats();
  const double t0 = scan.T0_s(), t1 = scan.T1_s();
  const std::string desc(h.description, strnlen(h.description, sizeof h.description));
  std::printf("recording %s: format v%u, \"%s\"\n", path.c_str(), h.version, desc.c_str());
  if (reader.header_bits_repaired() > 0) {
    std::printf("  header: CRC mismatch, %d flipped bit%s repaired\n", reader.header_bits_repaired(),
                reader.header_bits_repaired() > 1 ? "s" : "");
  }
  std::printf(
      "  array: %u accelerometers, cube side %.4g m, %u Hz; gyro %u Hz; mag %u Hz; air %u Hz; GPS %u baud\n",
      h.array_sensor_count, static_cast<double>(h.array_cube_side_m), h.accel_rate_hz, h.gyro_rate_hz,
      h.mag_rate_hz, h.air_rate_hz, h.gps_baud);
  std::printf("  calibration id 0x%08x; time %.6f s .. %.6f s\n", h.calibration_id, t0, t1);
  for (const auto& [name, n] : scan.counts) std::printf("  %-12s %zu frames\n", name.c_str(), n);
  std::printf("  valid %u, CRC errors %u, bad length %u, unknown type %u, truncated %u, bytes skipped %llu\n",
              s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated,
              static_cast<unsigned long long>(s.bytes_skipped));
  std::printf(
      "  time reversals %u: frames older than the frame before them; normal, the sensor streams\n"
      "    interleave (a GPS sentence is stamped at its fix and written after later IMU frames)\n",
      s.time_reversals);
  std::printf("  stream reversals %u: a sensor's own time going back (never in a healthy recording)\n",
              s.stream_reversals);
  if (const std::string why = scan.times.Problem(); !why.empty()) {
    std::printf("  WARNING: implausible time span, tetranav-sim --replay refuses it: %s\n", why.c_str());
  }
  if (s.segments > 1) {
    std::printf(
        "  WARNING: %u recordings in this file (%u further headers); tetranav-sim --replay refuses it:\n",
        s.segments, s.headers);
    for (const Boundary& b : scan.boundaries) {
      std::printf(
          "    new recording at byte %llu, t %.6f s: %s\n", static_cast<unsigned long long>(b.offset),
          static_cast<double>(b.t_us) * 1e-6,
          b.header ? "a further file header (concatenated files)" : "time goes back (restarted capture)");
    }
  }
}

int Info(const std::string& path, bool json) {
  tn::host::RecordingReader reader;
  std::string err;
  if (!reader.Open(path, err)) return Error(err, 1);
  RecordingScan scan;
  if (!ScanRecording(reader, scan)) return Error(reader.error(), 1);
  if (json) {
    PrintRecordingJson(reader, scan);
  } else {
    PrintRecordingText(path, reader, scan);
  }
  return 0;
}

// ---- flight logs ------------------------------------------------------------------------------------------
bool IsFlightLog(const std::string& path) {
  std::string err;
  std::FILE* f = tn::host::OpenInput(path, err);
  if (f == nullptr || f == stdin) {
    tn::host::CloseInput(f);
    return false;
  }
  unsigned char head[8] = {};
  const std::size_t n = std::fread(head, 1, sizeof head, f);
  tn::host::CloseInput(f);
  return tn::flightlog::DetectFormat(head, n) != tn::flightlog::Format::kUnknown;
}

std::string DamageLine(const tn::flightlog::ReadReport& r) {
  char b[256];
  std::snprintf(b, sizeof b, "%llu bytes skipped, %llu messages of unknown type, %llu bad messages%s",
                static_cast<unsigned long long>(r.skipped_bytes),
                static_cast<unsigned long long>(r.unknown_messages),
                static_cast<unsigned long long>(r.bad_messages), r.truncated ? ", truncated" : "");
  return b;
}

std::string Num(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[48];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// The parameters every user of the import asks about; all of them are in meta.json.
constexpr const char* kShownParams[] = {
    "ARSPD_RATIO", "ARSPD_USE",       "ARSPD_AUTOCAL",    "AHRS_ORIENTATION", "AHRS_EKF_TYPE",
    "COMPASS_DEC", "COMPASS_PRIMARY", "INS_ACCEL_FILTER", "INS_GYRO_FILTER",  "EK2_ENABLE",
    "EK3_ENABLE",  "GPS_TYPE",        "GPS_DELAY_MS",     "FRAME_CLASS"};

// The sensor streams of a flight log by name, in the order they are shown.
using SensorStreams = std::array<std::pair<const char*, const std::map<int, tn::flightlog::StreamStats>*>, 6>;
SensorStreams Sensors(const tn::flightlog::FlightSummary& s) {
  return {{{"imu", &s.imu},
           {"imu_delta", &s.imu_delta},
           {"gps", &s.gps},
           {"mag", &s.mag},
           {"baro", &s.baro},
           {"airspeed", &s.airspeed}}};
}

void PrintFlightJson(const tn::flightlog::FlightSummary& s) {
  const tn::flightlog::ReadReport& r = s.report;
  const double duration = std::isfinite(s.all.t1_s) ? s.all.t1_s - s.all.t0_s : 0.0;
  const SensorStreams sensors = Sensors(s);
  std::printf(
      "{\"format\":%s,\"vehicle\":%s,\"firmware\":%s,\"frame\":%s,\"t_start_s\":%s,\"t_end_s\":%s,"
      "\"duration_s\":%s,\"sensors\":{",
      JsonString(tn::flightlog::FormatName(r.format)).c_str(), JsonString(s.vehicle).c_str(),
      JsonString(s.firmware).c_str(), JsonString(s.frame).c_str(), Num(s.all.t0_s).c_str(),
      Num(s.all.t1_s).c_str(), Num(duration).c_str());
  bool first = true;
  for (const auto& [name, m] : sensors) {
    std::printf("%s\"%s\":[", first ? "" : ",", name);
    first = false;
    bool f2 = true;
    for (const auto& [inst, st] : *m) {
      std::printf("%s{\"instance\":%d,\"n\":%llu,\"rate_hz\":%s,\"t0_s\":%s,\"t1_s\":%s}", f2 ? "" : ",",
                  inst, static_cast<unsigned long long>(st.n), Num(st.Rate_hz(), "%.3f").c_str(),
                  Num(st.t0_s).c_str(), Num(st.t1_s).c_str());
      f2 = false;
    }
    std::printf("]");
  }
  std::printf("},\"onboard\":{");
  first = true;
  for (const auto& [name, st] : s.onboard) {
    std::printf("%s\"%s\":{\"n\":%llu,\"rate_hz\":%s}", first ? "" : ",", name.c_str(),
                static_cast<unsigned long long>(st.n), Num(st.Rate_hz(), "%.3f").c_str());
    first = false;
  }
  std::printf("},\"gps_fix\":{\"n\":%llu,\"t0_s\":%s,\"t1_s\":%s,\"week\":%s},\"params\":{",
              static_cast<unsigned long long>(s.gps_fix.n), Num(s.gps_fix.t0_s).c_str(),
              Num(s.gps_fix.t1_s).c_str(), Num(s.gps_week).c_str());
  first = true;
  for (const char* p : kShownParams) {
    const auto it = s.params.find(p);
    if (it == s.params.end()) continue;
    std::printf("%s\"%s\":%s", first ? "" : ",", p, Num(it->second, "%.9g").c_str());
    first = false;
  }
  std::printf("},\"n_params\":%zu,\"messages\":{", s.params.size());
  first = true;
  for (const auto& [name, n] : s.message_counts) {
    std::printf("%s%s:%llu", first ? "" : ",", JsonString(name).c_str(), static_cast<unsigned long long>(n));
    first = false;
  }
  std::printf(
      "},\"bytes\":%llu,\"messages_decoded\":%llu,\"skipped_bytes\":%llu,\"unknown_messages\":%llu,"
      "\"bad_messages\":%llu,\"truncated\":%s,\"first_error\":%s}\n",
      static_cast<unsigned long long>(r.bytes), static_cast<unsigned long long>(r.messages),
      static_cast<unsigned long long>(r.skipped_bytes), static_cast<unsigned long long>(r.unknown_messages),
      static_cast<unsigned long long>(r.bad_messages), r.truncated ? "true" : "false",
      r.first_error.empty() ? "null" : JsonString(r.first_error).c_str());
}

void PrintFlightText(const std::string& path, const tn::flightlog::FlightSummary& s) {
  const tn::flightlog::ReadReport& r = s.report;
  const double duration = std::isfinite(s.all.t1_s) ? s.all.t1_s - s.all.t0_s : 0.0;
  const SensorStreams sensors = Sensors(s);
  std::printf("flight log %s: %s, %llu bytes, %llu messages\n", path.c_str(),
              tn::flightlog::FormatName(r.format), static_cast<unsigned long long>(r.bytes),
              static_cast<unsigned long long>(r.messages));
  std::printf("  vehicle %s%s%s; firmware %s\n", s.vehicle.empty() ? "unknown" : s.vehicle.c_str(),
              s.frame.empty() ? "" : ", frame ", s.frame.c_str(),
              s.firmware.empty() ? "unknown" : s.firmware.c_str());
  std::printf("  time %.3f s .. %.3f s (%.1f s)\n", s.all.t0_s, s.all.t1_s, duration);
  for (const auto& [name, m] : sensors) {
    if (m->empty()) {
      std::printf("  %-10s none\n", name);
      continue;
    }
    for (const auto& [inst, st] : *m) {
      std::printf("  %-10s #%d: %llu records, %.1f Hz, %.3f .. %.3f s\n", name, inst,
                  static_cast<unsigned long long>(st.n), st.Rate_hz(), st.t0_s, st.t1_s);
    }
  }
  for (const auto& [name, st] : s.onboard) {
    std::printf("  onboard    %s: %llu records, %.1f Hz\n", name.c_str(),
                static_cast<unsigned long long>(st.n), st.Rate_hz());
  }
  if (s.gps_fix.n == 0) {
    std::printf("  GPS fix    none (no GPS record with status >= 3)\n");
  } else {
    std::printf("  GPS fix    %llu fixes (status >= 3), %.3f .. %.3f s, GPS week %s\n",
                static_cast<unsigned long long>(s.gps_fix.n), s.gps_fix.t0_s, s.gps_fix.t1_s,
                Num(s.gps_week, "%.0f").c_str());
  }
  std::printf("  parameters %zu", s.params.size());
  for (const char* p : kShownParams) {
    const auto it = s.params.find(p);
    if (it != s.params.end()) std::printf(", %s %.6g", p, it->second);
  }
  std::printf("\n  messages  ");
  int col = 0;
  for (const auto& [name, n] : s.message_counts) {
    if (name.find('[') != std::string::npos) continue;
    std::printf("%s %s %llu", col++ % 6 == 0 && col > 1 ? "\n            " : (col > 1 ? "," : ""),
                name.c_str(), static_cast<unsigned long long>(n));
  }
  std::printf("\n  damage     %s\n", DamageLine(r).c_str());
  if (!r.first_error.empty()) std::printf("  first error %s\n", r.first_error.c_str());
}

int FlightInfo(const std::string& path, bool json) {
  tn::flightlog::FlightSummary s;
  if (!tn::flightlog::SummariseFlightLog(path, &s)) return Error(s.report.first_error, 1);
  if (json) {
    PrintFlightJson(s);
  } else {
    PrintFlightText(path, s);
  }
  return 0;
}

void PrintClips(const char* name, const tn::host::SensorQuantiser& q) {
  std::fprintf(stderr, " %s %llu/%llu", name, static_cast<unsigned long long>(q.clipped),
               static_cast<unsigned long long>(q.values));
}

int ImportTnr(const std::string& flight, const std::string& out, const tn::flightlog::ImportOptions& o,
              double duration_s) {
  tn::flightlog::TnrResult res;
  std::string err;
  if (!tn::flightlog::ExportFlightTnr(flight, out, o, duration_s, &res, &err)) return Error(err, 1);
  const auto& src = res.sources;
  std::fprintf(stderr,
               "tnav log: encoded %s into %s: %.2f s from log time %.3f s (t = 0), %llu IMU sets at %d Hz "
               "(IMU #%d, linear interpolation%s), "
               "%llu magnetometer (#%d), %llu GPS fixes (#%d), %llu air-data (baro #%d)\n",
               flight.c_str(), out.c_str(), res.t1_s - res.t0_s, res.t0_s,
               static_cast<unsigned long long>(res.imu_samples), tn::flightlog::kTnrImuRate_hz, src.imu,
               src.imu_from_deltas ? ", from increments" : "",
               static_cast<unsigned long long>(res.mag_frames), src.mag,
               static_cast<unsigned long long>(res.gps_fixes), src.gps,
               static_cast<unsigned long long>(res.air_frames), src.baro);
  std::fputs("tnav log: clipped at the sensors' range (clipped/values):", stderr);
  PrintClips("H48C", res.h48c);
  PrintClips("LISY300", res.lisy300);
  PrintClips("HMC5883L", res.hmc5883l);
  PrintClips("SCP1000", res.scp1000);
  PrintClips("MPXV7002DP", res.mpxv7002);
  std::fprintf(stderr, "; IMU gaps > 0.05 s: %llu\n", static_cast<unsigned long long>(res.imu_gaps));
  if (res.gps_fixes == 0)
    std::fprintf(stderr, "tnav log: warning: no GPS fix (status >= 3) in %s\n", flight.c_str());
  return 0;
}

int Import(int argc, char** argv) {
  long long imu = -1, mag = -1, baro = -1;
  std::vector<std::string> files;
  std::string tnr;
  bool have_tnr = false, have_duration = false;
  double duration_s = 0;
  tn::host::tools::args::Parser args("tnav log");
  args.Integer("--imu", &imu, 0, 255)
      .Integer("--mag", &mag, 0, 255)
      .Integer("--baro", &baro, 0, 255)
      .Text("--tnr", &tnr, &have_tnr)
      .Number("--duration-s", &duration_s, 0, 1e7, &have_duration, true)
      .Positional(&files, 2);
  if (const int rc = args.Run(argc, argv, 2, [](std::FILE* out) { std::fputs(kUsage, out); }); rc >= 0)
    return rc;
  tn::flightlog::ImportOptions o;
  o.imu = static_cast<int>(imu);
  o.mag = static_cast<int>(mag);
  o.baro = static_cast<int>(baro);
  std::string err;
  if (have_tnr) {
    if (files.size() != 1) return Error("import --tnr OUT.tnr needs FLIGHT only", 2);
    if (!tn::host::CheckOutputsAreNotInputs({files[0]}, {tnr}, err)) return Error(err, 2);
    return ImportTnr(files[0], tnr, o, duration_s);
  }
  if (have_duration) return Error("import: --duration-s goes with --tnr", 2);
  if (files.size() != 2) return Error("import needs FLIGHT and OUTDIR (or FLIGHT --tnr OUT.tnr)", 2);
  if (!tn::host::CheckOutputsAreNotInputs({files[0]}, tn::flightlog::ImportOutputs(files[1]), err))
    return Error(err, 2);
  tn::flightlog::ImportResult res;
  if (!tn::flightlog::ImportFlightLog(files[0], files[1], o, &res, &err)) return Error(err, 1);
  std::fprintf(
      stderr,
      "tnav log: imported %s into %s: imu.txt %llu rows (IMU #%d%s), gnss.txt %llu, mag.txt %llu, baro.txt "
      "%llu, airspeed.txt %llu, reference.nav %llu (%s)\n",
      files[0].c_str(), files[1].c_str(), static_cast<unsigned long long>(res.imu_rows), res.imu,
      res.imu_from_deltas ? ", delta messages" : "", static_cast<unsigned long long>(res.gnss_rows),
      static_cast<unsigned long long>(res.mag_rows), static_cast<unsigned long long>(res.baro_rows),
      static_cast<unsigned long long>(res.airspeed_rows), static_cast<unsigned long long>(res.reference_rows),
      res.reference_source.empty() ? "no onboard solution" : res.reference_source.c_str());
  const std::string skipped = tn::flightlog::SkippedRowsSummary(res);
  if (!skipped.empty()) std::fprintf(stderr, "tnav log: warning: %s\n", skipped.c_str());
  const tn::flightlog::ReadReport& r = res.summary.report;
  if (!r.first_error.empty()) {
    std::fprintf(stderr, "tnav log: warning: %s (%s)\n", r.first_error.c_str(), DamageLine(r).c_str());
  }
  if (res.gnss_rows == 0) {
    std::fprintf(stderr,
                 "tnav log: warning: no GPS fix (status >= 3) in %s (read to byte %llu): gnss.txt is empty\n",
                 files[0].c_str(), static_cast<unsigned long long>(r.bytes));
  }
  return 0;
}

int CsvToBinary(const std::string& in, const std::string& out) {
  std::string err;
  std::FILE* f = tn::host::OpenInput(in, err);
  if (f == nullptr) return Error(err, 1);
  const tn::host::InputCloser closer(f);
  tn::host::LineReader lines(f);
  tn::host::CsvRecordingParser parser;
  tn::host::RecordingWriter writer;
  bool writer_open = false;
  std::string line;
  tn::drivers::recording::Frame frame;
  bool have_frame = false;
  tn::host::LineReader::Status st;
  while ((st = lines.Next(line)) == tn::host::LineReader::kLine) {
    if (!parser.Line(line, frame, &have_frame, err)) return Error(in + ": " + err, 1);
    if (parser.have_names() && !writer_open) {
      if (!writer.Open(out, parser.header(), err)) return Error(err, 1);
      writer_open = true;
    }
    if (have_frame && !writer.Write(frame, err)) {
      return Error(in + ": line " + std::to_string(lines.line_no()) + ": " + err, 1);
    }
  }
  if (st == tn::host::LineReader::kError) return Error(in + ": " + lines.error(), 1);
  if (lines.line_no() == 0) return Error("'" + in + "' is empty", 1);
  if (!parser.have_names()) return Error(in + ": no column-name line", 1);
  if (writer.frames() == 0) return Error(in + ": no frame rows after the column names", 1);
  if (!writer.Commit(err)) return Error(err, 1);
  std::fprintf(stderr, "tnav log: wrote %zu frames to %s\n", writer.frames(), out.c_str());
  return 0;
}

int BinaryToCsv(const std::string& in, const std::string& out) {
  tn::host::RecordingReader reader;
  std::string err;
  if (!reader.Open(in, err)) return Error(err, 1);
  tn::host::OutputFile file;
  if (!file.Open(out, err)) return Error(err, 1);
  const unsigned n = reader.header().array_sensor_count;
  bool ok = std::fputs(tn::host::CsvHead(reader.header()).c_str(), file.get()) >= 0;
  std::size_t frames = 0;
  tn::drivers::recording::Frame f;
  tn::host::RecordingReader::Status st;
  while (ok && (st = reader.Next(f)) == tn::host::RecordingReader::kFrame) {
    ok = std::fputs(tn::host::CsvRow(f, n).c_str(), file.get()) >= 0;
    ++frames;
  }
  if (!ok) return Error("cannot write '" + out + "': " + std::strerror(errno), 1);
  if (st == tn::host::RecordingReader::kError) return Error(reader.error(), 1);
  if (!file.Commit(err)) return Error(err, 1);
  const auto& s = reader.stats();
  std::fprintf(stderr,
               "tnav log: wrote %zu frames to %s (skipped: %u CRC errors, %u bad length, %u truncated)\n",
               frames, out.c_str(), s.crc_errors, s.bad_length, s.truncated);
  if (s.segments > 1) {
    std::fprintf(stderr, "tnav log: warning: %s holds %u recordings (see tnav log info)\n", in.c_str(),
                 s.segments);
  }
  return 0;
}

// --gyro-bias-dps X,Y,Z: each within +-10 deg/s.
bool ParseGyroBias(const char* v, tn::host::SynthParams* p, std::string& why) {
  const std::vector<std::string> c = tn::host::tools::csv::SplitCsv(v);
  double b[3] = {};
  bool ok = c.size() == 3;
  for (std::size_t k = 0; ok && k < 3; ++k) {
    ok = tn::host::tools::csv::ParseDecimal(c[k].c_str(), &b[k]) && std::fabs(b[k]) <= 10.0;
  }
  if (!ok) {
    why = "needs X,Y,Z in deg/s, each within +-10";
    return false;
  }
  for (int k = 0; k < 3; ++k) p->gyro_bias_radps[k] = b[k] * tn::math::kRadPerDeg;
  return true;
}

// --truth: the generator's trajectory at every accelerometer sample.
bool WriteSynthTruth(const std::string& path, const std::vector<tn::host::SynthTruth>& truth,
                     std::string& err) {
  tn::host::OutputFile f;
  if (!f.Open(path, err)) return false;
  bool ok =
      std::fputs("t_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg\n", f.get()) >= 0;
  for (const auto& t : truth) {
    if (!ok) break;
    ok = std::fprintf(f.get(), "%.3f,%.9f,%.9f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t.t_s, t.lat_deg,
                      t.lon_deg, t.h_m, t.vel_ned_mps[0], t.vel_ned_mps[1], t.vel_ned_mps[2],
                      t.roll_rad * tn::math::kDegPerRad, t.pitch_rad * tn::math::kDegPerRad,
                      t.yaw_rad * tn::math::kDegPerRad) > 0;
  }
  if (!ok) {
    err = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  return f.Commit(err);
}

int Synth(int argc, char** argv) {
  tn::host::SynthParams p;
  std::string truth_path;
  std::vector<std::string> files;
  long long seed = p.seed;
  // --gps-outage-s and --wind-ned-mps take two values: taken out here, the rest goes through the one args
  // layer.
  std::vector<char*> rest(argv, argv + 2);
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--wind-ned-mps") == 0) {
      double n = 0, e = 0;
      if (i + 2 >= argc || !tn::host::tools::csv::ParseDecimal(argv[i + 1], &n) ||
          !tn::host::tools::csv::ParseDecimal(argv[i + 2], &e) || std::fabs(n) > 50.0 ||
          std::fabs(e) > 50.0) {
        return Error("--wind-ned-mps needs N E in m/s, each within +-50", 2);
      }
      p.wind_ned_mps[0] = n;
      p.wind_ned_mps[1] = e;
      i += 2;
      continue;
    }
    if (std::strcmp(argv[i], "--gps-outage-s") != 0) {
      rest.push_back(argv[i]);
      continue;
    }
    double a = 0, b = 0;
    if (i + 2 >= argc || !tn::host::tools::csv::ParseDecimal(argv[i + 1], &a) ||
        !tn::host::tools::csv::ParseDecimal(argv[i + 2], &b) || a < 0 || b <= a) {
      return Error("--gps-outage-s needs START END seconds with 0 <= START < END", 2);
    }
    p.gps_outage_start_s = a;
    p.gps_outage_end_s = b;
    i += 2;
  }
  rest.push_back(nullptr);
  tn::host::tools::args::Parser args("tnav log");
  double turn_dps = p.turn_rate_radps * tn::math::kDegPerRad;
  args.Number("--duration-s", &p.duration_s, 0.0, tn::host::kMaxSynthDuration_s, nullptr, true)
      .Custom("--gyro-bias-dps", [&p](const char* v, std::string& why) { return ParseGyroBias(v, &p, why); })
      .Number("--gyro-bias-from-s", &p.gyro_bias_from_s, 0.0, tn::host::kMaxSynthDuration_s)
      .Number("--still-s", &p.still_s, 1.0, tn::host::kMaxSynthDuration_s)
      .Number("--turn-rate-dps", &turn_dps, -90.0, 90.0)
      .Integer("--seed", &seed, 0, 4294967295LL)
      .Number("--gps-noise-m", &p.gps_noise_m, 0.0, 1.0e4)
      .Number("--pitot-scale", &p.pitot_scale, 0.5, 2.0)
      .Text("--truth", &truth_path)
      .Positional(&files, 1);
  if (const int rc = args.Run(static_cast<int>(rest.size()) - 1, rest.data(), 2,
                              [](std::FILE* out) { std::fputs(kUsage, out); });
      rc >= 0) {
    return rc;
  }
  if (files.empty()) return Error("synth needs an OUT file", 2);
  p.seed = static_cast<std::uint32_t>(seed);
  p.turn_rate_radps = turn_dps * tn::math::kRadPerDeg;
  const std::string& out = files[0];
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs({}, {out, truth_path}, err)) return Error(err, 2);
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  if (!tn::host::GenerateSynthRecording(p, rec, truth, err)) return Error(err, 2);
  if (!tn::host::WriteRecordingFile(out, rec, err)) return Error(err, 1);
  if (!truth_path.empty() && !WriteSynthTruth(truth_path, truth, err)) return Error(err, 1);
  std::fprintf(stderr, "tnav log: wrote %zu frames (%.1f s) to %s\n", rec.frames.size(), p.duration_s,
               out.c_str());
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
  const auto usage = [](std::FILE* out) { std::fputs(kUsage, out); };
  if (sub == "info") {
    bool json = false;
    std::vector<std::string> files;
    tn::host::tools::args::Parser args("tnav log");
    args.Flag("--json", &json).Positional(&files, 1);
    if (const int rc = args.Run(argc, argv, 2, usage); rc >= 0) return rc;
    if (files.empty()) return Error("info needs a FILE", 2);
    return IsFlightLog(files[0]) ? FlightInfo(files[0], json) : Info(files[0], json);
  }
  if (sub == "convert") {
    std::vector<std::string> files;
    tn::host::tools::args::Parser args("tnav log");
    args.Positional(&files, 2);
    if (const int rc = args.Run(argc, argv, 2, usage); rc >= 0) return rc;
    if (files.size() != 2) return Error("convert needs IN and OUT", 2);
    const std::string& in = files[0];
    const std::string& out = files[1];
    const bool ok =
        (EndsWith(in, ".csv") && !EndsWith(out, ".csv")) || (!EndsWith(in, ".csv") && EndsWith(out, ".csv"));
    if (!ok) return Error("one of IN and OUT must end in .csv and the other not", 2);
    std::string err;
    if (!tn::host::CheckOutputsAreNotInputs({in}, {out}, err)) return Error(err, 2);
    return EndsWith(in, ".csv") ? CsvToBinary(in, out) : BinaryToCsv(in, out);
  }
  if (sub == "synth") return Synth(argc, argv);
  if (sub == "import") return Import(argc, argv);
  return Error("unknown subcommand '" + sub + "' (info, convert, synth, import)", 2);
}

}  // namespace

TNAV_COMMAND(log, "recordings: info, convert between binary and CSV; flight logs: info, import", RunLog);
