// math/ins's optional scale-factor states (InsFilter<T, N, kNumStatesScale>, 22 states) on generated
// trajectories with known truth (the independent forward model of tests/math/ins/ins_test_trajectory.hpp; the
// scale and bias errors are applied to its ideal increments by tests/math/ins/ins_test_sim.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

template <typename T>
using ScaleFilter = mi::InsFilter<T, mi::kImuBufferSize, mi::kNumStatesScale>;

constexpr double kPpm = 1e-6;

// Sustained turns: the yaw rate swings +-0.3 rad/s with a 120 s period (60 s left, 60 s right), the speed
// 12 +- 6 m/s over 40 s: a z-gyro scale error is then a rate-proportional drift that changes sign with the
// turn (not a bias), and the longitudinal and lateral accelerations (up to 1 and 3.6 m/s^2) expose the x and
// y accelerometer scale.
SimConfig TurningDrive() {
  SimConfig c;
  c.shape.yaw_rate_amp_radps = 0.3;
  c.shape.yaw_period_s = 120;
  c.shape.speed0_mps = 12;
  c.shape.speed_amp_mps = 6;
  c.shape.speed_period_s = 40;
  c.duration_s = 600;
  c.gyro_bias = Eigen::Vector3d(0.01, -0.01, 0.02) * kDeg;
  c.accel_bias = Eigen::Vector3d(0.01, -0.005, 0.01);
  c.gyro_scale = Eigen::Vector3d(0, 0, 5000 * kPpm);
  c.accel_scale = Eigen::Vector3d(3000, -2000, 1000) * kPpm;
  // Four 30 s GNSS outages would leave the error the scale factors cause visible; one is enough per run
  // (Sim has one window): 400-430 s, in the middle of a left turn.
  c.outage_start = 400;
  c.outage_end = 430;
  return c;
}

// Random-constant scale factors (the simulated ones are constant) with the given prior 1-sigma.
template <typename T>
mi::InsScaleParams<T> ConstantScaleParams(double gyro_init_std, double accel_init_std) {
  mi::InsScaleParams<T> sp;
  sp.gyro_scale_std = T(0);
  sp.accel_scale_std = T(0);
  sp.init_gyro_scale_std = static_cast<T>(gyro_init_std);
  sp.init_accel_scale_std = static_cast<T>(accel_init_std);
  return sp;
}

struct RunErrors {
  double yaw_rms_deg = 0, horiz_rms_m = 0, outage_max_m = 0;
};

struct Accum {
  double yaw2 = 0, h2 = 0, outage_max = 0;
  long n = 0;
  void Add(const TruthState& s, const Errors& e, const SimConfig& c) {
    if (s.t < 60) return;  // after the initial convergence
    yaw2 += e.yaw_deg * e.yaw_deg;
    h2 += e.horiz_m * e.horiz_m;
    ++n;
    if (s.t >= c.outage_start && s.t <= c.outage_end + 1) outage_max = std::max(outage_max, e.horiz_m);
  }
  RunErrors Result() const {
    return RunErrors{std::sqrt(yaw2 / static_cast<double>(n)), std::sqrt(h2 / static_cast<double>(n)),
                     outage_max};
  }
};

