// What the telemetry encoders (NMEA 0183, MAVLink 2) send: the unit's navigation solution in the units and
// conventions of the outputs, read from nav::NavState by ONE adapter function (FromNavState), so a change of
// the navigation filter touches only that function. Pure data; the encoders never see NavState.
#pragma once

#include <cstdint>

namespace tn::app::nav {
struct NavState;
}

namespace tn::app::telemetry {

/// The age after which the position counts as dead reckoning (no usable GPS fix for this long) [us].
inline constexpr std::uint64_t kDeadReckoningAfter_us = 2500000;

struct Solution {
  std::uint64_t t_us = 0;  ///< unit time of the solution (last inertial sample) [us]
  // Time.
  bool utc_valid = false;
  std::int64_t unix_ms = 0;  ///< UTC of the solution, ms since 1970-01-01
  // Position and velocity.
  bool attitude_valid = false;      ///< aligned
  bool position_valid = false;      ///< the INS position is initialised (from a 3D GPS fix)
  bool dead_reckoning = false;      ///< position_valid, but no usable GPS fix for kDeadReckoningAfter_us
  double lat_deg = 0, lon_deg = 0;  ///< WGS84 geodetic (double: 1e-8 deg formatting)
  float alt_hae_m = 0;              ///< height above the ellipsoid [m]
  float geoid_sep_m = 0;            ///< geoid above the ellipsoid (from the receiver's GGA) [m]
  float vel_ned_mps[3] = {};
  float ground_speed_mps = 0;
  float track_deg = 0;  ///< course over ground, true, 0..360 (0 when not moving)
  // Attitude (aerospace 3-2-1 Euler, radians; quaternion q_ned_from_body, w x y z).
  float roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  float q_ned_from_body[4] = {1, 0, 0, 0};
  float true_heading_deg = 0;      ///< the unit's (INS) heading, 0..360
  bool variation_valid = false;    ///< WMM declination known (a position and a field evaluation)
  float variation_deg = 0;         ///< magnetic declination, east positive [deg]
  float magnetic_heading_deg = 0;  ///< true_heading_deg - variation_deg, 0..360
  // Inertial sensors (body FRD).
  float omega_body_radps[3] = {};
  float accel_body_mps2[3] = {};  ///< specific force
  // GPS receiver (the last fix as received).
  bool gps_fresh = false;     ///< a usable fix within kDeadReckoningAfter_us
  std::uint8_t gps_mode = 0;  ///< 0 none, 1 no fix, 2 2D, 3 3D (of the last fix)
  std::uint8_t gps_sats = 0;
  float gps_hdop = 0;
  double gps_lat_deg = 0, gps_lon_deg = 0;
  float gps_alt_hae_m = 0, gps_speed_mps = 0, gps_track_deg = 0;
  std::uint32_t gps_rejected = 0;
  // Air data.
  bool air_valid = false;
  bool airspeed_valid = false;
  float static_pa = 0, diff_pa = 0;
  float pressure_alt_m = 0, baro_alt_m = 0;
  float cas_mps = 0, tas_mps = 0, vs_mps = 0, oat_c = 0;
  bool humidity_valid = false;
  float rh_pct = 0;
  float imu_temp_c = 0;
  // Wind (the estimator's air states, AIR FUSION): only with air_fusion; wind_valid once aligned.
  bool air_fusion = false;     ///< the airspeed update is on (MWV and WIND_COV are sent)
  bool wind_valid = false;     ///< air_fusion and the estimator is aligned
  float wind_ned_mps[2] = {};  ///< air mass velocity north, east (towards) [m/s]
  float wind_std_mps = 0;      ///< horizontal 1-sigma (RMS of the north and east sigmas) [m/s]
  float wind_speed_mps = 0;
  float wind_from_deg = 0;   ///< true direction the wind blows from, 0..360
  float wind_angle_deg = 0;  ///< the same relative to the heading (true_heading_deg), 0..360 (MWV)
  float airspeed_scale = 0;  ///< pitot scale (measured TAS / true TAS)
  std::uint32_t errors = 0;  ///< mechanization + decode errors
};

/// The adapter: the only place that reads NavState for telemetry.
Solution FromNavState(const nav::NavState& s);

/// Civil UTC of `unix_ms`.
struct UtcTime {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, millisecond = 0;
};
UtcTime ToUtc(std::int64_t unix_ms);

}  // namespace tn::app::telemetry
