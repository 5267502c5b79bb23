// ATT: attitude, compass heading, magnetometer flags, rates and the in-mission gyro bias (firmware/app/nav).
#include "firmware/app/console.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace {

// A heading in [0, 360) deg. One out-of-line copy for the three headings (math::Wrap360Deg is always
// inlined).
[[gnu::noinline]] float HeadingDeg(float rad) { return tn::math::Wrap360Deg(rad * tn::math::kDegPerRadF); }

// " x y z" of a 3-vector in rad/s (or rad) as degrees.
void Degrees3(tn::app::TextOut& out, const float v_rad[3], unsigned decimals) {
  for (int k = 0; k < 3; ++k) out.Char(' ').Fixed(v_rad[k] * tn::math::kDegPerRadF, decimals);
}

tn::app::CommandResult RunAtt(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  const tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "ATT");
    return tn::app::CommandResult::kFailed;
  }
  const tn::app::nav::NavState& s = nav->state();
  ctx.out.Str("ATT aligned ")
      .Uint(s.aligned ? 1 : 0)
      .Str(" roll_deg ")
      .Fixed(s.roll_rad * tn::math::kDegPerRadF, 2)
      .Str(" pitch_deg ")
      .Fixed(s.pitch_rad * tn::math::kDegPerRadF, 2)
      .Str(" yaw_deg ")
      .Fixed(HeadingDeg(s.yaw_rad), 2)
      .Line();
  ctx.out.Str("MAG heading_valid ")
      .Uint(s.heading_valid ? 1 : 0)
      .Str(" true_heading_deg ")
      .Fixed(HeadingDeg(s.true_heading_rad), 2)
      .Str(" magnetic_heading_deg ")
      .Fixed(HeadingDeg(s.magnetic_heading_rad), 2)
      .Str(" decl_deg ")
      .Fixed(s.decl_rad * tn::math::kDegPerRadF, 2)
      .Str(" field_nt ")
      .Fixed(s.mag_field_nt, 0)
      .Str(" flags ")
      .Uint(s.mag_flags)
      .Str(" reliable ")
      .Uint(s.mag_reliable ? 1 : 0)
      .Str(" wmm_evals ")
      .Uint(s.wmm_evaluations)
      .Line();
  ctx.out.Str("RATE gyro_dps");
  Degrees3(ctx.out, s.omega_gyro_radps, 2);
  ctx.out.Str(" array_dps");
  Degrees3(ctx.out, s.omega_array_radps, 2);
  ctx.out.Line();
  // The estimator's gyro bias (removed from RATE gyro_dps) with its 1-sigma, and the attitude 1-sigma.
  ctx.out.Str("DRIFT gyro_bias_dps");
  Degrees3(ctx.out, s.gyro_bias_radps, 4);
  ctx.out.Str(" std_dps");
  Degrees3(ctx.out, s.gyro_bias_std_radps, 4);
  ctx.out.Str(" att_std_deg");
  Degrees3(ctx.out, s.att_std_rad, 3);
  ctx.out.Line();
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(att, "ATT", "ATT", "roll/pitch/yaw, compass heading, magnetometer flags, rates, gyro bias",
                   RunAtt);
