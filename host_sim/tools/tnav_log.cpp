// tnav log info|convert: inspect recordings and convert between the binary format and CSV (docs/formats.md).
#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "host_sim/recording_io.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/synth_recording.hpp"
#include "host_sim/tools/args.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/units.hpp"

namespace {

constexpr const char* kUsage =
    "usage: tnav log info FILE.tnr [--json]\n"
    "       tnav log convert IN OUT      (IN .tnr -> OUT .csv, or IN .csv -> OUT .tnr)\n"
    "       tnav log synth OUT.tnr [--duration-s S (0 < S <= 3600)] [--seed N] [--truth TRUTH.csv]\n"
    "                      [--gps-noise-m M]\n"
    "                      [--gps-outage-s START END]\n"
    "                                    (synthetic demo recording from a closed-form trajectory; no GPS\n"
    "                                    sentences from START to END s: an outage)\n"
    "Reads tetranav recordings (docs/formats.md) as a stream; damaged frames are skipped and counted, a header\n"
    "with one or two flipped bits is repaired, a file holding several recordings is shown (info) and refused\n"
    "by tetranav-sim --replay (as is one whose time runs beyond 30 days or stops for over an hour: info\n"
    "warns). A bad CSV is rejected at its first bad line (the output is not written).\n"
    "Exit status: 0 ok, 1 unreadable or bad input (or a write error), 2 bad arguments.\n";

bool EndsWith(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

int Error(const std::string& msg, int code) {
  std::fprintf(stderr, "tnav log: error: %s\n", msg.c_str());
  return code;
}

std::string JsonString(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

// Where one recording in the file ends and the next begins (a further header, or a sensor's time going back).
struct Boundary {
  std::uint64_t offset;
  std::uint64_t t_us;
  bool header;
};

int Info(const std::string& path, bool json) {
  tn::host::RecordingReader reader;
  std::string err;
  if (!reader.Open(path, err)) return Error(err, 1);
  std::map<std::string, std::size_t> counts;
  std::uint64_t t_min = UINT64_MAX, t_max = 0;
  std::vector<Boundary> boundaries;  // the first kMaxListed only (memory stays bounded)
  constexpr std::size_t kMaxListed = 20;
  std::uint32_t segments = 0, headers = 0;
  tn::drivers::recording::Frame f;
  tn::host::RecordingReader::Status st;
  tn::host::ReplayTimeCheck times;
  while ((st = reader.Next(f)) == tn::host::RecordingReader::kFrame) {
    ++counts[tn::drivers::recording::TypeName(f.type)];
    if (f.type != tn::drivers::recording::FrameType::kEvent) times.Add(f.t_us);
    t_min = std::min(t_min, f.t_us);
    t_max = std::max(t_max, f.t_us);
    const auto& s = reader.stats();
    if (s.segments > 1 && s.segments != segments && boundaries.size() < kMaxListed) {
      boundaries.push_back({reader.frame_offset(), f.t_us, s.headers != headers});
    }
    segments = s.segments;
    headers = s.headers;
  }
  if (st == tn::host::RecordingReader::kError) return Error(reader.error(), 1);
  if (t_min == UINT64_MAX) t_min = 0;
  const double t0 = static_cast<double>(t_min) * 1e-6, t1 = static_cast<double>(t_max) * 1e-6;
  const auto& h = reader.header();
  const auto& s = reader.stats();
  const std::string desc(h.description, strnlen(h.description, sizeof h.description));
  if (json) {
    std::printf("{\"version\":%u,\"sensor_set\":%u,\"array_sensor_count\":%u,\"array_cube_side_m\":%.6g,"
                "\"accel_rate_hz\":%u,\"gyro_rate_hz\":%u,\"mag_rate_hz\":%u,\"air_rate_hz\":%u,\"gps_baud\":%u,"
                "\"calibration_id\":%u,\"description\":%s,\"header_bits_repaired\":%d,\"t_start_s\":%.6f,"
                "\"t_end_s\":%.6f,\"frames\":{",
                h.version, h.sensor_set, h.array_sensor_count, static_cast<double>(h.array_cube_side_m),
                h.accel_rate_hz, h.gyro_rate_hz, h.mag_rate_hz, h.air_rate_hz, h.gps_baud, h.calibration_id,
                JsonString(desc).c_str(), reader.header_bits_repaired(), t0, t1);
    bool first = true;
    for (const auto& [name, n] : counts) {
      std::printf("%s\"%s\":%zu", first ? "" : ",", name.c_str(), n);
      first = false;
    }
    std::printf("},\"frames_ok\":%u,\"crc_errors\":%u,\"bad_length\":%u,\"unknown_type\":%u,\"truncated\":%u,"
                "\"time_reversals\":%u,\"stream_reversals\":%u,\"headers\":%u,\"segments\":%u,"
                "\"bytes_skipped\":%llu,\"boundaries\":[",
                s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated, s.time_reversals,
                s.stream_reversals, s.headers, s.segments, static_cast<unsigned long long>(s.bytes_skipped));
    for (std::size_t i = 0; i < boundaries.size(); ++i) {
      std::printf("%s{\"byte\":%llu,\"t_s\":%.6f,\"cause\":\"%s\"}", i ? "," : "",
                  static_cast<unsigned long long>(boundaries[i].offset), static_cast<double>(boundaries[i].t_us) * 1e-6,
                  boundaries[i].header ? "header" : "time_back");
    }
    const std::string why = times.Problem();
    std::printf("],\"replay_time_problem\":%s}\n", why.empty() ? "null" : JsonString(why).c_str());
    return 0;
  }
  std::printf("recording %s: format v%u, \"%s\"\n", path.c_str(), h.version, desc.c_str());
  if (reader.header_bits_repaired() > 0) {
    std::printf("  header: CRC mismatch, %d flipped bit%s repaired\n", reader.header_bits_repaired(),
                reader.header_bits_repaired() > 1 ? "s" : "");
  }
  std::printf("  array: %u accelerometers, cube side %.4g m, %u Hz; gyro %u Hz; mag %u Hz; air %u Hz; GPS %u baud\n",
              h.array_sensor_count, static_cast<double>(h.array_cube_side_m), h.accel_rate_hz, h.gyro_rate_hz,
              h.mag_rate_hz, h.air_rate_hz, h.gps_baud);
  std::printf("  calibration id 0x%08x; time %.6f s .. %.6f s\n", h.calibration_id, t0, t1);
  for (const auto& [name, n] : counts) std::printf("  %-12s %zu frames\n", name.c_str(), n);
  std::printf("  valid %u, CRC errors %u, bad length %u, unknown type %u, truncated %u, bytes skipped %llu\n",
              s.frames_ok, s.crc_errors, s.bad_length, s.unknown_type, s.truncated,
              static_cast<unsigned long long>(s.bytes_skipped));
  std::printf("  time reversals %u: frames older than the frame before them; normal, the sensor streams\n"
              "    interleave (a GPS sentence is stamped at its fix and written after later IMU frames)\n",
              s.time_reversals);
  std::printf("  stream reversals %u: a sensor's own time going back (never in a healthy recording)\n",
              s.stream_reversals);
  if (const std::string why = times.Problem(); !why.empty()) {
    std::printf("  WARNING: implausible time span, tetranav-sim --replay refuses it: %s\n", why.c_str());
  }
  if (s.segments > 1) {
    std::printf("  WARNING: %u recordings in this file (%u further headers); tetranav-sim --replay refuses it:\n",
                s.segments, s.headers);
    for (const Boundary& b : boundaries) {
      std::printf("    new recording at byte %llu, t %.6f s: %s\n", static_cast<unsigned long long>(b.offset),
                  static_cast<double>(b.t_us) * 1e-6,
                  b.header ? "a further file header (concatenated files)" : "time goes back (restarted capture)");
    }
  }
  return 0;
}

int CsvToBinary(const std::string& in, const std::string& out) {
  std::string err;
  std::FILE* f = tn::host::OpenInput(in, err);
  if (f == nullptr) return Error(err, 1);
  tn::host::LineReader lines(f);
  tn::host::CsvRecordingParser parser;
  tn::host::RecordingWriter writer;
  bool writer_open = false;
  std::string line;
  tn::drivers::recording::Frame frame;
  bool have_frame = false;
  tn::host::LineReader::Status st;
  while ((st = lines.Next(line)) == tn::host::LineReader::kLine) {
    if (!parser.Line(line, frame, &have_frame, err)) {
      tn::host::CloseInput(f);
      return Error(in + ": " + err, 1);
    }
    if (parser.have_names() && !writer_open) {
      if (!writer.Open(out, parser.header(), err)) {
        tn::host::CloseInput(f);
        return Error(err, 1);
      }
      writer_open = true;
    }
    if (have_frame && !writer.Write(frame, err)) {
      tn::host::CloseInput(f);
      return Error(in + ": line " + std::to_string(lines.line_no()) + ": " + err, 1);
    }
  }
  tn::host::CloseInput(f);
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
  std::fprintf(stderr, "tnav log: wrote %zu frames to %s (skipped: %u CRC errors, %u bad length, %u truncated)\n",
               frames, out.c_str(), s.crc_errors, s.bad_length, s.truncated);
  if (s.segments > 1) {
    std::fprintf(stderr, "tnav log: warning: %s holds %u recordings (see tnav log info)\n", in.c_str(), s.segments);
  }
  return 0;
}

int Synth(int argc, char** argv) {
  tn::host::SynthParams p;
  std::string truth_path;
  std::vector<std::string> files;
  long long seed = p.seed;
  // --gps-outage-s takes two values (START END): taken out here, the rest goes through the one args layer.
  std::vector<char*> rest(argv, argv + 2);
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--gps-outage-s") != 0) {
      rest.push_back(argv[i]);
      continue;
    }
    double a = 0, b = 0;
    if (i + 2 >= argc || !tn::host::tools::csv::ParseDecimal(argv[i + 1], &a) || !tn::host::tools::csv::ParseDecimal(argv[i + 2], &b) ||
        a < 0 || b <= a) {
      return Error("--gps-outage-s needs START END seconds with 0 <= START < END", 2);
    }
    p.gps_outage_start_s = a;
    p.gps_outage_end_s = b;
    i += 2;
  }
  rest.push_back(nullptr);
  tn::host::tools::args::Parser args("tnav log");
  args.Number("--duration-s", &p.duration_s, 0.0, tn::host::kMaxSynthDuration_s, nullptr, true)
      .Integer("--seed", &seed, 0, 4294967295LL)
      .Number("--gps-noise-m", &p.gps_noise_m, 0.0, 1.0e4)
      .Text("--truth", &truth_path)
      .Positional(&files, 1);
  if (const int rc = args.Run(static_cast<int>(rest.size()) - 1, rest.data(), 2,
                              [](std::FILE* out) { std::fputs(kUsage, out); });
      rc >= 0) {
    return rc;
  }
  if (files.empty()) return Error("synth needs an OUT file", 2);
  p.seed = static_cast<std::uint32_t>(seed);
  const std::string& out = files[0];
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs({}, {out, truth_path}, err)) return Error(err, 2);
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  if (!tn::host::GenerateSynthRecording(p, rec, truth, err)) return Error(err, 2);
  if (!tn::host::WriteRecordingFile(out, rec, err)) return Error(err, 1);
  if (!truth_path.empty()) {
    tn::host::OutputFile f;
    if (!f.Open(truth_path, err)) return Error(err, 1);
    bool ok = std::fputs("t_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg\n", f.get()) >= 0;
    constexpr double kDeg = tn::math::kDegPerRad;
    for (const auto& t : truth) {
      if (!ok) break;
      ok = std::fprintf(f.get(), "%.3f,%.9f,%.9f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", t.t_s, t.lat_deg, t.lon_deg,
                        t.h_m, t.vel_ned_mps[0], t.vel_ned_mps[1], t.vel_ned_mps[2], t.roll_rad * kDeg,
                        t.pitch_rad * kDeg, t.yaw_rad * kDeg) > 0;
    }
    if (!ok) return Error("cannot write '" + truth_path + "': " + std::strerror(errno), 1);
    if (!f.Commit(err)) return Error(err, 1);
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
  const auto usage = [](std::FILE* out) { std::fputs(kUsage, out); };
  if (sub == "info") {
    bool json = false;
    std::vector<std::string> files;
    tn::host::tools::args::Parser args("tnav log");
    args.Flag("--json", &json).Positional(&files, 1);
    if (const int rc = args.Run(argc, argv, 2, usage); rc >= 0) return rc;
    if (files.empty()) return Error("info needs a FILE", 2);
    return Info(files[0], json);
  }
  if (sub == "convert") {
    std::vector<std::string> files;
    tn::host::tools::args::Parser args("tnav log");
    args.Positional(&files, 2);
    if (const int rc = args.Run(argc, argv, 2, usage); rc >= 0) return rc;
    if (files.size() != 2) return Error("convert needs IN and OUT", 2);
    const std::string& in = files[0];
    const std::string& out = files[1];
    const bool ok = (EndsWith(in, ".csv") && !EndsWith(out, ".csv")) || (!EndsWith(in, ".csv") && EndsWith(out, ".csv"));
    if (!ok) return Error("one of IN and OUT must end in .csv and the other not", 2);
    std::string err;
    if (!tn::host::CheckOutputsAreNotInputs({in}, {out}, err)) return Error(err, 2);
    return EndsWith(in, ".csv") ? CsvToBinary(in, out) : BinaryToCsv(in, out);
  }
  if (sub == "synth") return Synth(argc, argv);
  return Error("unknown subcommand '" + sub + "' (info, convert, synth)", 2);
}

}  // namespace

TNAV_COMMAND(log, "recordings: info, convert between binary and CSV", RunLog);
