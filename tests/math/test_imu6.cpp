// Tests of the 6DOF IMU combination (math/imu6.hpp): three single-axis gyros with arbitrary sensitive axes,
// an accelerometer triad with a mounting rotation, and gyros beside the accelerometer array. Readings come
// from the definition of each sensor written out in the test (a single-axis gyro reads s . omega; a rotated
// triad reads C^T f), and attitudes from Eigen's AngleAxis.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "math/imu6.hpp"

namespace {

using tn::math::GyroArrayImu;
using tn::math::GyroArrayParams;
using tn::math::Imu6;
using tn::math::Imu6Error;
using Vec3d = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3d = Eigen::Matrix3d;

Vec3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(Imu6, OrthogonalAxesPassRatesThrough) {
  auto imu = Imu6<double>::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()});
  ASSERT_TRUE(imu.ok());
  auto s = imu->Combine(Vec3d(0.1, -0.2, -9.8), Vec3d(1.0, -2.0, 3.0));
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->omega_body_radps, Vec3d(1.0, -2.0, 3.0));
  EXPECT_EQ(s->specific_force_body_mps2, Vec3d(0.1, -0.2, -9.8));
}

// Axes in a different order and sign: gyro 1 senses -z, gyro 2 senses +x, gyro 3 senses -y (by hand).
TEST(Imu6, PermutedAndFlippedAxes) {
  auto imu = Imu6<double>::Create({-Vec3d::UnitZ(), Vec3d::UnitX(), -Vec3d::UnitY()});
  ASSERT_TRUE(imu.ok());
  auto w = imu->Rate(Vec3d(-3.0, 1.0, 2.0));  // omega = (1, -2, 3): readings -3, 1, 2
  ASSERT_TRUE(w.ok());
  EXPECT_LT((*w - Vec3d(1.0, -2.0, 3.0)).norm(), 1e-15);
}

// The skewed "cube-corner" layout: three axes 54.74 deg from the vertical, 120 deg apart in azimuth.
TEST(Imu6, SkewedAxesAndScaleFactors) {
  const double el = std::asin(1.0 / std::sqrt(3.0));
  std::array<Vec3d, 3> axes;
  for (int k = 0; k < 3; ++k) {
    const double az = 2.0 * M_PI * k / 3.0;
    axes[static_cast<size_t>(k)] =
        Vec3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
  }
  axes[1] *= 1.05;  // a gyro 5% too sensitive: its axis vector carries the scale factor
  auto imu = Imu6<double>::Create(axes);
  ASSERT_TRUE(imu.ok());
  std::mt19937 rng(1);
  for (int t = 0; t < 1000; ++t) {
    const Vec3d w = RandomUnit(rng) * 12.0 * (t / 1000.0);
    const Vec3d g(axes[0].dot(w), axes[1].dot(w), axes[2].dot(w));
    auto r = imu->Rate(g);
    ASSERT_TRUE(r.ok());
    ASSERT_LT((*r - w).norm(), 1e-13);
  }
}

TEST(Imu6, RandomAxesFloatRoundTrip) {
  std::mt19937 rng(9);
  int tried = 0;
  for (int t = 0; t < 2000; ++t) {
    std::array<Vec3d, 3> axes = {RandomUnit(rng), RandomUnit(rng), RandomUnit(rng)};
    Mat3d S;
    for (int k = 0; k < 3; ++k) S.row(k) = axes[static_cast<size_t>(k)].transpose();
    Eigen::SelfAdjointEigenSolver<Mat3d> es(S * S.transpose());  // singular values^2, ascending
    const double cond = std::sqrt(es.eigenvalues()(2) / std::max(es.eigenvalues()(0), 1e-300));
    std::array<Vec3f, 3> af = {axes[0].cast<float>(), axes[1].cast<float>(), axes[2].cast<float>()};
    auto imu = Imu6<float>::Create(af);
    if (cond > 1e3 * 0.999) continue;  // borderline cases: the decoder's own threshold decides
    ASSERT_TRUE(imu.ok()) << cond;
    ++tried;
    const Vec3d w = RandomUnit(rng) * 12.566;  // 720 deg/s
    const Vec3d g(axes[0].dot(w), axes[1].dot(w), axes[2].dot(w));
    auto r = imu->Rate(g.cast<float>());
    ASSERT_TRUE(r.ok());
    // float rounding of the readings and of S^-1: about cond * 1e-7 relative
    ASSERT_LT((r->cast<double>() - w).norm() / w.norm(), 4e-7 * cond) << cond;
  }
  EXPECT_GT(tried, 1900);
}

TEST(Imu6, AccelerometerMountingRotation) {
  const Mat3d C =
      (Eigen::AngleAxisd(0.3, Vec3d::UnitZ()) * Eigen::AngleAxisd(-1.2, Vec3d(1, 1, 0).normalized()))
          .toRotationMatrix();
  auto imu = Imu6<double>::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()}, &C);
  ASSERT_TRUE(imu.ok());
  const Vec3d f_body(0.5, -1.0, -9.80665);
  auto s = imu->Combine(C.transpose() * f_body, Vec3d::Zero());
  ASSERT_TRUE(s.ok());
  EXPECT_LT((s->specific_force_body_mps2 - f_body).norm(), 1e-14);
}

