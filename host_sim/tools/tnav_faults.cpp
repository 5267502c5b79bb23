// tnav faults: copies a recording with faults injected over time windows (host_sim/synth_faults.hpp), for the
// host/target agreement test and robustness replays. Streams: one block and one frame at a time.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "drivers/recording/format.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/synth_faults.hpp"
#include "host_sim/tools/tnav_command.hpp"

namespace {

constexpr const char* kUsage =
    "usage: tnav faults IN.tnr OUT.tnr [--gps-jump T,DUR,NORTH_M] [--gps-outage T,DUR]\n"
    "                   [--imu-dropout T,DUR] [--mag-disturbance T,DUR,X_NT,Y_NT,Z_NT]\n"
    "                   [--bumps T,DUR,PERIOD_S,LEN_S,AMP_MPS2] [--h48c-stuck SENSOR|all,T,DUR[,VALUE]]\n"
    "  Copies IN to OUT with faults in the windows [T, T+DUR) (seconds of recording time):\n"
    "  --gps-jump         GGA/RMC latitudes moved NORTH_M metres north (|NORTH_M| <= 20001600, pole to "
    "pole;\n"
    "                     a fix the jump would carry past a pole stays at the pole)\n"
    "  --gps-outage       no NMEA sentences\n"
    "  --imu-dropout      no accelerometer-array, gyro or triad frames\n"
    "  --mag-disturbance  (X,Y,Z) nT added to the magnetometer frames\n"
    "  --bumps            every PERIOD_S a LEN_S burst of AMP_MPS2 vibration on the accelerometer array\n"
    "                     (splits a still phase into separate still poses for SELF_CALIBRATE)\n"
    "  --h48c-stuck       the raw x, y, z channels of H48C SENSOR (0..3) or of all four held at VALUE\n"
    "                     (m/s^2, default 0): a stuck accelerometer\n"
    "  Damaged input frames are dropped and counted.\n";

int Error(const std::string& msg, int code) {
  std::fprintf(stderr, "tnav faults: error: %s\n", msg.c_str());
  return code;
}

// The fault options into `plan` and the two paths. Returns -1 to go on, else the exit code (2).
int ParseFaultArgs(int argc, char** argv, tn::host::FaultPlan* plan, std::string* in, std::string* out) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--gps-jump" || a == "--gps-outage" || a == "--imu-dropout" || a == "--mag-disturbance" ||
        a == "--bumps" || a == "--h48c-stuck") {
      if (!has_value) return Error(a + " needs T,DUR[,...]", 2);
      const std::string v = argv[++i];
      bool ok = false;
      if (a == "--gps-jump") {
        ok = tn::host::ParseFaultWindow(v, 1, plan->gps_jump, &plan->gps_jump_north_m);
        if (ok && std::fabs(plan->gps_jump_north_m) > tn::host::kMaxGpsJump_m) {
          return Error(
              "bad --gps-jump value '" + v + "': NORTH_M beyond pole to pole (|NORTH_M| <= 20001600 m)", 2);
        }
      }
      if (a == "--gps-outage") ok = tn::host::ParseFaultWindow(v, 0, plan->gps_outage, nullptr);
      if (a == "--imu-dropout") ok = tn::host::ParseFaultWindow(v, 0, plan->imu_dropout, nullptr);
      if (a == "--mag-disturbance")
        ok = tn::host::ParseFaultWindow(v, 3, plan->mag_disturbance, plan->mag_disturbance_nt);
      if (a == "--h48c-stuck") {
        ok = tn::host::ParseH48cStuck(v, *plan);
        if (!ok) return Error("bad --h48c-stuck value '" + v + "' (SENSOR 0..3 or all, T >= 0, DUR > 0)", 2);
      }
      if (a == "--bumps") {
        double b[3] = {0, 0, 0};
        ok = tn::host::ParseFaultWindow(v, 3, plan->bumps, b) && b[0] > 0 && b[1] > 0 && b[1] < b[0] &&
             b[2] > 0;
        plan->bump_period_s = b[0];
        plan->bump_len_s = b[1];
        plan->bump_amp_mps2 = b[2];
      }
      if (!ok) return Error("bad " + a + " value '" + v + "' (T >= 0, DUR > 0, finite numbers)", 2);
    } else if (!a.empty() && a[0] == '-') {
      return Error("unknown option " + a, 2);
    } else if (in->empty()) {
      *in = a;
    } else if (out->empty()) {
      *out = a;
    } else {
      return Error("faults takes IN and OUT", 2);
    }
  }
  if (in->empty() || out->empty()) return Error("faults needs IN and OUT", 2);
  return -1;
}

