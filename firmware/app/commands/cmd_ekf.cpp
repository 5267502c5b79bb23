// EKF: what the navigation estimator (math/ins/ins_filter.hpp) knows: validity, standard deviations, bias
// estimates, flags, and per measurement kind (math::ins::kMeasKindTable) the last innovation test ratio with
// accepted/rejected/reset counts and the samples refused as too late or dropped from a full delay buffer.
#include "firmware/app/console.hpp"
#include "firmware/app/nav/air_fusion.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"
#include "math/units.hpp"

namespace {

void Three(tn::app::TextOut& out, const float v[3], float scale, unsigned decimals) {
  for (int k = 0; k < 3; ++k) out.Char(' ').Fixed(v[k] * scale, decimals);
}

tn::app::CommandResult RunEkf(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  const tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "EKF");
    return tn::app::CommandResult::kFailed;
  }
  const tn::app::nav::NavState& s = nav->state();
  ctx.out.Str("EKF aligned ").Uint(s.aligned ? 1 : 0);
  ctx.out.Str(" position_valid ").Uint(s.aligned && s.position_valid ? 1 : 0);
  ctx.out.Str(" aided ").Uint(s.position_aided ? 1 : 0);
  ctx.out.Str(" fix_age_s ");
  if (s.gps_fix_age_s >= 0.0f) {
    ctx.out.Fixed(s.gps_fix_age_s, 1);
  } else {
    ctx.out.Str("--");
  }
  ctx.out.Str(" flags ").Uint(s.ekf_flags).Str(" cov_resets ").Uint(s.ekf_cov_resets);
  ctx.out.Str(" imu_gaps ").Uint(s.ekf_imu_gaps).Str(" state_resets ").Uint(s.ekf_state_resets).Line();
  if (!s.aligned) return tn::app::CommandResult::kOk;
  ctx.out.Str("EKF std pos_m");
  if (s.position_valid) {
    Three(ctx.out, s.pos_std_ned_m, 1.0f, 2);
  } else {
    ctx.out.Str(" -- -- --");
  }
  ctx.out.Str(" vel_mps");
  Three(ctx.out, s.vel_std_ned_mps, 1.0f, 3);
  ctx.out.Str(" att_deg");
  Three(ctx.out, s.att_std_rad, tn::math::kDegPerRadF, 3);
  ctx.out.Line();
  ctx.out.Str("EKF bias gyro_dps");
  Three(ctx.out, s.gyro_bias_radps, tn::math::kDegPerRadF, 4);
  ctx.out.Str(" accel_mps2");
  Three(ctx.out, s.accel_bias_mps2, 1.0f, 4);
  ctx.out.Str(" baro_m ").Fixed(s.baro_bias_m, 2).Line();
  if (s.air_fusion) {  // the air states (AIR FUSION on)
    ctx.out.Str("EKF air");
    tn::app::nav::WriteWind(ctx.out, s);
    ctx.out.Line();
  }
  for (const tn::math::ins::MeasKindInfo& k : tn::math::ins::kMeasKindTable) {
    const tn::math::ins::MeasStats& m = s.ekf_meas[k.kind];
    ctx.out.Str("EKF ").Str(k.name).Str(" ratio ").Fixed(m.test_ratio, 2);
    ctx.out.Str(" accepted ").Uint(m.used).Str(" rejected ").Uint(m.rejected);
    ctx.out.Str(" resets ")
        .Uint(m.resets)
        .Str(" too_late ")
        .Uint(m.too_late)
        .Str(" full ")
        .Uint(m.buffer_full);
    ctx.out.Str(" nis ").Fixed(m.nis_mean, 2).Str(" ").Str(tn::math::ins::MeasVerdictName(m.verdict));
    ctx.out.Str(" scale ").Fixed(m.noise_scale, 2);
    ctx.out.Line();
  }
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(ekf, "EKF", "EKF",
                   "navigation estimator: validity, sigmas, biases, test ratios, accepted/rejected counts",
                   RunEkf);
