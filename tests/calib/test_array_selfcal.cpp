// Self-calibration of an inertial-sensor array without a turntable (calib/array_selfcal.hpp with
// calib/gyro_array_selfcal.hpp) on an independent forward model: the MIMU4444 layout (eight accelerometer +
// gyro chips at +-9.45 mm, +-1 mm; the bottom four rotated by [[0,-1,0],[-1,0,0],[0,0,-1]]), each chip with
// its own accelerometer bias (up to 0.5 m/s^2), scale (+-2 %), misalignment (+-1 deg), its own gyro errors
// and a position error of up to +-0.5 mm; 20 still poses (300 samples each) then 40 s of closed-form
// hand-like rotation (up to ~20 rad/s) with a closed-form angular acceleration and translation. The fit
// recovers every generated error, in the estimate's gauge, within 3 of its own standard errors over several
// seeds, and its normalised errors have unit spread (the covariance is right, not merely loose).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "calib/array_selfcal.hpp"
#include "calib/gyro_array_selfcal.hpp"
#include "tests/calib/array_selfcal_session.hpp"

namespace tn::calib {
namespace {

using namespace tn::calib::test;  // NOLINT: the generated session

// Normalised errors (estimate - truth) / standard error of every parameter of one seed.
void RunSeed(unsigned seed, std::vector<double>* z) {
  std::mt19937 rng(seed);
  const std::vector<Chip> chip = MakeChips(rng);
  std::normal_distribution<double> na(0, kAccNoise), ng(0, kGyroNoise), u(0, 1);
  auto noise = [&](std::normal_distribution<double>& d, double k) -> Eigen::Vector3d {
    return Eigen::Vector3d(d(rng), d(rng), d(rng)) * k;
  };
  // Still poses: random directions, the mean of kPoseSamples samples.
  std::array<Eigen::Matrix3d, kN> nominal_a, nominal_g;
  std::array<Eigen::Vector3d, kN> bias0, r0;
  for (int s = 0; s < kN; ++s) {
    nominal_a[static_cast<std::size_t>(s)] = chip[static_cast<std::size_t>(s)].c_array_from_chip;
    nominal_g[static_cast<std::size_t>(s)] = chip[static_cast<std::size_t>(s)].c_array_from_chip;
    bias0[static_cast<std::size_t>(s)].setZero();
    r0[static_cast<std::size_t>(s)] = chip[static_cast<std::size_t>(s)].r0_m;
  }
  AccelArrayStillCal<double> acc;
  ASSERT_EQ(acc.Begin(kN, nominal_a.data(), kG), ArraySelfCalError::kNone);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d f = kG * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    std::array<Eigen::Vector3d, kN> y;
    for (int s = 0; s < kN; ++s) {
      const Chip& x = chip[static_cast<std::size_t>(s)];
      y[static_cast<std::size_t>(s)] = x.ta * f + x.ba + noise(na, 1 / std::sqrt(double(kPoseSamples)));
    }
    ASSERT_EQ(acc.AddPose(y.data()), ArraySelfCalError::kNone);
  }
  ASSERT_EQ(acc.Solve(2000), ArraySelfCalError::kNone);
  if (std::getenv("SELFCAL_PRINT"))
    std::printf("still fit: %d iterations, change %g\n", acc.iterations(), acc.last_change());

