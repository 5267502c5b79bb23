// The application with the QEMU image's stationary synthetic feed: the alignment must put the unit at the
// position written in the feed's NMEA fields (degrees + minutes, converted here by hand), level, with the
// heading that follows from the fixed magnetometer field in closed form, and keep it there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "firmware/app/ram_storage.hpp"
#include "host_sim/sim_platform.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

TEST(NavStationary, AlignsAtTheFixAndStaysPut) {
  tn::test::HostAppRig rig;
  tn::app::App& app = rig.app;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(app), tn::app::Status::kOk);
  app.Start();
  const auto run_to = [&](std::uint64_t end_us) { rig.RunTo(end_us); };
  run_to(5000000);
  EXPECT_FALSE(nav.state().aligned);  // 10 s of still data needed
  run_to(60000000);
  const auto& s = nav.state();
  ASSERT_TRUE(s.aligned);
  // 5230.97800 N, 01322.66200 E; height = 34.5 m MSL + 39.5 m geoid.
  const double lat = 52.0 + 30.978 / 60.0, lon = 13.0 + 22.662 / 60.0;
  EXPECT_NEAR(s.lat_rad * kDegPerRad, lat, 1.0 / 111000.0 * 2.0);  // 2 m
  EXPECT_NEAR(s.lon_rad * kDegPerRad, lon, 1.0 / 68000.0 * 2.0);
  EXPECT_NEAR(s.alt_hae_m, 74.0, 1.0);
  for (float v : s.vel_ned_mps) EXPECT_NEAR(v, 0.0f, 0.05f);
  EXPECT_NEAR(s.roll_rad * kDegPerRad, 0.0, 0.05);
  EXPECT_NEAR(s.pitch_rad * kDegPerRad, 0.0, 0.05);
  // Level, body x north: the field (18270, 1460, 46390) nT points atan2(1460, 18270) east of the nose, so the
  // magnetic heading is minus that angle, and the true heading adds the WMM declination.
  const double mag_heading = std::remainder(-std::atan2(1460.0, 18270.0) * kDegPerRad, 360.0);
  EXPECT_NEAR(std::remainder(s.magnetic_heading_rad * kDegPerRad - mag_heading, 360.0), 0.0, 0.05);
  EXPECT_NEAR(
      std::remainder(s.true_heading_rad * kDegPerRad - (mag_heading + s.decl_rad * kDegPerRad), 360.0), 0.0,
      0.05);
  // Plausibility only (tests/math checks the model against NOAA's WMM2025 test values): the declination near
  // Berlin in 2026 is a few degrees east.
  EXPECT_GT(s.decl_rad * kDegPerRad, 3.0);
  EXPECT_LT(s.decl_rad * kDegPerRad, 7.0);
  EXPECT_NEAR(std::remainder((s.yaw_rad - s.true_heading_rad) * kDegPerRad, 360.0), 0.0, 0.3);
  EXPECT_TRUE(s.mag_reliable);
  EXPECT_EQ(s.gps_mode, 3);
  EXPECT_GE(s.gps_fixes, 59u);
  EXPECT_EQ(s.gps_rejected, 0u);
  EXPECT_TRUE(s.air_valid);
  EXPECT_NEAR(s.pressure_alt_m, 34.5, 1.0);  // US-1976: 100911 Pa is 34.5 m
  EXPECT_FALSE(s.airspeed_valid);            // still air: qc = 0
  EXPECT_EQ(app.data().task_errors, 0u);
  // The feed's DS1620 plate temperature (30 C, once a second) reaches every 200 Hz sample, where the stored
  // calibration's temperature terms and SELF_CALIBRATE use it.
  EXPECT_EQ(app.data().imu_raw.imu_temp_c, 30.0f);
}

