// General Sensor Model fit on synthetic sessions with known truth. The truth and the raw
// readings come from the independent forward model in synth_session.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "calib/fit.hpp"
#include "calib/sensor_model.hpp"
#include "synth_session.hpp"

namespace tn::calib {
namespace {
using test::kG;
using test::kMg;

// 5 mg RMS per-sample noise, each pose the mean of 100 samples (0.5 s at 200 Hz).
constexpr double kNoise = 5.0 * kMg;
constexpr int kSamplesPerPose = 100;

template <typename S>
std::unique_ptr<PoseSet<S>> ProcedureSession(const test::TruthSensor& s, unsigned seed, int n_dirs_known) {
  auto set = std::make_unique<PoseSet<S>>();
  std::mt19937 rng(seed);
  const auto dirs = test::ProcedureDirections96();
  int known = 0;
  for (const auto& d : dirs) {
    // The vise poses (an axis straight up or down) are the ones with a known direction.
    const bool vise = d.cwiseAbs().maxCoeff() > 0.999 && known < n_dirs_known;
    if (vise) ++known;
    EXPECT_TRUE(set->Add(test::MakePose<S>(s, d, kG, kNoise, kSamplesPerPose, 25.0, rng, vise, false)));
  }
  return set;
}

// RMS of |calibrated| - g over fresh random orientations (noise-free raw readings).
template <typename S>
double FreshMagnitudeRms(const test::TruthSensor& s, const SensorModel<S>& m, double temp_lo = 25.0,
                         double temp_hi = 25.0, unsigned seed = 99) {
  const auto dirs = test::RandomDirections(500, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> ut(temp_lo, temp_hi);
  double sum = 0;
  for (const auto& d : dirs) {
    const double t = ut(rng);
    const Vec3<S> raw = s.Raw(kG * d, t).template cast<S>();
    const double mag = static_cast<double>(Apply(m, raw, static_cast<S>(t)).norm());
    sum += (mag - kG) * (mag - kG);
  }
  return std::sqrt(sum / static_cast<double>(dirs.size()));
}

TEST(CalibFit, Accel96PosesMagnitudeOnlyRecoversTriangularModelWithin3Sigma) {
  // GIVEN the worst-case accelerometer turned through the 96 procedure poses, no known directions
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<double>(truth, 1, 0);
  SensorFitter<double> fitter;
  ASSERT_EQ(fitter.Run(*poses, FitParams<double>{}), FitState::kConverged);
  FitReport<double> r;
  fitter.MakeReport(&r);
  // THEN a usable 9-parameter fit (rotation not observable)
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_EQ(r.parameters_determined, 9);
  const Eigen::Matrix3d u_true = test::TriangularPart(truth.A());
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(r.bias_std(i), 0.0);
    EXPECT_LT(std::abs(r.model.bias(i) - truth.bias(i)), 3.0 * r.bias_std(i)) << "bias " << i;
    for (int j = i; j < 3; ++j) {
      EXPECT_GT(r.matrix_std(i, j), 0.0);
      EXPECT_LT(std::abs(r.model.matrix(i, j) - u_true(i, j)), 3.0 * r.matrix_std(i, j)) << "A " << i << j;
    }
    for (int j = 0; j < i; ++j) EXPECT_EQ(r.model.matrix(i, j), 0.0);
  }
  // Residual RMS matches the pose noise: 5 mg / sqrt(100) = 0.5 mg (radial component), within 30%.
  EXPECT_NEAR(r.residual_rms / (0.5 * kMg), 1.0, 0.3);
  EXPECT_EQ(r.n_outliers, 0);
  EXPECT_FALSE(r.coverage.poor);
  EXPECT_LT(FreshMagnitudeRms(truth, r.model), 0.5 * kMg);
}

TEST(CalibFit, Accel96PosesWithViseDirectionsRecoversAll12Within3Sigma) {
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<double>(truth, 2, 6);
  SensorFitter<double> fitter;
  ASSERT_EQ(fitter.Run(*poses, FitParams<double>{}), FitState::kConverged);
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_EQ(r.parameters_determined, 12);
  const Eigen::Matrix3d a_true = truth.A();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r.model.bias(i) - truth.bias(i)), 3.0 * r.bias_std(i)) << "bias " << i;
    for (int j = 0; j < 3; ++j) {
      EXPECT_GT(r.matrix_std(i, j), 0.0);
      EXPECT_LT(std::abs(r.model.matrix(i, j) - a_true(i, j)), 3.0 * r.matrix_std(i, j)) << "A " << i << j;
    }
  }
  EXPECT_LT(FreshMagnitudeRms(truth, r.model), 0.5 * kMg);
  // Directions too: a fresh vector comes out within 1 mrad-equivalent (2 mg) of the truth.
  for (const auto& d : test::RandomDirections(50, 5)) {
    const Eigen::Vector3d out = Apply(r.model, Eigen::Vector3d(truth.Raw(kG * d, 25.0)), 25.0);
    EXPECT_LT((out - kG * d).norm(), 2.0 * kMg);
  }
}

