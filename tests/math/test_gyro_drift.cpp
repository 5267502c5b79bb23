// In-mission gyro drift estimator (math/gyro_drift.hpp) on closed-form sensor streams: a known bias (and bias
// drift with temperature) under LISY300-like white noise (0.017 rad/s per 200 Hz sample, i.e. about
// 0.1 deg/s/sqrt(Hz) over the 88 Hz bandwidth), the Earth rate as the still reference, steady turns with the
// true rate as reference, and the cases that must not be learned: manoeuvres, a slow rotation "at rest",
// a wrong reference, NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "math/gyro_drift.hpp"

namespace {

using tn::math::GyroDriftEstimator;
using tn::math::RateReference;
using Vec3d = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;

constexpr double kG = 9.80665;
constexpr double kGyroNoise = 0.017;  // rad/s per sample
constexpr double kAccelNoise = 0.03;  // m/s^2 per axis (decoded array specific force)
constexpr double kEarthRate = 7.292115e-5;

struct Stream {
  std::mt19937 rng{42};
  std::normal_distribution<double> n{0.0, 1.0};
  Vec3d Noise(double s) { return Vec3d(n(rng), n(rng), n(rng)) * s; }
};

// The Earth rate in body axes for a level unit heading north at 52 deg N (FRD): (cos lat, 0, -sin lat) *
// w_ie.
Vec3d EarthRateBody() {
  const double lat = 52.0 * M_PI / 180.0;
  return Vec3d(std::cos(lat), 0.0, -std::sin(lat)) * kEarthRate;
}

void Feed(GyroDriftEstimator<float>& e, Stream& s, int samples, const Vec3d& true_rate, const Vec3d& bias,
          RateReference ref, const Vec3d& ref_rate, const Vec3d& f, double temp_c) {
  for (int i = 0; i < samples; ++i) {
    const Vec3d w = true_rate + bias + s.Noise(kGyroNoise);
    const Vec3d fs = f + s.Noise(kAccelNoise);
    e.Add(w.cast<float>(), ref, ref_rate.cast<float>(), fs.cast<float>(), static_cast<float>(temp_c));
  }
}

TEST(GyroDrift, StandingStillRecoversTheBiasWithinNoise) {
  GyroDriftEstimator<float> e;
  Stream s;
  const Vec3d bias(0.012, -0.021, 0.0047);
  EXPECT_FALSE(e.valid());
  EXPECT_EQ(e.Bias(25.0f), Vec3f::Zero());
  Feed(e, s, 200 * 30, EarthRateBody(), bias, RateReference::kStill, EarthRateBody(), Vec3d(0, 0, -kG), 25.0);
  ASSERT_TRUE(e.valid());
  EXPECT_EQ(e.windows_used(), 29u);  // the first window of a still run only arms the steadiness check
  EXPECT_EQ(e.windows_rejected(), 0u);
  // Running mean of 29 windows of 200 samples: sigma = 0.017 / sqrt(5800) = 2.2e-4 rad/s per axis.
  const double sigma = kGyroNoise / std::sqrt(29.0 * 200.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.Bias(25.0f)(i), bias(i), 4.0 * sigma) << i;
  EXPECT_FALSE(e.temperature_model());
}

TEST(GyroDrift, WarmingUnitGivesTheBiasDriftLine) {
  // b(T) = b25 + b1 (T - 25), the plate warming 20 -> 35 C over 15 minutes of standing still.
  GyroDriftEstimator<float> e;
  Stream s;
  const Vec3d b25(0.012, -0.021, 0.0047), b1(2e-4, -1.5e-4, 1e-4);
  for (int w = 0; w < 900; ++w) {
    const double t = 20.0 + 15.0 * w / 900.0;
    Feed(e, s, 200, Vec3d::Zero(), b25 + b1 * (t - 25.0), RateReference::kStill, Vec3d::Zero(),
         Vec3d(0, 0, -kG), t);
  }
  ASSERT_TRUE(e.temperature_model());
  // Each 1 C bin holds a running mean of its last 30 windows (sigma ~2.2e-4 rad/s); 15 bins over 15 C give
  // the slope to ~1.3e-5 rad/s/C.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.bias_drift_per_c()(i), b1(i), 5e-5) << i;
  for (const double t : {21.0, 27.5, 34.0}) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(e.Bias(static_cast<float>(t))(i), b25(i) + b1(i) * (t - 25.0), 4e-4)
          << t << " C axis " << i;
    }
  }
  // Far outside the span the line is clamped at the span + 5 C (no wild extrapolation).
  EXPECT_EQ(e.Bias(80.0f), e.Bias(40.0f + 0.5f));
}

TEST(GyroDrift, SteadyTurnWithTheGpsRateAsReference) {
  GyroDriftEstimator<float> e;
  Stream s;
  const Vec3d bias(-0.008, 0.015, 0.011);
  const Vec3d turn(0.0, 0.009, 0.098);  // steady banked turn, body axes
  Feed(e, s, 200 * 20, turn, bias, RateReference::kSteady, turn, Vec3d(0.0, 0.98, -kG), 25.0);
  ASSERT_TRUE(e.valid());
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(e.Bias(25.0f)(i), bias(i), 4.0 * kGyroNoise / std::sqrt(19.0 * 200.0));
}

