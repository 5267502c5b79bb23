// NMEA 0183 writers (firmware/app/telemetry/nmea_writer.hpp) on hand-built solutions. Expected values come
// from outside the writer: the classic GGA example of the NMEA 0183 literature ("$GPGGA,123519,4807.038,N,
// 01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47": 48 deg 07.038' N, 11 deg 31.000' E), Unix times computed with
// Python's datetime (2026-06-01T10:00:40.020Z = 1780308040020 ms, 2024-02-29T23:59:59.999Z = 1709251199999
// ms), and the project's independent NMEA parser (drivers/nmea, itself checked against gpsd's regression
// captures) reading every sentence back.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "drivers/nmea/nmea.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/telemetry/nmea_writer.hpp"

namespace tel = tn::app::telemetry;
namespace wr = tn::app::telemetry::nmea;
namespace parse = tn::drivers::nmea;

namespace {

// The GGA example's fix as a unit solution: 545.4 m above the geoid, geoid 46.9 m above the ellipsoid.
tel::Solution Munich() {
  tel::Solution s;
  s.utc_valid = true;
  s.unix_ms = 1780308040020;  // 2026-06-01T10:00:40.020Z
  s.attitude_valid = true;
  s.position_valid = true;
  s.gps_fresh = true;
  s.lat_deg = 48.0 + 7.038 / 60.0;
  s.lon_deg = 11.0 + 31.0 / 60.0;
  s.alt_hae_m = 545.4f + 46.9f;
  s.geoid_sep_m = 46.9f;
  s.gps_sats = 8;
  s.gps_hdop = 0.9f;
  s.vel_ned_mps[0] = 5.0f;
  s.ground_speed_mps = 5.0f;
  s.track_deg = 0.0f;
  s.true_heading_deg = 359.5f;
  s.variation_valid = true;
  s.variation_deg = 3.25f;
  s.magnetic_heading_deg = 356.25f;
  s.roll_rad = 0.1f;
  s.pitch_rad = -0.05f;
  s.air_valid = true;
  s.static_pa = 95000.0f;
  s.diff_pa = 312.5f;
  s.oat_c = -2.5f;
  s.vs_mps = 1.25f;
  s.humidity_valid = true;
  s.rh_pct = 61.0f;
  s.airspeed_valid = true;
  s.tas_mps = 25.0f;
  return s;
}

std::string Write(std::size_t (*w)(const tel::Solution&, char*, std::size_t), const tel::Solution& s) {
  char buf[wr::kMaxSentence];
  const std::size_t n = w(s, buf, sizeof buf);
  EXPECT_EQ(n, std::strlen(buf));
  return std::string(buf, n);
}

// Parses with drivers/nmea (checksum, address, fields); the sentence without CR LF.
parse::Sentence ParseBack(const std::string& line, parse::ParseError want = parse::ParseError::kOk) {
  EXPECT_GE(line.size(), 2u);
  EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
  parse::Sentence s;
  EXPECT_EQ(parse::ParseSentence(line.c_str(), line.size() - 2, s), want) << line;
  return s;
}

}  // namespace

TEST(TelemetryNmea, ChecksumOfTheClassicGgaExample) {
  const char* body = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  EXPECT_EQ(wr::Checksum(body, std::strlen(body)), 0x47);
}

TEST(TelemetryNmea, GgaOfTheClassicExample) {
  const std::string gga = Write(&wr::Gga, Munich());
  EXPECT_EQ(gga.substr(0, gga.find('*')),
            "$INGGA,100040.020,4807.038000,N,01131.000000,E,1,08,0.9,545.400,M,46.900,M,,");
  const parse::Sentence p = ParseBack(gga);
  ASSERT_EQ(p.type, parse::SentenceType::kGga);
  EXPECT_NEAR(p.gga.lat_deg, 48.0 + 7.038 / 60.0, 1e-9);
  EXPECT_NEAR(p.gga.lon_deg, 11.0 + 31.0 / 60.0, 1e-9);
  EXPECT_EQ(p.gga.quality, 1);
  EXPECT_EQ(p.gga.time.ms, ((10u * 60u + 0u) * 60u + 40u) * 1000u + 20u);
}

