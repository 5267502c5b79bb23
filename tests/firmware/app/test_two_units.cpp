// Two units in one process share nothing: each builds its own Services (SELF_CALIBRATE
// session, recorder, calibration in use, sensor taps, telemetry output) next to its App and NavSystem, and
// the two are stepped in alternation, 10 ms at a time, on their own clocks. Before, these lived in static
// registries keyed by the App: starting a session in the second unit rebuilt the first unit's session, and
// the NavSystem table kept only the last four Apps.
#include <gtest/gtest.h>

#include <GeographicLib/NormalGravity.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "firmware/app/recording/recorder.hpp"
#include "firmware/app/services.hpp"
#include "tests/firmware/selfcal_rig.hpp"
#include "tests/support/host_app_rig.hpp"
#include "tests/support/stationary_imu.hpp"

namespace {

using namespace tn::selfcal_test;
namespace cal = tn::app::calibration;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

// Steps both rigs in turn, 10 ms each, until both clocks reach t_us.
template <typename R>
void RunBothTo(R& a, R& b, std::uint64_t t_us) {
  while (a.clock.NowUs() < t_us || b.clock.NowUs() < t_us) {
    for (R* r : {&a, &b}) {
      const std::uint64_t now = r->clock.NowUs();
      if (now < t_us) r->RunTo(std::min<std::uint64_t>(now + 10000, t_us));
    }
  }
}

// The classic six vise poses (+X, -X, +Y, -Y, +Z, -Z up), 2 s still and 0.5 s turning each.
std::vector<Eigen::Vector3d> SixPoses() {
  std::vector<Eigen::Vector3d> dirs;
  for (int a = 0; a < 6; ++a) {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    axis(a / 2) = a % 2 == 0 ? 1.0 : -1.0;
    dirs.push_back(axis);
  }
  return dirs;
}

// Two SELF_CALIBRATE ACCEL sessions at the same time, one per unit, on different sensors (B's biases are A's
// negated and scaled by 0.6): each unit's stored model recovers its own sensors' biases (the forward model's
// truth) within 1 mg, as tests/firmware/app/calibration/test_selfcal.cpp
// SixLabelledVisePosesAreAcceptedAsUsable does for one.
TEST(TwoUnits, SelfCalibrationSessionsAreEachUnitsOwn) {
  Rig a, b;
  const double g = GeographicLib::NormalGravity::WGS84().SurfaceGravity(45.0);
  std::vector<TruthAccel> truth_a = MakeArray();
  for (auto& t : truth_a) t.r_sensor_from_body.setIdentity();
  std::vector<TruthAccel> truth_b = truth_a;
  for (auto& t : truth_b) t.bias *= -0.6;
  ScriptedImu imu_a(truth_a, SixPoses(), g, 2.0, 0.5, &a.clock, 100, 7);
  ScriptedImu imu_b(truth_b, SixPoses(), g, 2.0, 0.5, &b.clock, 100, 11);
  a.app.hooks().imu_source = &imu_a;
  b.app.hooks().imu_source = &imu_b;

  // A collects; B has no session and may record; A may not (its own session owns the sensor stream).
  ASSERT_NE(a.Type("SELF_CALIBRATE ACCEL 45 0\r").find("collecting"), std::string::npos);
  EXPECT_EQ(a.app.services().session.state(), cal::SessionState::kCollecting);
  EXPECT_EQ(b.app.services().session.state(), cal::SessionState::kIdle);
  EXPECT_TRUE(cal::Bypassed(a.app));
  EXPECT_FALSE(cal::Bypassed(b.app));
  EXPECT_NE(a.Type("RECORD 1\r").find("ERROR RECORD: busy (SELF_CALIBRATE running)"), std::string::npos);
  EXPECT_FALSE(a.app.services().recorder.active());
  EXPECT_NE(b.Type("SELF_CALIBRATE ACCEL 45 0\r").find("collecting"), std::string::npos);
  EXPECT_EQ(a.app.services().session.state(), cal::SessionState::kCollecting);  // B's start left A's alone

  const char* const names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  for (std::size_t k = 0; k < 6; ++k) {
    RunBothTo(a, b, static_cast<std::uint64_t>((2.5 * static_cast<double>(k) + 1.0) * 1e6));
    a.uart.rx += std::string("SELF_CALIBRATE POSE ") + names[k] + "\r";
    b.uart.rx += std::string("SELF_CALIBRATE POSE ") + names[k] + "\r";
  }
  RunBothTo(a, b, static_cast<std::uint64_t>(imu_a.SessionSeconds() * 1e6));
  // Each session saw its own unit's 200 Hz stream only (both clocks ran the same time).
  cal::Session& sa = a.app.services().session;
  cal::Session& sb = b.app.services().session;
  EXPECT_NE(&sa, &sb);
  EXPECT_NEAR(static_cast<double>(sa.samples()), static_cast<double>(imu_a.reads), 2.0);
  EXPECT_NEAR(static_cast<double>(sb.samples()), static_cast<double>(imu_b.reads), 2.0);

  a.uart.tx.clear();
  b.uart.tx.clear();
  a.app.console().Execute("SELF_CALIBRATE DONE");
  b.app.console().Execute("SELF_CALIBRATE DONE");
  for (int i = 0;
       i < 12000 && (sa.state() != cal::SessionState::kIdle || sb.state() != cal::SessionState::kIdle); ++i) {
    RunBothTo(a, b, a.clock.NowUs() + 5000);
  }
  ASSERT_TRUE(sa.last_result().stored) << a.uart.tx;
  ASSERT_TRUE(sb.last_result().stored) << b.uart.tx;
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(sa.labelled_poses(c), 6) << c;
    EXPECT_EQ(sb.labelled_poses(c), 6) << c;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(cal::Active(a.app).model[c].bias(i), truth_a[c].bias(i), 1e-3 * kG0) << c << i;
      EXPECT_NEAR(cal::Active(b.app).model[c].bias(i), truth_b[c].bias(i), 1e-3 * kG0) << c << i;
    }
  }
}

