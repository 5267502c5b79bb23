// ARRAY AIDING [ON | OFF] shows or sets the array-rate aiding of the estimator's gyro bias (the accelerometer
// array's omega omega^T, NavSystem::SetArrayAiding); ARRAY DECODER [FILTER | ALGEBRAIC] shows or sets what
// the array_decoder task runs (NavSystem::SetArrayFilter). Both stored with the settings
// (firmware/app/nav/array_aiding.hpp); docs/navigation.md, "Array-rate aiding", docs/accel_array.md "The
// array filter on the unit".
#include "firmware/app/console.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"

namespace {

using tn::app::CommandResult;
using tn::app::EqualsIgnoreCase;

// argv[2] as one of two words: 1 the first, 0 the second, -1 neither.
int Choice(const tn::app::CommandArgs& args, const char* first, const char* second) {
  if (EqualsIgnoreCase(args.argv[2], first)) return 1;
  return EqualsIgnoreCase(args.argv[2], second) ? 0 : -1;
}

CommandResult RunAiding(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx,
                        tn::app::nav::NavSystem& nav) {
  if (args.argc == 2) {
    const tn::math::ins::MeasStats& m = nav.state().ekf_meas[tn::math::ins::kMeasArray];
    ctx.out.Str("ARRAY aiding ").Str(nav.array_aiding() ? "ON" : "OFF");
    ctx.out.Str(" accepted ").Uint(m.used).Str(" rejected ").Uint(m.rejected).Line();
    return CommandResult::kOk;
  }
  const int on = Choice(args, "ON", "OFF");
  if (on < 0) return CommandResult::kBadArgs;
  nav.SetArrayAiding(on == 1);
  ctx.out.Str("ARRAY aiding ").Str(on == 1 ? "ON" : "OFF");
  const tn::app::Status st = ctx.unit != nullptr ? tn::app::nav::StoreArrayAiding(*ctx.unit, on == 1)
                                                 : tn::app::Status::kUnavailable;
  tn::app::EndStoredLine(ctx.out, st);
  return CommandResult::kOk;
}

CommandResult RunDecoder(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx,
                         tn::app::nav::NavSystem& nav) {
  const int filter = args.argc == 3 ? Choice(args, "FILTER", "ALGEBRAIC") : -1;
  if (args.argc == 3 && filter < 0) return CommandResult::kBadArgs;
  if (filter >= 0 && nav.SetArrayFilter(filter == 1) != tn::app::Status::kOk) {
    ctx.out.Str("ARRAY decoder FILTER unavailable (no filter memory or array layout)").Line();
    return CommandResult::kFailed;  // nothing changed, nothing stored
  }
  ctx.out.Str("ARRAY decoder ").Str(nav.array_filter() ? "FILTER" : "ALGEBRAIC");
  if (filter < 0) {
    ctx.out.Line();
    return CommandResult::kOk;
  }
  const tn::app::Status st = ctx.unit != nullptr ? tn::app::nav::StoreArrayFilter(*ctx.unit, filter == 1)
                                                 : tn::app::Status::kUnavailable;
  tn::app::EndStoredLine(ctx.out, st);
  return CommandResult::kOk;
}

CommandResult RunArray(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc < 2 || args.argc > 3) return CommandResult::kBadArgs;
  const bool aiding = EqualsIgnoreCase(args.argv[1], "AIDING");
  if (!aiding && !EqualsIgnoreCase(args.argv[1], "DECODER")) return CommandResult::kBadArgs;
  tn::app::nav::NavSystem* nav = ctx.services != nullptr ? ctx.services->nav : nullptr;
  if (nav == nullptr) {
    tn::app::PrintNoNavigation(ctx.out, "ARRAY");
    return CommandResult::kFailed;
  }
  return aiding ? RunAiding(args, ctx, *nav) : RunDecoder(args, ctx, *nav);
}

}  // namespace

TN_CONSOLE_COMMAND(array, "ARRAY", "ARRAY AIDING [ON | OFF] | ARRAY DECODER [FILTER | ALGEBRAIC]",
                   "array-rate aiding of the gyro bias (the accelerometer array's omega omega^T), the array "
                   "decoder (algebraic or the array filter): show, set",
                   RunArray);
