// The whole application (task table, scheduler, NavSystem hooks) replaying a synthetic recording, compared
// with the generator's truth. The generator (host_sim/synth_recording.cpp) is a forward model written
// independently of math/ and firmware/app/nav (GeographicLib gravity and radii, its own kinematics), so these
// are end-to-end checks against outside numbers. Distances are measured with GeographicLib::Geodesic.
//
// Bounds and why:
//  - Position: GPS-aided (1 Hz fixes quantised to 1e-5 arc-minute, ~2 cm, and 0.1 m in height); the INS
//    integrates 1 s between fixes with a few-mrad attitude, and the fix latency is compensated from the
//    NMEA timing, so a loosely-coupled filter tracks within ~1 m; 5 m final / 3 m RMS leaves room for the
//    float (24-bit) latitude of the state (~0.4 m) and the filter's settling after the 10 m/s start:
//    2 m RMS, 4 m worst, 3 m final (measured: 0.66 m RMS, 1.4 m worst).
//  - Attitude: white gyro noise 0.002 rad/s at 200 Hz is an angle random walk of 0.14 mrad/sqrt(s), about
//    0.1 deg after 90 s; the levelling from 10 s of 5 mg noise is ~0.01 deg; 1 deg bounds roll/pitch.
//  - Heading: alignment and feedback from the tilt-compensated magnetometer with WMM2025 declination. The
//    generator's field is WMM2025 near the start point (its declination atan2(1460, 18270) = 4.57 deg); 2
//    deg.
//  - TAS: impact pressure noise 0.5 Pa at qc ~ 61 Pa (10 m/s) is 0.04 m/s; 0.3 m/s bounds TAS vs |v|.
#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/ram_storage.hpp"
#include "firmware/app/services.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/sim_platform.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

double WrapDeg(double d) { return std::remainder(d, 360.0); }

struct RunResult {
  std::vector<tn::app::nav::NavState> states;  // one per mechanized sample (after alignment)
  tn::app::nav::NavState final_state;
  std::uint32_t task_errors = 0;
};

// Runs the App on `rec` for `duration_s` with the simulated clock in 1 ms ticks (as tetranav-sim does).
RunResult Replay(const tn::host::Recording& rec, double duration_s) {
  RunResult r;
  tn::test::HostAppRig rig;
  tn::app::App& app = rig.app;
  tn::host::ReplayFeed feed;
  std::string err;
  EXPECT_TRUE(feed.Load(rec, err)) << err;
  tn::app::nav::NavSystem nav(feed);
  EXPECT_EQ(nav.Install(app), tn::app::Status::kOk);
  EXPECT_EQ(app.services().nav, &nav);
  app.Start();
  const auto end_us = static_cast<std::uint64_t>(std::llround(duration_s * 1e6));
  std::uint64_t last_t = 0;
  while (rig.clock.NowUs() <= end_us) {
    while (app.Poll()) {
    }
    const auto& s = nav.state();
    if (s.aligned && s.t_us != last_t) {
      r.states.push_back(s);
      last_t = s.t_us;
    }
    rig.clock.Advance(1000);
  }
  r.final_state = nav.state();
  r.task_errors = app.data().task_errors;
  return r;
}

tn::host::SynthParams NoisyParams() {
  tn::host::SynthParams p;
  p.duration_s = 120.0;
  p.seed = 7;
  p.gps_noise_m = 0.0;
  return p;
}

class ReplayNav : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string err;
    ASSERT_TRUE(tn::host::GenerateSynthRecording(NoisyParams(), rec_, truth_, err)) << err;
    run_ = Replay(rec_, 120.0);
  }
  static tn::host::Recording rec_;
  static std::vector<tn::host::SynthTruth> truth_;
  static RunResult run_;

  // Truth at a mechanized sample time (the generator samples at 200 Hz from t = 0).
  static const tn::host::SynthTruth& TruthAt(std::uint64_t t_us) {
    const std::size_t k = static_cast<std::size_t>(t_us / 5000);
    return truth_.at(std::min(k, truth_.size() - 1));
  }
};
tn::host::Recording ReplayNav::rec_;
std::vector<tn::host::SynthTruth> ReplayNav::truth_;
RunResult ReplayNav::run_;

