// Rotation helpers: skew matrices, rotation vectors, quaternions, DCMs and aerospace 3-2-1 Euler angles.
// Conventions (docs/conventions.md): Hamilton quaternions, scalar first (Eigen w,x,y,z), passive naming by
// direction: `q_a_from_b` maps vectors from frame b into frame a, v_a = q_a_from_b * v_b. Euler angles are
// yaw (z), pitch (y), roll (x) applied in that order: C_ned_from_body = Rz(yaw) Ry(pitch) Rx(roll).
// Everything is templated on the scalar type (float on target, double on host); no heap, no I/O.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace tn::math {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Quat = Eigen::Quaternion<T>;

/// Roll, pitch, yaw (rad) of the aerospace 3-2-1 sequence.
template <typename T>
struct Euler {
  T roll_rad{};   // about body x (forward), right wing down positive
  T pitch_rad{};  // about the once-rotated y axis, nose up positive, in [-pi/2, pi/2]
  T yaw_rad{};    // about the local-level z (down) axis, clockwise from north seen from above, in (-pi, pi]
};

/// Skew-symmetric cross-product matrix: Skew(a) * b == a.cross(b).
template <typename T>
Mat3<T> Skew(const Vec3<T>& a) {
  Mat3<T> m;
  m << T(0), -a.z(), a.y(),  //
      a.z(), T(0), -a.x(),   //
      -a.y(), a.x(), T(0);
  return m;
}

/// Quaternion of the rotation vector `phi_rad` (axis * angle), i.e. exp(phi/2). Uses a 6th-order series for
/// |phi| < 0.1 rad (truncation error below 1e-15, so exact in float and double) and sin/cos above.
template <typename T>
Quat<T> QuatFromRotationVector(const Vec3<T>& phi_rad) {
  const T a2 = phi_rad.squaredNorm();
  T c;  // cos(|phi|/2)
  T s;  // sin(|phi|/2) / |phi|
  if (a2 < T(0.01)) {
    c = T(1) - a2 * (T(1) / T(8) - a2 * (T(1) / T(384) - a2 * (T(1) / T(46080))));
    s = T(0.5) - a2 * (T(1) / T(48) - a2 * (T(1) / T(3840) - a2 * (T(1) / T(645120))));
  } else {
    const T a = std::sqrt(a2);
    c = std::cos(T(0.5) * a);
    s = std::sin(T(0.5) * a) / a;
  }
  return Quat<T>(c, s * phi_rad.x(), s * phi_rad.y(), s * phi_rad.z());
}

/// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion; inverse of QuatFromRotationVector.
template <typename T>
Vec3<T> RotationVectorFromQuat(const Quat<T>& q_in) {
  Quat<T> q = q_in;
  if (q.w() < T(0)) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vec3<T> v = q.vec();
  const T sn = v.norm();
  if (sn < T(1e-6)) {
    // angle = 2 atan2(sn, w) ~ 2 sn / w (1 - sn^2/(3 w^2)); small-angle form avoids 0/0
    return (T(2) / q.w()) * v;
  }
  const T angle = T(2) * std::atan2(sn, q.w());
  return (angle / sn) * v;
}

/// C_ned_from_body for the 3-2-1 Euler angles.
template <typename T>
Mat3<T> DcmFromEuler(const Euler<T>& e) {
  const T cr = std::cos(e.roll_rad), sr = std::sin(e.roll_rad);
  const T cp = std::cos(e.pitch_rad), sp = std::sin(e.pitch_rad);
  const T cy = std::cos(e.yaw_rad), sy = std::sin(e.yaw_rad);
  Mat3<T> c;
  c << cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy,  //
      cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy,   //
      -sp, sr * cp, cr * cp;
  return c;
}

/// q_ned_from_body for the 3-2-1 Euler angles (w >= 0 for |angles| <= pi/2).
template <typename T>
Quat<T> QuatFromEuler(const Euler<T>& e) {
  const T cr = std::cos(T(0.5) * e.roll_rad), sr = std::sin(T(0.5) * e.roll_rad);
  const T cp = std::cos(T(0.5) * e.pitch_rad), sp = std::sin(T(0.5) * e.pitch_rad);
  const T cy = std::cos(T(0.5) * e.yaw_rad), sy = std::sin(T(0.5) * e.yaw_rad);
  return Quat<T>(cr * cp * cy + sr * sp * sy,  //
                 sr * cp * cy - cr * sp * sy,  //
                 cr * sp * cy + sr * cp * sy,  //
                 cr * cp * sy - sr * sp * cy);
}

/// 3-2-1 Euler angles of C_ned_from_body. At pitch = +-90 deg (gimbal lock) roll is set to 0 and the whole
/// heading goes into yaw; pitch is clamped so a slightly non-orthogonal matrix never yields NaN.
template <typename T>
Euler<T> EulerFromDcm(const Mat3<T>& c) {
  Euler<T> e;
  T s = -c(2, 0);
  if (s > T(1)) s = T(1);
  if (s < T(-1)) s = T(-1);
  e.pitch_rad = std::asin(s);
  const T cos_p2 = c(2, 1) * c(2, 1) + c(2, 2) * c(2, 2);
  if (cos_p2 < T(1e-12)) {
    e.roll_rad = T(0);
    e.yaw_rad = std::atan2(-c(0, 1), c(1, 1));
  } else {
    e.roll_rad = std::atan2(c(2, 1), c(2, 2));
    e.yaw_rad = std::atan2(c(1, 0), c(0, 0));
  }
  return e;
}

/// 3-2-1 Euler angles of q_ned_from_body (need not be exactly unit; it is used as a rotation).
template <typename T>
Euler<T> EulerFromQuat(const Quat<T>& q) {
  return EulerFromDcm<T>(q.normalized().toRotationMatrix());
}

/// Angle (rad) of the rotation taking a to b, both unit quaternions: the attitude error metric.
template <typename T>
T QuatAngleBetween(const Quat<T>& a, const Quat<T>& b) {
  return RotationVectorFromQuat<T>(a.conjugate() * b).norm();
}

}  // namespace tn::math
