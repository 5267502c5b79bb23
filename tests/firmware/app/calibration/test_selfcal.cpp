// SELF_CALIBRATE on the whole App: a scripted acquisition source plays a synthetic calibration session (an
// independent forward model with known bias, scale, cross-axis coupling and misalignment, the original
// design's 96 vise poses, 5 mg noise); the stored result must recover the truth within 3 reported standard
// errors. The reference gravity comes from GeographicLib (NormalGravity::WGS84), the magnetometer reference
// from NOAA's WMM2025 test values (tests/data/wmm/WMM2025_TEST_VALUES.txt).
#include <gtest/gtest.h>

#include <GeographicLib/NormalGravity.hpp>
#include <cstdio>
#include <cstdlib>

#include "calib/fit.hpp"
#include "firmware/app/calibration/apply.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/services.hpp"
#include "tests/firmware/selfcal_rig.hpp"

namespace {

using namespace tn::selfcal_test;
namespace cal = tn::app::calibration;
using DriverStatus = tn::drivers::Status;  // the storage's own results

// Models the target's execution time of one background slice: the calib bench measures up to ~189k
// instructions per fit slice (MakeReport at 256 poses; pass one ~132k, a 32-pose block ~56k;
// bench_calib.cpp), 1.13 ms at 168 MHz; modelled here as 1.2 ms, inside the 1.5 ms budget.
class CostlyJob final : public tn::app::BackgroundJob {
 public:
  CostlyJob(tn::app::BackgroundJob* inner, StepClock* clock, std::uint32_t cost_us)
      : inner_(inner), clock_(clock), cost_us_(cost_us) {}
  bool Step() override {
    clock_->now_us += cost_us_;
    ++steps;
    return inner_->Step();
  }
  int steps = 0;

 private:
  tn::app::BackgroundJob* inner_;
  StepClock* clock_;
  std::uint32_t cost_us_;
};

std::vector<std::uint8_t> Slots(Rig& r) {
  std::vector<std::uint8_t> bytes(2 * r.a.Size());
  EXPECT_EQ(r.a.Read(0, bytes.data(), r.a.Size()), DriverStatus::kOk);
  EXPECT_EQ(r.b.Read(0, bytes.data() + r.a.Size(), r.b.Size()), DriverStatus::kOk);
  return bytes;
}

double Gravity45() { return GeographicLib::NormalGravity::WGS84().SurfaceGravity(45.0); }

// The calibration record in the rig's two flash slots, decoded (false: none or corrupt).
bool LoadStored(Rig& r, cal::CalibrationSet* out) {
  tn::app::RecordStore store(r.a, r.b);
  std::uint8_t rec[cal::kRecordSize];
  std::size_t len = 0;
  return store.Load(rec, sizeof(rec), len) == tn::app::Status::kOk && cal::DecodeRecord(rec, len, *out);
}

// Runs until the session is idle again (bounded).
void RunUntilIdle(Rig& r, cal::Session& s, std::uint64_t max_us) {
  const std::uint64_t end = r.clock.now_us + max_us;
  while (s.state() != cal::SessionState::kIdle && r.clock.now_us < end) r.RunFor(5000);
}

TEST(SelfCal, AccelSessionRecoversTruthWithoutDelaying200HzTasks) {
  Rig r;
  const double g = Gravity45();
  const std::vector<TruthAccel> truth = MakeArray();
  ScriptedImu imu(truth, ViseDirections96(), g, 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  std::string out = r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  ASSERT_NE(out.find("SELF_CALIBRATE ACCEL collecting"), std::string::npos) << out;
  EXPECT_TRUE(cal::Bypassed(r.app));  // acquisition must see raw data while collecting
  r.RunFor(static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6));
  cal::Session& s = r.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  out = r.Type("SELF_CALIBRATE STATUS\r");
  EXPECT_NE(out.find("collecting ACCEL poses"), std::string::npos) << out;

  // DONE, then model each slice's target execution time (1.2 ms) on the simulated clock.
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  ASSERT_EQ(s.state(), cal::SessionState::kFitting) << r.uart.tx;
  for (int c = 0; c < 4; ++c) EXPECT_EQ(s.poses(c), 96) << "sensor " << c;
  EXPECT_EQ(r.app.hooks().imu_source, &imu);  // tap removed, the source restored
  ASSERT_EQ(r.app.hooks().calibration, &s);
  CostlyJob costly(&s, &r.clock, 1200);
  r.app.hooks().calibration = &costly;
  const std::uint32_t misses_before =
      r.Stats("accel_gyro").misses + r.Stats("array_decoder").misses + r.Stats("mechanization").misses;
  const std::uint32_t runs_before = r.Stats("accel_gyro").runs;
  const std::uint64_t t_fit0 = r.clock.now_us;
  RunUntilIdle(r, s, 60000000);
  ASSERT_EQ(s.state(), cal::SessionState::kIdle);
  const std::uint64_t fit_us = r.clock.now_us - t_fit0;
  out = r.uart.tx;
  if (std::getenv("SELFCAL_PRINT") != nullptr)
    std::fputs(out.c_str(), stdout);  // docs/calibration.md example

  // The optimizer ran in many slices while the 200 Hz chain kept every deadline.
  EXPECT_GT(costly.steps, 8);
  EXPECT_EQ(static_cast<std::uint32_t>(costly.steps), s.slices());
  EXPECT_EQ(r.Stats("accel_gyro").misses + r.Stats("array_decoder").misses + r.Stats("mechanization").misses,
            misses_before);
  EXPECT_EQ(misses_before, 0u);
  EXPECT_NEAR(static_cast<double>(r.Stats("accel_gyro").runs - runs_before), fit_us / 5000.0, 2.0);
  EXPECT_GE(r.Stats("cal_optimizer").worst_counts, 1200u);

  // Verdict printed, result stored.
  EXPECT_NE(out.find("SELF_CALIBRATE ACCEL verdict GOOD, stored"), std::string::npos) << out;
  EXPECT_EQ(CountOf(out, " GOOD poses 96"), 4) << out;
  EXPECT_NE(out.find("residual_rms"), std::string::npos);
  EXPECT_NE(out.find("coverage axes 6/6"), std::string::npos) << out;
  EXPECT_GT(cal::StoredSequence(r.app), 0u);
  EXPECT_EQ(cal::Active(r.app).valid_mask, 0xFu);

  for (int c = 0; c < 4; ++c) {
    const cal::Session::Report& rep = s.report(c);
    ASSERT_TRUE(rep.usable) << c;
    EXPECT_EQ(rep.parameters_determined, 9);
    EXPECT_EQ(rep.n_outliers, 0);
    const Eigen::Matrix3d u = TriangularPart(truth[c].a);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(rep.model.bias(i), truth[c].bias(i), 3.0 * rep.bias_std(i) + 1e-5) << c << " bias " << i;
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(rep.model.matrix(i, j), u(i, j), 3.0 * rep.matrix_std(i, j) + 2e-6)
            << c << " A " << i << j;
      }
      EXPECT_GT(rep.bias_std(i), 0.0f);
      EXPECT_LT(rep.bias_std(i), 1e-3f * 9.81f);  // well determined: < 1 mg
    }
    // Residual RMS of averaged poses: 5 mg / sqrt(samples per pose) scale, far below one sample's noise.
    EXPECT_LT(rep.residual_rms, 0.5e-3 * kG0);

