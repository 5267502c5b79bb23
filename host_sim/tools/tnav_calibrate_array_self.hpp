// tnav calibrate array --self (tnav_calibrate_array_self.cpp), reached from tnav_calibrate_array.cpp.
#pragma once

#include <cmath>
#include <string>

#include "host_sim/tools/array_description.hpp"

namespace tn::host::tools {

/// The options of --self (the rest of tnav calibrate array's are shared).
struct SelfOptions {
  std::string input;
  double g_mps2 = 9.80665;
  std::string g_source;
  bool json = false;
  double saturation_mps2 =
      INFINITY;  ///< rows with any |accelerometer reading| at or above: not in the motion
  double saturation_radps = INFINITY;  ///< the same for the gyros
  bool accel_motion = false;  ///< the accelerometers fitted to the still poses and the motion together
};

/// Runs the self-calibration of the array `desc` (one row per position, each with a gyro) on o.input and
/// writes the report; returns the exit code (0 good or usable, 1 bad data or unusable).
int RunCalibrateArraySelf(const SelfOptions& o, const HostArrayDescription& desc);

}  // namespace tn::host::tools
