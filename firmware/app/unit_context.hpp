// The context of one unit as its parts see it: the platform (its interface references and facts, copied),
// the console text output, the task hooks and the parts themselves, by reference. The App
// (firmware/app/app.hpp), the composition root, owns one and hands it to the parts (navigation, calibration,
// recording, telemetry, the sensor front end), so none of them depends on the App: each takes this context
// instead. The objects referred to live in the platform, the App and the unit's Services
// (firmware/app/services.hpp), built by the same owner; two units in one process have two contexts and share
// nothing. docs/architecture.md ("Inside firmware/app").
#pragma once

#include "firmware/app/hooks.hpp"
#include "firmware/app/platform.hpp"

namespace tn::app {

class TextOut;
class Scheduler;
class SensorFrontEnd;
namespace calibration {
struct CalibrationRuntime;
class Session;
}  // namespace calibration
namespace recording {
class Recorder;
}  // namespace recording
namespace telemetry {
struct OutputRuntime;
}  // namespace telemetry
namespace nav {
class NavSystem;
}  // namespace nav

struct UnitContext {
  Platform platform;           ///< clock, console UART, record storage (a copy of the platform's)
  TextOut& out;                ///< console text (bytes that do not fit are dropped)
  AppHooks& hooks;             ///< the installed task hooks
  const Scheduler& scheduler;  ///< CPU load (telemetry's SYS_STATUS)
  SensorFrontEnd& front_end;   ///< every sensor sample (front_end.hpp)
  calibration::CalibrationRuntime& calibration;  ///< the calibration in use (calibration_set.hpp)
  calibration::Session& session;                 ///< SELF_CALIBRATE (session.hpp)
  recording::Recorder& recorder;                 ///< RECORD (recording/recorder.hpp)
  telemetry::OutputRuntime& telemetry;           ///< OUTPUT and its port (telemetry/output.hpp)
  nav::NavSystem*& nav;  ///< set by NavSystem::Install (null: no navigation installed)
};

}  // namespace tn::app