TEST(TelemetryNmea, DeadReckoningAndNoPosition) {
  tel::Solution s = Munich();
  s.dead_reckoning = true;
  s.gps_fresh = false;
  const std::string gga = Write(&wr::Gga, s);
  EXPECT_NE(gga.find(",E,6,00,,545.400,M,"), std::string::npos) << gga;
  EXPECT_EQ(ParseBack(gga).gga.quality, 6);
  const std::string rmc = Write(&wr::Rmc, s);
  EXPECT_NE(rmc.find(",A,4807.038000,N,"), std::string::npos) << rmc;
  EXPECT_NE(rmc.find(",010626,3.25,E,E*"), std::string::npos) << rmc;  // mode E: estimated (dead reckoning)
  ParseBack(rmc);

  s = Munich();
  s.position_valid = false;
  const std::string none = Write(&wr::Gga, s);
  EXPECT_EQ(none.substr(0, none.find('*')), "$INGGA,100040.020,,,,,0,,,,,,,,");
  ParseBack(none);
  const std::string rmc_none = Write(&wr::Rmc, s);
  EXPECT_EQ(rmc_none.substr(0, rmc_none.find('*')), "$INRMC,100040.020,V,,,,,,,010626,3.25,E,N");
  s.utc_valid = false;
  s.variation_valid = false;
  const std::string zda = Write(&wr::Zda, s);
  EXPECT_EQ(zda.substr(0, zda.find('*')), "$INZDA,,,,,,");
}

TEST(TelemetryNmea, RmcVtgSpeedsAndCourses) {
  tel::Solution s = Munich();
  s.ground_speed_mps = 10.0f;  // 19.438 kn (1 kn = 1852/3600 m/s), 36 km/h
  s.track_deg = 123.45f;
  const std::string rmc = Write(&wr::Rmc, s);
  EXPECT_EQ(rmc.substr(0, rmc.find('*')),
            "$INRMC,100040.020,A,4807.038000,N,01131.000000,E,19.438,123.45,010626,3.25,E,A");
  const parse::Sentence p = ParseBack(rmc);
  EXPECT_NEAR(p.rmc.speed_mps, 10.0f, 1e-3f);
  EXPECT_NEAR(p.rmc.track_deg, 123.45f, 1e-4f);
  const std::string vtg = Write(&wr::Vtg, s);
  EXPECT_EQ(vtg.substr(0, vtg.find('*')), "$INVTG,123.45,T,120.20,M,19.438,N,36.000,K,A");
  ParseBack(vtg);
}

TEST(TelemetryNmea, HemispheresAndRoundingCarry) {
  tel::Solution s = Munich();
  s.lat_deg = -(33.0 + 51.408 / 60.0);   // Sydney Opera House, 33 deg 51.408' S
  s.lon_deg = -(151.0 + 12.918 / 60.0);  // written as W to test the sign (151 deg 12.918' W)
  std::string gga = Write(&wr::Gga, s);
  EXPECT_NE(gga.find(",3351.408000,S,15112.918000,W,"), std::string::npos) << gga;
  const parse::Sentence p = ParseBack(gga);
  EXPECT_NEAR(p.gga.lat_deg, s.lat_deg, 1e-9);
  EXPECT_NEAR(p.gga.lon_deg, s.lon_deg, 1e-9);
  // 48.9999999999 deg is 48 deg 59.999999994': to 1e-6 minute it rounds up to 49 deg 00.000000'.
  s.lat_deg = 48.9999999999;
  s.lon_deg = 0.0;
  gga = Write(&wr::Gga, s);
  EXPECT_NE(gga.find(",4900.000000,N,00000.000000,E,"), std::string::npos) << gga;
}

