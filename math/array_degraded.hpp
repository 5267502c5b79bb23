// Degraded accelerometer-array decode: the rigid-body specific force at the array centroid, and the angular
// acceleration, from the array's accelerometers with one left out, given the angular rate from the gyros.
// On a rigid body each accelerometer at r_i (from the centroid) senses f_i = a_c + alpha x r_i + w x (w x
// r_i), i.e. f_i - w x (w x r_i) = a_c - [r_i]x alpha: 3 equations per sensor for the 6 unknowns (a_c,
// alpha). Three non-collinear sensors give 9 equations, solved by least squares (6x6 normal equations, LDLT).
// Without the fourth sensor the array cannot give the angular rate itself (the gyro-free decode needs all
// four), so the rate comes from the gyros. Pure, fixed size, no heap.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "math/result.hpp"

namespace tn::math {

enum class DegradedArrayError : unsigned char {
  kBadIndex,   ///< `skip` outside 0..N-1
  kNonFinite,  ///< NaN or infinite input among the sensors used, or in the rate
  kSingular,   ///< the remaining positions are collinear (normal equations not positive definite)
};

template <typename T>
struct DegradedArraySample {
  Eigen::Matrix<T, 3, 1> a_c_mps2;      ///< specific force at the full array's centroid, body frame, m/s^2
  Eigen::Matrix<T, 3, 1> alpha_radps2;  ///< angular acceleration, body frame, rad/s^2
};

/// `r_m`: positions relative to the full array's centroid (columns, body frame, m); `f_mps2`: body-frame
/// readings of every sensor (the one at `skip` is ignored, it may be NaN); `omega_radps`: body rate from the
/// gyros.
template <typename T, int N>
Result<DegradedArraySample<T>, DegradedArrayError> DecodeArrayWithout(
    const Eigen::Matrix<T, 3, N>& r_m, const std::array<Eigen::Matrix<T, 3, 1>, N>& f_mps2, int skip,
    const Eigen::Matrix<T, 3, 1>& omega_radps) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  if (skip < 0 || skip >= N) return DegradedArrayError::kBadIndex;
  if (!omega_radps.allFinite()) return DegradedArrayError::kNonFinite;
  Eigen::Matrix<T, 6, 6> ata = Eigen::Matrix<T, 6, 6>::Zero();
  Eigen::Matrix<T, 6, 1> atb = Eigen::Matrix<T, 6, 1>::Zero();
  for (int i = 0; i < N; ++i) {
    if (i == skip) continue;
    const Vec3 f = f_mps2[static_cast<std::size_t>(i)];
    if (!f.allFinite()) return DegradedArrayError::kNonFinite;
    const Vec3 r = r_m.col(i);
    Mat3 rx;
    rx << T(0), -r.z(), r.y(), r.z(), T(0), -r.x(), -r.y(), r.x(), T(0);
    Eigen::Matrix<T, 3, 6> a;
    a << Mat3::Identity(), -rx;
    const Vec3 b = f - omega_radps.cross(omega_radps.cross(r));
    ata += a.transpose() * a;
    atb += a.transpose() * b;
  }
  const Eigen::LDLT<Eigen::Matrix<T, 6, 6>> ldlt(ata);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      ldlt.vectorD().minCoeff() <= T(1e-9) * ata.trace()) {
    return DegradedArrayError::kSingular;
  }
  const Eigen::Matrix<T, 6, 1> x = ldlt.solve(atb);
  if (!x.allFinite()) return DegradedArrayError::kNonFinite;
  DegradedArraySample<T> out;
  out.a_c_mps2 = x.template head<3>();
  out.alpha_radps2 = x.template tail<3>();
  return out;
}

}  // namespace tn::math
