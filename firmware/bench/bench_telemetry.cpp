// Target instruction counts of the telemetry encoders (firmware/app/telemetry): the adapter from NavState,
// the NMEA set of one OUTPUT NMEA epoch (8 sentences), and the MAVLink frames of one fast step (ATTITUDE,
// ATTITUDE_QUATERNION, HIGHRES_IMU) and of the 1 Hz step (HEARTBEAT, SYS_STATUS, GPS_RAW_INT).
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/telemetry/mavlink_writer.hpp"
#include "firmware/app/telemetry/nmea_writer.hpp"
#include "firmware/bench/target_bench.hpp"

namespace {
namespace tel = tn::app::telemetry;

tn::app::nav::NavState State() {
  tn::app::nav::NavState s;
  s.aligned = s.position_valid = true;
  s.t_us = 40020000;
  s.lat_rad = 0.9166f;
  s.lon_rad = 0.2335f;
  s.alt_hae_m = 74.0f;
  s.vel_ned_mps[0] = 8.66f;
  s.vel_ned_mps[1] = 5.0f;
  s.roll_rad = 0.02f;
  s.pitch_rad = -0.01f;
  s.yaw_rad = 0.5236f;
  s.gps_mode = 3;
  s.gps_sats = 8;
  s.gps_hdop = 0.9f;
  s.gps_fix_t_us = 40000000;
  s.gps_geoid_sep_m = 39.5f;
  s.utc_valid = true;
  s.utc_ref_unix_ms = 1780308040000;
  s.utc_ref_t_us = 40000000;
  s.wmm_evaluations = 1;
  s.decl_rad = 0.0894f;
  s.air_valid = s.airspeed_valid = true;
  s.static_pa = 100911.0f;
  s.diff_pa = 60.4f;
  s.tas_mps = 9.96f;
  s.oat_c = 14.78f;
  s.rh_pct = 45.0f;
  s.imu_temp_c = 30.0f;
  return s;
}
const tn::app::nav::NavState g_state = State();
tel::Solution g_sol;
char g_line[tel::nmea::kMaxSentence];
std::uint8_t g_frame[tel::mavlink::kMaxFrame];
}  // namespace

TN_TARGET_BENCH(telemetry_from_nav_state, 20) {
  g_sol = tel::FromNavState(g_state);
  tn::bench::DoNotOptimize(&g_sol);
}

TN_TARGET_BENCH(telemetry_nmea_epoch_8_sentences, 10) {
  const tel::Solution s = tel::FromNavState(g_state);
  std::size_t n = 0;
  for (auto w : {&tel::nmea::Gga, &tel::nmea::Rmc, &tel::nmea::Vtg, &tel::nmea::Zda, &tel::nmea::Hdt,
                 &tel::nmea::Hdg, &tel::nmea::Xdr, &tel::nmea::Pov}) {
    n += w(s, g_line, sizeof g_line);
    tn::bench::DoNotOptimize(g_line);
  }
  tn::bench::DoNotOptimize(&n);
}

TN_TARGET_BENCH(telemetry_mavlink_fast_step, 10) {
  const tel::Solution s = tel::FromNavState(g_state);
  std::size_t n = tel::mavlink::Frame(tel::mavlink::MakeAttitude(s), 1, g_frame, sizeof g_frame);
  n += tel::mavlink::Frame(tel::mavlink::MakeAttitudeQuaternion(s), 2, g_frame, sizeof g_frame);
  n += tel::mavlink::Frame(tel::mavlink::MakeHighresImu(s), 3, g_frame, sizeof g_frame);
  tn::bench::DoNotOptimize(g_frame);
  tn::bench::DoNotOptimize(&n);
}

TN_TARGET_BENCH(telemetry_mavlink_1hz_step, 10) {
  const tel::Solution s = tel::FromNavState(g_state);
  tel::mavlink::UnitStatus u;
  std::size_t n = tel::mavlink::Frame(tel::mavlink::MakeHeartbeat(s), 1, g_frame, sizeof g_frame);
  n += tel::mavlink::Frame(tel::mavlink::MakeSysStatus(s, u), 2, g_frame, sizeof g_frame);
  n += tel::mavlink::Frame(tel::mavlink::MakeGpsRawInt(s), 3, g_frame, sizeof g_frame);
  tn::bench::DoNotOptimize(g_frame);
  tn::bench::DoNotOptimize(&n);
}