TEST(CalibFit, FloatInstantiationReachesTheNoiseLimitToo) {
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<float>(truth, 1, 0);
  SensorFitter<float> fitter;
  ASSERT_EQ(fitter.Run(*poses, FitParams<float>{}), FitState::kConverged);
  FitReport<float> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_LT(FreshMagnitudeRms(truth, r.model), 0.5 * kMg);
}

TEST(CalibFit, ResumableOneIterationPerCallMatchesRun) {
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<double>(truth, 3, 0);
  SensorFitter<double> stepped;
  ASSERT_EQ(stepped.Begin(*poses, FitParams<double>{}), FitError::kNone);
  int calls = 0;
  while (stepped.Step() == FitState::kRunning) ++calls;
  EXPECT_EQ(stepped.state(), FitState::kConverged);
  EXPECT_GE(calls, 1);
  EXPECT_EQ(stepped.iterations(), calls + 1);
  SensorFitter<double> run;
  run.Run(*poses, FitParams<double>{});
  FitReport<double> a;
  FitReport<double> b;
  stepped.MakeReport(&a);
  run.MakeReport(&b);
  EXPECT_EQ(a.model.bias, b.model.bias);
  EXPECT_EQ(a.model.matrix, b.model.matrix);
}

// FitParams::poses_per_step spreads each cost evaluation over several Step() calls (the target's slices): the
// result must be bit-identical to the unblocked fit, every call must touch at most one block, and the call
// count follows from the pose count: ceil(96 / 7) = 14 calls for the first cost, then 1 + 14 per iteration.
TEST(CalibFit, BlockwiseStepsGiveTheSameFitAsWholeIterations) {
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<float>(truth, 1, 0);
  ASSERT_EQ(poses->size(), 96);
  SensorFitter<float> whole;
  ASSERT_EQ(whole.Run(*poses, FitParams<float>{}), FitState::kConverged);
  FitParams<float> bp;
  bp.poses_per_step = 7;
  SensorFitter<float> blocks;
  ASSERT_EQ(blocks.Begin(*poses, bp), FitError::kNone);
  int calls = 0;
  while (blocks.Step() == FitState::kRunning) ++calls;
  ASSERT_EQ(blocks.state(), FitState::kConverged);
  EXPECT_EQ(blocks.iterations(), whole.iterations());
  EXPECT_EQ(calls + 1,
            14 + blocks.iterations() * 15);  // the last call (the final decision) returns kConverged
  FitReport<float> a, b;
  blocks.MakeReport(&a);
  whole.MakeReport(&b);
  EXPECT_EQ(a.model.bias, b.model.bias);
  EXPECT_EQ(a.model.matrix, b.model.matrix);
  EXPECT_EQ(a.residual_rms, b.residual_rms);
  EXPECT_EQ(a.bias_std, b.bias_std);

  // A block larger than the pose set (up to INT_MAX) is one whole pass.
  FitParams<float> huge;
  huge.poses_per_step = std::numeric_limits<int>::max();
  SensorFitter<float> one;
  ASSERT_EQ(one.Run(*poses, huge), FitState::kConverged);
  FitReport<float> c;
  one.MakeReport(&c);
  EXPECT_EQ(c.model.matrix, b.model.matrix);

  // Too few residuals are still reported by Begin (counted up front instead of by the first cost).
  auto few = std::make_unique<PoseSet<float>>();
  for (int k = 0; k < 9; ++k) ASSERT_TRUE(few->Add((*poses)[k * 10]));
  SensorFitter<float> f2;
  const FitError e2 = f2.Begin(*few, bp);
  SensorFitter<float> f3;
  EXPECT_EQ(e2, f3.Begin(*few, FitParams<float>{}));  // the same verdict either way
}

