// The services of one unit, owned in one place: the board's main, the QEMU images, tetranav-sim and the test
// rigs build one Services (next to the App and the NavSystem they build) and hand it to the App, which hands
// it to the console commands (CommandContext::services) and the tasks (App::services()). Nothing is kept in
// static storage, so two units in one process share nothing (tests/firmware/app/test_two_units.cpp).
// docs/architecture.md ("Who owns what").
#pragma once

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/recording/recorder.hpp"
#include "firmware/app/stack_probe.hpp"
#include "firmware/app/telemetry/output.hpp"

namespace tn::app {

namespace nav {
class NavSystem;
}  // namespace nav

struct Services {
  /// `pose_memory`: the SELF_CALIBRATE session's poses, kept outside (the board places it in CCM).
  explicit Services(calibration::PoseMemory& pose_memory) : session(pose_memory) {}
  Services(const Services&) = delete;
  Services& operator=(const Services&) = delete;

  nav::NavSystem* nav = nullptr;                ///< set by NavSystem::Install (null: no navigation installed)
  calibration::CalibrationRuntime calibration;  ///< the calibration in use (calibration_set.hpp)
  SensorFrontEnd front_end;            ///< every sensor sample: observers, calibration (front_end.hpp)
  calibration::Session session;        ///< SELF_CALIBRATE (session.hpp)
  recording::Recorder recorder;        ///< RECORD (recording/recorder.hpp)
  telemetry::OutputRuntime telemetry;  ///< OUTPUT and its port (telemetry/output.hpp)
  StackProbe stack_probe;              ///< STATUS's stack line (the board images set it; none on the host)
};

/// Services together with their pose memory, for the platforms that have no CCM to place it in (QEMU's
/// replay image, tetranav-sim, tnav panel, the test rigs).
struct OwnedServices {
  OwnedServices() = default;
  OwnedServices(const OwnedServices&) = delete;
  OwnedServices& operator=(const OwnedServices&) = delete;
  calibration::PoseMemory pose_memory;
  Services services{pose_memory};
};

}  // namespace tn::app