  // The capture: gyro still samples, then the motion (accelerometers and gyros).
  struct Sample {
    std::array<Eigen::Vector3d, kN> a, g;
    bool still;
  };
  std::vector<Sample> cap(kStillSamples + kMotionSamples);
  for (int k = 0; k < static_cast<int>(cap.size()); ++k) {
    Sample& sm = cap[static_cast<std::size_t>(k)];
    sm.still = k < kStillSamples;
    const double t = (k - kStillSamples) * kDt_s;
    const Eigen::Vector3d w = sm.still ? Eigen::Vector3d::Zero() : Omega(t);
    const Eigen::Matrix3d W = Skew(Alpha(t)) + Skew(w) * Skew(w);
    for (int s = 0; s < kN; ++s) {
      const Chip& x = chip[static_cast<std::size_t>(s)];
      sm.g[static_cast<std::size_t>(s)] = x.tg * w + x.bg + noise(ng, 1);
      sm.a[static_cast<std::size_t>(s)] = x.ta * (Ac(t) + W * x.r_m) + x.ba + noise(na, 1);
    }
  }
  GyroArraySelfCal<double> gyr;
  ASSERT_EQ(gyr.Begin(kN, nominal_g.data(), bias0.data()), GyroArrayError::kNone);
  double change = 1, bias_change = 1;
  for (int pass = 0; pass < 60 && (change > 1e-10 || bias_change > 1e-7); ++pass) {
    for (const Sample& sm : cap) gyr.Add(sm.g.data(), sm.still);
    ASSERT_EQ(gyr.EndPass(&change, &bias_change), GyroArrayError::kNone);
  }
  ArrayPositionCal<double> pos;
  ASSERT_EQ(pos.Begin(kN, r0.data()), ArraySelfCalError::kNone);
  std::array<Eigen::Matrix3d, kN> m_acc;
  for (int s = 0; s < kN; ++s) m_acc[static_cast<std::size_t>(s)] = acc.result(s).matrix;
  pos.SetAccelErrors(m_acc.data(), acc.covariance());
  double pchange = 1;
  for (int pass = 0; pass < 200 && pchange > 1e-9; ++pass) {
    for (const Sample& sm : cap) {
      if (sm.still) continue;
      std::array<Eigen::Vector3d, kN> a;
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      for (int s = 0; s < kN; ++s) {
        const auto& ra = acc.result(s);
        const auto& rg = gyr.result(s);
        a[static_cast<std::size_t>(s)] = ra.matrix * (sm.a[static_cast<std::size_t>(s)] - ra.bias);
        w += rg.matrix * (sm.g[static_cast<std::size_t>(s)] - rg.bias) / kN;
      }
      pos.Add(a.data(), w);
    }
    ASSERT_EQ(pos.EndPass(&pchange), ArraySelfCalError::kNone);
  }
  EXPECT_LT(pchange, 1e-9);