TEST(CalibFit, MagnetometerHardAndSoftIron) {
  // GIVEN a magnetometer in a 50 uT field with 12 uT hard iron and a symmetric soft-iron matrix (15% / 8%)
  test::TruthSensor truth;
  Eigen::Matrix3d soft;
  soft << 1.15, 0.08, -0.05, 0.08, 0.90, 0.06, -0.05, 0.06, 1.05;
  truth.t_raw_from_body = soft;  // raw in nT-like counts
  truth.bias = Eigen::Vector3d(12000.0, -8000.0, 5000.0);
  const double field_nt = 50000.0;
  auto poses = std::make_unique<PoseSet<double>>();
  std::mt19937 rng(11);
  for (const auto& d : test::RandomDirections(150, 12))
    ASSERT_TRUE(poses->Add(test::MakePose<double>(truth, d, field_nt, 300.0, 10, 25.0, rng, false, false)));
  SensorFitter<double> fitter;
  ASSERT_EQ(fitter.Run(*poses, FitParams<double>{}), FitState::kConverged);
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  const Eigen::Matrix3d u_true = test::TriangularPart(truth.A());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r.model.bias(i) - truth.bias(i)), 3.0 * r.bias_std(i)) << "hard iron " << i;
    for (int j = i; j < 3; ++j)
      EXPECT_LT(std::abs(r.model.matrix(i, j) - u_true(i, j)), 3.0 * r.matrix_std(i, j)) << "A " << i << j;
  }
  // Calibrated field strength on fresh orientations: pose noise 300/sqrt(10) = 95 nT; model error far below.
  double sum = 0;
  const auto fresh = test::RandomDirections(300, 13);
  for (const auto& d : fresh) {
    const double e = Apply(r.model, Eigen::Vector3d(truth.Raw(field_nt * d, 25.0)), 25.0).norm() - field_nt;
    sum += e * e;
  }
  EXPECT_LT(std::sqrt(sum / fresh.size()), 30.0);
}

TEST(CalibFit, InjectedOutlierIsFlaggedAndRefitWithoutItIsClean) {
  const test::TruthSensor truth = test::MakeAccel();
  auto poses = ProcedureSession<double>(truth, 4, 0);
  // A bump during pose 40: its reading is off by 30 mg along the body x axis.
  (*poses)[40].raw += truth.t_raw_from_body * Eigen::Vector3d(30.0 * kMg, 0, 0);
  SensorFitter<double> fitter;
  fitter.Run(*poses, FitParams<double>{});
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable);
  EXPECT_TRUE(r.outlier[40]);
  EXPECT_EQ(r.n_outliers, 1);
  EXPECT_TRUE(r.warnings & kWarnOutliers);
  // Refit without the flagged pose (the caller's explicit choice).
  SensorFitter<double> refit;
  refit.Run(*poses, FitParams<double>{}, r.outlier.data());
  FitReport<double> r2;
  refit.MakeReport(&r2);
  ASSERT_TRUE(r2.usable);
  EXPECT_TRUE(r2.excluded[40]);
  EXPECT_EQ(r2.n_poses_used, 95);
  EXPECT_EQ(r2.n_outliers - (r2.outlier[40] ? 1 : 0), 0);
  EXPECT_LT(r2.residual_rms, r.residual_rms);
  EXPECT_LT(FreshMagnitudeRms(truth, r2.model), 0.5 * kMg);
}

TEST(CalibFit, OneHemisphereSessionIsReportedAsPoorlyCovered) {
  const test::TruthSensor truth = test::MakeAccel();
  PoseSet<double> poses;
  std::mt19937 rng(5);
  for (auto d : test::RandomDirections(200, 6)) {
    if (d.z() < 0.1 || poses.size() >= 96) continue;  // only the "z up" half of the sphere
    ASSERT_TRUE(poses.Add(test::MakePose<double>(truth, d, kG, kNoise, 100, 25, rng, false, false)));
  }
  SensorFitter<double> fitter;
  fitter.Run(poses, FitParams<double>{});
  FitReport<double> r;
  fitter.MakeReport(&r);
  EXPECT_TRUE(r.coverage.poor);
  EXPECT_TRUE(r.warnings & kWarnPoorCoverage);
  EXPECT_LT(r.coverage.axes_covered, 6);
  EXPECT_GT(r.coverage.mean_resultant, 0.3);
  // The full procedure is not.
  auto full = ProcedureSession<double>(truth, 1, 0);
  SensorFitter<double> f2;
  f2.Run(*full, FitParams<double>{});
  FitReport<double> r2;
  f2.MakeReport(&r2);
  EXPECT_FALSE(r2.coverage.poor);
  EXPECT_EQ(r2.coverage.axes_covered, 6);
}