    // The same poses fitted in one go on the host give the same model: the slices resumed the one fit.
    tn::calib::SensorFitter<float> once;
    ASSERT_EQ(once.Run(s.pose_set(c), tn::calib::FitParams<float>{}), tn::calib::FitState::kConverged);
    cal::Session::Report ref;
    once.MakeReport(&ref);
    EXPECT_EQ(ref.iterations, rep.iterations);
    EXPECT_TRUE(ref.model.matrix.isApprox(rep.model.matrix, 1e-6f));
    EXPECT_TRUE(ref.model.bias.isApprox(rep.model.bias, 1e-6f));
  }

  // The record in the slots decodes to the same models.
  cal::CalibrationSet loaded;
  ASSERT_TRUE(LoadStored(r, &loaded));
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(loaded.model[c].matrix.isApprox(s.report(c).model.matrix));

  // Applying the stored calibration to fresh orientations gives |f| = g within 0.5 mg RMS.
  std::mt19937 rng(99);
  std::normal_distribution<double> nd(0.0, 1.0);
  double sq = 0.0;
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d dir = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    tn::app::ImuRaw raw;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d x = truth[c].Raw(g * dir, Eigen::Vector3d::Zero());
      for (int i = 0; i < 3; ++i) raw.accel_sensor_mps2[c][i] = static_cast<float>(x(i));
    }
    cal::ApplyImu(r.app, raw);
    for (int c = 0; c < 4; ++c) {
      const double m = Eigen::Vector3d(raw.accel_sensor_mps2[c][0], raw.accel_sensor_mps2[c][1],
                                       raw.accel_sensor_mps2[c][2])
                           .norm();
      sq += (m - g) * (m - g);
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(sq / n), 0.5e-3 * kG0);
  EXPECT_FALSE(cal::Bypassed(r.app));

  out = r.Type("CAL SHOW\r");
  EXPECT_EQ(CountOf(out, " calibrated poses 96 params 9"), 4) << out;
  EXPECT_NE(out.find("gyro identity"), std::string::npos) << out;
}

// A stored calibration that a failed session must leave alone.
cal::CalibrationSet KnownSet() {
  cal::CalibrationSet set;
  set.model[cal::kAccel0].matrix = tn::calib::Mat3<float>::Identity() * 1.01f;
  set.model[cal::kAccel0].bias = tn::calib::Vec3<float>(0.1f, -0.2f, 0.3f);
  set.valid_mask = 1u << cal::kAccel0;
  set.poses[cal::kAccel0] = 42;
  set.parameters[cal::kAccel0] = 9;
  return set;
}

void ExpectBad(const std::vector<Eigen::Vector3d>& dirs, tn::calib::FitError expected) {
  Rig r;
  ASSERT_EQ(cal::SaveAndActivate(r.app, KnownSet()), tn::app::Status::kOk);
  const std::vector<std::uint8_t> before = Slots(r);
  const std::uint32_t seq = cal::StoredSequence(r.app);
  ScriptedImu imu(MakeArray(), dirs, Gravity45(), 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  r.RunFor(static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6));
  std::string out = r.Type("SELF_CALIBRATE DONE\r", 2000000);
  cal::Session& s = r.app.services().session;
  EXPECT_EQ(s.state(), cal::SessionState::kIdle);
  EXPECT_NE(out.find("verdict BAD, NOT stored: previous calibration kept"), std::string::npos) << out;
  EXPECT_EQ(CountOf(out, std::string("reason: ") + tn::calib::FitErrorText(expected)), 4) << out;
  EXPECT_FALSE(s.last_result().stored);
  EXPECT_EQ(Slots(r), before);
  EXPECT_EQ(cal::StoredSequence(r.app), seq);
  const cal::CalibrationSet& act = cal::Active(r.app);
  EXPECT_EQ(act.valid_mask, KnownSet().valid_mask);
  EXPECT_TRUE(act.model[cal::kAccel0].matrix.isApprox(KnownSet().model[cal::kAccel0].matrix));
  // And it survives a reload from the slots.
  EXPECT_EQ(cal::Reload(r.app), tn::app::Status::kOk);
  EXPECT_EQ(cal::Active(r.app).poses[cal::kAccel0], 42);
}

// Watches the session's slices: which ones made a sensor's report (Session::Report filled by MakeReport).
class SliceProbe final : public tn::app::BackgroundJob {
 public:
  explicit SliceProbe(cal::Session* s) : s_(s) {}
  bool Step() override {
    const int before = Reported();
    const bool more = s_->Step();
    const int after = Reported();
    ++steps;
    if (after != before) {
      ++report_slices;
      if (after - before > 1 || s_->state() != cal::SessionState::kFitting)
        ++crowded;  // more than the report
      steps_after_last_report = 0;
    } else if (Reported() == static_cast<int>(s_->channels())) {
      ++steps_after_last_report;
    }
    return more;
  }
  int steps = 0, report_slices = 0, crowded = 0, steps_after_last_report = 0;

 private:
  int Reported() const {
    int n = 0;
    for (std::size_t c = 0; c < s_->channels(); ++c)
      n += s_->report(c).error != tn::calib::FitError::kNotStarted;
    return n;
  }
  cal::Session* s_;
};

