// Hooks through which later work fills the tasks, and the data the tasks pass along (the "blackboard" that
// replaces the Propeller's shared hub RAM). Each task body (tasks/<task>.cpp) stays thin: it calls its hook
// and moves data; the hook implementations live with their subsystem (drivers/, math/, calib/).
#pragma once

#include <cstdint>
#include <limits>

#include "firmware/app/status.hpp"

namespace tn::app {

struct UnitContext;

/// The per-sensor readings of one acquisition cycle (not yet decoded to the body): the four 3-axis
/// accelerometers of the gyro-free array and the three single-axis gyros. The source fills it raw; the sensor
/// front end (firmware/app/front_end.hpp) hands it raw to its observers and then applies the stored
/// calibration in place, so AppData::imu_raw holds it calibrated (when a calibration is stored and no
/// SELF_CALIBRATE session is collecting).
struct ImuRaw {
  std::uint64_t t_us = 0;              ///< sample time [us since start-up]
  float accel_sensor_mps2[4][3] = {};  ///< specific force of each H48C, in its own sensor frame [m/s^2]
  /// Each LISY300's rate about its own sensitive axis [rad/s] (gyro k's axis is mounted along body axis k;
  /// math::Imu6 maps the three readings to the body rate with the stored axes).
  float gyro_axis_radps[3] = {};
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
  std::uint64_t t_us = 0;                  ///< [us since start-up]
  float specific_force_body_mps2[3] = {};  ///< body FRD [m/s^2]
  float omega_body_radps[3] = {};          ///< body FRD [rad/s]
  /// The accelerometer array's omega omega^T, body FRD [(rad/s)^2]: xx, yy, zz, xy, xz, yz (array-rate
  /// aiding; set only by a full four-sensor decode with healthy gyros: has_omega_outer).
  float omega_outer_radps2[6] = {};
  bool has_omega_outer = false;
  bool valid = false;
};

/// Acquisition hook (accelerometer/gyro COG): fills `out` with the raw readings due at `t_us`
/// (NavSystem's reads the SensorFeed). None installed: the acquisition task reads nothing.
class ImuSource {
 public:
  virtual ~ImuSource() = default;
  virtual Status Read(std::uint64_t t_us, ImuRaw& out) = 0;
};

/// Array-decoder hook: accelerometer array + gyros -> rigid-body sample (NavSystem's: math::GyroArrayImu).
/// None installed: the sample is dropped.
class ArrayDecoder {
 public:
  virtual ~ArrayDecoder() = default;
  virtual Status Decode(const ImuRaw& raw, ImuSample& out) = 0;
};

/// Mechanization hook: consumes one decoded sample (NavSystem's: the estimator). None installed: counted.
class Mechanizer {
 public:
  virtual ~Mechanizer() = default;
  virtual Status Update(const ImuSample& sample) = 0;
};

/// Hook of a periodic sensor task (magnetometer, GPS, air data): one bounded step at the task's rate, with
/// the unit's context (firmware/app/unit_context.hpp: its front end, console, ...).
class PeriodicHook {
 public:
  virtual ~PeriodicHook() = default;
  virtual Status Step(UnitContext& unit, std::uint64_t now_us) = 0;
};

/// Background work (calibration optimizer): Step() does one bounded slice (shorter than the task's budget)
/// and returns true while more work remains.
class BackgroundJob {
 public:
  virtual ~BackgroundJob() = default;
  virtual bool Step() = 0;
};

/// The installed hooks (NavSystem::Install sets the sensor ones); null: the task only runs and is accounted.
struct AppHooks {
  ImuSource* imu_source = nullptr;
  ArrayDecoder* array_decoder = nullptr;
  Mechanizer* mechanizer = nullptr;
  PeriodicHook* magnetometer = nullptr;
  PeriodicHook* gps = nullptr;
  PeriodicHook* air_data = nullptr;
  BackgroundJob* calibration = nullptr;
  BackgroundJob* settings_store = nullptr;  ///< a settings save in progress (firmware/app/settings_store.hpp)
  /// NavState::aligned of the navigation installed (null: none): the calibration storage below the navigation
  /// reads it (a write that stalls the CPU waits while the unit navigates).
  const bool* nav_aligned = nullptr;
};

/// Data passed between tasks and counters shown by diagnostics.
struct AppData {
  ImuRaw imu_raw;  ///< the last acquisition's readings after the front end (calibrated, see ImuRaw)
  ImuSample imu;
  std::uint32_t raw_samples = 0;         ///< acquisition cycles that produced data (through the front end)
  std::uint32_t decoded_samples = 0;     ///< samples decoded
  std::uint32_t mechanized_samples = 0;  ///< samples consumed by mechanization
  std::uint32_t task_errors = 0;         ///< hook calls that returned an error status
  std::uint32_t calibration_slices = 0;  ///< background slices run
  std::uint32_t console_tx_dropped = 0;  ///< console bytes that did not fit the UART's transmit buffer
};

}  // namespace tn::app