TEST(CalibFit, TemperatureDriftSessionIsCorrected) {
  // GIVEN bias drift of 0.5 counts/degC (0.5 mg/degC) per axis and scale drift 3e-4 /degC over 10..40 degC
  test::TruthSensor truth = test::MakeAccel();
  truth.bias_drift = Eigen::Vector3d(0.5, -0.4, 0.6);
  truth.scale_drift = 3e-4;
  truth.t_cal_c = 25.0;
  PoseSet<double> poses;
  std::mt19937 rng(21);
  const auto dirs = test::ProcedureDirections96();
  // Two passes through the procedure at different temperatures (cold and warm soak), 192 poses.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const double t = (pass == 0 ? 10.0 : 40.0) + 2.0 * std::sin(0.1 * static_cast<double>(i));
      ASSERT_TRUE(poses.Add(test::MakePose<double>(truth, dirs[i], kG, kNoise, 100, t, rng, false, true)));
    }
  }
  SensorFitter<double> fitter;
  fitter.Run(poses, FitParams<double>{});
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_TRUE(r.temperature_fitted);
  EXPECT_TRUE(r.model.has_temperature);
  // The model's reference temperature is the session mean; compare the drift terms directly.
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(std::abs(r.model.bias_drift_per_c(i) - truth.bias_drift(i)), 3.0 * r.bias_drift_std(i) + 1e-9);
  EXPECT_LT(std::abs(r.model.scale_drift_per_c - truth.scale_drift), 3.0 * r.scale_drift_std + 1e-5);
  EXPECT_LT(FreshMagnitudeRms(truth, r.model, 10.0, 40.0), 0.5 * kMg);
  // Without temperature terms the same session is visibly worse over the span.
  FitParams<double> no_temp;
  no_temp.fit_temperature = false;
  SensorFitter<double> f2;
  f2.Run(poses, no_temp);
  FitReport<double> r2;
  f2.MakeReport(&r2);
  EXPECT_FALSE(r2.temperature_fitted);
  EXPECT_TRUE(r2.warnings & kWarnTemperatureSpread);
  EXPECT_GT(FreshMagnitudeRms(truth, r2.model, 10.0, 40.0), 2.0 * kMg);
}

TEST(CalibFit, GyroTurntableRecoversBiasScaleAndMisalignment) {
  // LISY300-like triad: 3.3 mV/(deg/s) into a 12-bit ADC is ~4 counts per deg/s; bias ~2000 counts.
  test::TruthSensor truth;
  const double k = 4.1 * 180.0 / M_PI;  // counts per rad/s
  Eigen::Matrix3d m;
  m << 1.05, 0.02, -0.01, -0.015, 0.95, 0.02, 0.01, -0.02, 1.08;
  truth.t_raw_from_body = k * m;
  truth.bias = Eigen::Vector3d(2048.0 + 40.0, 2048.0 - 30.0, 2048.0 + 15.0);
  PoseSet<double> poses;
  std::mt19937 rng(31);
  const double noise = 0.05 * M_PI / 180.0;  // per-sample rate noise
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(
        poses.Add(test::MakePose<double>(truth, Eigen::Vector3d::UnitZ(), 0.0, noise, 400, 25, rng, 1, 0)));
  for (double rate_dps : {1.0, 10.0, 90.0, 360.0, 720.0}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d a = Eigen::Vector3d::Zero();
        a(axis) = sign;
        ASSERT_TRUE(
            poses.Add(test::MakePose<double>(truth, a, rate_dps * M_PI / 180.0, noise, 400, 25, rng, 1, 0)));
      }
    }
  }
  SensorFitter<double> fitter;
  fitter.Run(poses, FitParams<double>{});
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_EQ(r.parameters_determined, 12);
  const Eigen::Matrix3d a_true = truth.A();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r.model.bias(i) - truth.bias(i)), 3.0 * r.bias_std(i)) << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_LT(std::abs(r.model.matrix(i, j) - a_true(i, j)), 3.0 * r.matrix_std(i, j)) << i << j;
  }
  // A fresh 200 deg/s rotation about a skew axis comes out within 0.05 deg/s.
  const Eigen::Vector3d w = 200.0 * M_PI / 180.0 * Eigen::Vector3d(1, -2, 0.5).normalized();
  EXPECT_LT((Apply(r.model, Eigen::Vector3d(truth.Raw(w, 25)), 25.0) - w).norm(), 0.05 * M_PI / 180.0);
}