TEST(TelemetryNmea, TimeOfALeapDay) {
  tel::Solution s = Munich();
  s.unix_ms = 1709251199999;  // 2024-02-29T23:59:59.999Z
  const std::string zda = Write(&wr::Zda, s);
  EXPECT_EQ(zda.substr(0, zda.find('*')), "$INZDA,235959.999,29,02,2024,00,00");
  const std::string rmc = Write(&wr::Rmc, s);
  EXPECT_NE(rmc.find(",290224,"), std::string::npos) << rmc;
  EXPECT_EQ(ParseBack(rmc).rmc.date.day, 29);
}

TEST(TelemetryNmea, HeadingsTransducersAndAirData) {
  tel::Solution s = Munich();
  EXPECT_EQ(Write(&wr::Hdt, s).substr(0, 15), "$INHDT,359.50,T");
  const std::string hdg = Write(&wr::Hdg, s);
  EXPECT_EQ(hdg.substr(0, hdg.find('*')), "$INHDG,356.25,,,3.25,E");
  s.variation_deg = -3.5f;
  const std::string hdg_w = Write(&wr::Hdg, s);
  EXPECT_NE(hdg_w.find(",3.50,W*"), std::string::npos) << hdg_w;
  s = Munich();
  const std::string xdr = Write(&wr::Xdr, s);
  // 0.1 rad = 5.73 deg, -0.05 rad = -2.86 deg; 95000 Pa = 0.95000 bar.
  EXPECT_EQ(xdr.substr(0, xdr.find('*')),
            "$INXDR,A,5.73,D,ROLL,A,-2.86,D,PTCH,P,0.95000,B,BARO,C,-2.50,C,AIRT,H,61.0,P,HUMI");
  ParseBack(xdr, parse::ParseError::kUnsupported);  // well-formed with a good checksum
  const std::string pov = Write(&wr::Pov, s);
  // OpenVario: P hPa, Q Pa, E m/s, T C, H %, S km/h (25 m/s = 90 km/h).
  EXPECT_EQ(pov.substr(0, pov.find('*')), "$POV,P,950.00,Q,312.5,E,1.25,T,-2.50,H,61.0,S,90.0");
  s.air_valid = false;
  s.airspeed_valid = false;
  s.humidity_valid = false;
  s.attitude_valid = false;
  EXPECT_EQ(Write(&wr::Pov, s), "");  // nothing known: no sentence
  const std::string xdr_none = Write(&wr::Xdr, s);
  EXPECT_EQ(xdr_none.substr(0, xdr_none.find('*')),
            "$INXDR,A,,D,ROLL,A,,D,PTCH,P,,B,BARO,C,,C,AIRT,H,,P,HUMI");
  EXPECT_EQ(Write(&wr::Hdt, s).substr(0, 9), "$INHDT,,T");
}

TEST(TelemetryNmea, SmallBuffersAndExtremeValues) {
  tel::Solution s = Munich();
  char small[20];
  EXPECT_EQ(wr::Gga(s, small, sizeof small), 0u);
  EXPECT_STREQ(small, "");
  EXPECT_EQ(wr::Gga(s, nullptr, 100), 0u);
  // The longest fields: every writer stays below kMaxSentence and keeps NMEA's 82-character limit except GGA
  // and XDR with their extra decimals (gpsd accepts up to 102).
  s.lat_deg = -89.999999;
  s.lon_deg = -179.999999;
  s.alt_hae_m = -500.0f;  // below the Dead Sea shore (-430 m MSL)
  s.geoid_sep_m = -106.0f;
  s.ground_speed_mps = 999.0f;
  s.static_pa = 110000.0f;
  s.oat_c = -56.5f;
  s.roll_rad = -3.14f;
  s.pitch_rad = -1.57f;
  s.diff_pa = 99999.0f;
  s.tas_mps = 999.0f;
  s.vs_mps = -99.0f;
  for (auto w : {&wr::Gga, &wr::Rmc, &wr::Vtg, &wr::Zda, &wr::Hdt, &wr::Hdg, &wr::Xdr, &wr::Pov}) {
    char buf[wr::kMaxSentence];
    const std::size_t n = w(s, buf, sizeof buf);
    EXPECT_GT(n, 0u);
    EXPECT_LT(n, wr::kMaxSentence);
    const std::string line(buf, n);
    parse::Sentence p;
    const parse::ParseError e = parse::ParseSentence(buf, n - 2, p);
    EXPECT_TRUE(e == parse::ParseError::kOk || e == parse::ParseError::kUnsupported)
        << parse::ToString(e) << ": " << line;
  }
}

