// 6DOF IMU from one accelerometer triad and three single-axis rate gyros with arbitrary sensitive axes, and
// the combination of a gyro set with the gyro-free accelerometer array (math/accel_array.hpp), giving both
// angular-rate estimates side by side.
//
// Gyro model: gyro k reads g_k = s_k . omega_body (rad/s), where s_k is its sensitive-axis vector in the body
// frame; a unit vector for a calibrated gyro, or scale factor times direction. Stacking S = [s_1; s_2; s_3]
// (rows), omega_body = S^-1 g, with S^-1 precomputed at init. Three coplanar (or nearly) axes leave a
// direction unobserved and are rejected.
//
// Pure math: no heap, no I/O, fixed-size Eigen; float on target, double on host.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstdint>

#include "math/accel_array.hpp"
#include "math/result.hpp"

namespace tn::math {

enum class Imu6Error : uint8_t {
  kNone = 0,
  kNonFiniteConfig,  ///< an axis vector or the accelerometer rotation holds NaN or infinity
  kZeroAxis,         ///< a gyro sensitive-axis vector has (near) zero length (< 1e-6)
  kDegenerateAxes,   ///< the three axes are coplanar or nearly so (smallest/largest singular value < 1e-3)
  kBadRotation,      ///< C_body_from_accel is not a proper rotation (orthonormality tolerance 1e-3, det > 0)
  kNonFiniteInput,   ///< a reading is NaN or infinite
  kArray,            ///< the accelerometer array rejected its input (see array_error)
};

/// Human-readable text for an Imu6Error (static storage).
const char* Imu6ErrorText(Imu6Error e);

/// One 6DOF sample, body frame.
template <typename T>
struct Imu6Sample {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Vec3 specific_force_body_mps2 = Vec3::Zero();  ///< accelerometer triad rotated into body axes, m/s^2
  Vec3 omega_body_radps = Vec3::Zero();          ///< angular rate solved from the three gyros, rad/s
};

/// Accelerometer triad + three single-axis gyros.
template <typename T>
class Imu6 {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;

  Imu6() = default;  ///< unusable placeholder; build with Create

  /// gyro_axis_body[k]: sensitive-axis vector of gyro k in body axes (length = scale factor, 1 if
  /// calibrated). C_body_from_accel: mounting rotation of the accelerometer triad (nullptr: aligned with the
  /// body). Errors: kNonFiniteConfig, kZeroAxis, kDegenerateAxes, kBadRotation.
  static Result<Imu6, Imu6Error> Create(const std::array<Vec3, 3>& gyro_axis_body,
                                        const Mat3* C_body_from_accel = nullptr);

  /// Body-frame specific force and rate from one accelerometer reading (its own axes, m/s^2) and the three
  /// gyro readings (rad/s, in the order of the axes given to Create). Error: kNonFiniteInput.
  Result<Imu6Sample<T>, Imu6Error> Combine(const Vec3& accel_sensor_mps2,
                                           const Vec3& gyro_readings_radps) const;

  /// Rate only, from the three gyro readings (rad/s). Error: kNonFiniteInput.
  Result<Vec3, Imu6Error> Rate(const Vec3& gyro_readings_radps) const;

  /// S (rows = axis vectors) and its inverse.
  const Mat3& S() const { return S_; }
  const Mat3& S_inv() const { return S_inv_; }
  const Mat3& C_body_from_accel() const { return C_body_from_accel_; }

 private:
  Mat3 S_ = Mat3::Identity();
  Mat3 S_inv_ = Mat3::Identity();
  Mat3 C_body_from_accel_ = Mat3::Identity();
};

/// Both angular-rate estimates side by side, with what each source gives on its own.
template <typename T>
struct GyroArraySample {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Vec3 omega_gyro_radps = Vec3::Zero();   ///< from the three rate gyros, body frame, rad/s
  Vec3 omega_array_radps = Vec3::Zero();  ///< from the accelerometer array, body frame, rad/s
  std::array<bool, 3> omega_array_resolved = {false, false, false};  ///< array's per-component sign flags
  Vec3 alpha_array_radps2 = Vec3::Zero();  ///< angular acceleration from the array, rad/s^2
  Vec3 a_c_mps2 = Vec3::Zero();            ///< specific force at the array centroid, body frame, m/s^2
  Vec3 omega_gyro_minus_array_radps = Vec3::Zero();  ///< difference (a consistency check / bias observable)
  /// The array's omega omega^T, (rad/s)^2, body frame (AccelArrayMotion::omega_outer_radps2: linear in the
  /// readings, no sign): what the estimator's array-rate aiding takes (math/ins ArrayRateSample).
  Eigen::Matrix<T, 3, 3> omega_outer_radps2 = Eigen::Matrix<T, 3, 3>::Zero();
};

/// Parameters of the gyro + array combination.
struct GyroArrayParams {
  /// When true, the gyro rate is the array decoder's sign reference every sample (the array then still gives
  /// its own magnitude and direction, but borrows the overall sign). False keeps the two fully independent.
  bool array_sign_from_gyro = false;
};

/// Rate gyros and an N-sensor accelerometer array on the same body.
template <typename T, int N>
class GyroArrayImu {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  GyroArrayImu() = default;
  GyroArrayImu(const Imu6<T>& gyros, const AccelArrayDecoder<T, N>& array, const GyroArrayParams& params = {})
      : gyros_(gyros), array_(array), params_(params) {}

