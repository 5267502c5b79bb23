// STATUS: uptime, CPU load and per-task accounting (rate, measured rate over the last second, runs, missed
// deadlines, budget overruns, worst and mean execution time, CPU share), the 200 Hz cycle's sum per release,
// then the fault counters.
#include "firmware/app/console.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/scheduler.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/telemetry/output.hpp"
#include "firmware/app/unit_context.hpp"

namespace {

// "stack_used_bytes N of M (P %)": the painted stack's high-water mark (board images only).
void PrintStackHighWater(const tn::app::Services& services, tn::app::TextOut& out) {
  const tn::app::StackProbe& probe = services.stack_probe;
  if (probe.used_bytes == nullptr) return;
  const std::uint32_t used = probe.used_bytes();
  const std::uint32_t size = probe.size_bytes;
  out.Str("stack_used_bytes ").Uint(used).Str(" of ").Uint(size);
  if (size > 0)
    out.Str(" (").Fixed(100.0f * static_cast<float>(used) / static_cast<float>(size), 1).Str(" %)");
  out.Line();
}

// The telemetry output's line (profile, queue, dropped bytes).
void PrintTelemetry(tn::app::UnitContext& unit, tn::app::TextOut& out) {
  tn::app::telemetry::PrintStatusLine(unit, out);
}

// Every counted fault on one line, so a fault is never only counted: hook calls that returned
// an error, array-decoder and mechanization rejections, failed sensor reads of the feed, and the console
// UART's receive losses (hardware overruns, framing/noise/parity errors, bytes dropped because the RX ring
// was full).
void PrintFaultCounters(const tn::app::CommandContext& ctx, tn::app::TextOut& out) {
  const tn::app::nav::NavSystem* nav = ctx.services->nav;
  const tn::drivers::UartRxErrors rx = ctx.unit->platform.console_uart.RxErrors();
  out.Str("faults task_errors ").Uint(ctx.data->task_errors);
  if (nav != nullptr) {
    out.Str(" decode_errors ")
        .Uint(nav->state().decode_errors)
        .Str(" mech_errors ")
        .Uint(nav->state().mech_errors)
        .Str(" feed_read_errors ")
        .Uint(nav->feed().ReadErrors());
  } else {
    out.Str(" decode_errors - mech_errors - feed_read_errors -");  // no navigation installed
  }
  out.Str(" console_rx_overruns ")
      .Uint(rx.overruns)
      .Str(" console_rx_line_errors ")
      .Uint(rx.line_errors)
      .Str(" console_rx_dropped ")
      .Uint(rx.ring_dropped)
      .Line();
}

// Which sensor is stuck, saturated, corrupt or silent, since when, and the array mode (nav_health.hpp).
void PrintSensorHealth(const tn::app::CommandContext& ctx, tn::app::TextOut& out) {
  const tn::app::nav::NavSystem* nav = ctx.services->nav;
  if (nav == nullptr) return;
  tn::app::nav::NavHealth::Print(nav->Health(ctx.unit->platform.clock.NowUs()), out);
}

tn::app::CommandResult RunStatus(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  if (ctx.unit == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return tn::app::CommandResult::kFailed;
  }
  const tn::app::Platform& platform = ctx.unit->platform;
  tn::app::PrintSchedulerStatus(ctx.unit->scheduler, platform.cycles.HzValue(), ctx.data->console_tx_dropped,
                                ctx.out);
  PrintFaultCounters(ctx, ctx.out);
  PrintSensorHealth(ctx, ctx.out);
  PrintStackHighWater(*ctx.services, ctx.out);
  PrintTelemetry(*ctx.unit, ctx.out);
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(status, "STATUS", "STATUS",
                   "per-task rate, runs, misses, worst/mean time, CPU load; fault counters", RunStatus);