// No GPS (indoors): after 30 s still the attitude aligns anyway (roll/pitch from gravity, magnetic heading),
// the position is reported unknown; the first 3D fix (here at 45 s) then supplies position and velocity and
// the attitude carries on.
TEST(NavStationary, AlignsAttitudeWithoutGpsThenTakesThePositionFromTheFirstFix) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeedParams fp;
  fp.gps_start_s = 45.0f;
  tn::app::nav::StationaryFeed feed(fp);
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
  rig.app.Start();
  rig.RunTo(25000000);
  EXPECT_FALSE(nav.state().aligned);  // 10 s would do with a fix; without one it waits 30 s
  rig.RunTo(40000000);
  const auto& s = nav.state();
  ASSERT_TRUE(s.aligned);
  EXPECT_FALSE(s.position_valid);
  EXPECT_NEAR(s.roll_rad * kDegPerRad, 0.0, 0.05);
  EXPECT_NEAR(s.pitch_rad * kDegPerRad, 0.0, 0.05);
  // Level, body x north: the magnetic heading is -atan2(1460, 18270) (no declination without a position).
  const double mag_heading = -std::atan2(1460.0, 18270.0) * kDegPerRad;
  EXPECT_NEAR(std::remainder(s.yaw_rad * kDegPerRad - mag_heading, 360.0), 0.0, 0.1);
  const std::string pos = rig.Execute("POS");
  EXPECT_EQ(pos.rfind("POS aligned 1 position unknown", 0), 0u) << pos;

  rig.RunTo(60000000);
  ASSERT_TRUE(s.position_valid);
  const double lat = 52.0 + 30.978 / 60.0, lon = 13.0 + 22.662 / 60.0;
  EXPECT_NEAR(s.lat_rad * kDegPerRad, lat, 2.0 / 111000.0);
  EXPECT_NEAR(s.lon_rad * kDegPerRad, lon, 2.0 / 68000.0);
  EXPECT_NEAR(s.alt_hae_m, 74.0, 1.0);
  for (float v : s.vel_ned_mps) EXPECT_NEAR(v, 0.0f, 0.05f);
  EXPECT_NEAR(s.roll_rad * kDegPerRad, 0.0, 0.05);
  EXPECT_NEAR(s.pitch_rad * kDegPerRad, 0.0, 0.05);
  EXPECT_GT(s.gps_corrections, 5u);
  EXPECT_NE(rig.Execute("POS").find(" lat_deg 52.516"), std::string::npos);
}

// AIR QNH: the altimeter setting. Set to the station's own pressure (QFE) the barometric altitude is zero by
// definition; at 1020 hPa it follows the ICAO standard-atmosphere relation h = T0/L (1 - (p/QNH)^(R L/g0)),
// T0 = 288.15 K, L = 0.0065 K/m, R L/g0 = 0.190263 (ICAO Doc 7488). Bad settings are refused and change
// nothing.
TEST(NavStationary, QnhSetsTheBarometricAltitude) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
  rig.app.Start();
  rig.RunTo(2000000);
  ASSERT_TRUE(nav.state().air_valid);
  EXPECT_NEAR(nav.state().baro_alt_m, nav.state().pressure_alt_m, 0.01);  // default QNH 1013.25 hPa
  EXPECT_NE(rig.Execute("AIR").find(" qnh_hpa 1013.25 "), std::string::npos);

  EXPECT_EQ(rig.Execute("AIR QNH 1009.11"), "AIR qnh_hpa 1009.11\r\n");  // the feed's 100911 Pa
  rig.RunTo(3000000);
  EXPECT_NEAR(nav.state().baro_alt_m, 0.0, 0.2);

  EXPECT_EQ(rig.Execute("AIR QNH 1020"), "AIR qnh_hpa 1020.00\r\n");
  rig.RunTo(4000000);
  const double h_icao = 288.15 / 0.0065 * (1.0 - std::pow(100911.0 / 102000.0, 0.190263));
  EXPECT_NEAR(nav.state().baro_alt_m, h_icao, 0.3);

  for (const char* bad : {"AIR QNH 500", "AIR QNH 1200", "AIR QNH abc", "AIR QNH nan"}) {
    EXPECT_EQ(rig.Execute(bad).rfind("ERROR AIR QNH", 0), 0u) << bad;
  }
  for (const char* bad : {"AIR QNH", "AIR X 1013", "AIR QNH 1013 1"}) {
    EXPECT_EQ(rig.Execute(bad).rfind("ERROR bad arguments", 0), 0u) << bad;
  }
  EXPECT_FLOAT_EQ(nav.state().qnh_pa, 102000.0f);
}

