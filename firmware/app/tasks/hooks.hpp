// Hooks through which later work fills the tasks, and the data the tasks pass along (the "blackboard" that
// replaces the Propeller's shared hub RAM). Each task body (tasks/<task>.cpp) stays thin: it calls its hook
// and moves data; the hook implementations live with their subsystem (drivers/, math/, calib/).
#pragma once

#include <cstdint>
#include <limits>

#include "drivers/bus/status.hpp"

namespace tn::app {

class App;

/// Raw samples of one acquisition cycle: the four 3-axis accelerometers of the gyro-free array and the gyros.
struct ImuRaw {
  std::uint64_t t_us = 0;            ///< sample time [us since start-up]
  float accel_sensor_mps2[4][3] = {};  ///< specific force per accelerometer, sensor frames [m/s^2]
  float omega_body_radps[3] = {};    ///< angular rate, body FRD [rad/s]
  /// Temperature of the sensor plate (DS1620 thermostat) [C]; NaN when unknown. The stored calibration's
  /// temperature terms use it, and SELF_CALIBRATE records it with every pose.
  float imu_temp_c = std::numeric_limits<float>::quiet_NaN();
  bool valid = false;
};

/// A plate temperature the calibration may use: finite and inside the DS1620's -55..+125 C range (anything
/// else, e.g. a failed read, counts as unknown).
inline bool ImuTempUsable(float temp_c) { return temp_c >= -55.0f && temp_c <= 125.0f; }

/// Decoded rigid-body inertial sample (output of the array decoder).
struct ImuSample {
  std::uint64_t t_us = 0;             ///< [us since start-up]
  float specific_force_body_mps2[3] = {};  ///< body FRD [m/s^2]
  float omega_body_radps[3] = {};     ///< body FRD [rad/s]
  bool valid = false;
};

/// Acquisition hook (accelerometer/gyro COG): fills `out` for time `t_us`. The default is a synthetic
/// stationary unit (firmware/app/tasks/acquisition.cpp) until the drivers are wired in.
class ImuSource {
 public:
  virtual ~ImuSource() = default;
  virtual drivers::Status Read(std::uint64_t t_us, ImuRaw& out) = 0;
};

/// Array-decoder hook: accelerometer array + gyros -> rigid-body sample. Default: mean of the four sensors.
class ArrayDecoder {
 public:
  virtual ~ArrayDecoder() = default;
  virtual drivers::Status Decode(const ImuRaw& raw, ImuSample& out) = 0;
};

/// Mechanization hook: consumes one decoded sample (strapdown integration). Default: counts samples.
class Mechanizer {
 public:
  virtual ~Mechanizer() = default;
  virtual drivers::Status Update(const ImuSample& sample) = 0;
};

/// Hook of a periodic sensor task (magnetometer, GPS, air data): one bounded step at the task's rate.
class PeriodicHook {
 public:
  virtual ~PeriodicHook() = default;
  virtual drivers::Status Step(App& app, std::uint64_t now_us) = 0;
};

/// Background work (calibration optimizer): Step() does one bounded slice (shorter than the task's budget)
/// and returns true while more work remains.
class BackgroundJob {
 public:
  virtual ~BackgroundJob() = default;
  virtual bool Step() = 0;
};

/// The installed hooks; null means "use the built-in default" (sensor tasks then only count their runs).
struct AppHooks {
  ImuSource* imu_source = nullptr;
  ArrayDecoder* array_decoder = nullptr;
  Mechanizer* mechanizer = nullptr;
  PeriodicHook* magnetometer = nullptr;
  PeriodicHook* gps = nullptr;
  PeriodicHook* air_data = nullptr;
  BackgroundJob* calibration = nullptr;
  BackgroundJob* settings_store = nullptr;  ///< a settings save in progress (firmware/app/settings_store.hpp)
};

/// Data passed between tasks and counters shown by diagnostics.
struct AppData {
  ImuRaw imu_raw;
  ImuSample imu;
  std::uint32_t raw_samples = 0;       ///< acquisition cycles that produced data
  std::uint32_t decoded_samples = 0;   ///< samples decoded
  std::uint32_t mechanized_samples = 0;  ///< samples consumed by mechanization
  std::uint32_t task_errors = 0;       ///< hook calls that returned an error status
  std::uint32_t calibration_slices = 0;  ///< background slices run
};

}  // namespace tn::app
