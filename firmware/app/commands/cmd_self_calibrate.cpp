// SELF_CALIBRATE: calibrate the accelerometer array, the gyros or the magnetometer on the unit from still
// poses (firmware/app/calibration/session.hpp; user guide: docs/calibration.md, "Calibrating from the serial
// terminal").
//   SELF_CALIBRATE ACCEL [lat_deg [height_m [poses]]]   reference: WGS84 normal gravity there (default 45
//   deg, 0 m) SELF_CALIBRATE MAG lat_deg lon_deg height_m year [poses]   reference: WMM2025 total field there
//   and then SELF_CALIBRATE GYRO [poses]                          still poses: gyro bias SELF_CALIBRATE POSE
//   +X|-X|+Y|-Y|+Z|-Z                 while an ACCEL session collects: the body axis that
//                                                        points up in the pose held now (the vise poses)
//   SELF_CALIBRATE DONE | STATUS | ABORT
// `poses`: start the fit automatically once every sensor has this many poses (0 or absent: wait for DONE).
#include <cmath>

#include "firmware/app/calibration/session.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/recording/recorder.hpp"
#include "firmware/app/services.hpp"
#include "math/gravity.hpp"
#include "math/magnetic_model.hpp"
#include "math/units.hpp"

namespace {

using tn::app::CommandResult;
namespace cal = tn::app::calibration;

bool ParsePoses(const tn::app::CommandArgs& args, std::size_t i, std::uint32_t& poses) {
  poses = 0;
  if (args.argc <= i) return true;
  return args.argc == i + 1 && tn::app::ParseUint(args.argv[i], tn::calib::kMaxPoses, poses) &&
         (poses == 0 || poses >= 9);
}

// "+X", "-x", "X" (= +X), ...: the body axis pointing up -> unit vector along it, canonical name.
bool ParseAxis(const char* text, float up[3], char name[3]) {
  if (text == nullptr) return false;
  float sign = 1.0f;
  if (*text == '+' || *text == '-') {
    sign = *text == '-' ? -1.0f : 1.0f;
    ++text;
  }
  int axis = -1;
  if (*text == 'X' || *text == 'x') axis = 0;
  if (*text == 'Y' || *text == 'y') axis = 1;
  if (*text == 'Z' || *text == 'z') axis = 2;
  if (axis < 0 || text[1] != '\0') return false;
  for (int i = 0; i < 3; ++i) up[i] = i == axis ? sign : 0.0f;
  name[0] = sign > 0.0f ? '+' : '-';
  name[1] = static_cast<char>('X' + axis);
  name[2] = '\0';
  return true;
}

CommandResult Start(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx, cal::SensorKind kind) {
  tn::app::UnitContext& unit = *ctx.unit;
  cal::SessionConfig cfg = cal::DefaultConfig(kind);
  if (kind == cal::SensorKind::kAccel) {
    float lat_deg = 45.0f;
    float h_m = 0.0f;
    if (args.argc > 5) return CommandResult::kBadArgs;
    if (args.argc > 2 && (!tn::app::ParseFloat(args.argv[2], lat_deg) || std::fabs(lat_deg) > 90.0f)) {
      return CommandResult::kBadArgs;
    }
    if (args.argc > 3 && (!tn::app::ParseFloat(args.argv[3], h_m) || h_m < -1000.0f || h_m > 20000.0f)) {
      return CommandResult::kBadArgs;
    }
    if (!ParsePoses(args, 4, cfg.auto_poses)) return CommandResult::kBadArgs;
    cfg.ref_magnitude = tn::math::NormalGravityNed_mps2<float>(lat_deg * tn::math::kRadPerDegF, h_m).norm();
  } else if (kind == cal::SensorKind::kMag) {
    float lat_deg = 0.0f, lon_deg = 0.0f, h_m = 0.0f, year = 0.0f;
    if (args.argc < 6 || args.argc > 7) return CommandResult::kBadArgs;
    if (!tn::app::ParseFloat(args.argv[2], lat_deg) || std::fabs(lat_deg) > 90.0f ||
        !tn::app::ParseFloat(args.argv[3], lon_deg) || std::fabs(lon_deg) > 180.0f ||
        !tn::app::ParseFloat(args.argv[4], h_m) || h_m < -1000.0f || h_m > 20000.0f ||
        !tn::app::ParseFloat(args.argv[5], year) || year < 2025.0f || year > 2030.0f ||
        !ParsePoses(args, 6, cfg.auto_poses)) {
      return CommandResult::kBadArgs;
    }
    const auto field = tn::math::EvaluateWmm2025<float>(lat_deg * tn::math::kRadPerDegF,
                                                        lon_deg * tn::math::kRadPerDegF, h_m, year);
    if (!field.ok()) {
      ctx.out.Str("ERROR SELF_CALIBRATE MAG: position or date outside the WMM2025 model (2025.0-2030.0)")
          .Line();
      return CommandResult::kFailed;
    }
    cfg.ref_magnitude = field.value().f_nt;
  } else {
    if (!ParsePoses(args, 2, cfg.auto_poses)) return CommandResult::kBadArgs;
  }
  if (tn::app::recording::Active(unit)) {
    ctx.out.Str("ERROR SELF_CALIBRATE: busy (RECORD running)").Line();
    return CommandResult::kFailed;
  }
  const tn::app::Status s = ctx.services->session.Start(unit, cfg, ctx.out);
  if (s == tn::app::Status::kOk) return CommandResult::kOk;
  ctx.out.Str("ERROR SELF_CALIBRATE: ")
      .Str(s == tn::app::Status::kBusy ? "busy (a session or background job is running; STATUS or ABORT)"
                                       : tn::app::ToString(s))
      .Line();
  return CommandResult::kFailed;
}

CommandResult Run(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc < 2) return CommandResult::kBadArgs;
  if (ctx.unit == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return CommandResult::kFailed;
  }
  tn::app::UnitContext& unit = *ctx.unit;
  const char* sub = args.argv[1];
  if (tn::app::EqualsIgnoreCase(sub, "ACCEL")) return Start(args, ctx, cal::SensorKind::kAccel);
  if (tn::app::EqualsIgnoreCase(sub, "MAG")) return Start(args, ctx, cal::SensorKind::kMag);
  if (tn::app::EqualsIgnoreCase(sub, "GYRO")) return Start(args, ctx, cal::SensorKind::kGyro);
  cal::Session& session = ctx.services->session;
  if (tn::app::EqualsIgnoreCase(sub, "POSE")) {
    float up[3];
    char name[3];
    if (args.argc != 3 || !ParseAxis(args.argv[2], up, name)) return CommandResult::kBadArgs;
    if (session.LabelPose(up, name, ctx.out) == tn::app::Status::kOk) return CommandResult::kOk;
    ctx.out.Str("ERROR SELF_CALIBRATE POSE: only while an ACCEL session collects").Line();
    return CommandResult::kFailed;
  }
  if (args.argc != 2) return CommandResult::kBadArgs;
  if (tn::app::EqualsIgnoreCase(sub, "STATUS")) {
    session.PrintStatus(ctx.out);
    return CommandResult::kOk;
  }
  if (tn::app::EqualsIgnoreCase(sub, "ABORT")) {
    if (!session.Abort(unit, ctx.out)) {
      ctx.out.Str("ERROR SELF_CALIBRATE ABORT: no session").Line();
      return CommandResult::kFailed;
    }
    return CommandResult::kOk;
  }
  if (tn::app::EqualsIgnoreCase(sub, "DONE")) {
    const tn::app::Status s = session.Done(unit, ctx.out);
    if (s == tn::app::Status::kOk) return CommandResult::kOk;
    ctx.out
        .Str(s == tn::app::Status::kBusy ? "ERROR SELF_CALIBRATE DONE: background job busy"
                                         : "ERROR SELF_CALIBRATE DONE: not collecting")
        .Line();
    return CommandResult::kFailed;
  }
  return CommandResult::kBadArgs;
}

}  // namespace

TN_CONSOLE_COMMAND(
    self_calibrate, "SELF_CALIBRATE",
    "SELF_CALIBRATE ACCEL [lat h [n]]|MAG lat lon h year [n]|GYRO [n]|POSE +X..-Z|DONE|STATUS|ABORT",
    "calibrate from still poses; stores the result only if the fit is good", Run);