  for (int s = 0; s < kN; ++s) {
    const Chip& x = chip[static_cast<std::size_t>(s)];
    const auto& ra = acc.result(s);
    const auto& rg = gyr.result(s);
    const auto& rp = pos.result(s);
    const Eigen::Matrix3d ta = ra.matrix.inverse(), tg = rg.matrix.inverse();
    for (int i = 0; i < 3; ++i) {
      z->push_back((ra.bias(i) - x.ba(i)) / ra.bias_std(i));
      z->push_back((rg.bias(i) - x.bg(i)) / rg.bias_std(i));
      z->push_back((rp.r_array_m(i) - x.r_m(i)) / rp.r_std_m(i));
      for (int j = 0; j < 3; ++j) {
        z->push_back((ta(i, j) - x.ta(i, j)) / ra.t_std(i, j));
        z->push_back((tg(i, j) - x.tg(i, j)) / rg.t_std(i, j));
      }
    }
    if (std::getenv("SELFCAL_PRINT"))
      std::printf(
          "chip %d: ba %.2f %.2f %.2f  r %.2f %.2f %.2f (std %.2g %.2g %.2g m) passes %d\n", s,
          (ra.bias - x.ba).cwiseQuotient(ra.bias_std)(0), (ra.bias - x.ba).cwiseQuotient(ra.bias_std)(1),
          (ra.bias - x.ba).cwiseQuotient(ra.bias_std)(2), (rp.r_array_m - x.r_m).cwiseQuotient(rp.r_std_m)(0),
          (rp.r_array_m - x.r_m).cwiseQuotient(rp.r_std_m)(1),
          (rp.r_array_m - x.r_m).cwiseQuotient(rp.r_std_m)(2), rp.r_std_m(0), rp.r_std_m(1), rp.r_std_m(2),
          pos.passes());
    // Before: biases up to 0.5 m/s^2 and 2 % scales; after: the magnitude of the poses at the noise.
    EXPECT_LT(ra.magnitude_rms_mps2, 3 * kAccNoise / std::sqrt(double(kPoseSamples))) << s;
    EXPECT_LT(rp.residual_rms_mps2.maxCoeff(), 1.2 * kAccNoise) << s;
  }
}

TEST(CalibArraySelfCal, RecoversGeneratedErrorsWithinThreeStandardErrorsOverSeeds) {
  std::vector<double> z;
  for (unsigned seed : {1u, 2u, 3u}) {
    RunSeed(seed, &z);
    if (HasFatalFailure()) return;
  }
  int outside = 0;
  double sum2 = 0, worst = 0;
  for (double v : z) {
    outside += std::abs(v) > 3 ? 1 : 0;
    sum2 += v * v;
    worst = std::max(worst, std::abs(v));
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(z.size()));
  {  // each kind of parameter on its own: its normalised errors have unit spread too
    const char* names[5] = {"accel bias", "gyro bias", "position", "accel T", "gyro T"};
    for (int c = 0; c < 5; ++c) {
      double s2 = 0;
      int n = 0;
      for (std::size_t i = 0; i < z.size(); ++i) {
        const int k = static_cast<int>(i % 27) % 9;  // per axis i: ba bg r ta*3 tg*3 interleaved
        const int cls = k < 3 ? k : 3 + (k - 3) % 2;
        if (cls != c) continue;
        s2 += z[i] * z[i];
        ++n;
      }
      std::printf("%s: normalised RMS %.3f over %d\n", names[c], std::sqrt(s2 / n), n);
      EXPECT_GT(std::sqrt(s2 / n), 0.75) << names[c];
      EXPECT_LT(std::sqrt(s2 / n), 1.3) << names[c];
    }
  }
  std::printf("%zu parameters: %d beyond 3 standard errors, normalised RMS %.3f, worst %.2f\n", z.size(),
              outside, rms, worst);
  EXPECT_EQ(z.size(), 3u * 8u * 27u);
  // 0.27 % of a normal sample lie beyond 3 sigma: 1.7 of 648 expected.
  EXPECT_LE(outside, 5);
  EXPECT_GT(rms, 0.8);
  EXPECT_LT(rms, 1.25);
}

TEST(CalibArraySelfCal, TooFewPosesFlatPosesAndNoRotationAreRefused) {
  std::array<Eigen::Matrix3d, kN> nominal;
  std::array<Eigen::Vector3d, kN> y, r0;
  for (int s = 0; s < kN; ++s) {
    nominal[static_cast<std::size_t>(s)].setIdentity();
    r0[static_cast<std::size_t>(s)] = Eigen::Vector3d(0.01 * s, 0.0, 0.0);
  }
  AccelArrayStillCal<double> acc;
  EXPECT_EQ(acc.Begin(1, nominal.data(), kG), ArraySelfCalError::kBadArguments);
  ASSERT_EQ(acc.Begin(kN, nominal.data(), kG), ArraySelfCalError::kNone);
  for (int k = 0; k < 8; ++k) {
    for (auto& v : y) v = kG * Eigen::Vector3d(std::cos(k), std::sin(k), 0.0);  // all in one plane
    ASSERT_EQ(acc.AddPose(y.data()), ArraySelfCalError::kNone);
  }
  EXPECT_EQ(acc.Solve(), ArraySelfCalError::kTooFewPoses);
  ASSERT_EQ(acc.AddPose(y.data()), ArraySelfCalError::kNone);
  EXPECT_EQ(acc.Solve(), ArraySelfCalError::kSingular);
  y[2].x() = NAN;
  EXPECT_EQ(acc.AddPose(y.data()), ArraySelfCalError::kNonFinite);

  ArrayPositionCal<double> pos;
  ASSERT_EQ(pos.Begin(kN, r0.data()), ArraySelfCalError::kNone);
  for (int k = 0; k < 100; ++k) {
    for (auto& v : y) v = Eigen::Vector3d(0, 0, kG);
    pos.Add(y.data(), Eigen::Vector3d(0, 0, 5.0 * std::sin(0.1 * k)));  // about z only
  }
  EXPECT_EQ(pos.EndPass(), ArraySelfCalError::kSingular);
}

}  // namespace
}  // namespace tn::calib
