#include "firmware/app/telemetry/mavlink_writer.hpp"

#include <cmath>
#include <limits>

#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::app::telemetry::mavlink {
namespace {

// Enum values of the common dialect used below (named as in the XML; checked by tests/clients against
// mavlink-mappings' enums).
constexpr std::uint8_t kMavTypeGeneric = 0;             // MAV_TYPE_GENERIC
constexpr std::uint8_t kMavAutopilotGeneric = 0;        // MAV_AUTOPILOT_GENERIC
constexpr std::uint8_t kMavStateCalibrating = 2;        // MAV_STATE_CALIBRATING (aligning)
constexpr std::uint8_t kMavStateActive = 4;             // MAV_STATE_ACTIVE
constexpr std::uint32_t kSensorGyro = 1u << 0;          // MAV_SYS_STATUS_SENSOR_3D_GYRO
constexpr std::uint32_t kSensorAccel = 1u << 1;         // MAV_SYS_STATUS_SENSOR_3D_ACCEL
constexpr std::uint32_t kSensorMag = 1u << 2;           // MAV_SYS_STATUS_SENSOR_3D_MAG
constexpr std::uint32_t kSensorAbsPressure = 1u << 3;   // MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
constexpr std::uint32_t kSensorDiffPressure = 1u << 4;  // MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
constexpr std::uint32_t kSensorGps = 1u << 5;           // MAV_SYS_STATUS_SENSOR_GPS
constexpr std::uint32_t kSensorAhrs = 1u << 21;         // MAV_SYS_STATUS_AHRS

std::int32_t DegE7(double deg) { return static_cast<std::int32_t>(std::llround(deg * 1e7)); }
std::int32_t Mm(float m) { return static_cast<std::int32_t>(std::lround(m * 1000.0f)); }
std::int16_t Cm16(float mps) {
  const float v = std::round(mps * 100.0f);
  return static_cast<std::int16_t>(v > 32767.0f ? 32767.0f : (v < -32767.0f ? -32767.0f : v));
}
std::uint16_t Cdeg(float deg) {
  auto v = static_cast<std::int32_t>(std::lround(deg * 100.0f)) % 36000;
  if (v < 0) v += 36000;
  return static_cast<std::uint16_t>(v);
}
std::uint32_t BootMs(const Solution& s) { return static_cast<std::uint32_t>(s.t_us / 1000u); }
float Hpa(float pa) { return pa * 0.01f; }

}  // namespace

