// POS: navigation position, velocity and GPS fix (firmware/app/nav).
#include "firmware/app/console.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"
#include "math/units.hpp"

namespace {

tn::app::CommandResult RunPos(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  const tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "POS");
    return tn::app::CommandResult::kFailed;
  }
  const tn::app::nav::NavState& s = nav->state();
  ctx.out.Str("POS aligned ").Uint(s.aligned ? 1 : 0);
  if (s.aligned && !s.position_valid) {
    ctx.out.Str(" position unknown (attitude only until the first 3D GPS fix)");
  } else if (s.aligned) {
    ctx.out.Str(" lat_deg ")
        .Fixed(static_cast<float>(s.lat_rad) * tn::math::kDegPerRadF, 6)
        .Str(" lon_deg ")
        .Fixed(static_cast<float>(s.lon_rad) * tn::math::kDegPerRadF, 6)
        .Str(" alt_m ")
        .Fixed(s.alt_hae_m, 2)
        .Str(" vn_mps ")
        .Fixed(s.vel_ned_mps[0], 2)
        .Str(" ve_mps ")
        .Fixed(s.vel_ned_mps[1], 2)
        .Str(" vd_mps ")
        .Fixed(s.vel_ned_mps[2], 2);
    // The estimator's 1-sigma (N E D) and whether a fix was fused recently.
    ctx.out.Str(" pos_std_m");
    for (float v : s.pos_std_ned_m) ctx.out.Char(' ').Fixed(v, 2);
    ctx.out.Str(" vel_std_mps");
    for (float v : s.vel_std_ned_mps) ctx.out.Char(' ').Fixed(v, 2);
    ctx.out.Str(" aided ").Uint(s.position_aided ? 1 : 0);
  } else {
    ctx.out.Str(" align_samples ").Uint(s.align_samples);
  }
  ctx.out.Line();
  ctx.out.Str("GPS fix ")
      .Uint(s.gps_mode)
      .Str(" sats ")
      .Uint(s.gps_sats)
      .Str(" hdop ")
      .Fixed(s.gps_hdop, 1)
      .Str(" fixes ")
      .Uint(s.gps_fixes)
      .Str(" rejected ")
      .Uint(s.gps_rejected)
      .Str(" corrections ")
      .Uint(s.gps_corrections)
      .Str(" innovation_m ")
      .Fixed(s.last_pos_innovation_m, 2)
      .Str(" age_s ");
  if (s.gps_fix_age_s >= 0.0f) {
    ctx.out.Fixed(s.gps_fix_age_s, 1);
  } else {
    ctx.out.Str("--");
  }
  ctx.out.Line();
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(pos, "POS", "POS", "position (lat/lon/alt), NED velocity and GPS fix", RunPos);
