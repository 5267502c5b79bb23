// STATUS: uptime, CPU load and per-task accounting (rate, measured rate over the last second, runs, missed
// deadlines, budget overruns, worst and mean execution time, CPU share).
#include "firmware/app/app.hpp"
#include "firmware/app/stack_probe.hpp"

namespace {

// "stack_used_bytes N of M (P %)": the painted stack's high-water mark (board images only).
void PrintStackHighWater(tn::app::TextOut& out) {
  const tn::app::StackProbe& probe = tn::app::InstalledStackProbe();
  if (probe.used_bytes == nullptr) return;
  const std::uint32_t used = probe.used_bytes();
  const std::uint32_t size = probe.size_bytes;
  out.Str("stack_used_bytes ").Uint(used).Str(" of ").Uint(size);
  if (size > 0) out.Str(" (").Fixed(100.0f * static_cast<float>(used) / static_cast<float>(size), 1).Str(" %)");
  out.Line();
}

tn::app::CommandResult RunStatus(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  if (ctx.app == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return tn::app::CommandResult::kFailed;
  }
  ctx.app->PrintStatus(ctx.out);
  PrintStackHighWater(ctx.out);
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(status, "STATUS", "STATUS", "per-task rate, runs, misses, worst/mean time, CPU load", RunStatus);
