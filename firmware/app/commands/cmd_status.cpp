// STATUS: uptime, CPU load and per-task accounting (rate, measured rate over the last second, runs, missed
// deadlines, budget overruns, worst and mean execution time, CPU share).
#include "firmware/app/app.hpp"
#include "firmware/app/telemetry/output.hpp"

namespace {

// The telemetry output's line (profile, queue, dropped bytes).
void PrintTelemetry(tn::app::App& app, tn::app::TextOut& out) { tn::app::telemetry::PrintStatusLine(app, out); }

tn::app::CommandResult RunStatus(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  if (ctx.app == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return tn::app::CommandResult::kFailed;
  }
  ctx.app->PrintStatus(ctx.out);
  PrintTelemetry(*ctx.app, ctx.out);
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(status, "STATUS", "STATUS", "per-task rate, runs, misses, worst/mean time, CPU load", RunStatus);