TEST_F(ReplayNav, AlignsDuringTheStillPeriodFromGpsAndCompass) {
  ASSERT_FALSE(run_.states.empty());
  const auto& first = run_.states.front();
  // Alignment needs 10 s of still data plus a 3D fix: done well inside the 30 s still phase.
  EXPECT_LT(static_cast<double>(first.t_us) * 1e-6, 12.0);
  const auto& t = TruthAt(first.t_us);
  double s12 = 0;
  GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, first.lat_rad * kDegPerRad,
                                           first.lon_rad * kDegPerRad, s12);
  EXPECT_LT(s12, 1.0);
  EXPECT_NEAR(first.alt_hae_m, t.h_m, 0.5);
  EXPECT_NEAR(first.roll_rad * kDegPerRad, t.roll_rad * kDegPerRad, 0.2);
  EXPECT_NEAR(first.pitch_rad * kDegPerRad, t.pitch_rad * kDegPerRad, 0.2);
  EXPECT_NEAR(WrapDeg(first.yaw_rad * kDegPerRad - t.yaw_rad * kDegPerRad), 0.0, 2.0);
}

TEST_F(ReplayNav, PositionStaysOnTheTrajectory) {
  ASSERT_GT(run_.states.size(), 20000u);
  double sum2 = 0, worst = 0, worst_h = 0, sum2_h = 0;
  for (const auto& s : run_.states) {
    const auto& t = TruthAt(s.t_us);
    double d = 0;
    GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, s.lat_rad * kDegPerRad,
                                             s.lon_rad * kDegPerRad, d);
    const double dh = static_cast<double>(s.alt_hae_m) - t.h_m;
    const double e2 = d * d + dh * dh;
    sum2 += e2;
    sum2_h += d * d;
    worst = std::max(worst, std::sqrt(e2));
    worst_h = std::max(worst_h, std::fabs(dh));
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(run_.states.size()));
  const auto& f = run_.final_state;
  const auto& t = TruthAt(f.t_us);
  double d_final = 0;
  GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, f.lat_rad * kDegPerRad,
                                           f.lon_rad * kDegPerRad, d_final);
  const double rms_h = std::sqrt(sum2_h / static_cast<double>(run_.states.size()));
  std::printf(
      "position error: rms %.3f m (horizontal %.3f m), worst %.3f m (vertical %.3f m), final horizontal "
      "%.3f m\n",
      rms, rms_h, worst, worst_h, d_final);
  EXPECT_LT(rms, 2.0);
  // The old unit filter (three 2-state filters and a 64-entry history) gave 0.21 m horizontal RMS here: the
  // estimator must be at least as good.
  EXPECT_LE(rms_h, 0.21);
  EXPECT_LT(worst, 4.0);
  EXPECT_LT(d_final, 3.0);
  EXPECT_NEAR(f.alt_hae_m, t.h_m, 3.0);
  // The unit really moved: ~900 m of track, so staying within metres is not a stationary accident.
  double travelled = 0;
  GeographicLib::Geodesic::WGS84().Inverse(truth_.front().lat_deg, truth_.front().lon_deg, t.lat_deg,
                                           t.lon_deg, travelled);
  EXPECT_GT(travelled, 50.0);
}

TEST_F(ReplayNav, VelocityAttitudeAndHeadingFollowTruth) {
  double worst_v = 0, worst_rp = 0, worst_yaw = 0, worst_hdg = 0;
  for (const auto& s : run_.states) {
    const auto& t = TruthAt(s.t_us);
    if (s.t_us < 15000000) continue;  // after the filter has settled
    for (int k = 0; k < 3; ++k) worst_v = std::max(worst_v, std::fabs(s.vel_ned_mps[k] - t.vel_ned_mps[k]));
    worst_rp = std::max(worst_rp, std::fabs(s.roll_rad - t.roll_rad) * kDegPerRad);
    worst_rp = std::max(worst_rp, std::fabs(s.pitch_rad - t.pitch_rad) * kDegPerRad);
    worst_yaw = std::max(worst_yaw, std::fabs(WrapDeg((s.yaw_rad - t.yaw_rad) * kDegPerRad)));
    if (s.heading_valid && s.mag_reliable) {
      const double e = std::fabs(WrapDeg(s.true_heading_rad * kDegPerRad - t.yaw_rad * kDegPerRad));
      worst_hdg = std::max(worst_hdg, e);
    }
  }
  std::printf("worst: velocity %.3f m/s, roll/pitch %.3f deg, yaw %.3f deg, compass true heading %.3f deg\n",
              worst_v, worst_rp, worst_yaw, worst_hdg);
  EXPECT_LT(worst_v, 0.2);
  EXPECT_LT(worst_rp, 1.0);
  EXPECT_LT(worst_yaw, 2.0);
  EXPECT_LT(worst_hdg, 3.0);
}

