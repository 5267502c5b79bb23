// MagneticFieldCache: the model runs at most at the configured rate, only when the unit has moved or the
// value is old, returns exactly what EvaluateWmm2025 returns, and keeps its state on bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "math/magnetic_model.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(WmmCache, EvaluatesOnMoveAndAgeOnly) {
  tn::math::MagneticFieldCache<float> cache;
  const float lat = float(46.5 * kDeg), lon = float(7.4 * kDeg);
  auto r = cache.Update(lat, lon, 500.f, 2026.1f, 0.f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(cache.evaluations(), 1u);
  const auto direct = tn::math::EvaluateWmm2025<float>(lat, lon, 500.f, 2026.1f);
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(r->f_nt, direct->f_nt);
  // Standing still for 59 s at 1 Hz: no new evaluation.
  for (int t = 1; t < 60; ++t) ASSERT_TRUE(cache.Update(lat, lon, 500.f, 2026.1f, float(t)).ok());
  EXPECT_EQ(cache.evaluations(), 1u);
  ASSERT_TRUE(cache.Update(lat, lon, 500.f, 2026.1f, 60.f).ok());  // max age
  EXPECT_EQ(cache.evaluations(), 2u);
  // 150 m north: below the 200 m threshold. 250 m: re-evaluated at the next 1 s slot only.
  const float dlat_150 = float(150.0 / 6371000.0), dlat_250 = float(250.0 / 6371000.0);
  ASSERT_TRUE(cache.Update(lat + dlat_150, lon, 500.f, 2026.1f, 61.f).ok());
  EXPECT_EQ(cache.evaluations(), 2u);
  ASSERT_TRUE(cache.Update(lat + dlat_250, lon, 500.f, 2026.1f, 60.5f).ok());
  EXPECT_EQ(cache.evaluations(), 2u);
  ASSERT_TRUE(cache.Update(lat + dlat_250, lon, 500.f, 2026.1f, 61.0f).ok());
  EXPECT_EQ(cache.evaluations(), 3u);
  // Climbing 300 m counts as a move too.
  ASSERT_TRUE(cache.Update(lat + dlat_250, lon, 800.f, 2026.1f, 62.0f).ok());
  EXPECT_EQ(cache.evaluations(), 4u);
}

TEST(WmmCache, BadInputKeepsTheLastGoodValue) {
  tn::math::MagneticFieldCache<double> cache;
  EXPECT_FALSE(cache.Update(std::nan(""), 0.1, 0.0, 2026.0, 0.0).ok());
  EXPECT_FALSE(cache.valid());
  ASSERT_TRUE(cache.Update(0.5, 0.1, 0.0, 2026.0, 0.0).ok());
  const double f0 = cache.Update(0.5, 0.1, 0.0, 2026.0, 0.5)->f_nt;
  EXPECT_EQ(cache.Update(2.0, 0.1, 0.0, 2026.0, 5.0).error(), tn::math::MagneticError::kLatitudeOutOfRange);
  EXPECT_EQ(cache.Update(0.5, std::nan(""), 0.0, 2026.0, 5.0).error(),
            tn::math::MagneticError::kNonFiniteInput);
  EXPECT_EQ(cache.Update(1.6, 0.1, 0.0, 2026.0, 0.6).error(),
            tn::math::MagneticError::kLatitudeOutOfRange);  // not due, still checked
  EXPECT_EQ(cache.Update(0.5, 0.1, 0.0, 2026.0, INFINITY).error(), tn::math::MagneticError::kNonFiniteInput);
  EXPECT_EQ(cache.evaluations(), 1u);
  const auto r = cache.Update(0.5, 0.1, 0.0, 2026.0, 5.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->f_nt, f0);
}

}  // namespace