  /// One sample: the array's N readings (sensor frames, m/s^2), the three gyro readings (rad/s) and dt (s).
  /// Errors (nothing updated): kNonFiniteInput for the gyros, kArray (array_error() tells why).
  Result<GyroArraySample<T>, Imu6Error> Update(const std::array<Vec3, N>& array_mps2,
                                               const Vec3& gyro_readings_radps, T dt_s) {
    const auto w = gyros_.Rate(gyro_readings_radps);
    if (!w.ok()) return w.error();
    AccelArrayDecoder<T, N> trial = array_;  // decode on a copy: a rejected sample changes nothing
    if (params_.array_sign_from_gyro) trial.Reset(*w);
    const auto m = trial.Decode(array_mps2, dt_s);
    if (!m.ok()) {
      array_error_ = m.error();
      return Imu6Error::kArray;
    }
    array_ = trial;
    array_error_ = AccelArrayError::kNone;
    GyroArraySample<T> s;
    s.omega_gyro_radps = *w;
    s.omega_array_radps = m->omega_radps;
    s.omega_array_resolved = m->omega_resolved;
    s.alpha_array_radps2 = m->alpha_radps2;
    s.a_c_mps2 = m->a_c_mps2;
    s.omega_gyro_minus_array_radps = *w - m->omega_radps;
    s.omega_outer_radps2 = m->omega_outer_radps2;
    return s;
  }

  AccelArrayError array_error() const { return array_error_; }
  const Imu6<T>& gyros() const { return gyros_; }
  AccelArrayDecoder<T, N>& array() { return array_; }

 private:
  Imu6<T> gyros_{};
  AccelArrayDecoder<T, N> array_{};
  GyroArrayParams params_{};
  AccelArrayError array_error_ = AccelArrayError::kNone;
};

// ---------------------------------------------------------------------------------------------------------------

template <typename T>
Result<Imu6<T>, Imu6Error> Imu6<T>::Create(const std::array<Vec3, 3>& gyro_axis_body,
                                           const Mat3* C_body_from_accel) {
  Imu6 imu;
  for (int k = 0; k < 3; ++k) {
    const Vec3& s = gyro_axis_body[static_cast<size_t>(k)];
    if (!s.allFinite()) return Imu6Error::kNonFiniteConfig;
    if (!(s.norm() >= T(1e-6))) return Imu6Error::kZeroAxis;
    imu.S_.row(k) = s.transpose();
  }
  // Conditioning from the singular values (init time only; fixed-size SVD, no heap).
  Eigen::JacobiSVD<Mat3> svd(imu.S_);
  const Vec3 sv = svd.singularValues();  // descending
  if (!(sv(2) >= T(1e-3) * sv(0))) return Imu6Error::kDegenerateAxes;
  imu.S_inv_ = imu.S_.inverse();
  if (C_body_from_accel != nullptr) {
    const Mat3& C = *C_body_from_accel;
    if (!C.allFinite()) return Imu6Error::kNonFiniteConfig;
    const T orth = (C.transpose() * C - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (!(orth < T(1e-3)) || !(C.determinant() > T(0))) return Imu6Error::kBadRotation;
    imu.C_body_from_accel_ = C;
  }
  return imu;
}

template <typename T>
Result<Eigen::Matrix<T, 3, 1>, Imu6Error> Imu6<T>::Rate(const Vec3& gyro_readings_radps) const {
  if (!gyro_readings_radps.allFinite()) return Imu6Error::kNonFiniteInput;
  return Vec3(S_inv_ * gyro_readings_radps);
}

template <typename T>
Result<Imu6Sample<T>, Imu6Error> Imu6<T>::Combine(const Vec3& accel_sensor_mps2,
                                                  const Vec3& gyro_readings_radps) const {
  if (!accel_sensor_mps2.allFinite() || !gyro_readings_radps.allFinite()) return Imu6Error::kNonFiniteInput;
  Imu6Sample<T> s;
  s.specific_force_body_mps2 = C_body_from_accel_ * accel_sensor_mps2;
  s.omega_body_radps = S_inv_ * gyro_readings_radps;
  return s;
}

extern template class Imu6<float>;
extern template class Imu6<double>;
extern template class GyroArrayImu<float, 4>;
extern template class GyroArrayImu<double, 4>;

}  // namespace tn::math
