// Its own translation unit: the board code that installs the probe must not pull the console commands (and
// with them every static object of the application) into images that have no console, like the bench.
#include "firmware/app/stack_probe.hpp"

namespace tn::app {
namespace {
StackProbe g_probe;
}

void SetStackProbe(const StackProbe& probe) { g_probe = probe; }
const StackProbe& InstalledStackProbe() { return g_probe; }

}  // namespace tn::app