// Gyro bias learned standing still: LISY300 biases of 0.6, -0.5 and 0.3 deg/s (typical zero-rate offsets)
// would tilt the solution by a radian within two minutes; the estimator's gyro-bias states learn them from
// the zero-rate updates of the still hint (reference: the Earth rate) and the attitude holds. Without the
// still hint (NavParams::still_updates off) only the GPS position/velocity updates observe the tilt: the same
// bias is learned more slowly, and the run with the hint is at least as close.
TEST(NavStationary, GyroBiasIsLearnedStandingStill) {
  const float bias[3] = {0.0105f, -0.0087f, 0.0052f};
  std::string att, ekf;  // the ATT and EKF console replies of the run with still updates
  const auto run = [&](bool still, tn::app::nav::NavState* out) {
    tn::test::HostAppRig rig;
    tn::app::App& app = rig.app;
    tn::app::nav::StationaryFeedParams fp;
    for (int k = 0; k < 3; ++k) fp.gyro_bias_radps[k] = bias[k];
    tn::app::nav::StationaryFeed feed(fp);
    tn::app::nav::NavParams np;
    np.still_updates = still;
    tn::app::nav::NavSystem nav(feed, np);
    ASSERT_EQ(nav.Install(app), tn::app::Status::kOk);
    app.Start();
    rig.RunTo(120000000u);
    *out = nav.state();
    if (still) {
      att = rig.Execute("ATT");
      ekf = rig.Execute("EKF");
    }
  };
  tn::app::nav::NavState on, off;
  run(true, &on);
  run(false, &off);
  ASSERT_TRUE(on.aligned);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(on.gyro_bias_radps[k], bias[k], 2e-5f) << k;  // Earth rate: 7.3e-5
  EXPECT_GT(on.ekf_meas[tn::math::ins::kMeasStill].used, 100u);
  EXPECT_EQ(off.ekf_meas[tn::math::ins::kMeasStill].used, 0u);
  EXPECT_NEAR(on.roll_rad * kDegPerRad, 0.0, 0.05);
  EXPECT_NEAR(on.pitch_rad * kDegPerRad, 0.0, 0.05);
  for (float v : on.vel_ned_mps) EXPECT_NEAR(v, 0.0f, 0.05f);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LE(std::fabs(on.gyro_bias_radps[k] - bias[k]), std::fabs(off.gyro_bias_radps[k] - bias[k]) + 2e-6f)
        << k;
  }
  // The console shows it: DRIFT gyro_bias_dps x y z std_dps ... (deg/s = rad/s * 57.2958).
  const std::size_t at = att.find("DRIFT gyro_bias_dps ");
  ASSERT_NE(at, std::string::npos) << att;
  double dx = 0, dy = 0, dz = 0;
  ASSERT_EQ(std::sscanf(att.c_str() + at, "DRIFT gyro_bias_dps %lf %lf %lf std_dps", &dx, &dy, &dz), 3)
      << att;
  EXPECT_NEAR(dx, 0.0105 * kDegPerRad, 2e-3);
  EXPECT_NEAR(dy, -0.0087 * kDegPerRad, 2e-3);
  EXPECT_NEAR(dz, 0.0052 * kDegPerRad, 2e-3);
  const std::size_t eb = ekf.find("EKF bias gyro_dps ");
  ASSERT_NE(eb, std::string::npos) << ekf;
  ASSERT_EQ(std::sscanf(ekf.c_str() + eb, "EKF bias gyro_dps %lf %lf %lf", &dx, &dy, &dz), 3) << ekf;
  EXPECT_NEAR(dx, 0.0105 * kDegPerRad, 2e-3);
  EXPECT_NE(ekf.find("EKF still ratio "), std::string::npos) << ekf;
}

// EKF console command: every line of a stationary run, and bad arguments refused with the usage error.
TEST(NavStationary, EkfCommandShowsTheEstimator) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
  rig.app.Start();
  rig.RunTo(5000000);
  EXPECT_EQ(rig.Execute("EKF").rfind("EKF aligned 0 position_valid 0 aided 0 fix_age_s ", 0), 0u);
  rig.RunTo(40000000);
  const std::string e = rig.Execute("EKF");
  EXPECT_EQ(e.rfind("EKF aligned 1 position_valid 1 aided 1 fix_age_s ", 0), 0u) << e;
  for (const char* key :
       {"EKF std pos_m ", "EKF bias gyro_dps ", "EKF gnss_pos ratio ", "EKF gnss_vel ratio ",
        "EKF mag ratio ", "EKF baro ratio ", "EKF still ratio ", "EKF nhc ratio ", "EKF array ratio ",
        "EKF airspeed ratio ", "EKF sideslip ratio "}) {
    EXPECT_NE(e.find(key), std::string::npos) << key << "\n" << e;
  }
  // Every kind's line also carries the samples refused as too late and dropped from a full delay buffer.
  unsigned kinds = 0;
  for (std::size_t at = e.find(" too_late "); at != std::string::npos; at = e.find(" too_late ", at + 1))
    ++kinds;
  EXPECT_EQ(kinds, 9u) << e;  // the nine kinds: the seven above the unit fuses, airspeed and sideslip
  // A stationary unit with its fixes at the true position: fixes accepted (about one a second since the
  // alignment at 10 s), none rejected.
  unsigned acc = 0, rej = 0;
  const std::size_t g = e.find("EKF gnss_pos ratio ");
  ASSERT_EQ(std::sscanf(e.c_str() + g, "EKF gnss_pos ratio %*f accepted %u rejected %u", &acc, &rej), 2) << e;
  EXPECT_GE(acc, 25u);
  EXPECT_EQ(rej, 0u);
  // The sigmas are the filter's: the position sigma below the GPS sigma of one fix (1.5 m x HDOP), above 0.
  EXPECT_GT(nav.state().pos_std_ned_m[0], 0.0f);
  EXPECT_LT(nav.state().pos_std_ned_m[0], 1.5f * 1.5f);
  for (const char* bad : {"EKF 1", "EKF RESET now", "EKF x"}) {
    EXPECT_EQ(rig.Execute(bad).rfind("ERROR bad arguments", 0), 0u) << bad;
  }
}

}  // namespace
