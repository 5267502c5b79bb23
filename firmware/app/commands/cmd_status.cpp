// STATUS: uptime, CPU load and per-task accounting (rate, measured rate over the last second, runs, missed
// deadlines, budget overruns, worst and mean execution time, CPU share), the 200 Hz cycle's sum per release,
// then the fault counters.
#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/telemetry/output.hpp"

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

// "cycle200 tasks 3 cycles N short N worst_us X mean_us Y": the fastest rate's tasks summed per release (the
// 200 Hz chain acquisition + decode + estimator step; Scheduler::Cycle).
void PrintCycle(const tn::app::App& app, tn::app::TextOut& out) {
  const tn::app::Scheduler& s = app.scheduler();
  const tn::app::CycleStats& c = s.Cycle();
  if (c.rate_hz == 0) return;
  const std::uint32_t hz = app.platform().cycles.HzValue();
  const auto to_us = [hz](std::uint32_t counts) {
    return hz == 0 ? 0.0f : static_cast<float>(counts) * (1.0e6f / static_cast<float>(hz));
  };
  out.Str("cycle")
      .Uint(c.rate_hz)
      .Str(" tasks ")
      .Uint(c.tasks)
      .Str(" cycles ")
      .Uint(c.cycles)
      .Str(" short ")
      .Uint(c.short_cycles)
      .Str(" worst_us ")
      .Fixed(to_us(c.worst_counts), 2)
      .Str(" mean_us ")
      .Fixed(to_us(s.CycleMeanCounts()), 2)
      .Line();
}

// The telemetry output's line (profile, queue, dropped bytes).
void PrintTelemetry(tn::app::App& app, tn::app::TextOut& out) {
  tn::app::telemetry::PrintStatusLine(app, out);
}

// Every counted fault on one line, so a fault is never only counted: hook calls that returned
// an error, array-decoder and mechanization rejections, failed sensor reads of the feed, and the console
// UART's receive losses (hardware overruns, framing/noise/parity errors, bytes dropped because the RX ring
// was full).
void PrintFaultCounters(tn::app::App& app, tn::app::TextOut& out) {
  const tn::app::nav::NavSystem* nav = app.services().nav;
  const tn::drivers::UartRxErrors rx = app.platform().console_uart.RxErrors();
  out.Str("faults task_errors ").Uint(app.data().task_errors);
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
void PrintSensorHealth(tn::app::App& app, tn::app::TextOut& out) {
  const tn::app::nav::NavSystem* nav = app.services().nav;
  if (nav == nullptr) return;
  tn::app::nav::NavHealth::Print(nav->Health(app.platform().clock.NowUs()), out);
}

tn::app::CommandResult RunStatus(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  if (ctx.app == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return tn::app::CommandResult::kFailed;
  }
  ctx.app->PrintStatus(ctx.out);
  PrintCycle(*ctx.app, ctx.out);
  PrintFaultCounters(*ctx.app, ctx.out);
  PrintSensorHealth(*ctx.app, ctx.out);
  PrintStackHighWater(*ctx.services, ctx.out);
  PrintTelemetry(*ctx.app, ctx.out);
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(status, "STATUS", "STATUS",
                   "per-task rate, runs, misses, worst/mean time, CPU load; fault counters", RunStatus);
