// The sensor feed: the one interface through which the navigation hooks (firmware/app/nav/nav_system.hpp) get
// their measurements, raw as the sensors give them (the sensor front end, firmware/app/front_end.hpp, applies
// the calibration). The board implements it on top of the drivers (firmware/boards/stm32f405/board_feed.*),
// tetranav-sim on top of a recording (host_sim/replay_feed.*), the QEMU image with a stationary synthetic
// unit (firmware/app/nav/stationary_feed.hpp). Every Read*() is non-blocking and returns the next sample that
// is due at `now_us` (sample time <= now_us) and not yet consumed, or false when there is none.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::app::nav {

/// One inertial sample (kImuRate_hz, firmware/app/task_rates.hpp): the accelerometer array, the three rate
/// gyros and the 6DOF triad, raw.
struct InertialFrame {
  std::uint64_t t_us = 0;  ///< sample time [us since start]
  bool has_array = false;
  float array_mps2[4][3] = {};  ///< specific force of each H48C, sensor frames [m/s^2]
  bool has_gyro = false;
  float gyro_radps[3] = {};  ///< each LISY300 about its sensitive axis [rad/s]
  bool has_triad = false;
  float triad_mps2[3] = {};  ///< 6DOF accelerometer triad, sensor frame [m/s^2]
};

/// One magnetometer reading, raw.
struct MagFrame {
  std::uint64_t t_us = 0;       ///< sample time [us since start]
  float mag_sensor_nt[3] = {};  ///< HMC5883L flux density as read (counts / gain), sensor frame [nT]
};

struct AirFrame {
  std::uint64_t t_us = 0;   ///< sample time [us since start]
  float static_pa = 0;      ///< SCP1000 static pressure [Pa]
  float diff_pa = 0;        ///< pitot - static (impact pressure), zero-offset corrected [Pa]
  float static_temp_c = 0;  ///< SCP1000 die temperature [C]
};

struct HumidityFrame {
  std::uint64_t t_us = 0;  ///< sample time [us since start]
  float air_temp_c = 0;    ///< SHT11 temperature [C]
  float rh_pct = 0;        ///< SHT11 relative humidity [%]
};

/// What the feed knows about the installation.
struct FeedConfig {
  float array_cube_side_m = 0.1f;  ///< tetrahedral array inscribed in a cube of this side [m]
  /// Mounting of each array accelerometer as signed axes (math::RotationFromSignedAxes): axes[i][j] = +-1..3
  /// says sensor i's axis j points along array (body) axis x, y, z with that sign. {1, 2, 3}: aligned (the
  /// H48C cube's wiring); {1, -2, -3}: upside down. A table, not a parsed file: 12 bytes on the unit.
  std::int8_t array_axes[4][3] = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
  std::uint32_t start_unix_s = 0;  ///< UTC at t = 0 (0: unknown; the GPS date is used)
};

class SensorFeed {
 public:
  virtual ~SensorFeed() = default;
  virtual FeedConfig Config() const = 0;
  virtual bool ReadInertial(std::uint64_t now_us, InertialFrame& out) = 0;
  virtual bool ReadMag(std::uint64_t now_us, MagFrame& out) = 0;
  /// One NMEA sentence without CR LF into `line` (at most `cap` bytes). Returns its length, 0 when none.
  /// `t_us` receives the time the sentence was received.
  virtual std::size_t ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) = 0;
  virtual bool ReadAir(std::uint64_t now_us, AirFrame& out) = 0;
  virtual bool ReadHumidity(std::uint64_t now_us, HumidityFrame& out) = 0;
  virtual bool ReadImuTemp(std::uint64_t now_us, float& temp_c) = 0;
  /// Sensor reads that failed (bus error, timeout, rejected sample) since start-up; STATUS shows it.
  virtual std::uint32_t ReadErrors() const { return 0; }
};

}  // namespace tn::app::nav
