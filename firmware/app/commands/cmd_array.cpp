// ARRAY AIDING [ON | OFF] shows or sets the array-rate aiding of the estimator's gyro bias (the accelerometer
// array's omega omega^T, NavSystem::SetArrayAiding), stored with the settings
// (firmware/app/nav/array_aiding.hpp); docs/navigation.md, "Array-rate aiding".
#include "firmware/app/console.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"

namespace {

using tn::app::CommandResult;
using tn::app::EqualsIgnoreCase;

CommandResult RunArray(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc < 2 || args.argc > 3 || !EqualsIgnoreCase(args.argv[1], "AIDING"))
    return CommandResult::kBadArgs;
  bool on = false;
  if (args.argc == 3) {
    on = EqualsIgnoreCase(args.argv[2], "ON");
    if (!on && !EqualsIgnoreCase(args.argv[2], "OFF")) return CommandResult::kBadArgs;
  }
  tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "ARRAY");
    return CommandResult::kFailed;
  }
  if (args.argc == 2) {
    const tn::math::ins::MeasStats& m = nav->state().ekf_meas[tn::math::ins::kMeasArray];
    ctx.out.Str("ARRAY aiding ").Str(nav->array_aiding() ? "ON" : "OFF");
    ctx.out.Str(" accepted ").Uint(m.used).Str(" rejected ").Uint(m.rejected).Line();
    return CommandResult::kOk;
  }
  nav->SetArrayAiding(on);
  ctx.out.Str("ARRAY aiding ").Str(on ? "ON" : "OFF");
  const tn::app::Status st =
      ctx.unit != nullptr ? tn::app::nav::StoreArrayAiding(*ctx.unit, on) : tn::app::Status::kUnavailable;
  tn::app::EndStoredLine(ctx.out, st);
  return CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(array, "ARRAY", "ARRAY AIDING [ON | OFF]",
                   "array-rate aiding of the gyro bias (the accelerometer array's omega omega^T): show, set",
                   RunArray);
