// Accelerometer-array description (where each sensor sits and how it is turned) and the geometry check: which
// of the terms the decoder recovers (math/accel_array.hpp) a given layout can observe, and how much sensor
// noise each one picks up.
//
// Decoding gives W = A P with P = pinv(R) (R: positions about the centroid, 3 x N). Every decoded term is
// linear in W, t = sum_jk C_jk W_jk:
//
//   alpha_x = (W_zy - W_yz) / 2, alpha_y = (W_xz - W_zx) / 2, alpha_z = (W_yx - W_xy) / 2,
//   omega_j omega_k = (W_jk + W_kj) / 2 (j != k),   omega_k^2 = W_kk - trace(W) / 2.
//
// With white noise sigma (m/s^2, per axis, independent between sensors) on the readings, W_jk's noise has
// covariance sigma^2 delta_jl (P^T P)_km and P^T P = (R R^T)^-1, so the term's standard deviation is
//
//   sigma(t) = sigma * sqrt(trace(C (R R^T)^-1 C^T)) = sigma * sqrt(sum_m |C v_m|^2 / lambda_m),
//
// (lambda_m, v_m) the eigenpairs of R R^T: the spread of the positions along v_m. A term that needs a
// direction without spread (|C v_m| > 0 with lambda_m ~ 0) cannot be observed at all: alpha about an axis
// with no spread around it, the omega products that need a lever arm along an axis the array does not extend
// along, every out-of-plane term of a coplanar layout. The gain g(t) = sigma(t) / sigma (1/m) is what the
// check reports per term; a term is weak when its gain exceeds weak_gain_ratio times the best asked term's.
//
// Pure math: no heap, no I/O; init-time only (double inside, whatever the decoder's scalar type).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "math/rotation.hpp"

namespace tn::math {

/// The nine terms the array decoder recovers from W (bit k of an ArrayTerms mask is term k).
enum class ArrayTerm : std::uint8_t {
  kAlphaX = 0,  ///< angular acceleration about x, rad/s^2
  kAlphaY,
  kAlphaZ,
  kOmegaXX,  ///< omega_x^2, (rad/s)^2 (the decoder's |omega_x|)
  kOmegaYY,
  kOmegaZZ,
  kOmegaXY,  ///< omega_x omega_y, (rad/s)^2 (relative sign of x and y)
  kOmegaXZ,
  kOmegaYZ,
};
inline constexpr int kArrayTermCount = 9;
using ArrayTerms = std::uint16_t;                    ///< bit mask over ArrayTerm
inline constexpr ArrayTerms kAllArrayTerms = 0x1FF;  ///< what AccelArrayDecoder needs: every term of W
inline constexpr ArrayTerms ArrayTermBit(ArrayTerm t) {
  return static_cast<ArrayTerms>(1u << static_cast<unsigned>(t));
}

/// Name of term k (0..8) as printed by the tools: "alpha_x" ... "omega_x^2" ... "omega_x*omega_y" (static
/// storage).
inline const char* ArrayTermName(int k) {
  static const char* const kNames[kArrayTermCount] = {
      "alpha_x",   "alpha_y",         "alpha_z",         "omega_x^2",      "omega_y^2",
      "omega_z^2", "omega_x*omega_y", "omega_x*omega_z", "omega_y*omega_z"};
  return k >= 0 && k < kArrayTermCount ? kNames[k] : "?";
}

/// What an array is: for each position i, the accelerometer's position and its axes in the array frame, and
/// (boards such as the MIMU4444, one accelerometer + gyro chip per position) whether a gyro sits there and
/// its axes. Readings in sensor axes map to the array frame as v_array = C_array_from_sensor[i] v_sensor.
template <typename T, int N>
struct ArrayDescription {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  std::array<Vec3, N> r_array_m{};            ///< accelerometer position, array frame, m (any origin)
  std::array<Mat3, N> C_array_from_sensor{};  ///< accelerometer axes -> array frame (proper rotation)
  std::array<bool, N> has_gyro{};             ///< a gyro triad sits at this position
  std::array<Mat3, N> C_array_from_gyro{};    ///< gyro axes -> array frame (meaningful where has_gyro)

