// math::Wrap360Deg (math/numeric.hpp), the one heading wrap of NMEA, MAVLink, ATT and the navigation CSV:
// closed-form values at the edges of [0, 360), on both sides of north, and what a non-finite input gives.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "math/numeric.hpp"

namespace {

template <typename T>
void ExpectWraps() {
  const struct {
    T in_deg, want_deg;
  } kTable[] = {
      {T(0), T(0)},    {T(360), T(0)},    {T(720), T(0)},       {T(-360), T(0)},
      {T(90), T(90)},  {T(-90), T(270)},  {T(-180), T(180)},    {T(180), T(180)},
      {T(450), T(90)}, {T(-450), T(270)}, {T(359.5), T(359.5)}, {T(-0.5), T(359.5)},
  };
  for (const auto& row : kTable) EXPECT_EQ(tn::math::Wrap360Deg(row.in_deg), row.want_deg) << row.in_deg;
  // A heading a hair west of north rounds to 360 when 360 is added: it is north, 0, never 360.
  const T tiny = std::numeric_limits<T>::epsilon();
  EXPECT_EQ(tn::math::Wrap360Deg(-tiny), T(0));
  EXPECT_LT(tn::math::Wrap360Deg(-T(1e-3)), T(360));
  EXPECT_EQ(tn::math::Wrap360Deg(T(-0.0)), T(0));
  EXPECT_TRUE(std::isnan(tn::math::Wrap360Deg(std::numeric_limits<T>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(tn::math::Wrap360Deg(std::numeric_limits<T>::infinity())));
  EXPECT_TRUE(std::isnan(tn::math::Wrap360Deg(-std::numeric_limits<T>::infinity())));
}

TEST(Wrap360Deg, FloatEdgesAndNonFinite) { ExpectWraps<float>(); }
TEST(Wrap360Deg, DoubleEdgesAndNonFinite) { ExpectWraps<double>(); }

}  // namespace
