// Rotation helpers against Eigen's AngleAxis compositions (an independent implementation of the same maths).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "math/rotation.hpp"

namespace {

using tn::math::Euler;

Eigen::Matrix3d RefDcm321(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(Rotation, EulerToDcmAndQuatMatchAngleAxisComposition) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), up(-M_PI / 2, M_PI / 2);
  for (int i = 0; i < 2000; ++i) {
    const Euler<double> e{u(rng), up(rng), u(rng)};
    const Eigen::Matrix3d ref = RefDcm321(e.roll_rad, e.pitch_rad, e.yaw_rad);
    EXPECT_LT((tn::math::DcmFromEuler<double>(e) - ref).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((tn::math::QuatFromEuler<double>(e).toRotationMatrix() - ref).cwiseAbs().maxCoeff(), 1e-14);
    const Euler<double> back = tn::math::EulerFromDcm<double>(ref);
    EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-9);
    EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-9);
    EXPECT_NEAR(back.yaw_rad, e.yaw_rad, 1e-9);
    const Euler<float> bf = tn::math::EulerFromQuat<float>(tn::math::QuatFromEuler<double>(e).cast<float>());
    EXPECT_NEAR(bf.pitch_rad, e.pitch_rad, 1e-3);  // float near gimbal lock loses digits
  }
}

TEST(Rotation, FrdConventionsAtKnownAngles) {
  // Yaw 90 deg: body forward points east.
  const Eigen::Vector3d fwd = tn::math::DcmFromEuler<double>({0, 0, M_PI / 2}) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(fwd.y(), 1.0, 1e-15);
  // Pitch +30 deg: forward has an up (negative down) component.
  const Eigen::Vector3d up = tn::math::DcmFromEuler<double>({0, M_PI / 6, 0}) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(up.z(), -0.5, 1e-15);
  // Roll +90 deg: right wing points down.
  const Eigen::Vector3d right = tn::math::DcmFromEuler<double>({M_PI / 2, 0, 0}) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(right.z(), 1.0, 1e-15);
}

TEST(Rotation, GimbalLockGivesFiniteAngles) {
  for (double pitch : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d c = RefDcm321(0.3, pitch, 1.1);
    const Euler<double> e = tn::math::EulerFromDcm<double>(c);
    EXPECT_TRUE(std::isfinite(e.roll_rad) && std::isfinite(e.yaw_rad));
    EXPECT_NEAR(e.pitch_rad, pitch, 1e-7);
    EXPECT_LT((tn::math::DcmFromEuler<double>(e) - c).cwiseAbs().maxCoeff(), 1e-7);
  }
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(2, 0) = -1.0000001;  // slightly non-orthogonal: pitch clamps, no NaN
  EXPECT_FALSE(std::isnan(tn::math::EulerFromDcm<double>(c).pitch_rad));
}

TEST(Rotation, RotationVectorMatchesAngleAxis) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double angle : {1e-12, 1e-7, 1e-3, 0.05, 0.0999, 0.1001, 1.0, 3.0}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Quaterniond ref(Eigen::AngleAxisd(angle, axis));
      const Eigen::Quaterniond q = tn::math::QuatFromRotationVector<double>(angle * axis);
      EXPECT_LT((q.coeffs() - ref.coeffs()).norm(), 1e-15);
      EXPECT_LT((tn::math::RotationVectorFromQuat<double>(ref) - angle * axis).norm(), 1e-15 + 1e-14 * angle);
      const Eigen::Quaternionf qf = tn::math::QuatFromRotationVector<float>((angle * axis).cast<float>());
      EXPECT_LT((qf.cast<double>().coeffs() - ref.coeffs()).norm(), 2e-7);
    }
  }
  // Shortest-rotation form: q and -q give the same rotation vector.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  Eigen::Quaterniond mq = q;
  mq.coeffs() = -q.coeffs();
  EXPECT_LT((tn::math::RotationVectorFromQuat<double>(mq) - Eigen::Vector3d(0, 0.4, 0)).norm(), 1e-15);
  EXPECT_NEAR(tn::math::QuatAngleBetween<double>(q, Eigen::Quaterniond::Identity()), 0.4, 1e-15);
}

TEST(Rotation, SkewIsCrossProduct) {
  const Eigen::Vector3d a(1.5, -2.0, 0.25), b(-0.5, 3.0, 7.0);
  EXPECT_LT((tn::math::Skew<double>(a) * b - a.cross(b)).norm(), 1e-15);
}

}  // namespace
