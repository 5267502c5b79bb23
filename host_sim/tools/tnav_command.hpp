// tnav subcommand registry. Each subcommand lives in its own tools/tnav_<name>.cpp and registers itself:
//
//   static int RunAir(int argc, char** argv);   // argv[0] is the subcommand name
//   TNAV_COMMAND(air, "air data: airspeeds and altitudes from pressures", RunAir);
//
// Conventions for every subcommand: `--help` prints usage to stdout and returns 0; errors go to stderr as one
// line starting with "tnav <name>: error: " and return a non-zero code (2 for bad arguments, 1 for bad input
// data).
#pragma once

namespace tn::host::tools {

using CommandFn = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* summary;
  CommandFn run;
};

/// Registers a command; called from static initialisers in each tnav_<name>.cpp.
bool RegisterCommand(const char* name, const char* summary, CommandFn run);

}  // namespace tn::host::tools

#define TNAV_COMMAND(name, summary, fn) \
  static const bool tnav_registered_##name = ::tn::host::tools::RegisterCommand(#name, summary, fn)