int RunFaults(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  tn::host::FaultPlan plan;
  std::string in, out;
  if (const int rc = ParseFaultArgs(argc, argv, &plan, &in, &out); rc >= 0) return rc;
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs({in}, {out}, err)) return Error(err, 2);
  std::FILE* f = tn::host::OpenInput(in, err);
  if (f == nullptr) return Error(err, 1);
  const tn::host::InputCloser closer(f);
  std::uint8_t head[tn::drivers::recording::kHeaderSize];
  const std::size_t head_len = std::fread(head, 1, sizeof head, f);
  if (std::ferror(f)) return Error("read error on '" + in + "': " + std::strerror(errno ? errno : EIO), 1);
  tn::drivers::recording::FileHeader h;
  const auto he = tn::drivers::recording::DecodeHeader(head, head_len, h);
  if (he != tn::drivers::recording::HeaderError::kOk)
    return Error(in + ": " + tn::drivers::recording::ToString(he), 1);
  tn::host::OutputFile o;  // beside OUT, renamed over it only when complete (host_sim/host_io.hpp)
  if (!o.Open(out, err, true)) return Error(err, 1);
  bool written = std::fwrite(head, 1, sizeof head, o.get()) == sizeof head;
  std::uint8_t buf[8192];
  std::size_t len = 0, pos = 0;
  bool eof = false;
  tn::drivers::recording::ScanStats stats;
  tn::drivers::recording::Frame fr;
  std::size_t kept = 0, dropped = 0;
  unsigned at_pole = 0;
  for (;;) {
    if (tn::drivers::recording::NextFrame(buf, len, pos, eof, fr, stats)) {
      if (!tn::host::ApplyFaults(plan, fr, &at_pole)) {
        ++dropped;
        continue;
      }
      std::uint8_t enc[tn::drivers::recording::kMaxFrameSize];
      const std::size_t n = tn::drivers::recording::EncodeFrame(fr, enc, sizeof enc);
      if (n == 0) return Error("cannot encode a frame", 1);
      written = written && std::fwrite(enc, 1, n, o.get()) == n;
      ++kept;
      continue;
    }
    if (eof) break;
    std::memmove(buf, buf + pos, len - pos);
    len -= pos;
    pos = 0;
    const std::size_t got = std::fread(buf + len, 1, sizeof buf - len, f);
    if (std::ferror(f)) {
      o.Abandon();
      return Error("read error on '" + in + "': " + std::strerror(errno ? errno : EIO), 1);
    }
    if (got == 0) eof = true;
    len += got;
  }
  if (!written) return Error("cannot write '" + out + "': " + std::strerror(errno ? errno : EIO), 1);
  if (!o.Commit(err)) return Error(err, 1);
  const unsigned damaged = stats.crc_errors + stats.bad_length + stats.truncated + stats.unknown_type;
  std::fprintf(stderr,
               "tnav faults: wrote %zu frames to %s (%zu removed by faults, %u damaged input frames)\n", kept,
               out.c_str(), dropped, damaged);
  if (at_pole > 0) {
    std::fprintf(
        stderr,
        "tnav faults: %u GPS sentences stopped at a pole (the jump would have carried them past it)\n",
        at_pole);
  }
  return 0;
}

}  // namespace

TNAV_COMMAND(faults,
             "copy a recording with GPS jump/outage, IMU dropout, magnetic disturbance, stuck H48Cs injected",
             RunFaults);
