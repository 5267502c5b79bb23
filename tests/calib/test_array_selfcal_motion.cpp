// The accelerometers' joint self-calibration (calib/array_selfcal.hpp: the still poses plus the motion rows,
// f_s = a_c + alpha x r_s + omega x (omega x r_s)) on an independent forward model: the MIMU4444 layout of
// tests/calib/array_selfcal_session.hpp with its generated chip errors, but only short still poses (20 of 6
// samples each: the pose means are 8 mm/s^2 noisy), then 40 s of the closed-form hand-like rotation. The
// still poses alone leave the sensors' relative scales and misalignments loose; with the motion rows every
// generated accelerometer error is recovered within 3 of the joint fit's standard errors, which are several
// times the still fit's, and the still fit alone misses the truth by more than those.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "calib/array_selfcal.hpp"
#include "tests/calib/array_selfcal_session.hpp"

namespace tn::calib {
namespace {

using namespace tn::calib::test;  // NOLINT: the generated session

constexpr int kPoses = 20;
constexpr int kShortPoseSamples = 6;

struct Errors {
  std::vector<double> est_minus_truth, std;  // every T(i, j) and b(i) of every sensor
};

Errors Collect(const AccelArrayStillCal<double>& acc, const std::vector<Chip>& chip) {
  Errors e;
  for (int s = 0; s < kN; ++s) {
    const auto& r = acc.result(s);
    const Chip& x = chip[static_cast<std::size_t>(s)];
    const Eigen::Matrix3d t = r.matrix.inverse();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        e.est_minus_truth.push_back(t(i, j) - x.ta(i, j));
        e.std.push_back(r.t_std(i, j));
      }
      e.est_minus_truth.push_back(r.bias(i) - x.ba(i));
      e.std.push_back(r.bias_std(i));
    }
  }
  return e;
}

// What one seed gives: the normalised errors of the joint fit, how many of its standard errors are under a
// third of the still fit's, how many still-fit errors exceed 3 of the joint's standard errors.
struct SeedResult {
  std::vector<double> z;
  int tighter = 0, still_misses = 0, passes = 0;
};

void RunSeed(unsigned seed, SeedResult* out) {
  std::mt19937 rng(seed);
  const std::vector<Chip> chip = MakeChips(rng);
  std::normal_distribution<double> na(0, kAccNoise), ng(0, kGyroNoise / std::sqrt(double(kN))), u(0, 1);
  auto noise = [&](std::normal_distribution<double>& d) { return Eigen::Vector3d(d(rng), d(rng), d(rng)); };
  std::array<Eigen::Matrix3d, kN> nominal;
  std::array<Eigen::Vector3d, kN> r_true;
  for (int s = 0; s < kN; ++s) {
    nominal[static_cast<std::size_t>(s)] = chip[static_cast<std::size_t>(s)].c_array_from_chip;
    r_true[static_cast<std::size_t>(s)] = chip[static_cast<std::size_t>(s)].r_m;
  }
  auto acc = std::make_unique<AccelArrayStillCal<double>>();
  ASSERT_EQ(acc->Begin(kN, nominal.data(), kG), ArraySelfCalError::kNone);
  for (int k = 0; k < kPoses; ++k) {
    const Eigen::Vector3d f = kG * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    std::array<Eigen::Vector3d, kN> y;
    for (int s = 0; s < kN; ++s) {
      const Chip& x = chip[static_cast<std::size_t>(s)];
      y[static_cast<std::size_t>(s)] = x.ta * f + x.ba + noise(na) / std::sqrt(double(kShortPoseSamples));
    }
    ASSERT_EQ(acc->AddPose(y.data()), ArraySelfCalError::kNone);
  }
  ASSERT_EQ(acc->Solve(2000), ArraySelfCalError::kNone);
  const Errors still = Collect(*acc, chip);

  // The motion: raw readings of the rigid-body model, omega as the calibrated gyros' consensus would give it.
  std::vector<std::array<Eigen::Vector3d, kN>> raw(kMotionSamples);
  std::vector<Eigen::Vector3d> omega(kMotionSamples);
  for (int k = 0; k < kMotionSamples; ++k) {
    const double t = k * kDt_s;
    const Eigen::Matrix3d w = Skew(Alpha(t)) + Skew(Omega(t)) * Skew(Omega(t));
    for (int s = 0; s < kN; ++s) {
      const Chip& x = chip[static_cast<std::size_t>(s)];
      raw[static_cast<std::size_t>(k)][static_cast<std::size_t>(s)] =
          x.ta * (Ac(t) + w * x.r_m) + x.ba + noise(na);
    }
    omega[static_cast<std::size_t>(k)] = Omega(t) + noise(ng);
  }
  double change = 1;
  for (out->passes = 0; out->passes < 20 && change > 1e-10; ++out->passes) {
    acc->BeginMotionPass(r_true.data());
    for (int k = 0; k < kMotionSamples; ++k)
      acc->AddMotion(raw[static_cast<std::size_t>(k)].data(), omega[static_cast<std::size_t>(k)]);
    ASSERT_EQ(acc->EndMotionPass(&change), ArraySelfCalError::kNone);
    if (std::getenv("SELFCAL_PRINT")) std::printf("pass %d change %g\n", out->passes, change);
  }
  EXPECT_LT(out->passes, 10);
  const Errors joint = Collect(*acc, chip);
  for (std::size_t i = 0; i < joint.std.size(); ++i) {
    out->z.push_back(joint.est_minus_truth[i] / joint.std[i]);
    out->still_misses += std::abs(still.est_minus_truth[i]) > 3 * joint.std[i] ? 1 : 0;
    out->tighter += joint.std[i] * 3 < still.std[i] ? 1 : 0;
  }
  for (int s = 0; s < kN; ++s) {  // the motion residual at the noise: the model holds
    EXPECT_LT(acc->result(s).motion_residual_rms.maxCoeff(), 1.15 * kAccNoise) << s;
    EXPECT_GT(acc->result(s).motion_residual_rms.minCoeff(), 0.8 * kAccNoise) << s;
  }
}

TEST(CalibArraySelfCalMotion, MotionRowsRecoverWhatShortStillPosesCannot) {
  int outside = 0, tighter = 0, still_misses = 0;
  double z2 = 0, worst = 0;
  std::size_t n = 0;
  for (unsigned seed : {7u, 8u, 9u}) {
    SeedResult r;
    RunSeed(seed, &r);
    if (HasFatalFailure()) return;
    for (double z : r.z) {
      outside += std::abs(z) > 3 ? 1 : 0;
      z2 += z * z;
      worst = std::max(worst, std::abs(z));
    }
    n += r.z.size();
    tighter += r.tighter;
    still_misses += r.still_misses;
    std::printf("seed %u: %d passes\n", seed, r.passes);
  }
  const double rms = std::sqrt(z2 / static_cast<double>(n));
  std::printf(
      "%zu parameters: %d beyond 3 standard errors (joint fit), normalised RMS %.3f, worst %.2f; %d with "
      "the joint standard error under 1/3 of the still fit's; the still fit off by more than 3 of the "
      "joint's on %d\n",
      n, outside, rms, worst, tighter, still_misses);
  EXPECT_EQ(n, 3u * 96u);
  EXPECT_LE(outside, 4);  // 0.27 % of a normal sample: 0.8 of 288 expected
  EXPECT_GT(rms, 0.8);
  EXPECT_LT(rms, 1.25);
  EXPECT_GT(tighter, 30);
  EXPECT_GT(still_misses, 30);
}

}  // namespace
}  // namespace tn::calib
