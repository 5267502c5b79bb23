// Sensor health of the navigation inputs: one drivers::SignalMonitor per sensor, fed from the
// samples the NavSystem takes from its SensorFeed, so a sensor that is stuck, saturated, corrupt or silent is
// named, with the time its condition began, in STATUS and in tetranav-sim's replay CSV; and the rule for the
// degraded array mode (one bad H48C left out, docs/navigation.md "Degraded array mode").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/common/sensor_health.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "math/rotation.hpp"

namespace tn::app::nav {

enum HealthSensor : std::uint8_t {
  kH48c0 = 0,
  kH48c1,
  kH48c2,
  kH48c3,
  kGyros,
  kMagnetometer,
  kBarometer,
  kGpsLink,
  kHealthSensorCount
};
const char* HealthSensorName(std::size_t i);  ///< "h48c0".."h48c3", "gyro", "mag", "baro", "gps"

/// The state and since-time of every monitored sensor at one instant (plain data, for NavState and the CSV).
struct HealthSnapshot {
  std::uint8_t state[kHealthSensorCount] = {};      ///< drivers::SensorState values
  std::uint64_t since_us[kHealthSensorCount] = {};  ///< when that condition began [us]
  std::int8_t array_excluded = -1;                  ///< H48C left out of the array solution, -1 none
};

/// NavHealth::ArrayExclusion's answer when two or more H48Cs are faulty.
inline constexpr int kArrayUnusable = 4;

/// True for a condition that makes the sensor's readings unusable (not kOk, not merely never seen).
inline bool Faulty(drivers::SensorState s) {
  return s != drivers::SensorState::kOk && s != drivers::SensorState::kUninitialised;
}

/// The error in the full decode's centroid specific force while one H48C reads wrong [m/s^2, largest axis]:
/// the full decode's centroid force is the mean of the four readings (array axes; the cube's lever-arm terms
/// cancel), `a_c_without_mps2` the decode without the faulty one (math/array_degraded.hpp).
float FullDecodeError_mps2(const std::array<math::Vec3<float>, 4>& arr_mps2,
                           const math::Vec3<float>& a_c_without_mps2);

class NavHealth {
 public:
  NavHealth();
  void OnInertial(const InertialFrame& f);
  void OnMag(const MagFrame& m);
  void OnAir(const AirFrame& a);
  void OnNmea(std::uint64_t t_us, std::size_t len);

  HealthSnapshot Snapshot(std::uint64_t now_us) const;
  /// The one H48C to leave out of the array decode (0..3), -1 when all four are usable, kArrayUnusable when
  /// more than one is faulty (no array solution then: NavSystem refuses those inertial samples).
  static int ArrayExclusion(const HealthSnapshot& s);

  /// "sensors ok" or "sensors h48c2 stuck since 12.345 s, gps silent since 3.000 s; array degraded (h48c2
  /// out)".
  static void Print(const HealthSnapshot& s, TextOut& out);
  /// CSV cell: "none" or "h48c2:stuck@12.345;gps:stale@3.000" (no commas).
  static std::size_t FormatCsv(const HealthSnapshot& s, char* out, std::size_t cap);

 private:
  drivers::SignalMonitor mon_[kHealthSensorCount];
};

}  // namespace tn::app::nav