// Each background slice does one bounded piece of the fit (the cal_optimizer budget, docs/performance.md:
// MakeReport alone is ~189k instructions at 256 poses): the slice that makes a sensor's report does nothing
// else (neither the next sensor's fit nor the verdict), and the four printed reports and the verdict with the
// save come in slices of their own after the last report (before: all in the last fit slice, 228k
// instructions in the in-motion QEMU replay). The result is the one-go fit's (AccelSessionRecoversTruth...).
TEST(SelfCal, TheReportsAndTheVerdictHaveSlicesOfTheirOwn) {
  Rig r;
  const std::vector<TruthAccel> truth = MakeArray();
  ScriptedImu imu(truth, ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  (void)r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  r.RunFor(static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6));
  cal::Session& s = r.app.services().session;
  r.app.console().Execute("SELF_CALIBRATE DONE");
  ASSERT_EQ(s.state(), cal::SessionState::kFitting);
  SliceProbe probe(&s);
  r.app.hooks().calibration = &probe;
  RunUntilIdle(r, s, 60000000);
  ASSERT_EQ(s.state(), cal::SessionState::kIdle);
  EXPECT_EQ(probe.report_slices, 4);
  EXPECT_EQ(probe.crowded, 0);
  EXPECT_EQ(probe.steps_after_last_report, 5);  // four printed reports, then the verdict and the save
  EXPECT_EQ(static_cast<std::uint32_t>(probe.steps), s.slices());
  EXPECT_NE(r.uart.tx.find("SELF_CALIBRATE ACCEL verdict GOOD, stored"), std::string::npos) << r.uart.tx;
  EXPECT_EQ(CountOf(r.uart.tx, " GOOD poses 96"), 4) << r.uart.tx;
  EXPECT_LT(r.uart.tx.find(" GOOD poses 96"), r.uart.tx.find("verdict GOOD"));
}

TEST(SelfCal, TooFewPosesIsReportedAndNothingStored) {
  std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(),
                                       -Eigen::Vector3d::UnitY()};
  ExpectBad(dirs, tn::calib::FitError::kTooFewPoses);
}

TEST(SelfCal, OnePlaneIsReportedAndNothingStored) {
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 24; ++i) {
    const double t = 2.0 * M_PI * i / 24.0;
    dirs.emplace_back(std::cos(t), std::sin(t), 0.0);  // every pose in the body x-y plane
  }
  ExpectBad(dirs, tn::calib::FitError::kCoplanar);
}

TEST(SelfCal, AbortWhileCollectingAndWhileFittingChangesNothing) {
  Rig r;
  ASSERT_EQ(cal::SaveAndActivate(r.app, KnownSet()), tn::app::Status::kOk);
  const std::vector<std::uint8_t> before = Slots(r);
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 1.6, 0.4, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  cal::Session& s = r.app.services().session;

  r.Type("SELF_CALIBRATE ACCEL\r");
  r.RunFor(10000000);
  EXPECT_GE(s.poses(0), 4);
  std::string out = r.Type("SELF_CALIBRATE GYRO\r");  // busy
  EXPECT_EQ(CountOf(out, "ERROR"), 1) << out;
  EXPECT_NE(out.find("busy"), std::string::npos);
  out = r.Type("SELF_CALIBRATE ABORT\r");
  EXPECT_NE(out.find("aborted, stored calibration unchanged"), std::string::npos) << out;
  EXPECT_EQ(s.state(), cal::SessionState::kIdle);
  EXPECT_EQ(r.app.hooks().imu_source, &imu);
  EXPECT_FALSE(cal::Bypassed(r.app));
  out = r.Type("SELF_CALIBRATE DONE\r");
  EXPECT_NE(out.find("ERROR SELF_CALIBRATE DONE: not collecting"), std::string::npos) << out;
  out = r.Type("SELF_CALIBRATE ABORT\r");
  EXPECT_NE(out.find("ERROR"), std::string::npos) << out;

  // A new session collects from scratch (nothing of the aborted one is reused), then is aborted mid-fit.
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  EXPECT_EQ(s.poses(0), 0);
  r.RunFor(60000000);
  EXPECT_GE(s.poses(0), 20);
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  ASSERT_EQ(s.state(), cal::SessionState::kFitting);
  r.app.console().Execute("SELF_CALIBRATE STATUS");
  EXPECT_NE(r.uart.tx.find("SELF_CALIBRATE fitting ACCEL"), std::string::npos) << r.uart.tx;
  r.app.console().Execute("SELF_CALIBRATE ABORT");
  EXPECT_EQ(r.app.hooks().calibration, nullptr);
  r.RunFor(2000000);
  EXPECT_EQ(r.uart.tx.find("verdict"), std::string::npos) << r.uart.tx;
  EXPECT_EQ(Slots(r), before);
  EXPECT_EQ(cal::Active(r.app).valid_mask, KnownSet().valid_mask);
  out = r.Type("SELF_CALIBRATE STATUS\r");
  EXPECT_NE(out.find("SELF_CALIBRATE idle last aborted"), std::string::npos) << out;
}

TEST(SelfCal, AutomaticFitAtRequestedPoseCount) {
  Rig r;
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type(
      "SELF_CALIBRATE ACCEL 45 0 70\r");  // 70: into the third great circle (fewer are coplanar or singular)
  cal::Session& s = r.app.services().session;
  RunUntilIdle(r, s, 200000000);
  EXPECT_EQ(s.state(), cal::SessionState::kIdle);
  EXPECT_TRUE(s.last_result().finished);
  EXPECT_EQ(s.poses(0), 70);
  EXPECT_NE(r.uart.tx.find("verdict GOOD, stored"), std::string::npos) << r.uart.tx;
}

TEST(SelfCal, GyroBiasFromStillPoses) {
  Rig r;
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  imu.gyro_bias = Eigen::Vector3d(0.012, -0.021, 0.0047);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE GYRO 12\r");
  cal::Session& s = r.app.services().session;
  RunUntilIdle(r, s, 100000000);
  ASSERT_TRUE(s.last_result().stored) << r.uart.tx;
  const cal::CalibrationSet& set = cal::Active(r.app);
  EXPECT_EQ(set.valid_mask, 1u << cal::kGyro);
  const cal::Session::Report& rep = s.report(0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(set.model[cal::kGyro].bias(i), imu.gyro_bias(i), 3.0 * rep.bias_std(i) + 1e-5) << i;
  }
  EXPECT_TRUE(set.model[cal::kGyro].matrix.isIdentity());
  tn::app::ImuRaw raw;
  for (int i = 0; i < 3; ++i) raw.gyro_axis_radps[i] = static_cast<float>(imu.gyro_bias(i));
  cal::ApplyImu(r.app, raw);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(raw.gyro_axis_radps[i], 0.0f, 2e-4f);
}

