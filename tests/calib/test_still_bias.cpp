// Bias-only fit from still poses (calib/still_bias.hpp): poses generated here with a known bias and seeded
// white noise; the recovered bias must lie within 3 standard errors of the truth, the standard error must
// match the one the noise implies (sigma / sqrt(samples per pose x poses)), and a wandering bias must be
// refused.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "calib/fit.hpp"
#include "calib/still_bias.hpp"

namespace {

using tn::calib::FitError;
using tn::calib::FitParams;
using tn::calib::FitReport;
using tn::calib::Pose;
using tn::calib::PoseSet;

// n_poses still poses of n_samples each: raw = bias + white noise (sigma per axis) + a per-pose offset of
// standard deviation wander (a bias that moves between poses).
std::unique_ptr<PoseSet<double>> StillPoses(const Eigen::Vector3d& bias, double sigma, double wander,
                                            int n_poses, int n_samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto set = std::make_unique<PoseSet<double>>();
  for (int k = 0; k < n_poses; ++k) {
    const Eigen::Vector3d offset = wander * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
    for (int s = 0; s < n_samples; ++s) {
      const Eigen::Vector3d x = bias + offset + sigma * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
      sum += x;
      sq += x.cwiseProduct(x);
    }
    Pose<double> p;
    p.raw = sum / n_samples;
    const Eigen::Vector3d var = (sq - n_samples * p.raw.cwiseProduct(p.raw)) / (n_samples - 1);
    p.raw_std = std::sqrt(var.mean());
    p.n_samples = static_cast<std::uint32_t>(n_samples);
    p.ref_magnitude = 0.0;
    EXPECT_TRUE(set->Add(p));
  }
  return set;
}

TEST(CalibStillBias, StillPosesRecoverTheBiasWithin3StdErrors) {
  // GIVEN 12 still poses of 200 samples of a gyro with bias (0.02, -0.013, 0.0071) rad/s and 0.005 rad/s
  // noise
  const Eigen::Vector3d bias(0.02, -0.013, 0.0071);
  const double sigma = 0.005;
  const int n_poses = 12, n_samples = 200;
  for (unsigned seed : {1u, 2u, 3u}) {
    auto poses = StillPoses(bias, sigma, 0.0, n_poses, n_samples, seed);
    auto r = std::make_unique<FitReport<double>>();
    tn::calib::FitBiasFromStillPoses(*poses, FitParams<double>{}, r.get());
    ASSERT_TRUE(r->usable) << tn::calib::FitErrorText(r->error);
    EXPECT_EQ(r->parameters_determined, 3);
    EXPECT_TRUE(r->model.matrix.isIdentity(0.0));  // not estimated
    // The standard error the noise implies: sigma / sqrt(200 x 12) = 1.02e-4 rad/s; the poses' scatter
    // estimates it from 11 degrees of freedom (+-21% at one sigma).
    const double se_noise = sigma / std::sqrt(double(n_poses * n_samples));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(r->model.bias(i), bias(i), 3.0 * r->bias_std(i)) << "seed " << seed << " axis " << i;
      EXPECT_NEAR(r->bias_std(i), se_noise, 0.7 * se_noise) << "seed " << seed << " axis " << i;
    }
    EXPECT_EQ(r->noise_source, tn::calib::NoiseSource::kPoses);
    EXPECT_NEAR(r->noise_out, sigma, 0.05 * sigma);
    EXPECT_LT(r->noise_ratio, 2.0);
  }
}

TEST(CalibStillBias, WanderingBiasIsAboveTheNoiseAndTooFewPosesAreRefused) {
  // A bias that moves by 10x the noise floor between poses: not a still capture of one bias.
  auto poses = StillPoses(Eigen::Vector3d(0.01, 0.0, 0.0), 0.005, 0.0035, 12, 200, 7);
  auto r = std::make_unique<FitReport<double>>();
  tn::calib::FitBiasFromStillPoses(*poses, FitParams<double>{}, r.get());
  EXPECT_FALSE(r->usable);
  EXPECT_EQ(r->error, FitError::kAboveNoise);
  poses->Resize(1);
  tn::calib::FitBiasFromStillPoses(*poses, FitParams<double>{}, r.get());
  EXPECT_EQ(r->error, FitError::kTooFewPoses);
  EXPECT_FALSE(r->usable);
}

TEST(CalibStillBias, GyroBiasLineRecoversATemperatureDriftWithin3StdErrors) {
  // GIVEN 17 still poses from 10 to 42 C of a gyro whose bias is b(T) = b0 + b1 (T - 25 C) plus 1e-4 rad/s of
  // white scatter per pose mean, and a stored model with a scale that a still pose cannot see
  const Eigen::Vector3d b0(0.02, -0.013, 0.0071), b1(4e-4, -3e-4, 5e-4);  // rad/s, rad/s per C
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  PoseSet<double> poses;
  for (int k = 0; k < 17; ++k) {
    Pose<double> p;
    p.temp_c = 10.0 + 2.0 * k;
    p.has_temp = true;
    p.raw = b0 + b1 * (p.temp_c - 25.0) + 1e-4 * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
    p.ref_magnitude = 0.0;
    ASSERT_TRUE(poses.Add(p));
  }
  tn::calib::SensorModel<double> stored;
  stored.matrix = 1.01 * Eigen::Matrix3d::Identity();
  auto r = std::make_unique<FitReport<double>>();
  // WHEN the unit's gyro fit runs
  tn::calib::FitGyroBiasLine(poses, stored, r.get());
  // THEN the line is fitted (the span, 32 C, is over FitParams::min_temp_span_c) and recovered: the bias at
  // the mean pose temperature (26 C) and the slope within 3 of their standard errors, which match the closed
  // form of a straight-line fit (sigma sqrt(1/n + xm^2/Sxx), sigma / sqrt(Sxx)) within the scatter's own
  // spread
  ASSERT_TRUE(r->usable) << tn::calib::FitErrorText(r->error);
  ASSERT_TRUE(r->temperature_fitted);
  EXPECT_DOUBLE_EQ(r->model.t_cal_c, 26.0);
  EXPECT_TRUE(r->model.matrix.isApprox(stored.matrix));  // kept from the stored model
  const double sxx = 1632.0;                             // sum of (T_k - 26)^2 for T = 10, 12, ..., 42
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r->model.bias(i), b0(i) + b1(i) * (26.0 - 25.0), 3.0 * r->bias_std(i)) << "axis " << i;
    EXPECT_NEAR(r->model.bias_drift_per_c(i), b1(i), 3.0 * r->bias_drift_std(i)) << "axis " << i;
    EXPECT_NEAR(r->bias_drift_std(i), 1e-4 / std::sqrt(sxx), 0.5 * 1e-4 / std::sqrt(sxx)) << "axis " << i;
  }
  // Pose means scattering over 0.01 rad/s (one pose 0.17 rad/s off the line): the unit was not still.
  Pose<double> moved = poses.at(8);
  moved.raw += Eigen::Vector3d(0.1, -0.1, 0.1);
  PoseSet<double> bad;
  for (int k = 0; k < 17; ++k) ASSERT_TRUE(bad.Add(k == 8 ? moved : poses.at(k)));
  tn::calib::FitGyroBiasLine(bad, stored, r.get());
  EXPECT_EQ(r->error, FitError::kResidualTooLarge);
  EXPECT_FALSE(r->usable);
}

}  // namespace