std::uint16_t Crc16(const std::uint8_t* data, std::size_t len, std::uint16_t crc) {
  for (std::size_t i = 0; i < len; ++i) {
    std::uint8_t tmp = static_cast<std::uint8_t>(data[i] ^ static_cast<std::uint8_t>(crc & 0xFF));
    tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                     (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::size_t FramePayload(std::uint32_t msg_id, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t len, std::uint8_t seq, std::uint8_t* out, std::size_t cap) {
  if (payload == nullptr || out == nullptr || len == 0 || len > 255) return 0;
  while (len > 1 && payload[len - 1] == 0) --len;  // MAVLink 2 payload truncation (the first byte stays)
  if (cap < kHeaderLen + len + 2) return 0;
  out[0] = kStx;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat_flags: not signed
  out[3] = 0;  // compat_flags
  out[4] = seq;
  out[5] = kSystemId;
  out[6] = kComponentId;
  out[7] = static_cast<std::uint8_t>(msg_id);
  out[8] = static_cast<std::uint8_t>(msg_id >> 8);
  out[9] = static_cast<std::uint8_t>(msg_id >> 16);
  for (std::size_t i = 0; i < len; ++i) out[kHeaderLen + i] = payload[i];
  std::uint16_t crc = Crc16(out + 1, kHeaderLen - 1 + len);
  crc = Crc16(&crc_extra, 1, crc);
  out[kHeaderLen + len] = static_cast<std::uint8_t>(crc);
  out[kHeaderLen + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderLen + len + 2;
}

Heartbeat MakeHeartbeat(const Solution& s) {
  Heartbeat m;
  m.type = kMavTypeGeneric;
  m.autopilot = kMavAutopilotGeneric;
  m.base_mode = 0;
  m.custom_mode = 0;
  m.system_status = s.attitude_valid ? kMavStateActive : kMavStateCalibrating;
  return m;
}

SysStatus MakeSysStatus(const Solution& s, const UnitStatus& u) {
  SysStatus m;
  const std::uint32_t present = kSensorGyro | kSensorAccel | kSensorMag | kSensorAbsPressure |
                                kSensorDiffPressure | kSensorGps | kSensorAhrs;
  m.onboard_control_sensors_present = present;
  m.onboard_control_sensors_enabled = present;
  std::uint32_t health = kSensorGyro | kSensorAccel | kSensorMag;
  if (s.air_valid) health |= kSensorAbsPressure;
  if (s.airspeed_valid) health |= kSensorDiffPressure;
  if (s.gps_mode >= 2 && s.gps_fresh) health |= kSensorGps;
  if (s.attitude_valid && s.errors == 0) health |= kSensorAhrs;
  m.onboard_control_sensors_health = health;
  m.load = u.load_permille > 1000 ? 1000 : u.load_permille;
  m.voltage_battery = std::numeric_limits<std::uint16_t>::max();  // not measured
  m.current_battery = -1;
  m.battery_remaining = -1;
  const std::uint64_t total = static_cast<std::uint64_t>(u.sent_bytes) + u.dropped_bytes;
  m.drop_rate_comm = static_cast<std::uint16_t>(
      total == 0 ? 0 : (10000u * static_cast<std::uint64_t>(u.dropped_bytes)) / total);
  m.errors_comm = static_cast<std::uint16_t>(u.dropped_bytes > 65535u ? 65535u : u.dropped_bytes);
  m.errors_count1 = static_cast<std::uint16_t>(s.gps_rejected > 65535u ? 65535u : s.gps_rejected);
  m.errors_count2 = static_cast<std::uint16_t>(s.errors > 65535u ? 65535u : s.errors);
  return m;
}

// ATTITUDE and ATTITUDE_QUATERNION: the boot time and the body rates (rad/s) both carry.
template <typename Msg>
Msg TimedBodyRates(const Solution& s) {
  Msg m;
  m.time_boot_ms = BootMs(s);
  m.rollspeed = s.omega_body_radps[0];
  m.pitchspeed = s.omega_body_radps[1];
  m.yawspeed = s.omega_body_radps[2];
  return m;
}

Attitude MakeAttitude(const Solution& s) {
  Attitude m = TimedBodyRates<Attitude>(s);
  m.roll = s.roll_rad;
  m.pitch = s.pitch_rad;
  m.yaw = math::WrapPi(s.yaw_rad);
  return m;
}

AttitudeQuaternion MakeAttitudeQuaternion(const Solution& s) {
  AttitudeQuaternion m = TimedBodyRates<AttitudeQuaternion>(s);
  m.q1 = s.q_ned_from_body[0];
  m.q2 = s.q_ned_from_body[1];
  m.q3 = s.q_ned_from_body[2];
  m.q4 = s.q_ned_from_body[3];
  // repr_offset_q stays [0, 0, 0, 0]: "send [0, 0, 0, 0] if field not supported".
  return m;
}

GlobalPositionInt MakeGlobalPositionInt(const Solution& s) {
  GlobalPositionInt m;
  m.time_boot_ms = BootMs(s);
  m.lat = DegE7(s.lat_deg);
  m.lon = DegE7(s.lon_deg);
  m.alt = Mm(s.alt_hae_m - s.geoid_sep_m);
  m.relative_alt = 0;  // no home altitude on the unit
  m.vx = Cm16(s.vel_ned_mps[0]);
  m.vy = Cm16(s.vel_ned_mps[1]);
  m.vz = Cm16(s.vel_ned_mps[2]);
  m.hdg = s.attitude_valid ? Cdeg(s.true_heading_deg) : std::numeric_limits<std::uint16_t>::max();
  return m;
}

GpsRawInt MakeGpsRawInt(const Solution& s) {
  GpsRawInt m;
  m.time_usec = s.utc_valid ? static_cast<std::uint64_t>(s.unix_ms) * 1000u : s.t_us;
  // GPS_FIX_TYPE NO_GPS/NO_FIX/2D_FIX/3D_FIX = 0..3, as the gpsd modes; a fix older than the dead-reckoning
  // limit is NO_FIX (the receiver went quiet).
  m.fix_type = s.gps_mode > 3 ? 0 : (s.gps_mode >= 2 && !s.gps_fresh ? 1 : s.gps_mode);
  const bool fix = m.fix_type >= 2;
  m.lat = fix ? DegE7(s.gps_lat_deg) : 0;
  m.lon = fix ? DegE7(s.gps_lon_deg) : 0;
  m.alt = fix ? Mm(s.gps_alt_hae_m - s.geoid_sep_m) : 0;
  m.eph = fix && s.gps_hdop > 0.0f ? static_cast<std::uint16_t>(std::lround(s.gps_hdop * 100.0f))
                                   : std::numeric_limits<std::uint16_t>::max();
  m.epv = std::numeric_limits<std::uint16_t>::max();
  m.vel = fix ? static_cast<std::uint16_t>(std::lround(s.gps_speed_mps * 100.0f))
              : std::numeric_limits<std::uint16_t>::max();
  m.cog = fix ? Cdeg(s.gps_track_deg) : std::numeric_limits<std::uint16_t>::max();
  m.satellites_visible = fix ? s.gps_sats : 255;
  m.alt_ellipsoid = fix ? Mm(s.gps_alt_hae_m) : 0;
  return m;
}

VfrHud MakeVfrHud(const Solution& s) {
  VfrHud m;
  m.airspeed = s.airspeed_valid ? s.cas_mps : 0.0f;
  m.groundspeed = s.ground_speed_mps;
  m.heading = static_cast<std::int16_t>(std::lround(s.true_heading_deg) % 360);
  m.throttle = 0;
  m.alt = s.alt_hae_m - s.geoid_sep_m;
  m.climb = -s.vel_ned_mps[2];
  return m;
}

ScaledPressure MakeScaledPressure(const Solution& s) {
  ScaledPressure m;
  m.time_boot_ms = BootMs(s);
  m.press_abs = Hpa(s.static_pa);
  m.press_diff = Hpa(s.diff_pa);
  m.temperature = static_cast<std::int16_t>(std::lround(s.oat_c * 100.0f));
  return m;
}

WindCov MakeWindCov(const Solution& s) {
  WindCov m;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.time_usec = s.t_us;
  m.wind_x = s.wind_ned_mps[0];
  m.wind_y = s.wind_ned_mps[1];
  m.wind_z = 0.0f;
  m.var_horiz = nan;  // no 1 Hz low-passed variability is kept
  m.var_vert = nan;
  m.wind_alt = s.position_valid ? s.alt_hae_m - s.geoid_sep_m : nan;
  m.horiz_accuracy = s.wind_std_mps;
  m.vert_accuracy = 0.0f;  // unknown
  return m;
}

HighresImu MakeHighresImu(const Solution& s) {
  HighresImu m;
  m.time_usec = s.t_us;
  m.xacc = s.accel_body_mps2[0];
  m.yacc = s.accel_body_mps2[1];
  m.zacc = s.accel_body_mps2[2];
  m.xgyro = s.omega_body_radps[0];
  m.ygyro = s.omega_body_radps[1];
  m.zgyro = s.omega_body_radps[2];
  std::uint16_t fields = 0x3F;  // HIGHRES_IMU_UPDATED_XACC .. ZGYRO (the magnetometer vector is not sent)
  if (s.air_valid) {
    m.abs_pressure = Hpa(s.static_pa);
    m.diff_pressure = Hpa(s.diff_pa);
    m.pressure_alt = s.pressure_alt_m;
    fields |= 0x200 | 0x400 | 0x800;  // ABS_PRESSURE, DIFF_PRESSURE, PRESSURE_ALT
  }
  if (std::isfinite(s.imu_temp_c)) {
    m.temperature = s.imu_temp_c;  // the IMU plate (DS1620)
    fields |= 0x1000;              // TEMPERATURE
  }
  m.fields_updated = fields;
  m.id = 0;
  return m;
}

}  // namespace tn::app::telemetry::mavlink
