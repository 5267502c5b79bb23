// Array calibration of the gyro-free accelerometer assembly as a whole.
//
// Two stages, both pure and bounded:
//  1. Each triaxial sensor's General Sensor Model from still poses (omega = 0, so every sensor reads the same
//     specific force a_c, |a_c| = g), with SensorFitter and the vise poses' known directions: this absorbs
//     each sensor's bias, scale, cross-axis coupling and mounting misalignment (12 parameters per sensor).
//  2. The decoder's pseudo-inverse P (N x 3, W = F_rel P) refitted from uniform rotations at known rates
//     (alpha = 0 by definition, so W = [omega]x^2 = omega omega^T - |omega|^2 I is known): linear least
//     squares
//       min_P  sum_k |F_k P - W_k|_F^2 + ridge |P - P_nominal|_F^2,
//     F_k the calibrated relative readings (3 x N, column mean removed). This absorbs the position errors of
//     the assembly (the true R satisfies R P = I only for the true positions). The ridge only pins the
//     (1,...,1) direction, which the zero-sum relative readings cannot see and the decoder removes anyway.
// The result feeds tn::math::AccelArrayDecoder<T,N>::FromPseudoInverse(nominal positions, P).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>

#include "calib/sensor_model.hpp"

namespace tn::calib {

/// One uniform rotation of the array at a known rate: every sensor's averaged raw reading.
template <typename S, int N>
struct ArrayRotationPose {
  std::array<Vec3<S>, N> raw{};                ///< per sensor, raw units
  Vec3<S> omega_body_radps = Vec3<S>::Zero();  ///< known rate, body frame, rad/s (turntable rate x axis)
  S temp_c = S(25);                            ///< degC, passed to the sensor models
};

enum class ArrayCalibError : std::uint8_t {
  kNone = 0,
  kTooFewRotations,  ///< fewer than 3 rotation poses
  kNonFinite,        ///< a reading or rate is NaN/Inf
  kSingular,         ///< the rotations do not span every direction of P (e.g. all about one axis)
};

/// Result of stage 2.
template <typename S, int N>
struct ArrayPFit {
  Eigen::Matrix<S, N, 3> P = Eigen::Matrix<S, N, 3>::Zero();  ///< calibrated pseudo-inverse, 1/m
  S residual_rms_radps2 = S(0);                               ///< RMS of F_k P - W_k entries, rad/s^2
  S nominal_rms_radps2 = S(0);                                ///< the same with P_nominal, for comparison
  ArrayCalibError error = ArrayCalibError::kNone;
};

/// Stage 2 (see file comment). `models` are the stage-1 sensor models (output: body frame, m/s^2). At most
/// max_poses rotation poses are read from `rot` (bounded loop). Errors: kTooFewRotations, kNonFinite,
/// kSingular.
template <typename S, int N>
ArrayPFit<S, N> FitArrayPseudoInverse(const std::array<SensorModel<S>, N>& models,
                                      const ArrayRotationPose<S, N>* rot, int n_rot,
                                      const Eigen::Matrix<S, N, 3>& p_nominal) {
  ArrayPFit<S, N> out;
  if (rot == nullptr || n_rot < 3) {
    out.error = ArrayCalibError::kTooFewRotations;
    return out;
  }
  using MatN = Eigen::Matrix<S, N, N>;
  using MatF = Eigen::Matrix<S, 3, N>;
  MatN ftf = MatN::Zero();
  Eigen::Matrix<S, N, 3> ftw = Eigen::Matrix<S, N, 3>::Zero();
  auto relative = [&](const ArrayRotationPose<S, N>& pose, MatF* f) {
    for (int i = 0; i < N; ++i)
      f->col(i) =
          Apply(models[static_cast<std::size_t>(i)], pose.raw[static_cast<std::size_t>(i)], pose.temp_c);
    const Vec3<S> mean = f->rowwise().sum() / S(N);
    f->colwise() -= mean;
  };
  auto w_of = [](const Vec3<S>& w) -> Mat3<S> {
    return w * w.transpose() - w.squaredNorm() * Mat3<S>::Identity();
  };
  for (int k = 0; k < n_rot; ++k) {
    MatF f;
    relative(rot[k], &f);
    if (!f.allFinite() || !rot[k].omega_body_radps.allFinite()) {
      out.error = ArrayCalibError::kNonFinite;
      return out;
    }
    ftf.noalias() += f.transpose() * f;
    ftw.noalias() += f.transpose() * w_of(rot[k].omega_body_radps);
  }
  // N-1 directions must be determined (the (1,...,1) direction never is).
  Eigen::SelfAdjointEigenSolver<MatN> es(ftf);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > es.eigenvalues()(N - 1) * S(1e-6))) {
    out.error = ArrayCalibError::kSingular;
    return out;
  }
  const S ridge = es.eigenvalues()(N - 1) * S(1e-9);
  out.P = (ftf + ridge * MatN::Identity()).ldlt().solve(ftw + ridge * p_nominal);
  S sum = S(0), sum_nom = S(0);
  for (int k = 0; k < n_rot; ++k) {
    MatF f;
    relative(rot[k], &f);
    const Mat3<S> w = w_of(rot[k].omega_body_radps);
    sum += (f * out.P - w).squaredNorm();
    sum_nom += (f * p_nominal - w).squaredNorm();
  }
  out.residual_rms_radps2 = std::sqrt(sum / S(9 * n_rot));
  out.nominal_rms_radps2 = std::sqrt(sum_nom / S(9 * n_rot));
  return out;
}

}  // namespace tn::calib
