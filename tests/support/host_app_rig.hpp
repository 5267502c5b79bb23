// The App on the host's simulated clock with its output in a temporary file, for tests that install the
// navigation system (tests/firmware/app/nav/test_nav_stationary.cpp, tests/host_sim/test_replay_nav.cpp); the
// App on a stepped clock with a capturing UART is tests/support/app_rig.hpp.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/services.hpp"
#include "host_sim/sim_platform.hpp"

namespace tn::test {

struct HostAppRig {
  tn::host::SimClock clock;
  tn::host::HostCycleCounter cycles;
  std::FILE* sink = std::tmpfile();  // console output
  tn::host::StdioUart uart{sink};
  tn::app::RamStorage<1024> a, b;
  tn::app::OwnedServices owned;  // the unit's services: owned.services
  tn::app::App app{tn::app::Platform{"host-sim", clock, cycles, uart, &a, &b, false}, owned.services};

  HostAppRig() = default;
  HostAppRig(const HostAppRig&) = delete;
  HostAppRig& operator=(const HostAppRig&) = delete;
  ~HostAppRig() {
    if (sink != nullptr) std::fclose(sink);
  }

  /// Polls the App until idle, then advances the clock 1 ms, until `end_us` (as tetranav-sim does).
  void RunTo(std::uint64_t end_us) {
    while (clock.NowUs() < end_us) {
      while (app.Poll()) {
      }
      clock.Advance(1000);
    }
  }

  /// Runs one console command line and returns what it printed.
  std::string Execute(const char* line) {
    if (sink == nullptr) return "";
    std::fflush(sink);
    const long start = std::ftell(sink);
    app.console().Execute(line);
    std::fflush(sink);
    std::fseek(sink, start, SEEK_SET);
    std::string out;
    char buf[512];
    while (std::fgets(buf, sizeof buf, sink) != nullptr) out += buf;
    return out;
  }
};

}  // namespace tn::test
