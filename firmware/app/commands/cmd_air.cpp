// AIR: air-data computer output (firmware/app/nav). AIR QNH hPa sets the altimeter setting for baro_alt_m.
#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"

namespace {

tn::app::CommandResult RunAir(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1 && !(args.argc == 3 && tn::app::EqualsIgnoreCase(args.argv[1], "QNH"))) {
    return tn::app::CommandResult::kBadArgs;
  }
  // The argument is checked before anything else, so a bad value gets the same answer with or without a
  // navigation system.
  float hpa = 0.0f;
  if (args.argc == 3 &&
      (!tn::app::ParseFloat(args.argv[2], hpa) || !(hpa * 100.0f >= tn::app::nav::NavSystem::kMinQnh_Pa) ||
       !(hpa * 100.0f <= tn::app::nav::NavSystem::kMaxQnh_Pa))) {
    ctx.out.Str("ERROR AIR QNH: give hPa between 870 and 1085").Line();
    return tn::app::CommandResult::kFailed;
  }
  tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    ctx.out.Str("AIR no navigation installed").Line();
    return tn::app::CommandResult::kFailed;
  }
  if (args.argc == 3) {
    if (nav->SetQnh(hpa * 100.0f) != tn::drivers::Status::kOk) {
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
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(air, "AIR", "AIR [QNH hPa]",
                   "air data: pressure/baro altitude, CAS/TAS, vertical speed; set QNH", RunAir);
