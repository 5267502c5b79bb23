// VERSION: firmware name, version and platform.
#include "firmware/app/console.hpp"
#include "firmware/app/unit_context.hpp"

namespace {

tn::app::CommandResult RunVersion(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 1) return tn::app::CommandResult::kBadArgs;
  ctx.out.Str("tetranav ").Str(tn::app::VersionString());
  if (ctx.unit != nullptr) ctx.out.Str(" platform ").Str(ctx.unit->platform.name);
  ctx.out.Line();
  return tn::app::CommandResult::kOk;
}

}  // namespace

TN_CONSOLE_COMMAND(version, "VERSION", "VERSION", "firmware name, version and platform", RunVersion);
