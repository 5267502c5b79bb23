// tnav faults' frame transforms (host_sim/synth_faults.hpp). The latitude shift is checked with the
// firmware's own NMEA parser (checksum and field decoding) against the nautical-mile definition: 1852 m per
// arc-minute.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "drivers/nmea/nmea.hpp"
#include "host_sim/synth_faults.hpp"

namespace {

using tn::drivers::recording::Frame;
using tn::drivers::recording::FrameType;
using tn::host::FaultPlan;
using tn::host::FaultWindow;

double ParsedLat(const std::string& s) {
  tn::drivers::nmea::Sentence out;
  EXPECT_EQ(tn::drivers::nmea::ParseSentence(s.c_str(), s.size(), out), tn::drivers::nmea::ParseError::kOk)
      << s;
  return out.type == tn::drivers::nmea::SentenceType::kGga ? out.gga.lat_deg : out.rmc.lat_deg;
}

TEST(SynthFaults, GpsJumpMovesGgaAndRmcNorthByNauticalMiles) {
  // GGA from the NMEA 0183 examples (gpsd's "NMEA 0183 revealed"): 48 deg 07.038' N.
  const std::string gga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
  std::string moved = gga;
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(moved, 1852.0));  // one arc-minute north
  EXPECT_NEAR(ParsedLat(moved), 48.0 + 8.038 / 60.0, 1e-7);
  const std::string rmc = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
  moved = rmc;
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(moved, -185.2));  // 0.1' south
  EXPECT_NEAR(ParsedLat(moved), 48.0 + 6.938 / 60.0, 1e-7);
  std::string gsa = "$GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1*39";
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(gsa, 100.0));
  EXPECT_EQ(gsa, "$GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1*39");
  std::string bad = "$GPGGA,123519,xx,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
  EXPECT_FALSE(tn::host::ShiftNmeaLatitude(bad, 10.0));
}

TEST(SynthFaults, WindowsDropAndDisturbOnlyInside) {
  FaultPlan plan;
  double v[3];
  ASSERT_TRUE(tn::host::ParseFaultWindow("10,0.5", 0, plan.imu_dropout, nullptr));
  ASSERT_TRUE(tn::host::ParseFaultWindow("20,2,100,-200,300", 3, plan.mag_disturbance, v));
  for (int k = 0; k < 3; ++k) plan.mag_disturbance_nt[k] = v[k];
  Frame g;
  g.type = FrameType::kGyro;
  g.value_count = 3;
  g.t_us = 9999999;
  EXPECT_TRUE(tn::host::ApplyFaults(plan, g));
  g.t_us = 10000000;
  EXPECT_FALSE(tn::host::ApplyFaults(plan, g));
  g.t_us = 10500000;  // the window is half-open
  EXPECT_TRUE(tn::host::ApplyFaults(plan, g));
  Frame m;
  m.type = FrameType::kMag;
  m.value_count = 3;
  m.values[0] = 18000.0f;
  m.t_us = 21000000;
  EXPECT_TRUE(tn::host::ApplyFaults(plan, m));
  EXPECT_FLOAT_EQ(m.values[0], 18100.0f);
  EXPECT_FLOAT_EQ(m.values[1], -200.0f);
  m.t_us = 22000000;
  EXPECT_TRUE(tn::host::ApplyFaults(plan, m));
  EXPECT_FLOAT_EQ(m.values[0], 18100.0f);  // outside: unchanged
}

TEST(SynthFaults, BadWindowTextIsRejectedAndChangesNothing) {
  for (const char* s : {"", "1", "1,0", "-1,2", "nan,1", "1,inf", "1,2,3", "1;2", "1,2,"}) {
    FaultWindow w;
    EXPECT_FALSE(tn::host::ParseFaultWindow(s, 0, w, nullptr)) << s;
    EXPECT_FALSE(w.active) << s;
  }
}

// The written latitude is always a latitude: a shift past a pole stops at it (flagged), minutes never print
// as 60 (47 deg 59.999996' is 48 deg 00.00000', not "4760.00000" as %08.5f of the remainder gave), and a
// non-finite or beyond-pole-to-pole shift is refused.
TEST(SynthFaults, ShiftStopsAtThePoleAndWritesValidMinutes) {
  const std::string gga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
  std::string moved = gga;
  bool at_pole = false;
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(moved, 1e7, &at_pole));
  EXPECT_TRUE(at_pole);
  EXPECT_NE(moved.find(",9000.00000,N,"), std::string::npos) << moved;
  EXPECT_DOUBLE_EQ(ParsedLat(moved), 90.0);
  moved = gga;
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(moved, -2e7, &at_pole));
  EXPECT_TRUE(at_pole);
  EXPECT_DOUBLE_EQ(ParsedLat(moved), -90.0);
  moved = gga;
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(moved, 1852.0, &at_pole));
  EXPECT_FALSE(at_pole);
  std::string edge = "$GPGGA,123519,4759.999996,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
  ASSERT_TRUE(tn::host::ShiftNmeaLatitude(edge, 0.0));
  EXPECT_NE(edge.find(",4800.00000,N,"), std::string::npos) << edge;
  for (double bad : {std::nan(""), 1e30, -2.1e7}) {
    moved = gga;
    EXPECT_FALSE(tn::host::ShiftNmeaLatitude(moved, bad)) << bad;
    EXPECT_EQ(moved, gga);
  }
}

}  // namespace