// GIVEN a drive through sustained turns with a 5,000 ppm z-gyro scale error and (3000, -2000, 1000) ppm
// accelerometer scale errors, 5 Hz GNSS and one 30 s outage
// THEN the 22-state filter learns the z gyro scale to within 20 % of the truth and 3 of its own sigmas, the
// lateral accelerometer scale to 40 % (the others, barely excited, stay within 3 sigma; the z accelerometer
// scale, nearly inseparable from its bias under gravity, is not asserted: docs/estimator.md), and its heading
// RMS and its drift in the outage are measurably smaller than the 16-state filter's on the same data.
TEST(InsScaleFactors, LearnedAndBetterThanBiasOnly) {
  const SimConfig c = TurningDrive();
  mi::InsParams<double> p = MatchedParams<double>(c);
  Accum acc16, acc22;
  {
    Sim<double> sim(c, p);
    sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
      acc16.Add(s, ErrorsOf(s, f.Output(), sim.trajectory()), c);
    });
  }
  Sim<double, ScaleFilter<double>> sim(c, p, ConstantScaleParams<double>(10000 * kPpm, 3000 * kPpm));
  sim.Run([&](const TruthState& s, const ScaleFilter<double>& f) {
    acc22.Add(s, ErrorsOf(s, f.Output(), sim.trajectory()), c);
  });
  const mi::InsScaleOutput<double> so = sim.filter().ScaleOutput();
  const RunErrors e16 = acc16.Result(), e22 = acc22.Result();
  std::printf("16 states: yaw rms %.3f deg, horiz rms %.3f m, outage max %.2f m\n", e16.yaw_rms_deg,
              e16.horiz_rms_m, e16.outage_max_m);
  std::printf("22 states: yaw rms %.3f deg, horiz rms %.3f m, outage max %.2f m\n", e22.yaw_rms_deg,
              e22.horiz_rms_m, e22.outage_max_m);
  for (int i = 0; i < 3; ++i) {
    std::printf(
        "axis %d: gyro scale %.0f +- %.0f ppm (truth %.0f), accel scale %.0f +- %.0f ppm (truth %.0f)\n", i,
        so.gyro_scale(i) / kPpm, so.gyro_scale_std(i) / kPpm, c.gyro_scale(i) / kPpm,
        so.accel_scale(i) / kPpm, so.accel_scale_std(i) / kPpm, c.accel_scale(i) / kPpm);
  }
  // Gyro scale (all axes) and the horizontal accelerometer scale within 3 of the filter's own sigmas.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::fabs(so.gyro_scale(i) - c.gyro_scale(i)), 3 * so.gyro_scale_std(i)) << "gyro axis " << i;
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::fabs(so.accel_scale(i) - c.accel_scale(i)), 3 * so.accel_scale_std(i))
        << "accel axis " << i;
  }
  // The well-excited ones: the z gyro (sustained turns) to a fifth of the truth, and the filter knows it to
  // that; the lateral (y) accelerometer to 40 %, its sigma below a quarter of the truth.
  EXPECT_LT(so.gyro_scale_std.z(), 0.2 * c.gyro_scale.z());
  EXPECT_NEAR(so.gyro_scale.z(), c.gyro_scale.z(), 0.2 * c.gyro_scale.z());
  EXPECT_LT(so.accel_scale_std.y(), 0.25 * std::fabs(c.accel_scale.y()));
  EXPECT_NEAR(so.accel_scale.y(), c.accel_scale.y(), 0.4 * std::fabs(c.accel_scale.y()));
  // Heading and position: measurably better than the bias-only filter's.
  EXPECT_LT(e22.yaw_rms_deg, 0.7 * e16.yaw_rms_deg);
  EXPECT_LT(e22.outage_max_m, 0.7 * e16.outage_max_m);
  EXPECT_LE(e22.horiz_rms_m, e16.horiz_rms_m);
}

// GIVEN M independent runs with biases and scale factors drawn from the filter's own prior (gyro scale
// 1-sigma 5,000 ppm, accelerometer 1,000 ppm) and matched noise, on a drive turning at up to 0.3 rad/s THEN
// the run-averaged NEES of the whole extended error state except the unused baro bias (21 dof: position,
// velocity, attitude, gyro and accel bias, gyro and accel scale) stays inside the chi-square 99% interval at
// most checkpoints, and its mean is near 21. (With a 5,000 ppm accelerometer prior the z accelerometer
// scale/bias pair grows overconfident, NEES 45 at 120 s: docs/estimator.md, "Scale factors".)
TEST(InsScaleFactors, NeesWithinChiSquareBounds) {
  const int runs = 8;
  const int checkpoints = 10;  // t = 30, 40, ..., 120 s
  const double gyro_scale_std = 5000 * kPpm, accel_scale_std = 1000 * kPpm;
  std::vector<double> nees_sum(checkpoints, 0.0);
  std::mt19937 draw(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int r = 0; r < runs; ++r) {
    SimConfig c;
    c.shape.yaw_rate_amp_radps = 0.3;
    c.shape.yaw_period_s = 60;
    c.duration_s = 120;
    c.seed = 300u + static_cast<unsigned>(r);
    mi::InsParams<double> p = NeesParams<double>(c);
    p.gyro_bias_std_radps = 1e-9;
    p.accel_bias_std_mps2 = 1e-9;
    for (int i = 0; i < 3; ++i) {
      c.gyro_bias(i) = p.init_gyro_bias_std_radps * n01(draw);
      c.accel_bias(i) = p.init_accel_bias_std_mps2 * n01(draw);
      c.gyro_scale(i) = gyro_scale_std * n01(draw);
      c.accel_scale(i) = accel_scale_std * n01(draw);
    }
    Sim<double, ScaleFilter<double>> sim(c, p, ConstantScaleParams<double>(gyro_scale_std, accel_scale_std));
    int next = 0;
    sim.Run([&](const TruthState& s, const ScaleFilter<double>& f) {
      if (next >= checkpoints || s.t + 1e-9 < 30.0 + 10.0 * next) return;
      const mi::InsOutput<double> o = f.Output();
      const mi::InsScaleOutput<double> so = f.ScaleOutput();
      const Errors e = ErrorsOf(s, o, sim.trajectory());
      // State order of the filter without the baro bias (index 15).
      Eigen::Matrix<double, 21, 1> x;
      x << e.dp, e.dv, e.phi, c.gyro_bias - o.gyro_bias_radps, c.accel_bias - o.accel_bias_mps2,
          c.gyro_scale - so.gyro_scale, c.accel_scale - so.accel_scale;
      int idx[21];
      for (int i = 0; i < 21; ++i) idx[i] = i < mi::kBaroBias ? i : i + 1;
      Eigen::Matrix<double, 21, 21> pp;
      for (int i = 0; i < 21; ++i) {
        for (int j = 0; j < 21; ++j) pp(i, j) = f.covariance()(idx[i], idx[j]);
      }
      nees_sum[static_cast<size_t>(next)] += x.dot(pp.ldlt().solve(x));
      ++next;
    });
    ASSERT_EQ(next, checkpoints);
  }
  EXPECT_EQ(NeesInconsistency(nees_sum, runs, 21), "");
}