// A unit warming from 20 C to 32 C during the session (DS1620 plate temperature in every sample): bias drift
// 0.6..1.2 mg/C per axis and scale drift 2..5e-4 /C per sensor. Above FitParams::min_temp_span_c (5 C) the
// fit adds the temperature terms; they must match the truth within 3 reported standard errors, be stored, and
// correct the output at both ends of the span (without them the error is several mg).
TEST(SelfCal, WarmingUnitGetsTemperatureTermsThatCorrectTheDrift) {
  Rig r;
  const double g = Gravity45();
  std::vector<TruthAccel> truth = MakeArray();
  for (int c = 0; c < 4; ++c) {
    truth[c].bias_drift = Eigen::Vector3d(1.0, -0.8, 0.6) * (1.0 + 0.2 * c) * 1e-3 * kG0;
    truth[c].scale_drift = (2.0 + c) * 1e-4;
    truth[c].t_ref_c = 25.0;
  }
  ScriptedImu imu(truth, ViseDirections96(), g, 2.0, 0.5, &r.clock, 100);
  imu.temp0_c = 20.0;
  imu.temp_rate_cps = 12.0 / imu.SessionSeconds();
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  r.RunFor(static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6));
  cal::Session& s = r.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  RunUntilIdle(r, s, 60000000);
  const std::string out = r.uart.tx;
  if (std::getenv("SELFCAL_PRINT") != nullptr)
    std::fputs(out.c_str(), stdout);  // docs/calibration.md example
  ASSERT_TRUE(s.last_result().stored) << out;
  EXPECT_EQ(CountOf(out, "  temperature T_cal "), 4) << out;

  cal::CalibrationSet loaded;
  ASSERT_TRUE(LoadStored(r, &loaded));
  for (int c = 0; c < 4; ++c) {
    const cal::Session::Report& rep = s.report(c);
    ASSERT_TRUE(rep.usable) << c;
    ASSERT_TRUE(rep.temperature_fitted) << c;
    const auto& m = loaded.model[c];
    ASSERT_TRUE(m.has_temperature) << c;
    EXPECT_NEAR(m.t_cal_c, 26.0, 0.5) << c;  // mean pose temperature of the ramp
    const double dt_cal = m.t_cal_c - truth[c].t_ref_c;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(m.bias_drift_per_c(i), truth[c].bias_drift(i), 3.0 * rep.bias_drift_std(i) + 1e-6)
          << c << i;
      // Truth referred to the fit's T_cal: b(T_cal) = b0 + b1 (T_cal - T_ref).
      EXPECT_NEAR(m.bias(i), truth[c].bias(i) + truth[c].bias_drift(i) * dt_cal, 3.0 * rep.bias_std(i) + 1e-5)
          << c << i;
    }
    // k(T) = 1 + c (T - T_cal) about the new reference: c' = c / (1 + c (T_cal - T_ref)).
    const double c_ref = truth[c].scale_drift / (1.0 + truth[c].scale_drift * dt_cal);
    EXPECT_NEAR(m.scale_drift_per_c, c_ref, 3.0 * rep.scale_drift_std + 1e-6) << c;
    EXPECT_GT(rep.bias_drift_std.minCoeff(), 0.0f);
    EXPECT_LT(rep.bias_drift_std.maxCoeff(), 0.1e-3f * 9.81f);  // well determined: < 0.1 mg/C
  }

  EXPECT_EQ(CountOf(r.Type("CAL SHOW\r"), "  temperature T_cal "), 4);

  // Fresh orientations at both ends of the span: |f| = g within 0.5 mg RMS with the plate temperature; the
  // same calibration without the temperature is off by several mg there.
  for (const double temp_c : {20.0, 32.0}) {
    std::mt19937 rng(5);
    std::normal_distribution<double> nd(0.0, 1.0);
    double sq = 0.0, sq_no_temp = 0.0;
    int n = 0;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d dir = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
      tn::app::ImuRaw raw;
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector3d x = truth[c].Raw(g * dir, Eigen::Vector3d::Zero(), temp_c);
        for (int i = 0; i < 3; ++i) raw.accel_sensor_mps2[c][i] = static_cast<float>(x(i));
      }
      tn::app::ImuRaw raw_no_temp = raw;
      cal::ApplyImu(r.app, raw, static_cast<float>(temp_c));
      cal::ApplyImu(r.app, raw_no_temp);  // temperature unknown: the model at T_cal
      for (int c = 0; c < 4; ++c) {
        const auto mag = [&](const tn::app::ImuRaw& v) {
          return Eigen::Vector3d(v.accel_sensor_mps2[c][0], v.accel_sensor_mps2[c][1],
                                 v.accel_sensor_mps2[c][2])
              .norm();
        };
        sq += (mag(raw) - g) * (mag(raw) - g);
        sq_no_temp += (mag(raw_no_temp) - g) * (mag(raw_no_temp) - g);
        ++n;
      }
    }
    EXPECT_LT(std::sqrt(sq / n), 0.5e-3 * kG0) << temp_c << " C";
    EXPECT_GT(std::sqrt(sq_no_temp / n), 2e-3 * kG0) << temp_c << " C";
  }

  // And the acquisition task applies it at the sample's plate temperature.
  tn::app::ImuRaw raw;
  const Eigen::Vector3d f(0.0, 0.0, -g);
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d x = truth[c].Raw(f, Eigen::Vector3d::Zero(), 31.0);
    for (int i = 0; i < 3; ++i) raw.accel_sensor_mps2[c][i] = static_cast<float>(x(i));
  }
  raw.imu_temp_c = 31.0f;
  raw.valid = true;
  class Fixed final : public tn::app::ImuSource {
   public:
    explicit Fixed(const tn::app::ImuRaw& v) : v_(v) {}
    tn::app::Status Read(std::uint64_t t_us, tn::app::ImuRaw& out) override {
      out = v_;
      out.t_us = t_us;
      return tn::app::Status::kOk;
    }

   private:
    tn::app::ImuRaw v_;
  } fixed(raw);
  class Capture final : public tn::app::ArrayDecoder {  // sees what the acquisition task hands on
   public:
    tn::app::Status Decode(const tn::app::ImuRaw& in, tn::app::ImuSample& out) override {
      raw = in;
      out.t_us = in.t_us;
      out.valid = true;
      return tn::app::Status::kOk;
    }
    tn::app::ImuRaw raw;
  } capture;
  r.app.hooks().imu_source = &fixed;
  r.app.hooks().array_decoder = &capture;
  r.RunFor(20000);
  const tn::app::ImuRaw& seen = capture.raw;
  ASSERT_TRUE(seen.valid);
  for (int c = 0; c < 4; ++c) {
    const double m = Eigen::Vector3d(seen.accel_sensor_mps2[c][0], seen.accel_sensor_mps2[c][1],
                                     seen.accel_sensor_mps2[c][2])
                         .norm();
    EXPECT_NEAR(m, g, 1e-3 * kG0) << c;
  }
}

