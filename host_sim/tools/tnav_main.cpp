// tnav: the host tool. Dispatches to the subcommands registered by tools/tnav_<name>.cpp.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/tnav_command.hpp"

namespace tn::host::tools {
namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}

// The forms of each command, one line each, printed under its summary when the command is built in (a line
// for a command that is not registered is not printed). A new form of an existing command is one line here. A
// new command takes two edits: its own tools/tnav_<name>.cpp, which registers it with TNAV_COMMAND
// (tnav_command.hpp; host_sim/CMakeLists.txt builds every tools/*.cpp into tnav), and its forms here.
struct Form {
  const char* command;
  const char* synopsis;
};
constexpr Form kForms[] = {
    {"air", "air --static-pa P --diff-pa Q --oat-c T [--json]"},
    {"calibrate", "calibrate accel|mag|gyro --input FILE.csv [--json]"},
    {"calibrate", "calibrate array --input FILE.csv [--positions FILE.csv] [--json]"},
    {"decode", "decode --input FILE.csv [--output FILE.csv]   |   decode --noise-study"},
    {"geodesy", "geodesy lla2ecef|ecef2lla|gravity < points"},
    {"ins", "ins ...   (strapdown navigation on a recording; tnav ins --help)"},
    {"ins",
     "ins --log FLIGHT --out FILE.nav [options]   (a flight log, scored against its onboard solution)"},
    {"log", "log info FILE.tnr|FLIGHT [--json]   (FLIGHT: an ArduPilot .bin/.log, told by its content)"},
    {"log", "log import FLIGHT OUTDIR [--imu N] [--mag N] [--baro N]"},
    {"log", "log convert IN.tnr OUT.csv   |   log convert IN.csv OUT.tnr"},
    {"log", "log synth OUT.tnr [--duration-s S] [--seed N] [--truth TRUTH.csv] [--gps-noise-m M]"},
    {"nmea", "nmea FILE [--json]"},
    {"panel", "panel ...   (tnav panel --help)"},
    {"plot", "plot ...   (tnav plot --help)"},
    {"wmm", "wmm --lat-deg L --lon-deg L --alt-km H --year Y [--json]"},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: tnav <command> [options]   (tnav <command> --help for each)\n\ncommands:\n");
  auto commands = Registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return std::strcmp(a.name, b.name) < 0; });
  for (const Command& c : commands) {
    std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    for (const Form& f : kForms) {
      if (std::strcmp(f.command, c.name) == 0) std::fprintf(out, "               tnav %s\n", f.synopsis);
    }
  }
  std::fprintf(
      out,
      "\nExit status of every command: 0 ok, 1 bad or unreadable input data (or a write error), 2 bad\n"
      "arguments. Errors are one line on stderr: \"tnav <command>: error: ...\".\n");
}
}  // namespace

bool RegisterCommand(const char* name, const char* summary, CommandFn run) {
  Registry().push_back(Command{name, summary, run});
  return true;
}
}  // namespace tn::host::tools

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    tn::host::tools::PrintUsage(argc < 2 ? stderr : stdout);
    std::string err;
    if (!tn::host::CloseStdout(err)) {
      std::fprintf(stderr, "tnav: error: %s\n", err.c_str());
      return 1;
    }
    return argc < 2 ? 2 : 0;
  }
  for (const tn::host::tools::Command& c : tn::host::tools::Registry()) {
    if (std::strcmp(c.name, argv[1]) != 0) continue;
    // One rule for every subcommand, also those with their own option parsing: an option given twice is an
    // error, not "the last one wins" (README, host tools). `plot --out` is the one option meant to repeat.
    for (int i = 2; i < argc; ++i) {
      if (std::strncmp(argv[i], "--", 2) != 0 || argv[i][2] == '\0') continue;
      if (std::strcmp(c.name, "plot") == 0 && std::strcmp(argv[i], "--out") == 0) continue;
      for (int j = 2; j < i; ++j) {
        if (std::strcmp(argv[i], argv[j]) == 0) {
          std::fprintf(stderr, "tnav %s: error: option %s given twice\n", c.name, argv[i]);
          return 2;
        }
      }
    }
    const int rc = c.run(argc - 1, argv + 1);
    // Every write to stdout is checked here, at the final flush and close (a full disk, /dev/full).
    std::string err;
    if (!tn::host::CloseStdout(err)) {
      std::fprintf(stderr, "tnav %s: error: %s\n", c.name, err.c_str());
      return rc != 0 ? rc : 1;
    }
    return rc;
  }
  std::fprintf(stderr, "tnav: error: unknown command '%s'\n", argv[1]);
  tn::host::tools::PrintUsage(stderr);
  return 2;
}
