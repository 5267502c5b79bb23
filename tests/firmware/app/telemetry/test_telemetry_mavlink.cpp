// MAVLink 2 framing and messages (firmware/app/telemetry/mavlink_writer.hpp, generated table). Expected
// values from outside the generator: the CRC-16/MCRF4XX check value of the CRC catalogue ("123456789" ->
// 0x6F91), the MAVLINK_MSG_ID_*_CRC / *_LEN / *_MIN_LEN constants of the official generated C library
// (mavlink/c_library_v2, common dialect), and the MAVLink 2 packet layout of the specification (mavlink.io
// "Packet Serialization": STX 0xFD, len, incompat, compat, seq, sysid, compid, msgid 24 bit, payload, CRC).
// tests/clients/mavlink_client_test.js checks the same table against node-mavlink's own.
#include <gtest/gtest.h>

#include <cstring>

#include "firmware/app/telemetry/mavlink_writer.hpp"

namespace mav = tn::app::telemetry::mavlink;
namespace tel = tn::app::telemetry;

TEST(TelemetryMavlink, Crc16CheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(mav::Crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x6F91);
}

TEST(TelemetryMavlink, GeneratedTableMatchesTheCLibrary) {
  // id, CRC_EXTRA, MIN_LEN, LEN from c_library_v2/common/mavlink_msg_*.h.
  EXPECT_EQ(mav::Heartbeat::kId, 0u);
  EXPECT_EQ(mav::Heartbeat::kCrcExtra, 50);
  EXPECT_EQ(mav::Heartbeat::kMaxLen, 9u);
  EXPECT_EQ(mav::SysStatus::kCrcExtra, 124);
  EXPECT_EQ(mav::SysStatus::kMinLen, 31u);
  EXPECT_EQ(mav::SysStatus::kMaxLen, 43u);
  EXPECT_EQ(mav::Attitude::kId, 30u);
  EXPECT_EQ(mav::Attitude::kCrcExtra, 39);
  EXPECT_EQ(mav::Attitude::kMaxLen, 28u);
  EXPECT_EQ(mav::AttitudeQuaternion::kCrcExtra, 246);
  EXPECT_EQ(mav::AttitudeQuaternion::kMinLen, 32u);
  EXPECT_EQ(mav::AttitudeQuaternion::kMaxLen, 48u);
  EXPECT_EQ(mav::GlobalPositionInt::kId, 33u);
  EXPECT_EQ(mav::GlobalPositionInt::kCrcExtra, 104);
  EXPECT_EQ(mav::GlobalPositionInt::kMaxLen, 28u);
  EXPECT_EQ(mav::GpsRawInt::kId, 24u);
  EXPECT_EQ(mav::GpsRawInt::kCrcExtra, 24);
  EXPECT_EQ(mav::GpsRawInt::kMinLen, 30u);
  EXPECT_EQ(mav::GpsRawInt::kMaxLen, 52u);
  EXPECT_EQ(mav::VfrHud::kId, 74u);
  EXPECT_EQ(mav::VfrHud::kCrcExtra, 20);
  EXPECT_EQ(mav::VfrHud::kMaxLen, 20u);
  EXPECT_EQ(mav::ScaledPressure::kId, 29u);
  EXPECT_EQ(mav::ScaledPressure::kCrcExtra, 115);
  EXPECT_EQ(mav::ScaledPressure::kMaxLen, 16u);
  EXPECT_EQ(mav::HighresImu::kId, 105u);
  EXPECT_EQ(mav::HighresImu::kCrcExtra, 93);
  EXPECT_EQ(mav::HighresImu::kMinLen, 62u);
  EXPECT_EQ(mav::HighresImu::kMaxLen, 63u);
}

TEST(TelemetryMavlink, HeartbeatFrameLayoutAndTruncation) {
  mav::Heartbeat hb;
  hb.type = 1;  // MAV_TYPE_FIXED_WING
  hb.autopilot = 3;
  hb.base_mode = 0x51;
  hb.custom_mode = 0x01020304u;
  hb.system_status = 4;
  std::uint8_t f[mav::kMaxFrame];
  const std::size_t n = mav::Frame(hb, 7, f, sizeof f);
  ASSERT_EQ(n, 10u + 9u + 2u);
  const std::uint8_t head[] = {0xFD, 9, 0, 0, 7, mav::kSystemId, mav::kComponentId, 0, 0, 0};
  EXPECT_EQ(std::memcmp(f, head, sizeof head), 0);
  // Wire order: custom_mode (uint32, little endian) first, then type, autopilot, base_mode, system_status,
  // mavlink_version (3, from the XML's <version>).
  const std::uint8_t payload[] = {4, 3, 2, 1, 1, 3, 0x51, 4, 3};
  EXPECT_EQ(std::memcmp(f + 10, payload, sizeof payload), 0);
  std::uint16_t crc = mav::Crc16(f + 1, 9 + 9);
  const std::uint8_t extra = 50;
  crc = mav::Crc16(&extra, 1, crc);
  EXPECT_EQ(f[19], crc & 0xFF);
  EXPECT_EQ(f[20], crc >> 8);

  // An all-zero ATTITUDE keeps one payload byte; a GPS_RAW_INT without extension values drops them.
  const std::size_t z = mav::Frame(mav::Attitude{}, 0, f, sizeof f);
  EXPECT_EQ(z, 10u + 1u + 2u);
  EXPECT_EQ(f[1], 1);
  mav::GpsRawInt raw;
  raw.satellites_visible = 8;  // the last base field (uint8) is non-zero
  EXPECT_EQ(mav::Frame(raw, 0, f, sizeof f), 10u + 30u + 2u);
  EXPECT_EQ(mav::Frame(hb, 0, f, 20), 0u);  // too small
}

TEST(TelemetryMavlink, ScalingOfTheSolution) {
  tel::Solution s;
  s.t_us = 12345678;
  s.attitude_valid = s.position_valid = true;
  s.lat_deg = 52.5163;
  s.lon_deg = -13.3777;
  s.alt_hae_m = 113.5f;
  s.geoid_sep_m = 39.5f;
  s.vel_ned_mps[0] = 1.234f;
  s.vel_ned_mps[1] = -5.678f;
  s.vel_ned_mps[2] = 0.5f;
  s.true_heading_deg = 359.996f;
  const mav::GlobalPositionInt g = mav::MakeGlobalPositionInt(s);
  EXPECT_EQ(g.time_boot_ms, 12345u);
  EXPECT_EQ(g.lat, 525163000);
  EXPECT_EQ(g.lon, -133777000);
  EXPECT_EQ(g.alt, 74000);  // mm above the geoid
  EXPECT_EQ(g.vx, 123);
  EXPECT_EQ(g.vy, -568);
  EXPECT_EQ(g.vz, 50);
  EXPECT_EQ(g.hdg, 0);  // 359.996 deg rounds to 36000 cdeg = 0
  s.static_pa = 101325.0f;
  s.oat_c = 15.0f;
  const mav::ScaledPressure p = mav::MakeScaledPressure(s);
  EXPECT_FLOAT_EQ(p.press_abs, 1013.25f);
  EXPECT_EQ(p.temperature, 1500);
  // A stale fix reads NO_FIX (1) with the unknown markers of the message definition.
  s.gps_mode = 3;
  s.gps_fresh = false;
  const mav::GpsRawInt r = mav::MakeGpsRawInt(s);
  EXPECT_EQ(r.fix_type, 1);
  EXPECT_EQ(r.eph, 65535);
  EXPECT_EQ(r.satellites_visible, 255);
}