TEST(SelfCal, GyroBiasDriftFromStillPosesOfAWarmingUnit) {
  Rig r;
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  imu.gyro_bias = Eigen::Vector3d(0.012, -0.021, 0.0047);
  imu.gyro_bias_drift = Eigen::Vector3d(2e-4, -1.5e-4, 1e-4);  // rad/s per C about 25 C
  imu.temp0_c = 22.0;
  imu.temp_rate_cps = 10.0 / (24 * 2.5);  // 22 -> 32 C over 24 poses
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE GYRO 24\r");
  cal::Session& s = r.app.services().session;
  RunUntilIdle(r, s, 100000000);
  ASSERT_TRUE(s.last_result().stored) << r.uart.tx;
  EXPECT_NE(r.uart.tx.find("  temperature T_cal "), std::string::npos) << r.uart.tx;
  const cal::Session::Report& rep = s.report(0);
  ASSERT_TRUE(rep.temperature_fitted);
  const auto& m = cal::Active(r.app).model[cal::kGyro];
  ASSERT_TRUE(m.has_temperature);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.bias_drift_per_c(i), imu.gyro_bias_drift(i), 3.0 * rep.bias_drift_std(i) + 1e-7) << i;
    const double truth_at_cal = imu.gyro_bias(i) + imu.gyro_bias_drift(i) * (m.t_cal_c - 25.0);
    EXPECT_NEAR(m.bias(i), truth_at_cal, 3.0 * rep.bias_std(i) + 1e-6) << i;
  }
  // At rest at 23 C and 31 C the corrected rate is zero within the LISY300's resolution.
  for (const double temp_c : {23.0, 31.0}) {
    tn::app::ImuRaw raw;
    for (int i = 0; i < 3; ++i) {
      raw.gyro_axis_radps[i] =
          static_cast<float>(imu.gyro_bias(i) + imu.gyro_bias_drift(i) * (temp_c - 25.0));
    }
    cal::ApplyImu(r.app, raw, static_cast<float>(temp_c));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(raw.gyro_axis_radps[i], 0.0f, 2e-4f) << temp_c << " C axis " << i;
  }
}

// The original design's vise poses from the terminal: while holding each of the six axis poses the user types
// SELF_CALIBRATE POSE <axis up>; two non-parallel labels make the sensor-to-body rotation observable, so the
// fit determines all 12 parameters and the calibrated output is the specific force in the body frame (1
// degree misalignments, invisible to the 9-parameter fit, are removed). One typing slip (the opposite axis)
// must be refused, not used.
TEST(SelfCal, VisePoseLabelsGiveTheFull12ParameterModel) {
  Rig r;
  const double g = Gravity45();
  std::vector<TruthAccel> truth = MakeArray();
  for (auto& t : truth)
    t.r_sensor_from_body.setIdentity();  // sensor axes along the body axes (docs/wiring.md)
  const std::vector<Eigen::Vector3d> dirs = ViseDirections96();
  ScriptedImu imu(truth, dirs, g, 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  const char* const names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  bool labelled[6] = {};
  bool slipped = false;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const auto mid_us = static_cast<std::uint64_t>((2.5 * static_cast<double>(k) + 1.0) * 1e6);
    if (r.clock.now_us < mid_us) r.RunFor(mid_us - r.clock.now_us);
    for (int a = 0; a < 6; ++a) {
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      axis(a / 2) = a % 2 == 0 ? 1.0 : -1.0;
      if (dirs[k].dot(axis) < 0.999) continue;
      if (!labelled[a]) {
        r.uart.rx += std::string("SELF_CALIBRATE POSE ") + names[a] + "\r";
        labelled[a] = true;
      } else if (!slipped) {
        r.uart.rx += std::string("SELF_CALIBRATE POSE ") + names[a ^ 1] + "\r";  // the opposite axis
        slipped = true;
      }
    }
  }
  const auto end_us = static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6);
  if (r.clock.now_us < end_us) r.RunFor(end_us - r.clock.now_us);
  cal::Session& s = r.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  std::string out = r.uart.tx;
  if (std::getenv("SELFCAL_PRINT") != nullptr)
    std::fputs(out.c_str(), stdout);  // docs/calibration.md example
  EXPECT_EQ(CountOf(out, " labelled\r\n"), 6) << out;
  EXPECT_EQ(CountOf(out, " deg away;"), 4) << out;  // the slip, refused on every sensor
  for (int c = 0; c < 4; ++c) EXPECT_EQ(s.labelled_poses(c), 6) << c;
  EXPECT_NE(r.Type("SELF_CALIBRATE STATUS\r").find(" labelled 6"), std::string::npos);

  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  RunUntilIdle(r, s, 60000000);
  out = r.uart.tx;
  ASSERT_TRUE(s.last_result().stored) << out;
  EXPECT_EQ(CountOf(out, " params 12 "), 4) << out;
  for (int c = 0; c < 4; ++c) {
    const cal::Session::Report& rep = s.report(c);
    ASSERT_EQ(rep.parameters_determined, 12) << c;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(rep.model.bias(i), truth[c].bias(i), 3.0 * rep.bias_std(i) + 1e-5) << c << " bias " << i;
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(rep.model.matrix(i, j), truth[c].a(i, j), 3.0 * rep.matrix_std(i, j) + 2e-6)
            << c << i << j;
      }
    }
  }
  // Fresh orientations: every sensor now reads the body-frame specific force itself, per component.
  std::mt19937 rng(17);
  std::normal_distribution<double> nd(0.0, 1.0);
  double sq = 0.0;
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d f = g * Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    tn::app::ImuRaw raw;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d x = truth[c].Raw(f, Eigen::Vector3d::Zero());
      for (int i = 0; i < 3; ++i) raw.accel_sensor_mps2[c][i] = static_cast<float>(x(i));
    }
    cal::ApplyImu(r.app, raw);
    for (int c = 0; c < 4; ++c) {
      for (int i = 0; i < 3; ++i) {
        const double e = raw.accel_sensor_mps2[c][i] - f(i);
        sq += e * e;
        ++n;
      }
    }
  }
  if (std::getenv("SELFCAL_PRINT") != nullptr)
    std::printf("per-component RMS %.4f mg\n", std::sqrt(sq / n) / kG0 * 1e3);
  EXPECT_LT(std::sqrt(sq / n), 1e-3 * kG0);  // 1 degree of misalignment alone is up to 17 mg
}

