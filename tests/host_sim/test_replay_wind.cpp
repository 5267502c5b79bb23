// The unit's airspeed update (AIR FUSION, firmware/app/nav/nav_system.cpp) through the whole application:
// the console command, the stored setting, the task table and NavSystem replaying a synthetic recording
// whose air-data frames carry a known steady wind and pitot error. The recording comes from
// host_sim/synth_recording.cpp, a forward model written independently of math/ and firmware/ (GeographicLib
// gravity and radii, its own kinematics): the SCP1000 static pressure of the 1976 atmosphere and the
// MPXV7002DP impact pressure by Saint-Venant's formula for k |v - w| at the static temperature.
//
// The circuit: 30 s still, 10 s to 10 m/s, then a steady 0.1 rad/s turn (a circle every 63 s: the airspeed
// swings between |10 - |w|| and 10 + |w| m/s) for 200 s. Wind w = (3, -2) m/s (3.6 m/s towards 326 deg, from
// 146 deg), pitot scale k = 1.04.
//
// Bounds and why: over a circle TAS = k |v - w| separates w (the once-per-turn swing, 2 k |w| peak to peak)
// from k (the mean), so both are observable; the unit fuses 5 TAS samples per second with the estimator's
// 1.4 m/s noise (EKF2_EAS_NOISE; the pitot's real noise, 0.5 Pa at qc ~ 60 Pa, is 0.04 m/s). After three
// circles the filter's own sigma is ~0.2 m/s per component (asserted < 0.5); the velocity estimate's error
// (the GPS speed and track are fused with 0.2 m/s per axis, NavParams::gps_vel_std_mps) goes into w one for
// one: 0.2-0.3 m/s together. 1 m/s per component (the figure) leaves a margin of three; k within
// 0.02 (a 0.2 m/s error on a 10 m/s mean airspeed). Measured (seed 11): wind (3.021, -1.995) m/s, sigma
// (0.24, 0.20), worst error over the last 60 s 0.054 m/s, k 1.0441 +- 0.0063, 1,018 airspeed samples fused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/air_fusion.hpp"
#include "firmware/app/nav/nav_csv.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "host_sim/replay_feed.hpp"
#include "host_sim/synth_recording.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

constexpr double kWindN = 3.0, kWindE = -2.0, kScale = 1.04;

tn::host::SynthParams WindyCircuit() {
  tn::host::SynthParams p;
  p.duration_s = 240.0;
  p.seed = 11;
  p.wind_ned_mps[0] = kWindN;
  p.wind_ned_mps[1] = kWindE;
  p.pitot_scale = kScale;
  p.roll_amp_rad = 0.0;
  p.climb_rate_mps = 0.0;
  return p;
}

struct WindRun {
  tn::app::nav::NavState final_state;
  std::string air_line, ekf_lines, fusion_reply;
  double wind_err_max_last60 = 0;  // largest |w_est - w| over the last 60 s [m/s]
};

WindRun Fly(const char* fusion_command, double duration_s) {
  WindRun r;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  EXPECT_TRUE(tn::host::GenerateSynthRecording(WindyCircuit(), rec, truth, err)) << err;
  tn::test::HostAppRig rig;
  tn::host::ReplayFeed feed;
  EXPECT_TRUE(feed.Load(rec, err)) << err;
  tn::app::nav::NavSystem nav(feed);
  EXPECT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
  rig.app.Start();
  if (fusion_command != nullptr) r.fusion_reply = rig.Execute(fusion_command);
  const auto end_us = static_cast<std::uint64_t>(duration_s * 1e6);
  while (rig.clock.NowUs() < end_us) {
    rig.RunTo(rig.clock.NowUs() + 100000);
    const auto& s = nav.state();
    if (s.air_fusion && s.t_us > end_us - 60000000) {
      const double e = std::hypot(s.wind_ned_mps[0] - kWindN, s.wind_ned_mps[1] - kWindE);
      r.wind_err_max_last60 = std::max(r.wind_err_max_last60, e);
    }
  }
  r.final_state = nav.state();
  r.air_line = rig.Execute("AIR");
  r.ekf_lines = rig.Execute("EKF");
  return r;
}

double Field(const std::string& line, const std::string& name) {
  const std::size_t at = line.find(" " + name + " ");
  if (at == std::string::npos) return NAN;
  return std::strtod(line.c_str() + at + name.size() + 2, nullptr);
}

}  // namespace

