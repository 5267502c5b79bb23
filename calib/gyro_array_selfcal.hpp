// Self-calibration of the gyros of an inertial-sensor array without a turntable (after Carlsson, Skog and
// Jalden, "Self-calibration of inertial sensor arrays", IEEE Sensors Journal 21(6), 2021): every gyro of a
// rigid board measures the same angular rate, so from any motion (still poses plus a hand rotation) each
// gyro's bias, scale and misalignment follow against the consensus of all of them,
//
//   raw_s(t) = T_s omega(t) + b_s + noise,   omega(t) = (1/N) sum_s M_s (raw_s(t) - b_s),   M_s = T_s^-1.
//
// The still poses (omega = 0) fix the biases; the motion, the matrices. Alternating least squares, one pass
// over the samples per iteration (a stream is read again each pass: bounded memory whatever its length): the
// pass takes omega(t) from the previous estimate and accumulates, per sensor, the normal equations of raw_s =
// T_s omega + b_s (4 x 4, shared by all sensors, and 4 x 3 per sensor); EndPass() solves them. The common
// frame and scale of the consensus are not observable (any common G: T_s G^-1, G omega), so after each solve
// the estimate is fixed to the gauge mean_s M0_s T_s = I (M0_s the nominal matrices given to Begin(), T_s
// taken to the array frame; for equal nominal matrices the same as mean_s T_s = mean_s T0_s, and defined
// for gyros mounted in different orientations, whose plain mean T may be singular): the array as a whole
// keeps its nominal scale and axes, each gyro is calibrated relative to the rest. Standard
// errors: sigma_s^2 (X^T X)^-1 per axis, sigma_s the sensor's residual RMS per axis (the consensus' own
// noise, 1/sqrt(N) of one gyro's, is neglected).
//
// Target use: float is adequate for short captures, double on the host; fixed size (NMax sensors), no heap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "calib/selfcal_pass.hpp"
#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Why a gyro-array self-calibration failed.
enum class GyroArrayError : unsigned char {
  kNone = 0,
  kBadArguments,   ///< Begin(): sensor count outside 2..NMax, or a singular nominal matrix
  kTooFewSamples,  ///< fewer samples than unknowns in a pass
  kNoRotation,     ///< the motion does not turn about three independent axes (Begin's min_rate_radps)
  kNonFinite,      ///< a sample or the solution holds NaN/Inf
};

/// One gyro's result. matrix: rad/s per raw unit (omega = matrix (raw - bias)); bias: raw units.
template <typename S>
struct GyroArrayResult {
  Mat3<S> matrix = Mat3<S>::Identity();
  Vec3<S> bias = Vec3<S>::Zero();
  Mat3<S> t_std = Mat3<S>::Zero();         ///< standard errors of T = matrix^-1 (raw units per rad/s)
  Vec3<S> bias_std = Vec3<S>::Zero();      ///< raw units
  Vec3<S> residual_rms = Vec3<S>::Zero();  ///< per axis, raw units: compare with the per-sample noise
};

template <typename S, int NMax = 8>
class GyroArraySelfCal : public SelfCalPasses<S> {
  using Passes = SelfCalPasses<S>;
  using Passes::n_;

 public:
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Mat43 = Eigen::Matrix<S, 4, 3>;

  /// Starts a calibration of `n` gyros (2..NMax) from their nominal matrices `nominal[s]` (rad/s per raw
  /// unit) and first biases `bias0[s]` (raw units; e.g. calib/still_bias.hpp on the still poses, or zero).
  /// `min_rate_radps`: the samples must reach at least this RMS rate about every axis (the smallest
  /// eigenvalue of the mean of omega omega^T), else EndPass() returns kNoRotation: a turn about one axis
  /// cannot calibrate the others.
  [[nodiscard]] GyroArrayError Begin(int n, const Mat3<S>* nominal, const Vec3<S>* bias0,
                                     S min_rate_radps = S(0.5)) {
    if (n < 2 || n > NMax || nominal == nullptr || bias0 == nullptr) return GyroArrayError::kBadArguments;
    this->BeginPasses(n, min_rate_radps);
    for (int s = 0; s < n; ++s) {
      const Eigen::FullPivLU<Mat3<S>> lu(nominal[s]);
      if (!lu.isInvertible()) return GyroArrayError::kBadArguments;
      r_[Idx(s)].matrix = nominal[s];
      r_[Idx(s)].bias = bias0[s];
      m0_[Idx(s)] = nominal[s];
    }
    StartPass();
    return GyroArrayError::kNone;
  }

  /// Adds one sample of all n gyros (raw[s], raw units) to the current pass. `still`: the board is at rest
  /// (a still pose, e.g. from calib/still_detector.hpp): omega = 0 there, which fixes the biases (the motion
  /// alone leaves a common rate offset unobservable: T_s (omega + c) + b_s - T_s c).
  void Add(const Vec3<S>* raw, bool still) {
    Vec3<S> omega = Vec3<S>::Zero();
    if (!still) {
      for (int s = 0; s < n_; ++s) omega += r_[Idx(s)].matrix * (raw[s] - r_[Idx(s)].bias);
      omega /= static_cast<S>(n_);
    }
    Eigen::Matrix<S, 4, 1> x;
    x << omega, S(1);
    if (!x.allFinite()) {
      this->MarkNonFinite();
      return;
    }
    a_.noalias() += x * x.transpose();
    for (int s = 0; s < n_; ++s) {
      b_[Idx(s)].noalias() += x * raw[s].transpose();
      c_[Idx(s)] += raw[s].cwiseAbs2();
    }
    this->CountSample();
  }

