#include "firmware/app/telemetry/solution.hpp"

#include <cmath>

#include "firmware/app/nav/air_fusion.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "math/civil_time.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::app::telemetry {
namespace {

constexpr float kDegPerRad = math::kDegPerRadF;

using math::Wrap360Deg;

}  // namespace

Solution FromNavState(const nav::NavState& s) {
  Solution o;
  o.t_us = s.t_us;
  if (s.utc_valid) {
    o.utc_valid = true;
    o.unix_ms = s.utc_ref_unix_ms +
                (static_cast<std::int64_t>(s.t_us) - static_cast<std::int64_t>(s.utc_ref_t_us)) / 1000;
  }
  o.attitude_valid = s.aligned;
  o.position_valid = s.aligned && s.position_valid;
  o.gps_fresh = s.gps_fix_t_us != 0 && s.t_us <= s.gps_fix_t_us + kDeadReckoningAfter_us;
  o.dead_reckoning = o.position_valid && !o.gps_fresh;
  o.lat_deg = static_cast<double>(s.lat_rad) * math::kDegPerRad;
  o.lon_deg = static_cast<double>(s.lon_rad) * math::kDegPerRad;
  o.alt_hae_m = s.alt_hae_m;
  o.geoid_sep_m = s.gps_geoid_sep_m;
  for (int i = 0; i < 3; ++i) {
    o.vel_ned_mps[i] = s.vel_ned_mps[i];
    o.omega_body_radps[i] = s.omega_gyro_radps[i];
    o.accel_body_mps2[i] = s.triad_mps2[i];
  }
  o.ground_speed_mps = std::hypot(s.vel_ned_mps[0], s.vel_ned_mps[1]);
  o.track_deg = o.ground_speed_mps > 0.05f
                    ? Wrap360Deg(std::atan2(s.vel_ned_mps[1], s.vel_ned_mps[0]) * kDegPerRad)
                    : 0.0f;
  o.roll_rad = s.roll_rad;
  o.pitch_rad = s.pitch_rad;
  o.yaw_rad = s.yaw_rad;
  // q_ned_from_body of the 3-2-1 sequence yaw, pitch, roll (docs/conventions.md).
  const float cr = std::cos(0.5f * s.roll_rad), sr = std::sin(0.5f * s.roll_rad);
  const float cp = std::cos(0.5f * s.pitch_rad), sp = std::sin(0.5f * s.pitch_rad);
  const float cy = std::cos(0.5f * s.yaw_rad), sy = std::sin(0.5f * s.yaw_rad);
  o.q_ned_from_body[0] = cr * cp * cy + sr * sp * sy;
  o.q_ned_from_body[1] = sr * cp * cy - cr * sp * sy;
  o.q_ned_from_body[2] = cr * sp * cy + sr * cp * sy;
  o.q_ned_from_body[3] = cr * cp * sy - sr * sp * cy;
  o.true_heading_deg = Wrap360Deg(s.yaw_rad * kDegPerRad);
  o.variation_valid = s.wmm_evaluations > 0 && std::isfinite(s.decl_rad);
  o.variation_deg = o.variation_valid ? s.decl_rad * kDegPerRad : 0.0f;
  o.magnetic_heading_deg = Wrap360Deg(o.true_heading_deg - o.variation_deg);
  o.gps_mode = s.gps_mode;
  o.gps_sats = s.gps_sats;
  o.gps_hdop = s.gps_hdop;
  o.gps_lat_deg = s.gps_lat_deg;
  o.gps_lon_deg = s.gps_lon_deg;
  o.gps_alt_hae_m = s.gps_alt_hae_m;
  o.gps_speed_mps = s.gps_speed_mps;
  o.gps_track_deg = s.gps_track_deg;
  o.gps_rejected = s.gps_rejected;
  o.air_valid = s.air_valid;
  o.airspeed_valid = s.air_valid && s.airspeed_valid;
  o.static_pa = s.static_pa;
  o.diff_pa = s.diff_pa;
  o.pressure_alt_m = s.pressure_alt_m;
  o.baro_alt_m = s.baro_alt_m;
  o.cas_mps = s.cas_mps;
  o.tas_mps = s.tas_mps;
  o.vs_mps = s.vs_mps;
  o.oat_c = s.oat_c;
  o.humidity_valid = s.air_valid && s.rh_pct > 0.0f;
  o.rh_pct = s.rh_pct;
  o.imu_temp_c = s.imu_temp_c;
  o.air_fusion = s.air_fusion;
  o.wind_valid = s.air_fusion && s.aligned;
  if (o.wind_valid) {
    o.wind_ned_mps[0] = s.wind_ned_mps[0];
    o.wind_ned_mps[1] = s.wind_ned_mps[1];
    o.wind_std_mps = std::sqrt(0.5f * (s.wind_std_ned_mps[0] * s.wind_std_ned_mps[0] +
                                       s.wind_std_ned_mps[1] * s.wind_std_ned_mps[1]));
    o.wind_speed_mps = nav::WindSpeed_mps(s);
    o.wind_from_deg = nav::WindFromDeg(s);
    o.wind_angle_deg = Wrap360Deg(o.wind_from_deg - o.true_heading_deg);
    o.airspeed_scale = s.airspeed_scale;
  }
  o.errors = s.mech_errors + s.decode_errors;
  return o;
}

UtcTime ToUtc(std::int64_t unix_ms) {
  UtcTime u;
  std::int64_t days = unix_ms / 86400000;
  std::int64_t ms = unix_ms % 86400000;
  if (ms < 0) {
    ms += 86400000;
    --days;
  }
  math::CivilFromDays(days, u.year, u.month, u.day);
  u.hour = static_cast<int>(ms / 3600000);
  u.minute = static_cast<int>(ms / 60000 % 60);
  u.second = static_cast<int>(ms / 1000 % 60);
  u.millisecond = static_cast<int>(ms % 1000);
  return u;
}

}  // namespace tn::app::telemetry