TEST(ReplayWind, AirFusionRecoversTheWindAndThePitotScaleOnACircuit) {
  const WindRun r = Fly("AIR FUSION ON SCALE", 239.0);
  EXPECT_EQ(r.fusion_reply, "AIR fusion ON scale 1 sideslip 0 stored\r\n");
  const tn::app::nav::NavState& s = r.final_state;
  ASSERT_TRUE(s.aligned && s.air_fusion);
  const auto& aspd = s.ekf_meas[tn::math::ins::kMeasAirspeed];
  std::printf(
      "wind %.3f %.3f (true %.1f %.1f) sigma %.3f %.3f scale %.4f +- %.4f (true %.2f); worst wind "
      "error over the last 60 s %.3f m/s; airspeed accepted %u rejected %u\n",
      s.wind_ned_mps[0], s.wind_ned_mps[1], kWindN, kWindE, s.wind_std_ned_mps[0], s.wind_std_ned_mps[1],
      s.airspeed_scale, s.airspeed_scale_std, kScale, r.wind_err_max_last60, aspd.used, aspd.rejected);
  EXPECT_GT(aspd.used, 800u);  // 5 Hz over ~195 s above the 5 m/s minimum
  EXPECT_LT(aspd.rejected, aspd.used / 50);
  EXPECT_NEAR(s.wind_ned_mps[0], kWindN, 1.0);
  EXPECT_NEAR(s.wind_ned_mps[1], kWindE, 1.0);
  EXPECT_LT(r.wind_err_max_last60, 1.0);
  EXPECT_NEAR(s.airspeed_scale, kScale, 0.02);
  EXPECT_LT(s.wind_std_ned_mps[0], 0.5);
  EXPECT_LT(s.wind_std_ned_mps[1], 0.5);
  EXPECT_FALSE(s.wind_held);

  // The console shows it: AIR's wind line and EKF's air line, speed and the direction it blows from.
  const std::size_t nl = r.air_line.find("\r\n");
  ASSERT_NE(nl, std::string::npos);
  const std::string wind_line = r.air_line.substr(nl + 2);
  EXPECT_EQ(wind_line.rfind("AIR wind_n_mps ", 0), 0u) << r.air_line;
  const double speed = std::hypot(kWindN, kWindE);
  const double from_deg = std::atan2(-kWindE, -kWindN) * 180.0 / 3.14159265358979323846 + 360.0;  // 146.3
  EXPECT_NEAR(Field(wind_line, "wind_speed_mps"), speed, 1.0);
  EXPECT_NEAR(Field(wind_line, "wind_from_deg"), std::fmod(from_deg, 360.0), 15.0);
  EXPECT_NEAR(Field(wind_line, "airspeed_scale"), kScale, 0.02);
  EXPECT_NE(r.ekf_lines.find("\r\nEKF air wind_n_mps "), std::string::npos) << r.ekf_lines;
}

TEST(ReplayWind, WithoutTheSettingNothingIsFusedAndNothingIsShown) {
  const WindRun r = Fly(nullptr, 70.0);  // 30 s flying at 10 m/s in the wind
  const tn::app::nav::NavState& s = r.final_state;
  ASSERT_TRUE(s.aligned);
  EXPECT_FALSE(s.air_fusion);
  EXPECT_EQ(s.ekf_meas[tn::math::ins::kMeasAirspeed].used, 0u);
  EXPECT_EQ(s.wind_ned_mps[0], 0.0f);
  EXPECT_EQ(r.air_line.find("wind"), std::string::npos) << r.air_line;
  EXPECT_EQ(r.ekf_lines.find("EKF air wind"), std::string::npos) << r.ekf_lines;
  EXPECT_NE(r.ekf_lines.find("EKF airspeed ratio 0.00 accepted 0 rejected 0"), std::string::npos)
      << r.ekf_lines;
  // The CSV keeps the columns of a unit without the update; with it, the wind columns come last.
  const std::string plain = tn::app::nav::NavCsvHeader();
  const std::string air = tn::app::nav::NavCsvHeader(true);
  EXPECT_EQ(plain.find("wind"), std::string::npos);
  EXPECT_EQ(air.rfind(plain.substr(0, plain.size() - 1), 0), 0u);
  EXPECT_NE(air.find(",wind_n_mps,wind_e_mps,"), std::string::npos);
}

TEST(ReplayWind, TheSettingIsStoredAndComesBackBesideTheOutputProfile) {
  tn::test::HostAppRig rig;
  tn::host::ReplayFeed feed;
  tn::host::Recording rec;
  std::vector<tn::host::SynthTruth> truth;
  std::string err;
  tn::host::SynthParams p;
  p.duration_s = 5.0;
  ASSERT_TRUE(tn::host::GenerateSynthRecording(p, rec, truth, err)) << err;
  ASSERT_TRUE(feed.Load(rec, err)) << err;
  {
    tn::app::nav::NavSystem nav(feed);
    ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
    EXPECT_FALSE(nav.air_fusion().enabled);  // the default: off (ground vehicles)
    EXPECT_EQ(rig.Execute("AIR FUSION"), "AIR fusion OFF\r\n");
    EXPECT_EQ(rig.Execute("OUTPUT NMEA 2"), "OUTPUT NMEA 2 Hz stored\r\n");
    EXPECT_EQ(rig.Execute("AIR FUSION ON SIDESLIP"), "AIR fusion ON scale 0 sideslip 1 stored\r\n");
    EXPECT_TRUE(nav.air_fusion().enabled && nav.air_fusion().sideslip && !nav.air_fusion().learn_scale);
    EXPECT_NE(rig.Execute("AIR FUSION MAYBE").find("ERROR"), std::string::npos);
  }
  // A new NavSystem on the same storage (a reset) finds both settings.
  tn::app::nav::NavSystem again(feed);
  ASSERT_EQ(again.Install(rig.app), tn::app::Status::kOk);
  EXPECT_TRUE(again.air_fusion().enabled);
  EXPECT_TRUE(again.air_fusion().sideslip);
  EXPECT_FALSE(again.air_fusion().learn_scale);
  EXPECT_EQ(tn::app::nav::LoadAirFusion(rig.app).enabled, true);
  std::uint8_t block[tn::app::calibration::kTailBlockBytes];
  ASSERT_EQ(tn::app::calibration::LoadTailBlock(rig.app, 0x534F4E54u /* "TNOS" */, block),
            tn::app::Status::kOk);
  EXPECT_EQ(block[5], 1u);  // Profile::kNmea
  EXPECT_EQ(block[6], 2u);  // 2 Hz
  EXPECT_EQ(rig.Execute("AIR FUSION OFF"), "AIR fusion OFF stored\r\n");
  EXPECT_FALSE(tn::app::nav::LoadAirFusion(rig.app).enabled);
}