TEST_F(ReplayNav, AirDataTasMatchesTruthSpeed) {
  const auto& f = run_.final_state;
  const auto& t = TruthAt(f.t_us);
  const double speed = std::sqrt(t.vel_ned_mps[0] * t.vel_ned_mps[0] + t.vel_ned_mps[1] * t.vel_ned_mps[1] +
                                 t.vel_ned_mps[2] * t.vel_ned_mps[2]);
  ASSERT_TRUE(f.air_valid);
  EXPECT_TRUE(f.airspeed_valid);
  EXPECT_NEAR(f.tas_mps, speed, 0.3);
  // Pressure altitude: the generator's static pressure is the US-1976 troposphere at the MSL height
  // (ellipsoidal height minus the 39.5 m geoid separation); geopotential vs geometric differs by h^2/R (mm).
  EXPECT_NEAR(f.pressure_alt_m, t.h_m - 39.5, 1.0);
  // Vertical speed: 0.5 m/s climb in the last phase (pressure-rate filter, 1 s lag).
  EXPECT_NEAR(f.vs_mps, -t.vel_ned_mps[2], 0.25);
}

TEST_F(ReplayNav, GpsFixesAndCorrectionsCounted) {
  const auto& f = run_.final_state;
  EXPECT_EQ(f.gps_mode, 3);
  // One fix per second from t = 0.1 s: 120 fixes (the last cycle closes after the end of the data window).
  EXPECT_GE(f.gps_fixes, 119u);
  EXPECT_LE(f.gps_fixes, 121u);
  EXPECT_EQ(f.gps_rejected, 0u);
  EXPECT_GT(f.gps_corrections, 100u);
  // A clean drive: no fix, velocity or compass reading refused by the estimator's gates.
  EXPECT_EQ(f.ekf_meas[tn::math::ins::kMeasGnssPos].rejected, 0u);
  EXPECT_EQ(f.ekf_meas[tn::math::ins::kMeasGnssVel].rejected, 0u);
  EXPECT_EQ(f.ekf_cov_resets, 0u);
  EXPECT_GE(f.wmm_evaluations, 2u);  // at least once, then again as the unit moves / the cache ages
  EXPECT_EQ(f.decode_errors, 0u);
  EXPECT_EQ(f.mech_errors, 0u);
}

// Gyro bias learned in motion: LISY300 offsets of 0.23/-0.17/0.14 deg/s, a still phase of only 12 s, then the
// acceleration and a steady flat turn at 0.1 rad/s with a steady climb (no roll oscillation). The estimator's
// bias states are taught by the GPS velocity/position and compass updates in motion as well as by the few
// still updates: the bias is recovered, with GPS velocity updates accepted through the drive.
TEST(ReplayNavGyroDrift, SteadyTurnWindowsTeachTheBias) {
  tn::host::SynthParams p = NoisyParams();
  p.still_s = 12.0;
  p.roll_amp_rad = 0.0;
  const double bias[3] = {0.004, -0.003, 0.0025};
  for (int k = 0; k < 3; ++k) p.gyro_bias_radps[k] = bias[k];
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  const RunResult run = Replay(rec, 120.0);
  const auto& s = run.final_state;
  ASSERT_TRUE(s.aligned);
  std::printf("steady-turn drive: %u still / %u GPS velocity updates, bias error %.2e %.2e %.2e rad/s\n",
              s.ekf_meas[tn::math::ins::kMeasStill].used, s.ekf_meas[tn::math::ins::kMeasGnssVel].used,
              s.gyro_bias_radps[0] - bias[0], s.gyro_bias_radps[1] - bias[1], s.gyro_bias_radps[2] - bias[2]);
  EXPECT_GT(s.ekf_meas[tn::math::ins::kMeasGnssVel].used, 90u);  // ~108 fixes after the alignment
  EXPECT_LE(s.ekf_meas[tn::math::ins::kMeasStill].used, 60u);    // a 12 s still phase gives at most ~55
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.gyro_bias_radps[k], bias[k], 5e-4) << k;
  // And the drive stays on the trajectory (the bound of PositionStaysOnTheTrajectory).
  double sum2 = 0;
  for (const auto& st : run.states) {
    const auto& t = truth.at(std::min<std::size_t>(st.t_us / 5000, truth.size() - 1));
    double d = 0;
    GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, st.lat_rad * kDegPerRad,
                                             st.lon_rad * kDegPerRad, d);
    sum2 += d * d;
  }
  EXPECT_LT(std::sqrt(sum2 / static_cast<double>(run.states.size())), 2.0);
}