TEST(SelfCal, PoseLabelOutsideAnAccelSessionIsAnError) {
  Rig r;
  EXPECT_NE(r.Type("SELF_CALIBRATE POSE +X\r").find("ERROR SELF_CALIBRATE POSE: only while an ACCEL session"),
            std::string::npos);
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE GYRO\r");
  EXPECT_NE(r.Type("SELF_CALIBRATE POSE +X\r").find("ERROR SELF_CALIBRATE POSE"), std::string::npos);
  r.Type("SELF_CALIBRATE ABORT\r");
  r.Type("SELF_CALIBRATE ACCEL\r");
  for (const char* bad : {"SELF_CALIBRATE POSE\r", "SELF_CALIBRATE POSE +W\r", "SELF_CALIBRATE POSE ++X\r",
                          "SELF_CALIBRATE POSE +X 1\r", "SELF_CALIBRATE POSE XY\r"}) {
    const std::string o = r.Type(bad);
    EXPECT_EQ(o.rfind("ERROR", 0), 0u) << bad << ": " << o;
  }
  EXPECT_EQ(r.app.services().session.labelled_poses(0), 0);
  r.Type("SELF_CALIBRATE ABORT\r");
}

// A failed thermometer read (999 C, outside the DS1620's -55..125 C) is no temperature: the poses carry none,
// no temperature terms are fitted or applied, the session still succeeds.
TEST(SelfCal, ImpossiblePlateTemperatureCountsAsUnknown) {
  Rig r;
  ScriptedImu imu(MakeArray(), ViseDirections96(), Gravity45(), 2.0, 0.5, &r.clock, 100);
  imu.gyro_bias = Eigen::Vector3d(0.012, -0.021, 0.0047);
  imu.temp0_c = 999.0;
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE GYRO 12\r");
  cal::Session& s = r.app.services().session;
  RunUntilIdle(r, s, 100000000);
  ASSERT_TRUE(s.last_result().stored) << r.uart.tx;
  for (int k = 0; k < s.pose_set(0).size(); ++k) EXPECT_FALSE(s.pose_set(0)[k].has_temp) << k;
  EXPECT_FALSE(s.report(0).temperature_fitted);
  EXPECT_FALSE(cal::Active(r.app).model[cal::kGyro].has_temperature);
  EXPECT_EQ(r.uart.tx.find("temperature"), std::string::npos) << r.uart.tx;
}

// Magnetometer: readings published by a magnetometer task hook (FeedMag: the sensor front end) at 50 Hz, hard
// and soft iron.
class ScriptedMag final : public tn::app::PeriodicHook {
 public:
  ScriptedMag(double field_nt, std::vector<Eigen::Vector3d> dirs) : f_(field_nt), dirs_(std::move(dirs)) {
    soft_ << 1.08, 0.03, -0.02, 0.03, 0.94, 0.015, -0.02, 0.015, 1.02;
    hard_ = Eigen::Vector3d(4200.0, -3100.0, 1500.0);
  }
  Eigen::Vector3d Raw(const Eigen::Vector3d& dir, const Eigen::Vector3d& noise) const {
    return soft_ * (f_ * dir + noise) + hard_;
  }
  tn::app::Status Step(tn::app::UnitContext& unit, std::uint64_t now_us) override {
    const double t = static_cast<double>(now_us) * 1e-6;
    const std::size_t k = static_cast<std::size_t>(t / 2.5);
    const bool moving = std::fmod(t, 2.5) >= 2.0 || k >= dirs_.size();
    Eigen::Vector3d dir = dirs_[k < dirs_.size() ? k : dirs_.size() - 1];
    if (moving) dir = (dir + Eigen::Vector3d(std::sin(7 * t), std::cos(5 * t), 0.3)).normalized();
    std::normal_distribution<double> nd(0.0, 100.0);
    const Eigen::Vector3d m = Raw(dir, Eigen::Vector3d(nd(rng_), nd(rng_), nd(rng_)));
    const float mag_nt[3] = {static_cast<float>(m(0)), static_cast<float>(m(1)), static_cast<float>(m(2))};
    FeedMag(unit, now_us, mag_nt);
    return tn::app::Status::kOk;
  }
  double SessionSeconds() const { return 2.5 * static_cast<double>(dirs_.size()); }

 private:
  double f_;
  std::vector<Eigen::Vector3d> dirs_;
  Eigen::Matrix3d soft_;
  Eigen::Vector3d hard_;
  std::mt19937 rng_{3};
};

TEST(SelfCal, MagnetometerAgainstWmmFieldStrength) {
  // NOAA WMM2025 test values: 2025.0, 3 km, lat -50, lon -103 -> F = 38431.724126 nT.
  constexpr double kF_nt = 38431.724126;
  Rig r;
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 30; ++i) dirs.push_back(Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized());
  ScriptedMag mag(kF_nt, dirs);
  r.app.hooks().magnetometer = &mag;
  std::string out = r.Type("SELF_CALIBRATE MAG -50 -103 3000 2025.0\r");
  ASSERT_NE(out.find("SELF_CALIBRATE MAG collecting: reference 3843"), std::string::npos) << out;
  r.RunFor(static_cast<std::uint64_t>(mag.SessionSeconds() * 1e6));
  cal::Session& s = r.app.services().session;
  EXPECT_GE(s.poses(0), 28);
  r.Type("SELF_CALIBRATE DONE\r", 2000000);
  ASSERT_TRUE(s.last_result().stored) << r.uart.tx;
  double sq = 0.0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d dir = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    const Eigen::Vector3d m = mag.Raw(dir, Eigen::Vector3d::Zero());
    float v[3] = {static_cast<float>(m(0)), static_cast<float>(m(1)), static_cast<float>(m(2))};
    cal::ApplyMag(r.app, v);
    const double e = Eigen::Vector3d(v[0], v[1], v[2]).norm() - kF_nt;
    sq += e * e;
  }
  EXPECT_LT(std::sqrt(sq / 40), 40.0);  // float WMM is within 5 nT; 30 poses of 100 nT noise
}

