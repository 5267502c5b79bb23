// Gyro-array self-calibration without a turntable (calib/gyro_array_selfcal.hpp) on an independent forward
// model: eight gyros on one rigid board (MIMU4444-like: MPU-9150 at +-2000 deg/s, 16.4 counts per deg/s,
// 62.5 Hz), each with its own bias, scale error and misalignment; 20 still poses then a hand-rotation-like
// motion (three incommensurate sines per axis up to ~20 rad/s); the estimate recovers every gyro's errors, in
// the consensus gauge, within 3 of its standard errors, and its residual sits at the noise.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "calib/gyro_array_selfcal.hpp"

namespace tn::calib {
namespace {

constexpr int kGyros = 8;
constexpr double kCountsPerRadps = 16.4 * 180.0 / M_PI;  // MPU-9150 at +-2000 deg/s
constexpr double kNoiseCounts = 3.0;                     // per sample per axis
constexpr double kDt_s = 1.0 / 62.5;

struct TruthGyro {
  Eigen::Matrix3d t;  // raw per rad/s: raw = t omega + bias + noise
  Eigen::Vector3d bias;
};

std::vector<TruthGyro> MakeGyros(std::mt19937& rng) {
  std::uniform_real_distribution<double> scale(-0.01, 0.01), mis(-0.5 * M_PI / 180, 0.5 * M_PI / 180),
      bias(-50, 50);
  std::vector<TruthGyro> g(kGyros);
  for (auto& x : g) {
    const Eigen::Matrix3d k =
        (Eigen::Vector3d::Ones() + Eigen::Vector3d(scale(rng), scale(rng), scale(rng))).asDiagonal();
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();  // non-orthogonal axes: small off-diagonal terms
    m(0, 1) = mis(rng);
    m(0, 2) = mis(rng);
    m(1, 0) = mis(rng);
    m(1, 2) = mis(rng);
    m(2, 0) = mis(rng);
    m(2, 1) = mis(rng);
    x.t = kCountsPerRadps * k * m;
    x.bias = Eigen::Vector3d(bias(rng), bias(rng), bias(rng));
  }
  return g;
}

// Angular rate of the session at sample k: 20 still poses of 1 s (omega = 0; the turns between them are left
// out), then 100 s of motion.
Eigen::Vector3d Omega(int k) {
  const int still = 20 * 62;
  if (k < still) return Eigen::Vector3d::Zero();
  const double t = (k - still) * kDt_s;
  return Eigen::Vector3d(12 * std::sin(1.3 * t) + 6 * std::sin(4.1 * t + 0.3),
                         10 * std::sin(1.7 * t + 1.0) + 7 * std::sin(3.3 * t),
                         11 * std::sin(0.9 * t + 2.0) + 5 * std::sin(5.2 * t + 0.7));
}

TEST(CalibGyroArraySelfCal, RecoversGeneratedErrorsWithinThreeStandardErrors) {
  std::mt19937 rng(2021);
  const std::vector<TruthGyro> truth = MakeGyros(rng);
  const int n_samples = 20 * 62 + static_cast<int>(100 / kDt_s);
  // The capture, kept here so every pass reads the same samples (the tool streams its file instead).
  std::normal_distribution<double> noise(0.0, kNoiseCounts);
  std::vector<std::array<Eigen::Vector3d, kGyros>> raw(static_cast<std::size_t>(n_samples));
  for (int k = 0; k < n_samples; ++k) {
    const Eigen::Vector3d w = Omega(k);
    for (int s = 0; s < kGyros; ++s)
      raw[static_cast<std::size_t>(k)][static_cast<std::size_t>(s)] =
          truth[static_cast<std::size_t>(s)].t * w + truth[static_cast<std::size_t>(s)].bias +
          Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  // Nominal matrices (datasheet scale, axes as mounted) and zero first biases.
  std::array<Eigen::Matrix3d, kGyros> nominal;
  std::array<Eigen::Vector3d, kGyros> bias0;
  for (int s = 0; s < kGyros; ++s) {
    nominal[static_cast<std::size_t>(s)] = Eigen::Matrix3d::Identity() / kCountsPerRadps;
    bias0[static_cast<std::size_t>(s)] = Eigen::Vector3d::Zero();
  }
  GyroArraySelfCal<double> cal;
  ASSERT_EQ(cal.Begin(kGyros, nominal.data(), bias0.data()), GyroArrayError::kNone);
  double change = 1, bias_change = 1;
  for (int pass = 0; pass < 100 && (change > 1e-10 || bias_change > 1e-4); ++pass) {
    for (std::size_t k = 0; k < raw.size(); ++k) cal.Add(raw[k].data(), k < 20 * 62);
    ASSERT_EQ(cal.EndPass(&change, &bias_change), GyroArrayError::kNone);
  }
  EXPECT_LT(change, 1e-10);
  EXPECT_LT(bias_change, 1e-4);
  std::printf("passes %d\n", cal.passes());

  // The truth in the estimate's gauge: mean T = mean nominal T (= kCountsPerRadps I).
  Eigen::Matrix3d t_mean = Eigen::Matrix3d::Zero();
  for (const auto& g : truth) t_mean += g.t / kGyros;
  const Eigen::Matrix3d gauge = t_mean.inverse() * kCountsPerRadps;
  int checked = 0;
  double worst_sigmas = 0, worst_scale_pct = 0;
  for (int s = 0; s < kGyros; ++s) {
    const GyroArrayResult<double>& r = cal.result(s);
    const Eigen::Matrix3d t_true = truth[static_cast<std::size_t>(s)].t * gauge;
    const Eigen::Matrix3d t_est = r.matrix.inverse();
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(r.bias(i) - truth[static_cast<std::size_t>(s)].bias(i)), 3 * r.bias_std(i))
          << s << i;
      worst_sigmas = std::max(
          worst_sigmas, std::abs(r.bias(i) - truth[static_cast<std::size_t>(s)].bias(i)) / r.bias_std(i));
      worst_scale_pct = std::max(worst_scale_pct, 100 * std::abs(t_est(i, i) / t_true(i, i) - 1));
      for (int j = 0; j < 3; ++j) {
        EXPECT_LT(std::abs(t_est(i, j) - t_true(i, j)), 3 * r.t_std(i, j)) << s << " T " << i << j;
        worst_sigmas = std::max(worst_sigmas, std::abs(t_est(i, j) - t_true(i, j)) / r.t_std(i, j));
        ++checked;
      }
      EXPECT_GT(r.t_std(i, i), 0);
    }
    // Verdict against the noise: the residual is the noise (ratio ~1), not the uncalibrated errors.
    const double ratio = GyroArrayNoiseRatio(r, kNoiseCounts, kGyros);
    EXPECT_GT(ratio, 0.9) << s;
    EXPECT_LT(ratio, 1.1) << s;
  }
  EXPECT_EQ(checked, 72);
  std::printf("worst error %.2f standard errors; worst scale error after calibration %.4f %%\n", worst_sigmas,
              worst_scale_pct);
  // Before calibration the nominal scale is off by up to 1 % (the generated errors).
  EXPECT_LT(worst_scale_pct, 0.01);
}

// A gyro that does not follow the consensus (one axis reading 5 % low only above 10 rad/s: a saturating chip)
// fails the verdict; a motion about one axis only cannot calibrate the others (kNoRotation).
TEST(CalibGyroArraySelfCal, VerdictAndDegenerateMotion) {
  std::mt19937 rng(5);
  const std::vector<TruthGyro> truth = MakeGyros(rng);
  std::normal_distribution<double> noise(0.0, kNoiseCounts);
  std::array<Eigen::Matrix3d, kGyros> nominal;
  std::array<Eigen::Vector3d, kGyros> bias0{};
  for (auto& m : nominal) m = Eigen::Matrix3d::Identity() / kCountsPerRadps;
  for (auto& b : bias0) b.setZero();
  auto run = [&](bool one_axis, bool saturate, GyroArraySelfCal<double>* cal) {
    EXPECT_EQ(cal->Begin(kGyros, nominal.data(), bias0.data()), GyroArrayError::kNone);
    GyroArrayError e = GyroArrayError::kNone;
    for (int pass = 0; pass < 40 && e == GyroArrayError::kNone; ++pass) {
      std::mt19937 r2(9);
      for (int k = 0; k < 4000; ++k) {
        Eigen::Vector3d w = Omega(k + 20 * 62 - 500);  // 500 still samples, then the motion
        if (one_axis) w = Eigen::Vector3d(0, 0, w.z());
        std::array<Eigen::Vector3d, kGyros> raw;
        for (int s = 0; s < kGyros; ++s) {
          Eigen::Vector3d x =
              truth[static_cast<std::size_t>(s)].t * w + truth[static_cast<std::size_t>(s)].bias;
          if (saturate && s == 3 && std::abs(w.x()) > 10) x.x() -= 0.05 * (truth[3].t * w).x();
          std::normal_distribution<double> nd(0.0, kNoiseCounts);
          raw[static_cast<std::size_t>(s)] = x + Eigen::Vector3d(nd(r2), nd(r2), nd(r2));
        }
        cal->Add(raw.data(), k < 500);
      }
      e = cal->EndPass();
    }
    return e;
  };
  GyroArraySelfCal<double> sat;
  ASSERT_EQ(run(false, true, &sat), GyroArrayError::kNone);
  std::printf("saturating gyro: noise ratio %.1f (others %.2f)\n",
              GyroArrayNoiseRatio(sat.result(3), kNoiseCounts, kGyros),
              GyroArrayNoiseRatio(sat.result(0), kNoiseCounts, kGyros));
  EXPECT_GT(GyroArrayNoiseRatio(sat.result(3), kNoiseCounts, kGyros), 3.0);
  GyroArraySelfCal<double> flat;
  EXPECT_EQ(run(true, false, &flat), GyroArrayError::kNoRotation);
  GyroArraySelfCal<double> bad;
  EXPECT_EQ(bad.Begin(1, nominal.data(), bias0.data()), GyroArrayError::kBadArguments);
}

}  // namespace
}  // namespace tn::calib

// The unit's precision compiles too (float, fixed size, no heap).
template class tn::calib::GyroArraySelfCal<float, 8>;