TEST(ReplayNavDeterminism, TwoRunsAreIdentical) {
  tn::host::SynthParams p = NoisyParams();
  p.duration_s = 40.0;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  const RunResult a = Replay(rec, 40.0), b = Replay(rec, 40.0);
  ASSERT_EQ(a.states.size(), b.states.size());
  ASSERT_FALSE(a.states.empty());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    ASSERT_EQ(a.states[i].t_us, b.states[i].t_us);
    ASSERT_EQ(a.states[i].lat_rad, b.states[i].lat_rad) << i;
    ASSERT_EQ(a.states[i].lon_rad, b.states[i].lon_rad) << i;
    ASSERT_EQ(a.states[i].alt_hae_m, b.states[i].alt_hae_m) << i;
    ASSERT_EQ(a.states[i].yaw_rad, b.states[i].yaw_rad) << i;
  }
}

TEST(ReplayFeedLoad, RejectsRecordingsThatCannotNavigate) {
  tn::host::ReplayFeed feed;
  std::string err;
  tn::host::Recording empty;
  EXPECT_FALSE(feed.Load(empty, err));
  EXPECT_NE(err.find("accelerometer-array"), std::string::npos) << err;

  tn::host::SynthParams p;
  p.duration_s = 2.0;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  tn::host::Recording no_side = rec;
  no_side.header.array_cube_side_m = 0.0f;
  EXPECT_FALSE(feed.Load(no_side, err));
  EXPECT_NE(err.find("cube side"), std::string::npos) << err;
  tn::host::Recording no_gyro = rec;
  no_gyro.frames.erase(std::remove_if(no_gyro.frames.begin(), no_gyro.frames.end(),
                                      [](const tn::drivers::recording::Frame& f) {
                                        return f.type == tn::drivers::recording::FrameType::kGyro;
                                      }),
                       no_gyro.frames.end());
  EXPECT_FALSE(feed.Load(no_gyro, err));
  EXPECT_NE(err.find("gyro"), std::string::npos) << err;
  EXPECT_TRUE(feed.Load(rec, err)) << err;
}

TEST(ReplayNavBadData, NanFramesAreRejectedAndChangeNothing) {
  tn::host::SynthParams p = NoisyParams();
  p.duration_s = 20.0;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  tn::host::Recording bad = rec;
  // Poison the array samples between 15 and 16 s and a magnetometer and air frame: the solution must not
  // become NaN. A NaN in one H48C (values[0] is sensor 1's x) leaves three good ones: those samples are
  // decoded in the degraded array mode instead of being rejected, all 200 of them (15.000 .. 15.995 s).
  for (auto& f : bad.frames) {
    if (f.t_us >= 15000000 && f.t_us < 16000000 &&
        (f.type == tn::drivers::recording::FrameType::kAccelArray ||
         f.type == tn::drivers::recording::FrameType::kMag ||
         f.type == tn::drivers::recording::FrameType::kAir)) {
      f.values[0] = std::nanf("");
    }
  }
  const RunResult r = Replay(bad, 20.0);
  ASSERT_FALSE(r.states.empty());
  EXPECT_EQ(r.final_state.degraded_samples, 200u);
  EXPECT_EQ(r.final_state.decode_errors, 0u);
  EXPECT_TRUE(std::isfinite(r.final_state.lat_rad));
  EXPECT_TRUE(std::isfinite(r.final_state.yaw_rad));
  EXPECT_TRUE(std::isfinite(r.final_state.tas_mps));
  const auto& t = truth.at(static_cast<std::size_t>(r.final_state.t_us / 5000));
  double d = 0;
  GeographicLib::Geodesic::WGS84().Inverse(t.lat_deg, t.lon_deg, r.final_state.lat_rad * kDegPerRad,
                                           r.final_state.lon_rad * kDegPerRad, d);
  EXPECT_LT(d, 5.0);
}

}  // namespace
