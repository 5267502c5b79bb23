// OUTPUT: the telemetry output profile (firmware/app/telemetry/output.hpp, docs/telemetry.md).
//   OUTPUT                 shows the profile, rate and counters
//   OUTPUT NMEA [rate_hz]  NMEA 0183 sentences, 1..10 Hz (default 5)
//   OUTPUT MAVLINK [rate_hz]  MAVLink 2 frames, 1..50 Hz for the fast messages (default 10)
//   OUTPUT OFF
// The setting is stored with the calibration record and comes back after a reset.
#include "firmware/app/console.hpp"
#include "firmware/app/telemetry/output.hpp"

namespace {

using tn::app::CommandResult;
namespace tel = tn::app::telemetry;

CommandResult Run(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc > 3) return CommandResult::kBadArgs;
  if (ctx.unit == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return CommandResult::kFailed;
  }
  tn::app::UnitContext& unit = *ctx.unit;
  if (args.argc == 1) {
    tel::PrintStatusLine(unit, ctx.out);
    return CommandResult::kOk;
  }
  tel::OutputSettings s;
  std::uint32_t max_hz = 0;
  if (tn::app::EqualsIgnoreCase(args.argv[1], "NMEA")) {
    s.profile = tel::Profile::kNmea;
    s.rate_hz = tel::kDefaultNmeaHz;
    max_hz = tel::kMaxNmeaHz;
  } else if (tn::app::EqualsIgnoreCase(args.argv[1], "MAVLINK")) {
    s.profile = tel::Profile::kMavlink;
    s.rate_hz = tel::kDefaultMavlinkHz;
    max_hz = tel::kMaxMavlinkHz;
  } else if (tn::app::EqualsIgnoreCase(args.argv[1], "OFF") && args.argc == 2) {
    s.profile = tel::Profile::kOff;
  } else {
    return CommandResult::kBadArgs;
  }
  if (args.argc == 3 && (!tn::app::ParseUint(args.argv[2], max_hz, s.rate_hz) || s.rate_hz == 0)) {
    ctx.out.Str("ERROR OUTPUT: rate_hz must be 1..").Uint(max_hz).Line();
    return CommandResult::kFailed;
  }
  const tn::app::Status st = tel::OutputFor(unit).ConfigureAndStore(unit, s);
  if (st == tn::app::Status::kInvalidArgument) return CommandResult::kBadArgs;
  ctx.out.Str("OUTPUT ").Str(tel::ToString(s.profile));
  if (s.profile != tel::Profile::kOff) ctx.out.Char(' ').Uint(s.rate_hz).Str(" Hz");
  tn::app::EndStoredLine(ctx.out, st);
  return CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(output, "OUTPUT", "OUTPUT [NMEA [rate_hz] | MAVLINK [rate_hz] | OFF]",
                   "telemetry port output profile, stored (docs/telemetry.md)", Run);
