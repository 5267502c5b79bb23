// Strapdown::ApplyCorrection (the estimator's in-place correction) and the float compensated position sum.
#include <gtest/gtest.h>

#include <cmath>

#include "math/geodesy.hpp"
#include "math/strapdown.hpp"

namespace {

using tn::math::Quat;
using tn::math::Strapdown;
using tn::math::StrapdownStatus;
using tn::math::Vec3;

// GIVEN a float strapdown at 40 deg latitude WHEN 100 corrections of 1 cm north and 2 cm east are applied
// (each far below the 0.4 m spacing of float latitudes) THEN the compensated position moved by 1 m and 2 m,
// as the meridian and prime-vertical radii (GeographicLib-checked in test_geodesy) say.
TEST(StrapdownCorrection, FloatCompensatedSumKeepsCentimetres) {
  Strapdown<float> nav;
  const double lat0 = 0.6981317, lon0 = 0.2;
  ASSERT_EQ(nav.Init({static_cast<float>(lat0), static_cast<float>(lon0), 100.0f}, Vec3<float>::Zero(),
                     Quat<float>::Identity()),
            StrapdownStatus::kOk);
  const double lat_start = nav.lat_rad_precise(), lon_start = nav.lon_rad_precise();
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(nav.ApplyCorrection(Vec3<float>(0.01f, 0.02f, 0.0f), Vec3<float>::Zero(), Vec3<float>::Zero()),
              StrapdownStatus::kOk);
  }
  const double rm = tn::math::MeridianRadius_m<double>(lat_start) + 100.0;
  const double rn = tn::math::PrimeVerticalRadius_m<double>(lat_start) + 100.0;
  EXPECT_NEAR((nav.lat_rad_precise() - lat_start) * rm, 1.0, 0.02);
  EXPECT_NEAR((nav.lon_rad_precise() - lon_start) * rn * std::cos(lat_start), 2.0, 0.02);
  EXPECT_NEAR((static_cast<double>(nav.lat_rad()) - lat_start) * rm, 1.0, 0.5);  // float: within its spacing
}

// Velocity and attitude corrections: v += dv, q <- exp(dtheta) q; the mechanization keeps its state
// otherwise.
TEST(StrapdownCorrection, VelocityAndAttitude) {
  Strapdown<double> nav;
  ASSERT_EQ(nav.Init({0.5, 0.1, 10.0}, Vec3<double>(1, 2, 3), Quat<double>::Identity()),
            StrapdownStatus::kOk);
  ASSERT_EQ(nav.ApplyCorrection(Vec3<double>::Zero(), Vec3<double>(0.5, -1, 0.25), Vec3<double>(0, 0, 0.1)),
            StrapdownStatus::kOk);
  EXPECT_NEAR(nav.vel_ned_mps().x(), 1.5, 1e-12);
  EXPECT_NEAR(nav.vel_ned_mps().y(), 1.0, 1e-12);
  EXPECT_NEAR(nav.vel_ned_mps().z(), 3.25, 1e-12);
  EXPECT_NEAR(tn::math::EulerFromQuat<double>(nav.q_ned_from_body()).yaw_rad, 0.1, 1e-12);
  const double nan = std::nan("");
  EXPECT_EQ(nav.ApplyCorrection(Vec3<double>(nan, 0, 0), Vec3<double>::Zero(), Vec3<double>::Zero()),
            StrapdownStatus::kNonFinite);
  EXPECT_NEAR(nav.vel_ned_mps().x(), 1.5, 1e-12);
  Strapdown<double> fresh;
  EXPECT_EQ(fresh.ApplyCorrection(Vec3<double>::Zero(), Vec3<double>::Zero(), Vec3<double>::Zero()),
            StrapdownStatus::kNotInitialized);
}

}  // namespace
