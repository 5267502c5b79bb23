// Synthetic sensor recordings from a closed-form trajectory on the rotating WGS84 Earth.
//
// The forward model here is written independently of math/ (it uses GeographicLib for gravity and radii and
// its own kinematics), so a replay of its output through the application is a test of the application, not of
// this generator against itself. docs/formats.md describes the demo trajectory.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host_sim/recording_io.hpp"
#include "host_sim/sensor_encode.hpp"  // NmeaChecksum, which the synthetic recordings' users share

namespace tn::host {

/// Longest synthetic recording [s]: it is built in memory (about 1,600 frames per second).
inline constexpr double kMaxSynthDuration_s = 3600.0;

struct SynthParams {
  double duration_s = 120.0;       ///< total length [s], (0, kMaxSynthDuration_s]
  double still_s = 30.0;           ///< initial stationary phase, for alignment and calibration checks [s]
  double accel_s = 10.0;           ///< smooth acceleration to cruise speed [s]
  double cruise_speed_mps = 10.0;  ///< ground speed after the acceleration phase [m/s]
  double turn_rate_radps = 0.10;   ///< steady turn rate in the last phase [rad/s]
  double climb_rate_mps = 0.5;     ///< steady climb in the last phase [m/s]
  double roll_amp_rad = 0.087;     ///< amplitude of a slow roll oscillation in the last phase [rad]
  double lat0_deg = 52.5163;       ///< start latitude [deg]
  double lon0_deg = 13.3777;       ///< start longitude [deg]
  double h0_m = 74.0;              ///< start ellipsoidal height [m]
  double yaw0_deg = 30.0;          ///< initial heading [deg]
  double geoid_sep_m = 39.5;       ///< geoid height reported in GGA [m] (EGM96 near the start point)
  double mag_ned_nt[3] = {18270.0, 1460.0,
                          46390.0};          ///< Earth field at the start point [nT] (WMM2025, 2026.4)
  double cube_side_m = 0.1;                  ///< tetrahedral array inscribed in a cube of this side [m]
  std::uint32_t start_unix_s = 1780308000u;  ///< 2026-06-01T10:00:00Z
  std::uint32_t seed = 1;                    ///< noise seed (0: no noise at all)
  double accel_noise_mps2 = 0.049;           ///< per-axis white noise of each H48C (5 mg) [m/s^2]
  double gyro_noise_radps = 0.002;           ///< per-axis white noise of each LISY300 [rad/s]
  double gyro_bias_radps[3] = {0, 0, 0};  ///< constant zero-rate offset of each LISY300 (drift tests) [rad/s]
  double gyro_bias_from_s = 0.0;          ///< the offset appears at this time (0: from the start) [s]
  double mag_noise_nt = 50.0;             ///< per-axis noise of the HMC5883L [nT]
  double gps_noise_m = 0.0;               ///< horizontal position noise of the GPS fixes [m]
  double static_noise_pa = 1.0;           ///< SCP1000 noise [Pa]
  double diff_noise_pa = 0.5;             ///< differential-pressure noise [Pa]
  double rh_pct = 45.0;                   ///< relative humidity [%]
  double gps_outage_start_s = 0.0;        ///< no GPS sentences for fixes in [start, end) (an outage) [s]
  double gps_outage_end_s = 0.0;          ///< end of the outage (equal to start: none) [s]
  double wind_ned_mps[2] = {0.0, 0.0};    ///< steady horizontal wind, air mass velocity north, east [m/s]
  double pitot_scale = 1.0;               ///< the pitot reads this times the true airspeed (its error)
};

/// Truth at one instant (what the recording's sensors were generated from).
struct SynthTruth {
  double t_s = 0;
  double lat_deg = 0, lon_deg = 0, h_m = 0;  ///< geodetic position, ellipsoidal height
  double vel_ned_mps[3] = {};
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double omega_ib_body_radps[3] = {};  ///< inertial angular rate in body axes
  double f_body_mps2[3] = {};          ///< specific force at the array centroid, body axes
};

/// Builds the recording (header + frames in time order) and the truth at every accelerometer sample.
/// Returns false with `error` for impossible parameters (non-positive durations, rates, NaN).
bool GenerateSynthRecording(const SynthParams& p, Recording& rec, std::vector<SynthTruth>& truth,
                            std::string& error);

}  // namespace tn::host