  /// Every sensor aligned with the array axes, no gyros.
  static ArrayDescription Aligned(const std::array<Vec3, N>& r_array_m) {
    ArrayDescription d;
    d.r_array_m = r_array_m;
    for (int i = 0; i < N; ++i) {
      d.C_array_from_sensor[static_cast<std::size_t>(i)].setIdentity();
      d.C_array_from_gyro[static_cast<std::size_t>(i)].setIdentity();
      d.has_gyro[static_cast<std::size_t>(i)] = false;
    }
    return d;
  }
};

/// True when C is a proper rotation: finite, max |C^T C - I| < 1e-3 and det C > 0 (the decoder's kBadRotation
/// test, math/accel_array.hpp).
template <typename T>
bool IsProperRotation(const Eigen::Matrix<T, 3, 3>& C) {
  if (!C.allFinite()) return false;
  const T orth = (C.transpose() * C - Eigen::Matrix<T, 3, 3>::Identity()).cwiseAbs().maxCoeff();
  return orth < T(1e-3) && C.determinant() > T(0);
}

/// A mounting given as signed axes (the unit's settings table: no parser, 3 bytes per sensor): axes[j] = +-1,
/// +-2, +-3 says sensor axis j points along array axis x, y, z (1, 2, 3) with that sign, i.e. column j of
/// C_array_from_sensor is sign(axes[j]) e_{|axes[j]|}. {1, 2, 3} is aligned; {-2, -1, -3} is the MIMU4444's
/// bottom chips. Returns false (C unchanged) unless the three axes are distinct and form a proper rotation
/// (det +1, no mirror).
template <typename T>
bool RotationFromSignedAxes(const std::int8_t axes[3], Eigen::Matrix<T, 3, 3>* C) {
  int k[3];
  int sign = 1;
  unsigned used = 0;
  for (int j = 0; j < 3; ++j) {
    const int a = axes[j];
    k[j] = (a < 0 ? -a : a) - 1;
    if (k[j] < 0 || k[j] > 2 || (used & (1u << k[j])) != 0) return false;
    used |= 1u << k[j];
    if (a < 0) sign = -sign;
  }
  // det = parity of the permutation (even: a cyclic shift of x, y, z) x the product of the signs; no Eigen
  // determinant on the unit for a matrix of zeros and ones.
  if ((k[1] - k[0] + 3) % 3 != 1) sign = -sign;
  if (sign < 0) return false;
  C->setZero();
  for (int j = 0; j < 3; ++j) (*C)(k[j], j) = axes[j] < 0 ? T(-1) : T(1);
  return true;
}

/// C_array_from_sensor from roll, pitch, yaw (rad) of the aerospace 3-2-1 sequence: Rz(yaw) Ry(pitch)
/// Rx(roll), the convention of DcmFromEuler (math/rotation.hpp) with the array frame in place of NED.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromRollPitchYaw(T roll_rad, T pitch_rad, T yaw_rad) {
  return DcmFromEuler(Euler<T>{roll_rad, pitch_rad, yaw_rad});
}

/// Thresholds of the geometry check.
struct ArrayGeometryParams {
  /// A direction with lambda_m below this fraction of the largest eigenvalue of R R^T has no spread: the
  /// terms that need it are unobservable (the decoder's own kCoplanarLayout test uses the same 1e-6).
  double no_spread_ratio = 1e-6;
  /// A term is weak when its noise gain exceeds this many times the best asked term's gain.
  double weak_gain_ratio = 3.0;
};

/// The geometry check's answer for one layout.
struct ArrayGeometryReport {
  Eigen::Vector3d spread_m2 =
      Eigen::Vector3d::Zero();  ///< eigenvalues of R R^T, ascending, m^2 (array frame)
  Eigen::Matrix3d spread_axes =
      Eigen::Matrix3d::Identity();  ///< their unit eigenvectors (columns), array frame
  /// Condition number of R, sqrt(lambda_max / lambda_min) (infinity when an axis has no spread).
  double condition = 0.0;
  /// Per term (ArrayTerm order): standard deviation of the decoded term per 1 m/s^2 of white noise on every
  /// reading axis, 1/m (rad/s^2 or (rad/s)^2 per m/s^2); infinity when unobservable.
  std::array<double, kArrayTermCount> noise_gain_per_m{};
  ArrayTerms asked = 0;         ///< the terms asked for
  ArrayTerms unobservable = 0;  ///< terms (asked or not) the layout cannot observe
  ArrayTerms weak = 0;          ///< asked, observable terms with gain > weak_gain_ratio x the best asked gain
  /// The layout observes every asked term.
  bool ok() const { return (unobservable & asked) == 0; }
};