// GIVEN the float build of the 22-state filter on a one-hour turning drive with scale errors, 1 Hz GNSS and a
// compass THEN the covariance stays symmetric positive definite without a reset, nothing is NaN, the solution
// stays on the truth and the z-gyro scale is learned.
TEST(InsScaleFactors, FloatNumericalHealthOneHour) {
  SimConfig c = TurningDrive();
  c.duration_s = 3600;
  c.imu_dt = 0.02;
  c.gnss_period_s = 1.0;
  c.outage_start = c.outage_end = -1;
  c.mag = true;
  c.mag_period_s = 0.5;
  Sim<float, ScaleFilter<float>> sim(c, MatchedParams<float>(c),
                                     ConstantScaleParams<float>(10000 * kPpm, 3000 * kPpm));
  double max_h = 0, min_eig_rel = 1;
  bool finite = true;
  long k = 0;
  sim.Run([&](const TruthState& s, const ScaleFilter<float>& f) {
    const mi::InsOutput<float> o = f.Output();
    finite = finite && std::isfinite(o.lat_rad) && std::isfinite(o.h_m) && o.vel_ned_mps.allFinite() &&
             o.q_ned_from_body.coeffs().allFinite();
    if (s.t > 60) max_h = std::max(max_h, ErrorsOf(s, o, sim.trajectory()).horiz_m);
    if (++k % 5000 == 0) {
      using M = Eigen::Matrix<double, mi::kNumStatesScale, mi::kNumStatesScale>;
      const M p = f.covariance().cast<double>();
      const Eigen::Matrix<double, mi::kNumStatesScale, 1> d = p.diagonal().cwiseSqrt().cwiseInverse();
      const M corr = d.asDiagonal() * p * d.asDiagonal();
      EXPECT_LT((p - p.transpose()).cwiseAbs().maxCoeff(), 1e-12);
      min_eig_rel = std::min(min_eig_rel, Eigen::SelfAdjointEigenSolver<M>(corr).eigenvalues()(0));
    }
  });
  const mi::InsScaleOutput<float> so = sim.filter().ScaleOutput();
  EXPECT_TRUE(finite && so.gyro_scale.allFinite() && so.accel_scale.allFinite());
  EXPECT_EQ(sim.filter().covariance_resets(), 0u);
  EXPECT_GT(min_eig_rel, 0.0);
  EXPECT_LT(max_h, 5.0);
  EXPECT_NEAR(so.gyro_scale.z(), c.gyro_scale.z(), 3.0 * so.gyro_scale_std.z());
  EXPECT_LT(so.gyro_scale_std.z(), 0.2 * c.gyro_scale.z());
}

// The 16-state filter reports no scale factors; the scale-state filter with zero scale errors and a prior of
// 1e-12 behaves as the 16-state one (the same solution to micrometres).
TEST(InsScaleFactors, ZeroPriorMatchesBiasOnlyFilter) {
  SimConfig c;
  c.duration_s = 60;
  c.gyro_bias = Eigen::Vector3d(0.02, -0.01, 0.03) * kDeg;
  const mi::InsParams<double> p = MatchedParams<double>(c);
  Sim<double> sim16(c, p);
  sim16.Run([](const TruthState&, const mi::InsFilter<double>&) {});
  const mi::InsScaleParams<double> sp = ConstantScaleParams<double>(1e-12, 1e-12);
  Sim<double, ScaleFilter<double>> sim22(c, p, sp);
  sim22.Run([](const TruthState&, const ScaleFilter<double>&) {});
  const mi::InsOutput<double> a = sim16.filter().Output(), b = sim22.filter().Output();
  EXPECT_NEAR((a.lat_rad - b.lat_rad) * 6.4e6, 0.0, 1e-6);
  EXPECT_NEAR((a.lon_rad - b.lon_rad) * 6.4e6, 0.0, 1e-6);
  EXPECT_NEAR((a.gyro_bias_radps - b.gyro_bias_radps).norm(), 0.0, 1e-12);
  EXPECT_EQ(sim16.filter().ScaleOutput().gyro_scale_std.norm(), 0.0);
  EXPECT_LT(sim22.filter().ScaleOutput().gyro_scale.norm(), 1e-11);
}

}  // namespace
