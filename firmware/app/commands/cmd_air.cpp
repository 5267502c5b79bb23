// AIR: air-data computer output (firmware/app/nav). AIR QNH hPa sets the altimeter setting for baro_alt_m.
// AIR FUSION [ON [SCALE] [SIDESLIP] | OFF] shows or sets the estimator's airspeed update (stored with the
// settings, firmware/app/nav/air_fusion.hpp); while it is on, AIR adds a line with the wind and airspeed
// scale.
#include "firmware/app/console.hpp"
#include "firmware/app/nav/air_fusion.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"

namespace {

using tn::app::CommandResult;
using tn::app::EqualsIgnoreCase;

void PrintFusion(tn::app::TextOut& out, const tn::app::nav::AirFusionSettings& f) {
  out.Str("AIR fusion ").Str(f.enabled ? "ON" : "OFF");
  if (f.enabled) out.Str(" scale ").Uint(f.learn_scale ? 1 : 0).Str(" sideslip ").Uint(f.sideslip ? 1 : 0);
}

CommandResult RunFusion(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx,
                        tn::app::nav::NavSystem& nav) {
  if (args.argc == 2) {
    PrintFusion(ctx.out, nav.air_fusion());
    ctx.out.Line();
    return CommandResult::kOk;
  }
  tn::app::nav::AirFusionSettings f;
  if (EqualsIgnoreCase(args.argv[2], "ON")) {
    f.enabled = true;
    for (std::size_t i = 3; i < args.argc; ++i) {
      if (EqualsIgnoreCase(args.argv[i], "SCALE")) {
        f.learn_scale = true;
      } else if (EqualsIgnoreCase(args.argv[i], "SIDESLIP")) {
        f.sideslip = true;
      } else {
        return CommandResult::kBadArgs;
      }
    }
  } else if (!EqualsIgnoreCase(args.argv[2], "OFF") || args.argc != 3) {
    return CommandResult::kBadArgs;
  }
  nav.SetAirFusion(f);
  PrintFusion(ctx.out, f);
  const tn::app::Status st =
      ctx.unit != nullptr ? tn::app::nav::StoreAirFusion(*ctx.unit, f) : tn::app::Status::kUnavailable;
  tn::app::EndStoredLine(ctx.out, st);
  return CommandResult::kOk;
}

tn::app::CommandResult RunAir(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  const bool fusion = args.argc >= 2 && EqualsIgnoreCase(args.argv[1], "FUSION") && args.argc <= 5;
  if (args.argc != 1 && !fusion && !(args.argc == 3 && EqualsIgnoreCase(args.argv[1], "QNH"))) {
    return tn::app::CommandResult::kBadArgs;
  }
  // The argument is checked before anything else, so a bad value gets the same answer with or without a
  // navigation system.
  float hpa = 0.0f;
  if (args.argc == 3 && !fusion &&
      (!tn::app::ParseFloat(args.argv[2], hpa) || !(hpa * 100.0f >= tn::app::nav::NavSystem::kMinQnh_Pa) ||
       !(hpa * 100.0f <= tn::app::nav::NavSystem::kMaxQnh_Pa))) {
    ctx.out.Str("ERROR AIR QNH: give hPa between 870 and 1085").Line();
    return tn::app::CommandResult::kFailed;
  }
  tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "AIR");
    return tn::app::CommandResult::kFailed;
  }
  if (fusion) return RunFusion(args, ctx, *nav);
  if (args.argc == 3) {
    if (nav->SetQnh(hpa * 100.0f) != tn::app::Status::kOk) {
      ctx.out.Str("ERROR AIR QNH: give hPa between 870 and 1085").Line();
      return tn::app::CommandResult::kFailed;
    }
    ctx.out.Str("AIR qnh_hpa ").Fixed(nav->state().qnh_pa * 0.01f, 2).Line();
    return tn::app::CommandResult::kOk;
  }
  const tn::app::nav::NavState& s = nav->state();
  ctx.out.Str("AIR valid ")
      .Uint(s.air_valid ? 1 : 0)
      .Str(" pressure_alt_m ")
      .Fixed(s.pressure_alt_m, 1)
      .Str(" baro_alt_m ")
      .Fixed(s.baro_alt_m, 1)
      .Str(" qnh_hpa ")
      .Fixed(s.qnh_pa * 0.01f, 2)
      .Str(" vs_mps ")
      .Fixed(s.vs_mps, 2)
      .Str(" airspeed_valid ")
      .Uint(s.airspeed_valid ? 1 : 0)
      .Str(" cas_mps ")
      .Fixed(s.cas_mps, 2)
      .Str(" tas_mps ")
      .Fixed(s.tas_mps, 2)
      .Str(" mach ")
      .Fixed(s.mach, 3)
      .Str(" oat_c ")
      .Fixed(s.oat_c, 1)
      .Str(" rh_pct ")
      .Fixed(s.rh_pct, 1)
      .Str(" imu_temp_c ")
      .Fixed(s.imu_temp_c, 1)
      .Line();
  if (s.air_fusion) {
    ctx.out.Str("AIR");
    tn::app::nav::WriteWind(ctx.out, s);
    ctx.out.Line();
  }
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(
    air, "AIR", "AIR [QNH hPa | FUSION [ON [SCALE] [SIDESLIP] | OFF]]",
    "air data: pressure/baro altitude, CAS/TAS, vertical speed, wind; set QNH, airspeed update", RunAir);