TEST(Imu6, RejectsDegenerateAxesAndBadInput) {
  using I = Imu6<double>;
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d(1, 1, 0)}).error(), Imu6Error::kDegenerateAxes);
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d::UnitX(), Vec3d::UnitZ()}).error(), Imu6Error::kDegenerateAxes);
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d(1, 1, 1e-5).normalized()}).error(),
            Imu6Error::kDegenerateAxes);
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d::Zero(), Vec3d::UnitZ()}).error(), Imu6Error::kZeroAxis);
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d(std::nan(""), 0, 0), Vec3d::UnitZ()}).error(),
            Imu6Error::kNonFiniteConfig);
  Mat3d refl = Mat3d::Identity();
  refl(2, 2) = -1;
  EXPECT_EQ(I::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()}, &refl).error(),
            Imu6Error::kBadRotation);
  auto imu = I::Create({Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()});
  ASSERT_TRUE(imu.ok());
  EXPECT_EQ(imu->Rate(Vec3d(0, std::nan(""), 0)).error(), Imu6Error::kNonFiniteInput);
  EXPECT_EQ(imu->Combine(Vec3d(0, 0, std::numeric_limits<double>::infinity()), Vec3d::Zero()).error(),
            Imu6Error::kNonFiniteInput);
  EXPECT_NE(tn::math::Imu6ErrorText(Imu6Error::kDegenerateAxes), nullptr);
}

// --- Gyros beside the accelerometer array ------------------------------------------------------------------
// Array readings from the rigid-body definition: each sensor point x_i = p + C r_i, its acceleration
// differentiated in closed form for a constant-rate spin about a fixed axis n (C = AngleAxis(w t, n)):
// d^2/dt^2 (C r) = C (w^2 [n]x^2 r), i.e. -w^2 times the part of r perpendicular to n, in body axes.
std::array<Vec3d, 4> SpinReadings(const std::array<Vec3d, 4>& r, const Vec3d& n, double w) {
  std::array<Vec3d, 4> f;
  for (size_t i = 0; i < 4; ++i) {
    const Vec3d perp = r[i] - n * n.dot(r[i]);
    f[i] = Vec3d(0, 0, -9.80665) - w * w * perp;
  }
  return f;
}

TEST(GyroArrayImu, BothRatesSideBySide) {
  const auto r = tn::math::CubeArrayPositions<double>(0.1);
  const std::array<Vec3d, 3> axes = {Vec3d(1, 0.1, 0).normalized(), Vec3d(0, 1, -0.2).normalized(),
                                     Vec3d(0.1, 0.1, 1).normalized()};
  auto gyros = Imu6<double>::Create(axes);
  auto array = tn::math::AccelArrayDecoder<double, 4>::Create(r);
  ASSERT_TRUE(gyros.ok() && array.ok());
  const Vec3d n = Vec3d(1, -2, 0.5).normalized();
  const double w = 8.0;
  const Vec3d omega = n * w;
  const Vec3d g(axes[0].dot(omega), axes[1].dot(omega), axes[2].dot(omega));

  // Independent: the array starts with no knowledge of the spin (prior at rest, no alpha): its sign is a
  // guess and it says so; the gyros know.
  GyroArrayImu<double, 4> indep(*gyros, *array);
  auto s = indep.Update(SpinReadings(r, n, w), g, 0.005);
  ASSERT_TRUE(s.ok());
  EXPECT_LT((s->omega_gyro_radps - omega).norm(), 1e-12);
  EXPECT_LT(std::abs(s->omega_array_radps.norm() - w), 1e-9);
  EXPECT_LT(std::abs(std::abs(s->omega_array_radps.dot(n)) - w), 1e-9);  // right axis, either sign
  EXPECT_FALSE(s->omega_array_resolved[0] || s->omega_array_resolved[1] || s->omega_array_resolved[2]);
  EXPECT_LT(s->alpha_array_radps2.norm(), 1e-9);

  // Sign borrowed from the gyros: both agree, signs resolved.
  GyroArrayParams p;
  p.array_sign_from_gyro = true;
  GyroArrayImu<double, 4> seeded(*gyros, *array, p);
  for (int k = 0; k < 3; ++k) {
    auto s2 = seeded.Update(SpinReadings(r, n, w), g, 0.005);
    ASSERT_TRUE(s2.ok());
    EXPECT_LT((s2->omega_array_radps - omega).norm(), 1e-9);
    EXPECT_LT(s2->omega_gyro_minus_array_radps.norm(), 1e-9);
    EXPECT_TRUE(s2->omega_array_resolved[0] && s2->omega_array_resolved[1] && s2->omega_array_resolved[2]);
  }
}

TEST(GyroArrayImu, RejectedSampleChangesNothing) {
  auto gyros = Imu6<float>::Create({Vec3f::UnitX(), Vec3f::UnitY(), Vec3f::UnitZ()});
  auto array = tn::math::AccelArrayDecoder<float, 4>::Create(tn::math::CubeArrayPositions<float>(0.1f));
  ASSERT_TRUE(gyros.ok() && array.ok());
  GyroArrayImu<float, 4> imu(*gyros, *array);
  imu.array().Reset(Vec3f(1, 2, 3));
  std::array<Vec3f, 4> f;
  for (auto& v : f) v = Vec3f(0, 0, -9.8f);
  f[2].x() = std::nanf("");
  EXPECT_EQ(imu.Update(f, Vec3f::Zero(), 0.005f).error(), Imu6Error::kArray);
  EXPECT_EQ(imu.array_error(), tn::math::AccelArrayError::kNonFiniteInput);
  EXPECT_EQ(imu.array().omega_ref_radps(), Vec3f(1, 2, 3));
  f[2].x() = 0;
  EXPECT_EQ(imu.Update(f, Vec3f(0, std::nanf(""), 0), 0.005f).error(), Imu6Error::kNonFiniteInput);
  EXPECT_EQ(imu.Update(f, Vec3f::Zero(), -1.0f).error(), Imu6Error::kArray);
  EXPECT_EQ(imu.array_error(), tn::math::AccelArrayError::kBadTimeStep);
  EXPECT_EQ(imu.array().omega_ref_radps(), Vec3f(1, 2, 3));
}

}  // namespace