  /// Ends the pass: solves every sensor, applies the gauge, fills the results and starts the next pass.
  /// *change (optional): the largest change of a matrix element relative to the matrix' norm; *bias_change
  /// (optional): the largest change of a bias, raw units. The common bias converges as the still share of the
  /// samples (each pass takes that fraction of the common rate offset off): iterate until both are small.
  [[nodiscard]] GyroArrayError EndPass(S* change = nullptr, S* bias_change = nullptr) {
    const GyroArrayError check =
        this->CheckPass(Mat3<S>(a_.template topLeftCorner<3, 3>()), GyroArrayError::kNoRotation);
    if (check != GyroArrayError::kNone) return check;
    const Eigen::FullPivLU<Mat4> lu(a_);
    if (!lu.isInvertible()) return GyroArrayError::kNoRotation;
    const Mat4 a_inv = lu.inverse();
    std::array<Mat3<S>, NMax> t{};
    Mat3<S> t_sum = Mat3<S>::Zero();
    S worst_bias = S(0);
    for (int s = 0; s < n_; ++s) {
      const Mat43 theta = a_inv * b_[Idx(s)];  // rows 0..2: T^T, row 3: b^T
      t[Idx(s)] = theta.template topRows<3>().transpose();
      worst_bias = std::max(worst_bias, (theta.row(3).transpose() - r_[Idx(s)].bias).cwiseAbs().maxCoeff());
      r_[Idx(s)].bias = theta.row(3).transpose();
      t_sum += m0_[Idx(s)] * t[Idx(s)];
      // Residual sum of squares per axis: sum raw^2 - 2 theta . B + theta^T A theta.
      GyroArrayResult<S>& r = r_[Idx(s)];
      const S dof = static_cast<S>(this->samples() - 4);
      for (int i = 0; i < 3; ++i) {
        const auto th = theta.col(i);
        const S rss = c_[Idx(s)](i) - S(2) * th.dot(b_[Idx(s)].col(i)) + th.dot(a_ * th);
        r.residual_rms(i) = std::sqrt(std::max(rss, S(0)) / dof);
        for (int j = 0; j < 3; ++j) r.t_std(i, j) = r.residual_rms(i) * std::sqrt(a_inv(j, j));
        r.bias_std(i) = r.residual_rms(i) * std::sqrt(a_inv(3, 3));
      }
    }
    // Gauge: mean M0 T = I (the consensus keeps the array's nominal scale and axes).
    const Eigen::FullPivLU<Mat3<S>> lu_mean(t_sum / static_cast<S>(n_));
    if (!lu_mean.isInvertible()) return GyroArrayError::kNoRotation;
    const Mat3<S> g = lu_mean.inverse();
    S worst = S(0);
    for (int s = 0; s < n_; ++s) {
      const Mat3<S> ts = t[Idx(s)] * g;
      const Eigen::FullPivLU<Mat3<S>> lu_s(ts);
      if (!lu_s.isInvertible()) return GyroArrayError::kNoRotation;
      const Mat3<S> m = lu_s.inverse();
      if (!m.allFinite()) return GyroArrayError::kNonFinite;
      worst = std::max(worst, ((m - r_[Idx(s)].matrix).cwiseAbs().maxCoeff()) / r_[Idx(s)].matrix.norm());
      r_[Idx(s)].matrix = m;
    }
    if (change != nullptr) *change = worst;
    if (bias_change != nullptr) *bias_change = worst_bias;
    this->CountPass();
    StartPass();
    return GyroArrayError::kNone;
  }

  const GyroArrayResult<S>& result(int s) const { return r_[Idx(s)]; }

 private:
  static std::size_t Idx(int s) { return static_cast<std::size_t>(s); }
  void StartPass() {
    a_.setZero();
    for (int s = 0; s < NMax; ++s) {
      b_[Idx(s)].setZero();
      c_[Idx(s)].setZero();
    }
    this->ResetPass();
  }

  std::array<Mat3<S>, NMax> m0_{};  // nominal matrices (gauge)
  Mat4 a_ = Mat4::Zero();
  std::array<Mat43, NMax> b_{};
  std::array<Vec3<S>, NMax> c_{};
  std::array<GyroArrayResult<S>, NMax> r_{};
};

/// The verdict against the noise: the worst over the axes of residual_rms / (noise_raw sqrt(1 - 1/n)), the
/// residual a gyro of per-sample noise `noise_raw` (raw units, per axis, e.g. the still poses' scatter)
/// leaves against the consensus of `n` gyros (its own noise is 1/n of the consensus). Above `max_ratio` (3,
/// as the other fits) the gyro does not follow the consensus: a loose chip, a saturated axis, or
/// g-sensitivity.
template <typename S>
S GyroArrayNoiseRatio(const GyroArrayResult<S>& r, S noise_raw, int n) {
  if (!(noise_raw > S(0)) || n < 2) return S(0);
  return r.residual_rms.maxCoeff() / (noise_raw * std::sqrt(S(1) - S(1) / static_cast<S>(n)));
}

}  // namespace tn::calib