/// Geometry check of the n positions r_array_m[0..n) (any origin; the centroid is removed): see the file
/// comment. Rotations do not enter (they turn readings, not lever arms). n < 1, all positions coincident:
/// every term unobservable. Non-finite positions: every term unobservable with condition = NaN.
template <typename T>
ArrayGeometryReport CheckArrayGeometry(const Eigen::Matrix<T, 3, 1>* r_array_m, int n,
                                       ArrayTerms asked = kAllArrayTerms,
                                       const ArrayGeometryParams& params = {}) {
  ArrayGeometryReport rep;
  rep.asked = static_cast<ArrayTerms>(asked & kAllArrayTerms);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  bool finite = r_array_m != nullptr && n >= 1;
  for (int i = 0; finite && i < n; ++i) {
    finite = r_array_m[i].allFinite();
    c += r_array_m[i].template cast<double>();
  }
  if (!finite) {
    rep.condition = std::numeric_limits<double>::quiet_NaN();
    rep.noise_gain_per_m.fill(std::numeric_limits<double>::infinity());
    rep.unobservable = kAllArrayTerms;
    return rep;
  }
  c /= static_cast<double>(n);
  Eigen::Matrix3d rrt = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = r_array_m[i].template cast<double>() - c;
    rrt += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(rrt);
  rep.spread_m2 = es.eigenvalues().cwiseMax(0.0);
  rep.spread_axes = es.eigenvectors();
  const double lmax = rep.spread_m2(2);
  const double floor = params.no_spread_ratio * lmax;
  rep.condition = lmax > 0.0 && rep.spread_m2(0) > floor ? std::sqrt(lmax / rep.spread_m2(0))
                                                         : std::numeric_limits<double>::infinity();
  // Coefficient matrices C (t = sum_jk C_jk W_jk) in ArrayTerm order.
  std::array<Eigen::Matrix3d, kArrayTermCount> coef;
  for (auto& m : coef) m.setZero();
  coef[0](2, 1) = 0.5, coef[0](1, 2) = -0.5;  // alpha_x
  coef[1](0, 2) = 0.5, coef[1](2, 0) = -0.5;  // alpha_y
  coef[2](1, 0) = 0.5, coef[2](0, 1) = -0.5;  // alpha_z
  for (int k = 0; k < 3; ++k) {               // omega_k^2 = W_kk - trace(W) / 2
    for (int l = 0; l < 3; ++l) coef[static_cast<std::size_t>(3 + k)](l, l) = l == k ? 0.5 : -0.5;
  }
  coef[6](0, 1) = coef[6](1, 0) = 0.5;  // omega_x omega_y
  coef[7](0, 2) = coef[7](2, 0) = 0.5;  // omega_x omega_z
  coef[8](1, 2) = coef[8](2, 1) = 0.5;  // omega_y omega_z
  for (int t = 0; t < kArrayTermCount; ++t) {
    const Eigen::Matrix3d& C = coef[static_cast<std::size_t>(t)];
    double g2 = 0.0;
    bool observable = lmax > 0.0;
    for (int m = 0; m < 3 && observable; ++m) {
      const double need = (C * rep.spread_axes.col(m)).squaredNorm();
      if (need < 1e-12) continue;  // the term does not use this direction
      if (!(rep.spread_m2(m) > floor)) {
        observable = false;
      } else {
        g2 += need / rep.spread_m2(m);
      }
    }
    const ArrayTerms bit = static_cast<ArrayTerms>(1u << t);
    if (observable) {
      rep.noise_gain_per_m[static_cast<std::size_t>(t)] = std::sqrt(g2);
    } else {
      rep.noise_gain_per_m[static_cast<std::size_t>(t)] = std::numeric_limits<double>::infinity();
      rep.unobservable = static_cast<ArrayTerms>(rep.unobservable | bit);
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (int t = 0; t < kArrayTermCount; ++t) {
    if ((rep.asked & (1u << t)) != 0)
      best = std::fmin(best, rep.noise_gain_per_m[static_cast<std::size_t>(t)]);
  }
  for (int t = 0; t < kArrayTermCount; ++t) {
    const double g = rep.noise_gain_per_m[static_cast<std::size_t>(t)];
    if ((rep.asked & (1u << t)) != 0 && std::isfinite(g) && g > params.weak_gain_ratio * best)
      rep.weak = static_cast<ArrayTerms>(rep.weak | (1u << t));
  }
  return rep;
}

/// The same for a fixed-size layout (as AccelArrayDecoder<T, N> takes it).
template <typename T, int N>
ArrayGeometryReport CheckArrayGeometry(const std::array<Eigen::Matrix<T, 3, 1>, N>& r_array_m,
                                       ArrayTerms asked = kAllArrayTerms,
                                       const ArrayGeometryParams& params = {}) {
  return CheckArrayGeometry<T>(r_array_m.data(), N, asked, params);
}

}  // namespace tn::math