TEST(GyroDrift, ManoeuvresSlowRotationsAndWrongReferencesAreNotLearned) {
  GyroDriftEstimator<float> e;
  Stream s;
  const Vec3d bias(0.012, -0.021, 0.0047);
  Feed(e, s, 200 * 10, Vec3d::Zero(), bias, RateReference::kStill, Vec3d::Zero(), Vec3d(0, 0, -kG), 25.0);
  const Vec3f before = e.Bias(25.0f);
  const std::uint32_t used = e.windows_used();

  // Manoeuvring (no reference): ignored.
  Feed(e, s, 200 * 10, Vec3d(0.3, -0.2, 0.5), bias, RateReference::kNone, Vec3d::Zero(), Vec3d(2, 1, -kG),
       25.0);
  EXPECT_EQ(e.windows_used(), used);

  // "Still" but rotating slowly about x at 0.04 rad/s: the gravity vector turns in the body, the
  // accelerometers see it, the windows are refused.
  const std::uint32_t rejected0 = e.windows_rejected();
  for (int i = 0; i < 200 * 10; ++i) {
    const double a = 0.04 * i / 200.0;
    const Vec3d f(0.0, -kG * std::sin(a), -kG * std::cos(a));
    const Vec3d w = Vec3d(0.04, 0, 0) + bias + s.Noise(kGyroNoise);
    e.Add(w.cast<float>(), RateReference::kStill, Vec3f::Zero(), (f + s.Noise(kAccelNoise)).cast<float>(),
          25.0f);
  }
  EXPECT_EQ(e.windows_used(), used);
  EXPECT_GE(e.windows_rejected(), rejected0 + 9);

  // An unsteady rate under a "steady" label (a roll oscillation, 0.07 rad/s at 8 s period): consecutive
  // windows disagree, nothing is learned.
  for (int i = 0; i < 200 * 16; ++i) {
    const double t = i / 200.0;
    const Vec3d w = Vec3d(0.07 * std::sin(2 * M_PI * t / 8.0), 0, 0) + bias + s.Noise(kGyroNoise);
    e.Add(w.cast<float>(), RateReference::kSteady, Vec3f::Zero(), Vec3f(0.0f, 0.0f, -9.80665f), 25.0f);
  }
  EXPECT_LE(e.windows_used(),
            used + 2u);  // only the windows near the extremes, where the rate barely changes,
  EXPECT_LT((e.Bias(25.0f) - before).cwiseAbs().maxCoeff(), 0.01f);  // and then within the gate

  // A steady turn with a wrong reference (the caller says 0, the unit turns at 0.05 rad/s): outside the gate.
  const std::uint32_t used2 = e.windows_used();
  Feed(e, s, 200 * 10, Vec3d(0, 0, 0.05), bias, RateReference::kSteady, Vec3d::Zero(), Vec3d(0, 0, -kG),
       25.0);
  EXPECT_EQ(e.windows_used(), used2);

  // NaN samples are counted and end the window; the estimate stays.
  const Vec3f b_now = e.Bias(25.0f);
  e.Add(Vec3f(NAN, 0, 0), RateReference::kStill, Vec3f::Zero(), Vec3f(0, 0, -9.8f), 25.0f);
  e.Add(Vec3f::Zero(), RateReference::kStill, Vec3f::Zero(), Vec3f(0, NAN, 0), 25.0f);
  EXPECT_EQ(e.samples_rejected(), 2u);
  EXPECT_EQ(e.Bias(25.0f), b_now);
}

TEST(GyroDrift, EarthRateTakenOutAfterTheAlignment) {
  // Before the alignment the Earth rate is not known in body axes: windows are learned against zero and
  // corrected once it is. Noise-free, so the result is exact to float rounding.
  GyroDriftEstimator<float> e;
  const Vec3d bias(0.012, -0.021, 0.0047);
  for (int i = 0; i < 200 * 12; ++i) {
    e.Add((EarthRateBody() + bias).cast<float>(), RateReference::kStill, Vec3f::Zero(),
          Vec3f(0, 0, -9.80665f), 25.0f);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.Bias(25.0f)(i), bias(i) + EarthRateBody()(i), 1e-7) << i;
  e.CorrectReference(EarthRateBody().cast<float>());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.Bias(25.0f)(i), bias(i), 1e-7) << i;
}

TEST(GyroDrift, NoThermometerStillWorksWithoutTemperatureTerms) {
  GyroDriftEstimator<float> e;
  Stream s;
  const Vec3d bias(0.004, 0.006, -0.009);
  Feed(e, s, 200 * 12, Vec3d::Zero(), bias, RateReference::kStill, Vec3d::Zero(), Vec3d(0, 0, -kG), NAN);
  ASSERT_TRUE(e.valid());
  EXPECT_FALSE(e.temperature_model());
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(e.Bias(NAN)(i), bias(i), 4.0 * kGyroNoise / std::sqrt(11.0 * 200.0));
  EXPECT_EQ(e.Bias(30.0f), e.Bias(NAN));
}

}  // namespace