// A hand-rotated capture of 5,000 magnetometer readings (the forward model of tests/calib: known hard
// and soft iron, 250 nT noise, one reading per magnetometer task run) through SELF_CALIBRATE MAG. The unit
// keeps collecting while it is turned, bins into at most 256 direction cells of the same pose memory, shows
// the coverage as it grows, and the stored model recovers the truth within 3 reported standard errors.
class CaptureMag final : public tn::app::PeriodicHook {
 public:
  CaptureMag(const tn::calib::test::TruthSensor& truth, int n, double field_nt, double sigma_nt)
      : truth_(truth), dirs_(tn::calib::test::HandRotatedDirections(n)), f_(field_nt), nd_(0.0, sigma_nt) {}
  tn::app::Status Step(tn::app::UnitContext& unit, std::uint64_t now_us) override {
    if (next_ >= dirs_.size()) return tn::app::Status::kOk;
    const Eigen::Vector3d m =
        truth_.Raw(f_ * dirs_[next_++], 25.0) + Eigen::Vector3d(nd_(rng_), nd_(rng_), nd_(rng_));
    const float mag_nt[3] = {static_cast<float>(m(0)), static_cast<float>(m(1)), static_cast<float>(m(2))};
    FeedMag(unit, now_us, mag_nt);
    return tn::app::Status::kOk;
  }
  std::size_t sent() const { return next_; }
  std::size_t total() const { return dirs_.size(); }

 private:
  tn::calib::test::TruthSensor truth_;
  std::vector<Eigen::Vector3d> dirs_;
  double f_;
  std::normal_distribution<double> nd_;
  std::mt19937 rng_{23};
  std::size_t next_ = 0;
};

// A MAG session with too few readings to fit: the verdict names the reason and its coverage is not "ok" (no
// fit, no coverage assessed). Before: "coverage axes 0/6 resultant 0.000 spread 0.000 ok" under "mag BAD".
TEST(SelfCal, MagnetometerVerdictWithoutCoverageIsNotOk) {
  Rig r;
  r.Type("SELF_CALIBRATE MAG -50 -103 3000 2025.0\r");
  r.RunFor(2000000);  // no magnetometer readings arrive
  cal::Session& s = r.app.services().session;
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  RunUntilIdle(r, s, 60000000);
  const std::string out = r.uart.tx;
  EXPECT_FALSE(s.last_result().stored) << out;
  EXPECT_NE(out.find("mag BAD"), std::string::npos) << out;
  const std::size_t cov = out.find("  coverage axes ");
  ASSERT_NE(cov, std::string::npos) << out;
  const std::string line = out.substr(cov, out.find('\n', cov) - cov);
  EXPECT_NE(line.find(" POOR"), std::string::npos) << line;
  EXPECT_EQ(line.find(" ok"), std::string::npos) << line;
}

TEST(SelfCal, MagnetometerHandRotated5000ReadingsBinnedRecoverTheTruth) {
  constexpr double kF_nt = 38431.724126;  // WMM2025 test value (2025.0, 3 km, -50, -103)
  Rig r;
  const tn::calib::test::TruthSensor truth = tn::calib::test::MakeMag();
  CaptureMag mag(truth, 5000, kF_nt, 250.0);
  std::string out = r.Type("SELF_CALIBRATE MAG -50 -103 3000 2025.0\r");
  r.app.hooks().magnetometer = &mag;  // the user starts turning the unit
  ASSERT_NE(out.find("turn the unit slowly through every direction (216 direction cells)"), std::string::npos)
      << out;
  const std::uint64_t end = r.clock.now_us + 400000000ull;
  while (mag.sent() < mag.total() && r.clock.now_us < end) r.RunFor(100000);
  ASSERT_EQ(mag.sent(), mag.total());
  cal::Session& s = r.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  EXPECT_EQ(s.samples(), 5000u);
  out = r.uart.tx;
  // Live coverage, one line per 10% step; the first lines name the gaps still to fill.
  EXPECT_NE(out.find("SELF_CALIBRATE MAG coverage 10% ("), std::string::npos) << out;
  EXPECT_NE(out.find("gaps: field along"), std::string::npos) << out;
  EXPECT_NE(out.find("SELF_CALIBRATE MAG coverage 90% ("), std::string::npos) << out;
  EXPECT_GT(s.bins().covered(), 200);
  EXPECT_NEAR(s.mag_noise_nt(), 250.0, 15.0);
  EXPECT_NE(r.Type("SELF_CALIBRATE STATUS\r").find(" coverage "), std::string::npos);
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  RunUntilIdle(r, s, 60000000);
  out = r.uart.tx;
  if (std::getenv("SELFCAL_PRINT") != nullptr)
    std::fputs(out.c_str(), stdout);  // docs/calibration.md example
  ASSERT_TRUE(s.last_result().stored) << out;
  EXPECT_NE(out.find("mag GOOD poses "), std::string::npos) << out;
  EXPECT_NE(out.find("  noise "), std::string::npos) << out;
  const cal::Session::Report& rep = s.report(0);
  EXPECT_LE(rep.n_poses_used, 216);
  EXPECT_GT(rep.n_poses_used, 200);
  EXPECT_LT(rep.noise_ratio, 3.0f);
  const Eigen::Matrix3d u = tn::calib::test::TriangularPart(truth.A() * (kF_nt / kF_nt));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rep.model.bias(i), truth.bias(i), 3.0 * rep.bias_std(i)) << i;
    for (int j = i; j < 3; ++j)
      EXPECT_NEAR(rep.model.matrix(i, j), u(i, j), 3.0 * rep.matrix_std(i, j) + 1e-6) << i << j;
  }
}