// RECORD in one unit: the other's recorder stays idle and its console keeps answering.
TEST(TwoUnits, RecordingInOneUnitLeavesTheOtherAlone) {
  Rig a, b;
  tn::test::StationaryImu imu_a, imu_b;  // a 200 Hz stream in each unit
  a.app.hooks().imu_source = &imu_a;
  b.app.hooks().imu_source = &imu_b;
  b.Type("RECORD 2\r", 10000);
  EXPECT_TRUE(b.app.services().recorder.active());
  EXPECT_TRUE(tn::app::recording::ConsoleCaptured(b.app));
  EXPECT_FALSE(a.app.services().recorder.active());
  EXPECT_FALSE(tn::app::recording::ConsoleCaptured(a.app));
  EXPECT_NE(a.Type("VERSION\r").find("platform test-rig"), std::string::npos);
  RunBothTo(a, b, b.clock.NowUs() + 2500000);
  // B stopped by its own 2 s limit; A never recorded a frame.
  EXPECT_FALSE(b.app.services().recorder.active());
  EXPECT_EQ(b.app.services().recorder.summary().reason, tn::app::recording::StopReason::kTime);
  EXPECT_NEAR(static_cast<double>(b.app.services().recorder.summary().duration_us), 2.0e6, 20000.0);
  EXPECT_GT(b.app.services().recorder.summary().frames, 400u);  // >= 200 Hz inertial frames for 2 s
  EXPECT_EQ(a.app.services().recorder.summary().frames, 0u);
  EXPECT_EQ(a.app.services().recorder.summary().reason, tn::app::recording::StopReason::kNone);
}

// Two NavSystems, one per unit, on stationary feeds that differ in the magnetic field (mirrored about the
// nose) and in the GPS (B's receiver is silent until 45 s): at 40 s A navigates at the fix's position with
// magnetic heading -atan2(1460, 18270), B has aligned its attitude without a fix (after 30 s still) with
// yaw +atan2(1460, 18270) and no position: the closed forms of
// tests/firmware/app/nav/test_nav_stationary.cpp, per unit.
TEST(TwoUnits, TwoNavSystemsNavigateIndependently) {
  tn::test::HostAppRig a, b;
  tn::app::nav::StationaryFeed feed_a;
  tn::app::nav::StationaryFeedParams pb;
  pb.mag_body_nt[1] = -pb.mag_body_nt[1];
  pb.gps_start_s = 45.0f;
  tn::app::nav::StationaryFeed feed_b(pb);
  tn::app::nav::NavSystem nav_a(feed_a), nav_b(feed_b);
  ASSERT_EQ(nav_a.Install(a.app), tn::app::Status::kOk);
  ASSERT_EQ(nav_b.Install(b.app), tn::app::Status::kOk);
  EXPECT_EQ(a.app.services().nav, &nav_a);
  EXPECT_EQ(b.app.services().nav, &nav_b);
  a.app.Start();
  b.app.Start();
  RunBothTo(a, b, 40000000);

  const tn::app::nav::NavState& sa = nav_a.state();
  const tn::app::nav::NavState& sb = nav_b.state();
  ASSERT_TRUE(sa.aligned);
  ASSERT_TRUE(sb.aligned);
  const double heading = std::atan2(1460.0, 18270.0) * kDegPerRad;
  EXPECT_NEAR(std::remainder(sa.magnetic_heading_rad * kDegPerRad + heading, 360.0), 0.0, 0.05);
  // B has no WMM elements without a fix: its heading is the aligned yaw (no declination without a position).
  EXPECT_NEAR(std::remainder(sb.yaw_rad * kDegPerRad - heading, 360.0), 0.0, 0.1);
  // A: the position written in the feed's NMEA fields (5230.97800 N, 01322.66200 E).
  EXPECT_TRUE(sa.position_valid);
  EXPECT_EQ(sa.gps_mode, 3);
  EXPECT_GE(sa.gps_fixes, 39u);
  EXPECT_NEAR(sa.lat_rad * kDegPerRad, 52.0 + 30.978 / 60.0, 2.0 / 111000.0);
  EXPECT_NEAR(sa.lon_rad * kDegPerRad, 13.0 + 22.662 / 60.0, 2.0 / 68000.0);
  // B: no fix yet, so no position and no GPS sentence counted.
  EXPECT_FALSE(sb.position_valid);
  EXPECT_EQ(sb.gps_fixes, 0u);
  EXPECT_EQ(sb.gps_sentences, 0u);
  // Each unit's console reports its own navigation.
  EXPECT_NE(a.Execute("POS").find("52.516"), std::string::npos);
  EXPECT_EQ(b.Execute("POS").find("52.516"), std::string::npos);
}

}  // namespace
