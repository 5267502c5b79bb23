// Telemetry, 50 Hz: NMEA 0183 / MAVLink 2 output of the solution (firmware/app/telemetry/output.hpp). Bounded
// work per run (one sentence set or one group of frames, then the queue drains without waiting).
#include "firmware/app/app.hpp"
#include "firmware/app/tasks/tasks.hpp"
#include "firmware/app/telemetry/output.hpp"

namespace tn::app::tasks {

bool Telemetry(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  telemetry::Step(app, app.platform().clock.NowUs());
  return false;
}

}  // namespace tn::app::tasks