// On the unit, only the classic six vise poses, each labelled with SELF_CALIBRATE POSE: 18
// residuals for 12 unknowns per sensor are accepted and stored, reported USABLE (not GOOD: fewer than 2
// residuals per unknown). Before: "too few poses (at least 9 needed ...)", nothing stored.
TEST(SelfCal, SixLabelledVisePosesAreAcceptedAsUsable) {
  Rig r;
  const double g = Gravity45();
  std::vector<TruthAccel> truth = MakeArray();
  for (auto& t : truth) t.r_sensor_from_body.setIdentity();
  std::vector<Eigen::Vector3d> dirs;
  for (int a = 0; a < 6; ++a) {
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    axis(a / 2) = a % 2 == 0 ? 1.0 : -1.0;
    dirs.push_back(axis);
  }
  ScriptedImu imu(truth, dirs, g, 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  const char* const names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const auto mid_us = static_cast<std::uint64_t>((2.5 * static_cast<double>(k) + 1.0) * 1e6);
    if (r.clock.now_us < mid_us) r.RunFor(mid_us - r.clock.now_us);
    r.uart.rx += std::string("SELF_CALIBRATE POSE ") + names[k] + "\r";
  }
  const auto end_us = static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6);
  if (r.clock.now_us < end_us) r.RunFor(end_us - r.clock.now_us);
  cal::Session& s = r.app.services().session;
  r.uart.tx.clear();
  r.app.console().Execute("SELF_CALIBRATE DONE");
  RunUntilIdle(r, s, 60000000);
  const std::string out = r.uart.tx;
  ASSERT_TRUE(s.last_result().stored) << out;
  for (int c = 0; c < 4; ++c) EXPECT_EQ(s.labelled_poses(c), 6) << c;
  EXPECT_EQ(CountOf(out, " USABLE poses 6 used 6 params 12 "), 4) << out;
  EXPECT_EQ(CountOf(out, "  dof residuals 18 unknowns 12 (GOOD needs 24)"), 4) << out;
  EXPECT_NE(out.find("verdict USABLE (few spare degrees of freedom), stored"), std::string::npos) << out;
  for (int c = 0; c < 4; ++c) {
    const cal::Session::Report& rep = s.report(c);
    // With 6 spare degrees of freedom the standard errors themselves are uncertain (+-30%), which is why the
    // fit is not GOOD; the bias is still within 1 mg (5 mg noise over ~300 samples per pose: 0.3 mg per
    // pose).
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rep.model.bias(i), truth[c].bias(i), 1e-3 * kG0) << c << i;
  }
}

// The session's static memory stays within what it was before direction binning and the noise estimate were
// added (sizeof on this host at commit 80bafa1: 72,304 bytes; on the Cortex-M4 72,256, now 70,032).
TEST(SelfCal, SessionMemoryNoLargerThanBefore) { EXPECT_LE(sizeof(cal::Session), 72304u); }

TEST(SelfCal, BadArgumentsAreOneLineErrorsAndChangeNothing) {
  Rig r;
  ASSERT_EQ(cal::SaveAndActivate(r.app, KnownSet()), tn::app::Status::kOk);
  const std::vector<std::uint8_t> before = Slots(r);
  tn::app::ImuSource* src = r.app.hooks().imu_source;
  for (const char* line :
       {"SELF_CALIBRATE", "SELF_CALIBRATE FOO", "SELF_CALIBRATE ACCEL 91", "SELF_CALIBRATE ACCEL nan",
        "SELF_CALIBRATE ACCEL 45 0 5", "SELF_CALIBRATE ACCEL 45 0 9999", "SELF_CALIBRATE ACCEL 45 1e9",
        "SELF_CALIBRATE ACCEL 45 0 20 1", "SELF_CALIBRATE MAG 45 7", "SELF_CALIBRATE MAG 45 7 0 2019.0",
        "SELF_CALIBRATE MAG 95 7 0 2026", "SELF_CALIBRATE GYRO x", "SELF_CALIBRATE DONE",
        "SELF_CALIBRATE ABORT", "SELF_CALIBRATE STATUS now", "CAL", "CAL FOO", "CAL SHOW x"}) {
    const std::string out = r.Type(std::string(line) + "\r");
    EXPECT_EQ(CountOf(out, "\r\n"), 1) << line << ": " << out;
    EXPECT_EQ(out.rfind("ERROR", 0), 0u) << line << ": " << out;
    EXPECT_EQ(r.app.services().session.state(), cal::SessionState::kIdle) << line;
    EXPECT_EQ(r.app.hooks().imu_source, src) << line;
    EXPECT_EQ(r.app.hooks().calibration, nullptr) << line;
    EXPECT_EQ(Slots(r), before) << line;
  }
  // CAL CLEAR stores identity.
  const std::string out = r.Type("CAL CLEAR\r");
  EXPECT_NE(out.find("CAL cleared"), std::string::npos) << out;
  EXPECT_EQ(cal::Active(r.app).valid_mask, 0u);
  EXPECT_EQ(cal::Reload(r.app), tn::app::Status::kOk);
  EXPECT_EQ(cal::Active(r.app).valid_mask, 0u);
}

TEST(SelfCal, RecordRoundTripAndCorruptRecordsRejected) {
  cal::CalibrationSet set = KnownSet();
  set.model[cal::kMag].bias = tn::calib::Vec3<float>(1000.0f, -2000.0f, 3.5f);
  set.valid_mask |= 1u << cal::kMag;
  std::uint8_t buf[cal::kRecordSize];
  ASSERT_TRUE(cal::EncodeRecord(set, buf, sizeof(buf)));
  EXPECT_FALSE(cal::EncodeRecord(set, buf, sizeof(buf) - 1));
  cal::CalibrationSet back;
  ASSERT_TRUE(cal::DecodeRecord(buf, sizeof(buf), back));
  EXPECT_EQ(back.valid_mask, set.valid_mask);
  EXPECT_TRUE(back.model[cal::kMag].bias.isApprox(set.model[cal::kMag].bias));
  EXPECT_FALSE(cal::DecodeRecord(buf, sizeof(buf) - 1, back));
  std::uint8_t bad[cal::kRecordSize];
  std::memcpy(bad, buf, sizeof(bad));
  bad[0] ^= 1;
  EXPECT_FALSE(cal::DecodeRecord(bad, sizeof(bad), back));
  std::memcpy(bad, buf, sizeof(bad));
  const float nan = NAN;
  std::memcpy(bad + 12, &nan, 4);  // first matrix element of accel0
  EXPECT_FALSE(cal::DecodeRecord(bad, sizeof(bad), back));
}

}  // namespace