namespace {

// An independent MWV reader for the test (not drivers/nmea, which does not decode MWV): NMEA 0183's frame
// "$" address "," fields "*" two hex digits CR LF, the checksum recomputed here byte by byte, then the fields
// split on ','.
std::vector<std::string> ReadMwv(const std::string& line) {
  std::vector<std::string> fields;
  EXPECT_GE(line.size(), 11u);
  if (line.size() < 11 || line[0] != '$' || line.substr(line.size() - 2) != "\r\n") return fields;
  const std::size_t star = line.rfind('*');
  EXPECT_EQ(star, line.size() - 5) << line;
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(line[i]);
  EXPECT_EQ(std::stoul(line.substr(star + 1, 2), nullptr, 16), sum) << line;
  std::string f;
  for (std::size_t i = 1; i < star; ++i) {
    if (line[i] == ',') {
      fields.push_back(f);
      f.clear();
    } else {
      f += line[i];
    }
  }
  fields.push_back(f);
  return fields;
}

}  // namespace

TEST(TelemetryNmea, MwvTrueWindRelativeToTheHeading) {
  // GIVEN a wind from 240 deg true at 6.5 m/s (NMEA 0183 MWV: the angle the wind comes from, clockwise from
  // the bow) and a heading of 359.5 deg: 240 - 359.5 = -119.5 -> 240.5 deg relative.
  tel::Solution s = Munich();
  s.air_fusion = true;
  s.wind_valid = true;
  s.wind_from_deg = 240.0f;
  s.wind_angle_deg = 240.5f;
  s.wind_speed_mps = 6.5f;
  const std::vector<std::string> f = ReadMwv(Write(&wr::Mwv, s));
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[0], "INMWV");
  EXPECT_EQ(f[1], "240.5");
  EXPECT_EQ(f[2], "T");  // true (theoretical) wind, not the apparent one
  EXPECT_EQ(f[3], "6.5");
  EXPECT_EQ(f[4], "M");  // m/s
  EXPECT_EQ(f[5], "A");
  // An angle that would round up to 360.0 is written as 0.0 (the field is 0 .. 359.9).
  s.wind_angle_deg = 359.97f;
  EXPECT_EQ(ReadMwv(Write(&wr::Mwv, s))[1], "0.0");
  // Not aligned yet: null fields, status V.
  s.wind_valid = false;
  const std::vector<std::string> v = ReadMwv(Write(&wr::Mwv, s));
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[1], "");
  EXPECT_EQ(v[3], "");
  EXPECT_EQ(v[5], "V");
  // Without the airspeed update there is no wind estimate and no sentence at all.
  s.air_fusion = false;
  EXPECT_EQ(Write(&wr::Mwv, s), "");
}

TEST(TelemetryNmea, MwvAngleFromTheNavigationState) {
  // The adapter: air mass moving towards north-east at (3, 4) m/s blows from 233.13 deg (atan2(-4, -3)),
  // speed 5 m/s; heading 90 deg (yaw pi/2): 143.13 deg relative.
  tn::app::nav::NavState n;
  n.aligned = true;
  n.air_fusion = true;
  n.wind_ned_mps[0] = 3.0f;
  n.wind_ned_mps[1] = 4.0f;
  n.yaw_rad = 1.5707963f;
  const tel::Solution s = tel::FromNavState(n);
  ASSERT_TRUE(s.wind_valid);
  EXPECT_NEAR(s.wind_speed_mps, 5.0f, 1e-5f);
  EXPECT_NEAR(s.wind_from_deg, 233.1301f, 1e-3f);
  EXPECT_NEAR(s.wind_angle_deg, 143.1301f, 1e-3f);
  const std::vector<std::string> f = ReadMwv(Write(&wr::Mwv, s));
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[1], "143.1");
  EXPECT_EQ(f[3], "5.0");
}
