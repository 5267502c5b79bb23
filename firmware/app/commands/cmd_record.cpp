// RECORD [seconds [decimation]]: binary raw-frame stream on the console UART
// (firmware/app/recording/recorder.hpp, docs/formats.md "Recording from the unit"). Stop early with three
// Ctrl-C (0x03 0x03 0x03).
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/recording/recorder.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/task_rates.hpp"

namespace {

using tn::app::CommandResult;
namespace rec = tn::app::recording;

CommandResult Run(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc > 3) return CommandResult::kBadArgs;
  rec::RecordConfig cfg;
  if (args.argc > 1 &&
      (!tn::app::ParseUint(args.argv[1], rec::kMaxSeconds, cfg.seconds) || cfg.seconds == 0)) {
    return CommandResult::kBadArgs;
  }
  if (args.argc > 2 &&
      (!tn::app::ParseUint(args.argv[2], rec::kMaxDecimation, cfg.decimation) || cfg.decimation == 0)) {
    return CommandResult::kBadArgs;
  }
  if (ctx.unit == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return CommandResult::kFailed;
  }
  tn::app::UnitContext& unit = *ctx.unit;
  if (tn::app::calibration::SessionActive(unit)) {
    ctx.out.Str("ERROR RECORD: busy (SELF_CALIBRATE running)").Line();
    return CommandResult::kFailed;
  }
  const tn::app::Status s = ctx.services->recorder.Start(unit, cfg);
  if (s != tn::app::Status::kOk) {
    ctx.out.Str("ERROR RECORD: ")
        .Str(s == tn::app::Status::kBusy ? "already recording" : tn::app::ToString(s))
        .Line();
    return CommandResult::kFailed;
  }
  // The rate the recording's header states (accel_rate_hz, recorder.cpp).
  ctx.out.Str("RECORD ")
      .Uint(cfg.seconds)
      .Str(" s at ")
      .Uint(tn::app::kImuRate_hz / cfg.decimation)
      .Str(" Hz: binary stream follows, stop with Ctrl-C x3")
      .Line();
  return CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(record, "RECORD", "RECORD [seconds [decimation]]",
                   "binary raw-frame stream on this port (docs/formats.md); Ctrl-C x3 stops", Run);