TEST(CalibFit, BadInputGivesClearErrorAndNeverReplacesStoredParameters) {
  const test::TruthSensor truth = test::MakeAccel();
  SensorModel<double> stored;
  stored.bias = Eigen::Vector3d(1, 2, 3);
  const SensorModel<double> before = stored;
  auto expect_unchanged = [&](const SensorFitter<double>& f) {
    FitReport<double> r;
    f.MakeReport(&r);
    EXPECT_FALSE(r.usable);
    EXPECT_FALSE(CommitIfUsable(r, &stored));
    EXPECT_EQ(stored.bias, before.bias);
    EXPECT_EQ(stored.matrix, before.matrix);
  };
  {  // NaN
    auto poses = ProcedureSession<double>(truth, 7, 0);
    (*poses)[3].raw.y() = std::nan("");
    SensorFitter<double> f;
    EXPECT_EQ(f.Begin(*poses, FitParams<double>{}), FitError::kNonFinite);
    EXPECT_EQ(f.Step(), FitState::kFailed);
    expect_unchanged(f);
  }
  {  // fewer than 9 poses
    PoseSet<double> poses;
    std::mt19937 rng(1);
    for (const auto& d : test::RandomDirections(8, 3))
      ASSERT_TRUE(poses.Add(test::MakePose<double>(truth, d, kG, kNoise, 100, 25, rng, 0, 0)));
    SensorFitter<double> f;
    EXPECT_EQ(f.Begin(poses, FitParams<double>{}), FitError::kTooFewPoses);
    expect_unchanged(f);
    FitReport<double> r;
    f.MakeReport(&r);
    EXPECT_TRUE(r.coverage.poor);
  }
  {  // no poses at all: no coverage assessed, which is poor, never "ok" (before: poor false with axes 0/6)
    PoseSet<double> poses;
    SensorFitter<double> f;
    EXPECT_NE(f.Begin(poses, FitParams<double>{}), FitError::kNone);
    FitReport<double> r;
    f.MakeReport(&r);
    EXPECT_EQ(r.coverage.axes_covered, 0);
    EXPECT_TRUE(r.coverage.poor);
    SensorFitter<double> never;
    never.MakeReport(&r);
    EXPECT_TRUE(r.coverage.poor);
  }
  {  // everything in one plane: one turn about z only
    PoseSet<double> poses;
    std::mt19937 rng(1);
    for (int i = 0; i < 32; ++i) {
      const double a = 2 * M_PI * i / 32;
      ASSERT_TRUE(poses.Add(test::MakePose<double>(truth, Eigen::Vector3d(std::cos(a), std::sin(a), 0), kG,
                                                   kNoise, 100, 25, rng, 0, 0)));
    }
    SensorFitter<double> f;
    EXPECT_EQ(f.Begin(poses, FitParams<double>{}), FitError::kCoplanar);
    expect_unchanged(f);
  }
  {  // wrong reference (a reading of the wrong sensor): residual too large
    auto poses = ProcedureSession<double>(truth, 8, 0);
    for (int k = 0; k < poses->size(); k += 2) (*poses)[k].ref_magnitude = 2 * kG;
    SensorFitter<double> f;
    f.Run(*poses, FitParams<double>{});
    expect_unchanged(f);
  }
  {  // a good fit does commit
    auto poses = ProcedureSession<double>(truth, 9, 0);
    SensorFitter<double> f;
    f.Run(*poses, FitParams<double>{});
    FitReport<double> r;
    f.MakeReport(&r);
    EXPECT_TRUE(CommitIfUsable(r, &stored));
    EXPECT_EQ(stored.bias, r.model.bias);
  }
}

}  // namespace
}  // namespace tn::calib
