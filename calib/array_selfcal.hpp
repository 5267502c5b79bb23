// Self-calibration of an inertial-sensor array without a turntable (after Carlsson, Skog and Jalden,
// "Self-calibration of inertial sensor arrays", IEEE Sensors Journal 21(6), 2021): the accelerometers' and
// the sensors' positions, to go with the gyros' calib/gyro_array_selfcal.hpp. The array's rigid-body model,
//
//   still pose k:  y_sk = T_s f_k + b_s + noise,                 |f_k| = g   (every sensor, the same f_k)
//   motion:        M_s (y_s(t) - b_s) = a_c(t) + W(t) r_s,        W = [alpha]x + [omega]x^2,
//
// is fitted by block coordinate descent as in the paper, each block a linear least-squares problem:
//  1. AccelArrayStillCal: the still poses fix every accelerometer's bias and full matrix against the others
//     (bias, scale, misalignment; T_s = M_s^-1): alternately the common specific force of each pose (the mean
//     of the calibrated sensors, scaled to g) and each sensor's 12 parameters from the poses. The common
//     frame is not observable (T_s Q^T, Q f for any rotation Q): after each solve the rotation is fixed to
//     the gauge "mean_s M0_s T_s is symmetric positive definite" (no rotation left; M0_s the nominal
//     mountings given to Begin(), as the gyros' gauge mean_s M0_s T_s = I).
//     Optionally (BeginMotionPass/AddMotion/EndMotionPass, the joint maximum likelihood of the paper) the
//     motion rows join the still rows: at each unsaturated motion sample the specific force at sensor s is
//     f_s = a_c + alpha x r_s + omega x (omega x r_s), omega from the calibrated gyros, r_s the fitted
//     positions, the nuisance (a_c, alpha) by weighted least squares over the calibrated sensors; each
//     sensor's 12 parameters then follow from both kinds of rows, each row weighted by its own measured
//     residual level (still: the pose means' residual RMS per axis; motion: the motion residual RMS per
//     axis). The motion ties the sensors to each other at up to the accelerometers' range; the common
//     bias and scale stay with the still poses (a common error is taken by a_c).
//  2. ArrayPositionCal: the motion, with omega(t) from the calibrated gyros (their consensus), gives the
//     positions: per sample the nuisance a_c and alpha by least squares over the sensors, then each sensor's
//     r_s from sum W^T W r_s = sum W^T (a_s - a_c). A common shift of all positions is absorbed by a_c
//     (not observable): the mean position is held at the nominal mean.
// Standard errors. Still block: the joint covariance of all sensors' parameters (the common forces
// marginalised, Schur complement; the rotation gauge removed), each sensor's noise its residual RMS per axis:
// the common bias is seen only through |f| = g and is the least determined term, which a per-sensor
// covariance would miss. Motion block: sigma^2 (sum W^T W)^-1 (sigma the residual RMS, the nuisance's share
// of the equations taken off), plus the accelerometers' calibration errors carried to the positions to first
// order (SetAccelErrors()). With motion rows the still information gains each motion sample's, the
// sample's nuisance (a_c, alpha) marginalised, and the rotation gauge is imposed as a constraint
// (Cov = Z (Z^T H Z)^-1 Z^T, Z spanning the parameter changes that keep the gauge).
//
// Host use (tnav calibrate array --self) in double; fixed size (NMax sensors, KMax poses), no heap.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "calib/selfcal_pass.hpp"
#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Why an array self-calibration step failed.
enum class ArraySelfCalError : unsigned char {
  kNone = 0,
  kBadArguments,   ///< Begin(): sensor count outside 2..NMax, singular nominal matrix, g <= 0
  kTooFewPoses,    ///< fewer still poses than needed (9), or AddPose() beyond KMax
  kTooFewSamples,  ///< fewer motion samples than unknowns in a pass
  kSingular,   ///< the poses do not span three directions, or the motion does not excite every position axis
  kNonFinite,  ///< a reading or the solution holds NaN/Inf
};

/// One accelerometer's result. matrix: m/s^2 (array frame) per raw unit: a = matrix (raw - bias).
template <typename S>
struct AccelArraySensorResult {
  Mat3<S> matrix = Mat3<S>::Identity();
  Vec3<S> bias = Vec3<S>::Zero();                 ///< raw units
  Mat3<S> t_std = Mat3<S>::Zero();                ///< standard errors of T = matrix^-1 (raw units per m/s^2)
  Mat3<S> matrix_std = Mat3<S>::Zero();           ///< first-order standard errors of matrix
  Vec3<S> bias_std = Vec3<S>::Zero();             ///< raw units
  Vec3<S> residual_rms = Vec3<S>::Zero();         ///< per axis over the poses, raw units
  S magnitude_rms_mps2 = S(0);                    ///< RMS over the poses of |matrix (y - bias)| - g
  Vec3<S> motion_residual_rms = Vec3<S>::Zero();  ///< per axis over the motion rows (joint fit), raw units
};

/// Still-pose block (see the file comment): n accelerometers, at most KMax poses.
template <typename S, int NMax = 8, int KMax = 64>
class AccelArrayStillCal {
 public:
  using Mat4 = Eigen::Matrix<S, 4, 4>;

  /// Starts with `n` sensors (2..NMax), nominal matrices `nominal[s]` (m/s^2 in the array frame per raw unit;
  /// e.g. C_array_from_sensor for readings already in m/s^2) and the reference magnitude g_mps2.
  [[nodiscard]] ArraySelfCalError Begin(int n, const Mat3<S>* nominal, S g_mps2) {
    if (n < 2 || n > NMax || nominal == nullptr || !(g_mps2 > S(0))) return ArraySelfCalError::kBadArguments;
    for (int s = 0; s < n; ++s) {
      const Eigen::FullPivLU<Mat3<S>> lu(nominal[s]);
      if (!lu.isInvertible()) return ArraySelfCalError::kBadArguments;
      r_[I(s)] = AccelArraySensorResult<S>{};
      r_[I(s)].matrix = nominal[s];
      m0_[I(s)] = nominal[s];
    }
    n_ = n;
    k_ = 0;
    g_ = g_mps2;
    motion_info_ = false;
    mpasses_ = 0;
    for (auto& w : mw_) w.setZero();
    return ArraySelfCalError::kNone;
  }

  /// Adds one still pose: every sensor's mean raw reading raw[s]. Errors: kTooFewPoses (KMax reached),
  /// kNonFinite.
  [[nodiscard]] ArraySelfCalError AddPose(const Vec3<S>* raw) {
    if (k_ >= KMax) return ArraySelfCalError::kTooFewPoses;
    for (int s = 0; s < n_; ++s) {
      if (!raw[s].allFinite()) return ArraySelfCalError::kNonFinite;
      y_[I(k_)][I(s)] = raw[s];
    }
    ++k_;
    return ArraySelfCalError::kNone;
  }

  /// Runs up to max_iterations alternations (stops when no matrix element moves by more than `tol` relative
  /// to its matrix' norm). Errors: kTooFewPoses (< 9), kSingular (the poses span fewer than 3 directions),
  /// kNonFinite.
  [[nodiscard]] ArraySelfCalError Solve(int max_iterations = 100, S tol = S(1e-12)) {
    if (k_ < 9) return ArraySelfCalError::kTooFewPoses;
    for (int it = 0; it < max_iterations; ++it) {
      S change = S(0);
      const ArraySelfCalError e = Iterate(&change);
      if (e != ArraySelfCalError::kNone) return e;
      iterations_ = it + 1;
      last_change_ = change;
      if (change < tol) break;
    }
    Finish();
    return ArraySelfCalError::kNone;
  }

  /// Joint fit with the motion rows (see the file comment), after Solve(): BeginMotionPass(), AddMotion()
  /// for every unsaturated motion sample, EndMotionPass(); repeated until *change is small (Gauss-Newton
  /// steps on all sensors' parameters at once, the nuisances marginalised: a few passes). The first pass
  /// only measures the motion's residual level (its weights, measured again after the first step, then
  /// held). r_array_m[s]: the positions (array frame, m),
  /// held during the pass. Each sample costs 12n x 12n x 6 operations (its information).
  void BeginMotionPass(const Vec3<S>* r_array_m) {
    for (int s = 0; s < NMax; ++s) {
      if (s < n_) {
        pos_[I(s)] = r_array_m[s];
        tm_[I(s)] = r_[I(s)].matrix.inverse();
      }
      mrss_[I(s)].setZero();
    }
    mcount_ = 0;
    mnon_finite_ = false;
    hm_.setZero();
    gm_.setZero();
  }

  /// One motion sample: every sensor's raw reading raw[s] and the array's angular rate (array frame, rad/s,
  /// e.g. the calibrated gyros' consensus).
  void AddMotion(const Vec3<S>* raw, const Vec3<S>& omega_radps) {
    const Mat3<S> o = math::Skew(omega_radps);
    const Mat3<S> o2 = o * o;
    Eigen::Matrix<S, 6, 6> h = Eigen::Matrix<S, 6, 6>::Zero();
    Eigen::Matrix<S, 6, 1> z = Eigen::Matrix<S, 6, 1>::Zero();
    for (int s = 0; s < n_; ++s) {  // nuisance: M_s (y_s - b_s) - Omega^2 r_s = a_c - [r_s]x alpha
      Eigen::Matrix<S, 3, 6> j;
      j << Mat3<S>::Identity(), -math::Skew(pos_[I(s)]);
      const S w = mw_[I(s)].minCoeff() > S(0) ? S(1) / mw_[I(s)].cwiseInverse().mean() : S(1);
      h.noalias() += w * j.transpose() * j;
      z.noalias() += w * j.transpose() * (r_[I(s)].matrix * (raw[s] - r_[I(s)].bias) - o2 * pos_[I(s)]);
    }
    const Eigen::Matrix<S, 6, 1> x = h.ldlt().solve(z);
    if (!x.allFinite() || !omega_radps.allFinite()) {
      mnon_finite_ = true;
      return;
    }
    const Mat3<S> w = math::Skew(Vec3<S>(x.template tail<3>())) + o2;
    std::array<Vec3<S>, NMax> f{}, e{};
    for (int s = 0; s < n_; ++s) {
      f[I(s)] = x.template head<3>() + w * pos_[I(s)];
      e[I(s)] = raw[s] - tm_[I(s)] * f[I(s)] - r_[I(s)].bias;
      mrss_[I(s)] += e[I(s)].cwiseAbs2();
    }
    if (mw_[0].minCoeff() > S(0)) MotionInformation(f, e);
    ++mcount_;
  }

  /// Ends the motion pass: one Gauss-Newton step of every sensor's parameters on the still and motion rows
  /// (the gauge held), then the motion's weights from its residuals and the residuals and covariance.
  /// Errors: kTooFewSamples (< 16 samples), kSingular, kNonFinite.
  [[nodiscard]] ArraySelfCalError EndMotionPass(S* change = nullptr) {
    if (mnon_finite_) return ArraySelfCalError::kNonFinite;
    if (mcount_ < 16 || k_ < 9) return ArraySelfCalError::kTooFewSamples;
    S worst = S(1);
    if (mw_[0].minCoeff() > S(0)) {
      if (const ArraySelfCalError e = MotionStep(&worst); e != ArraySelfCalError::kNone) return e;
      motion_info_ = true;
    }
    // The nuisance takes 6 of the 3n equations of each sample.
    const S dof = static_cast<S>(mcount_) * static_cast<S>(3 * n_ - 6) / static_cast<S>(3 * n_);
    ++mpasses_;
    for (int s = 0; s < n_; ++s) {
      r_[I(s)].motion_residual_rms = (mrss_[I(s)] / dof).cwiseSqrt();
      // The weights from the residuals of the first two passes (the still fit's, then the first step's),
      // then held: a fixed objective for the steps.
      if (mpasses_ > 2) continue;
      for (int i = 0; i < 3; ++i) mw_[I(s)](i) = S(1) / std::max(mrss_[I(s)](i) / dof, S(1e-30));
    }
    if (change != nullptr) *change = worst;
    Finish();
    return ArraySelfCalError::kNone;
  }

  /// Motion samples of the last motion pass.
  long motion_samples() const { return mcount_; }
  int sensors() const { return n_; }
  int poses() const { return k_; }
  /// The joint covariance of every sensor's parameters after Solve(): index 12 s + 3 i + j is T_s(i, j),
  /// 12 s + 9 + i is b_s(i) (raw units per m/s^2, raw units).
  const Eigen::Matrix<S, 12 * NMax, 12 * NMax>& covariance() const { return cov_; }
  int iterations() const { return iterations_; }
  /// The last iteration's largest relative matrix change (compare with Solve's tol).
  S last_change() const { return last_change_; }
  const AccelArraySensorResult<S>& result(int s) const { return r_[I(s)]; }
  /// The fitted specific force of pose k (array frame, |f| = g).
  const Vec3<S>& force(int k) const { return f_[I(k)]; }

 private:
  static std::size_t I(int i) { return static_cast<std::size_t>(i); }

  void Forces() {
    for (int k = 0; k < k_; ++k) {
      Vec3<S> f = Vec3<S>::Zero();
      for (int s = 0; s < n_; ++s) f += r_[I(s)].matrix * (y_[I(k)][I(s)] - r_[I(s)].bias);
      f_[I(k)] = f.norm() > S(0) ? Vec3<S>(f * (g_ / f.norm())) : f;
    }
  }

  ArraySelfCalError Iterate(S* change) {
    Forces();
    Mat4 a = Mat4::Zero();
    for (int k = 0; k < k_; ++k) {
      Eigen::Matrix<S, 4, 1> x;
      x << f_[I(k)], S(1);
      a.noalias() += x * x.transpose();
    }
    const Eigen::FullPivLU<Mat4> lu(a);
    if (!lu.isInvertible() || !(lu.rcond() > S(1e-10))) return ArraySelfCalError::kSingular;
    a_inv_ = lu.inverse();
    std::array<Mat3<S>, NMax> t{};
    Mat3<S> t_sum = Mat3<S>::Zero();
    for (int s = 0; s < n_; ++s) {
      Eigen::Matrix<S, 4, 3> b = Eigen::Matrix<S, 4, 3>::Zero();
      for (int k = 0; k < k_; ++k) {
        Eigen::Matrix<S, 4, 1> x;
        x << f_[I(k)], S(1);
        b.noalias() += x * y_[I(k)][I(s)].transpose();
      }
      const Eigen::Matrix<S, 4, 3> theta = a_inv_ * b;  // rows 0..2: T^T, row 3: b^T
      t[I(s)] = theta.template topRows<3>().transpose();
      r_[I(s)].bias = theta.row(3).transpose();
      t_sum += m0_[I(s)] * t[I(s)];
    }
    return SetGauged(t, t_sum, change);
  }

  // Gauge: Q^T, the rotation closest to (mean M0 T)^-1 (polar factor), applied to every T_s; the matrices
  // set, *change their largest relative change.
  ArraySelfCalError SetGauged(const std::array<Mat3<S>, NMax>& t, const Mat3<S>& t_sum, S* change) {
    const Eigen::FullPivLU<Mat3<S>> lu_mean(t_sum / static_cast<S>(n_));
    if (!lu_mean.isInvertible()) return ArraySelfCalError::kSingular;
    const Eigen::JacobiSVD<Mat3<S>> svd(lu_mean.inverse(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3<S> d = Mat3<S>::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < S(0) ? S(-1) : S(1);
    const Mat3<S> qt = svd.matrixU() * d * svd.matrixV().transpose();
    S worst = S(0);
    for (int s = 0; s < n_; ++s) {
      const Eigen::FullPivLU<Mat3<S>> lu_s(t[I(s)] * qt);
      if (!lu_s.isInvertible()) return ArraySelfCalError::kSingular;
      const Mat3<S> m = lu_s.inverse();
      if (!m.allFinite() || !r_[I(s)].bias.allFinite()) return ArraySelfCalError::kNonFinite;
      worst = std::max(worst, (m - r_[I(s)].matrix).cwiseAbs().maxCoeff() / r_[I(s)].matrix.norm());
      r_[I(s)].matrix = m;
    }
    *change = worst;
    return ArraySelfCalError::kNone;
  }

  // Residuals, standard errors and magnitude errors at the solution.
  void Finish() {
    Forces();
    // Each sensor's 12 parameters take 4 of a pose's residuals per axis, the common force 2 of the 3n.
    const S dof =
        std::max(static_cast<S>(k_ - 4) - static_cast<S>(2 * k_ - 3) / static_cast<S>(3 * n_), S(1));
    for (int s = 0; s < n_; ++s) {
      AccelArraySensorResult<S>& r = r_[I(s)];
      const Mat3<S> t = r.matrix.inverse();
      Vec3<S> rss = Vec3<S>::Zero();
      S mag2 = S(0);
      for (int k = 0; k < k_; ++k) {
        const Vec3<S>& y = y_[I(k)][I(s)];
        rss += (y - t * f_[I(k)] - r.bias).cwiseAbs2();
        const S m = (r.matrix * (y - r.bias)).norm() - g_;
        mag2 += m * m;
      }
      r.magnitude_rms_mps2 = std::sqrt(mag2 / static_cast<S>(k_));
      for (int i = 0; i < 3; ++i) r.residual_rms(i) = std::sqrt(rss(i) / dof);
      if (!(mw_[0].minCoeff() > S(0))) sig_[I(s)] = r.residual_rms;  // the still fit's; held in the motion
    }
    JointCovariance();
    for (int s = 0; s < n_; ++s) {
      AccelArraySensorResult<S>& r = r_[I(s)];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r.t_std(i, j) = std::sqrt(std::max(cov_(P(s, i, j), P(s, i, j)), S(0)));
        r.bias_std(i) = std::sqrt(std::max(cov_(P(s, 3, i), P(s, 3, i)), S(0)));
      }
      // dM = -M dT M, entries taken as independent.
      const Mat3<S> m2 = r.matrix.cwiseAbs2();
      r.matrix_std = (m2 * r.t_std.cwiseAbs2() * m2).cwiseSqrt();
    }
  }

  // Parameter index of sensor s: T(i, j) for i < 3, b(j) for i == 3.
  static int P(int s, int i, int j) { return 12 * s + 3 * i + j; }

  // The still poses' information h_ on the parameters (each pose's force marginalised: Schur complement) and
  // their gradient gs_ (sum J^T w e, the force's share taken off) at the current parameters.
  void StillInformation() {
    h_.setZero();
    gs_.setZero();
    for (int k = 0; k < k_; ++k) {
      const Vec3<S> fh = f_[I(k)].normalized();
      const Vec3<S> e1 =
          (std::abs(fh.x()) < S(0.9) ? Vec3<S>::UnitX() : Vec3<S>::UnitY()).cross(fh).normalized();
      Eigen::Matrix<S, 3, 2> e;
      e << e1, fh.cross(e1);
      hp_.setZero();
      Eigen::Matrix<S, 2, 2> hff = Eigen::Matrix<S, 2, 2>::Zero();
      Eigen::Matrix<S, 2, 1> gf = Eigen::Matrix<S, 2, 1>::Zero();
      for (int s = 0; s < n_; ++s) {
        const Mat3<S> t = r_[I(s)].matrix.inverse();
        const Eigen::Matrix<S, 3, 2> te = t * e;
        const Vec3<S> res = y_[I(k)][I(s)] - t * f_[I(k)] - r_[I(s)].bias;
        for (int i = 0; i < 3; ++i) {
          const S w = S(1) / std::max(sig_[I(s)](i) * sig_[I(s)](i), S(1e-30));
          // e_i = y_i - T(i,:) f - b_i: d/dT(i,j) = -f_j, d/db_i = -1, d/dphi = -(T E)(i,:).
          int idx[4] = {P(s, i, 0), P(s, i, 1), P(s, i, 2), P(s, 3, i)};
          const S jt[4] = {-f_[I(k)](0), -f_[I(k)](1), -f_[I(k)](2), S(-1)};
          for (int a = 0; a < 4; ++a) {
            for (int b = 0; b < 4; ++b) h_(idx[a], idx[b]) += w * jt[a] * jt[b];
            hp_.row(idx[a]) += w * jt[a] * (-te.row(i));
            gs_(idx[a]) += w * jt[a] * res(i);
          }
          hff += w * te.row(i).transpose() * te.row(i);
          gf -= w * te.row(i).transpose() * res(i);
        }
      }
      const Eigen::Matrix<S, 2, 2> hff_inv = hff.inverse();
      h_.noalias() -= hp_ * hff_inv * hp_.transpose();
      gs_.noalias() -= hp_ * (hff_inv * gf);
    }
  }

  // cov_ = the gauge-constrained inverse of the Schur complement of the information (see the file comment):
  // Cov = (H + C^T C)^-1 - Nn (C Nn)^-1 (C Nn)^-T Nn^T, Nn the three rotation directions H cannot see, C
  // the gauge (antisymmetric part of sum M0_s dT_s).
  void JointCovariance() {
    StillInformation();
    Eigen::Matrix<S, 12 * NMax, 3> nn = Eigen::Matrix<S, 12 * NMax, 3>::Zero();
    const Eigen::Matrix<S, 3, 12 * NMax> c = GaugeRows();
    for (int m = 0; m < 3; ++m) {
      Mat3<S> sk = Mat3<S>::Zero();
      sk((m + 2) % 3, (m + 1) % 3) = S(1);
      sk((m + 1) % 3, (m + 2) % 3) = S(-1);  // [e_m]x
      for (int s = 0; s < n_; ++s) {
        const Mat3<S> dt = -r_[I(s)].matrix.inverse() * sk;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) nn(P(s, i, j), m) = dt(i, j);
      }
    }
    for (int p = 12 * n_; p < 12 * NMax; ++p) h_(p, p) = S(1);  // unused sensors
    if (motion_info_) {
      ConstrainedCovariance();
      return;
    }
    h_.noalias() += c.transpose() * c;
    cov_ = h_.ldlt().solve(Eigen::Matrix<S, 12 * NMax, 12 * NMax>::Identity());
    const Mat3<S> cn_inv = (c * nn).inverse();
    cov_.noalias() -= nn * cn_inv * cn_inv.transpose() * nn.transpose();
  }

  // One motion sample's information and gradient on the parameters, its nuisance (a_c, alpha)
  // marginalised: rows e_si = y_si - T_s(i,:) f_s - b_si, d/dT(i,j) = -f_sj, d/db_i = -1,
  // d/d(a_c, alpha) = -T_s(i,:) [I, -[r_s]x].
  void MotionInformation(const std::array<Vec3<S>, NMax>& f, const std::array<Vec3<S>, NMax>& e) {
    Eigen::Matrix<S, 12 * NMax, 6> l = Eigen::Matrix<S, 12 * NMax, 6>::Zero();
    Eigen::Matrix<S, 6, 6> hnu = Eigen::Matrix<S, 6, 6>::Zero();
    Eigen::Matrix<S, 6, 1> gnu = Eigen::Matrix<S, 6, 1>::Zero();
    for (int s = 0; s < n_; ++s) {
      Eigen::Matrix<S, 3, 6> j;
      j << Mat3<S>::Identity(), -math::Skew(pos_[I(s)]);
      const Eigen::Matrix<S, 3, 6> tj = -tm_[I(s)] * j;
      for (int i = 0; i < 3; ++i) {
        const S w = mw_[I(s)](i);
        const int idx[4] = {P(s, i, 0), P(s, i, 1), P(s, i, 2), P(s, 3, i)};
        const S jt[4] = {-f[I(s)](0), -f[I(s)](1), -f[I(s)](2), S(-1)};
        for (int a = 0; a < 4; ++a) {
          for (int b = 0; b < 4; ++b) hm_(idx[a], idx[b]) += w * jt[a] * jt[b];
          l.row(idx[a]) += w * jt[a] * tj.row(i);
          gm_(idx[a]) += w * jt[a] * e[I(s)](i);
        }
        hnu.noalias() += w * tj.row(i).transpose() * tj.row(i);
        gnu.noalias() += w * tj.row(i).transpose() * e[I(s)](i);
      }
    }
    const Eigen::Matrix<S, 6, 6> hnu_inv = hnu.inverse();
    hm_.noalias() -= l * hnu_inv * l.transpose();
    gm_.noalias() -= l * (hnu_inv * gnu);
  }

  // The Gauss-Newton step on the still and motion rows, the gauge as a constraint; *change: the largest
  // relative matrix change.
  ArraySelfCalError MotionStep(S* change) {
    constexpr int kP = 12 * NMax;
    Forces();
    StillInformation();
    for (int p = 12 * n_; p < kP; ++p) h_(p, p) = S(1);  // unused sensors
    h_.noalias() += hm_;
    const Eigen::Matrix<S, kP, kP - 3> z = GaugeBasis();
    const Eigen::Matrix<S, kP - 3, kP - 3> zhz = z.transpose() * h_ * z;
    const Eigen::LDLT<Eigen::Matrix<S, kP - 3, kP - 3>> ldlt(zhz);
    if (ldlt.info() != Eigen::Success) return ArraySelfCalError::kSingular;
    const Eigen::Matrix<S, kP, 1> step = -(z * ldlt.solve(z.transpose() * (gs_ + gm_)));
    if (!step.allFinite()) return ArraySelfCalError::kNonFinite;
    std::array<Mat3<S>, NMax> t{};
    Mat3<S> t_sum = Mat3<S>::Zero();
    for (int s = 0; s < n_; ++s) {
      t[I(s)] = r_[I(s)].matrix.inverse();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) t[I(s)](i, j) += step(P(s, i, j));
        r_[I(s)].bias(i) += step(P(s, 3, i));
      }
      t_sum += m0_[I(s)] * t[I(s)];
    }
    return SetGauged(t, t_sum, change);
  }

  // The gauge's constraint rows C (3 x 12 NMax: the antisymmetric part of sum M0_s dT_s).
  Eigen::Matrix<S, 3, 12 * NMax> GaugeRows() const {
    Eigen::Matrix<S, 3, 12 * NMax> c = Eigen::Matrix<S, 3, 12 * NMax>::Zero();
    for (int s = 0; s < n_; ++s) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          Mat3<S> a = m0_[I(s)].col(i) * Vec3<S>::Unit(j).transpose();
          c(0, P(s, i, j)) = a(2, 1) - a(1, 2);
          c(1, P(s, i, j)) = a(0, 2) - a(2, 0);
          c(2, P(s, i, j)) = a(1, 0) - a(0, 1);
        }
      }
    }
    return c;
  }

  // Z: an orthonormal basis of the parameter changes that keep the gauge (C Z = 0).
  Eigen::Matrix<S, 12 * NMax, 12 * NMax - 3> GaugeBasis() const {
    constexpr int kP = 12 * NMax;
    const Eigen::JacobiSVD<Eigen::Matrix<S, 3, kP>> svd(GaugeRows(), Eigen::ComputeFullV);
    return svd.matrixV().template rightCols<kP - 3>();
  }

  // cov_ with the motion's information: the gauge C dtheta = 0 as a constraint, Cov = Z (Z^T H Z)^-1 Z^T.
  void ConstrainedCovariance() {
    constexpr int kP = 12 * NMax;
    h_.noalias() += hm_;
    const Eigen::Matrix<S, kP, kP - 3> z = GaugeBasis();
    const Eigen::Matrix<S, kP - 3, kP - 3> zhz = z.transpose() * h_ * z;
    cov_.noalias() = z * zhz.ldlt().solve(z.transpose());
  }

  int n_ = 0;
  int k_ = 0;
  int iterations_ = 0;
  S last_change_ = S(0);
  S g_ = S(9.80665);
  std::array<Mat3<S>, NMax> m0_{};  // nominal matrices (gauge)
  Mat4 a_inv_ = Mat4::Identity();
  std::array<std::array<Vec3<S>, NMax>, KMax> y_{};
  std::array<Vec3<S>, KMax> f_{};
  std::array<AccelArraySensorResult<S>, NMax> r_{};
  Eigen::Matrix<S, 12 * NMax, 12 * NMax> h_, cov_;  // information (Schur complement), joint covariance
  Eigen::Matrix<S, 12 * NMax, 2> hp_;               // one pose's parameter-force information
  // Motion rows (joint fit): positions and T_s held during the pass, residual sums, the motion's weights
  // 1 / sigma^2 per axis (from the first pass) and the still rows' sigma (the still fit's residual RMS).
  std::array<Vec3<S>, NMax> pos_{}, mrss_{}, mw_{}, sig_{};
  std::array<Mat3<S>, NMax> tm_{};
  long mcount_ = 0;
  int mpasses_ = 0;
  bool mnon_finite_ = false, motion_info_ = false;
  Eigen::Matrix<S, 12 * NMax, 12 * NMax> hm_;  // motion information (nuisances marginalised)
  Eigen::Matrix<S, 12 * NMax, 1> gs_, gm_;     // still and motion gradients
};

/// One position's result.
template <typename S>
struct ArrayPositionResult {
  Vec3<S> r_array_m = Vec3<S>::Zero();          ///< position, array frame, m
  Vec3<S> r_std_m = Vec3<S>::Zero();            ///< standard errors, m
  Vec3<S> residual_rms_mps2 = Vec3<S>::Zero();  ///< per axis over the motion samples, m/s^2
};

/// Motion block (see the file comment): the positions of n sensors from their calibrated readings and the
/// array's angular rate. One pass over the motion samples per iteration (a stream is read again each pass).
template <typename S, int NMax = 8>
class ArrayPositionCal : public SelfCalPasses<S> {
  using Passes = SelfCalPasses<S>;
  using Passes::n_;

 public:
  using Mat6 = Eigen::Matrix<S, 6, 6>;
  using Vec6 = Eigen::Matrix<S, 6, 1>;

  /// Starts with `n` sensors (2..NMax) at their nominal positions r0[s] (array frame, m). `min_rate_radps`:
  /// the motion must reach at least this RMS rate about every axis, else EndPass() returns kSingular.
  [[nodiscard]] ArraySelfCalError Begin(int n, const Vec3<S>* r0, S min_rate_radps = S(0.5)) {
    if (n < 2 || n > NMax || r0 == nullptr) return ArraySelfCalError::kBadArguments;
    this->BeginPasses(n, min_rate_radps);
    mean0_.setZero();
    for (int s = 0; s < n; ++s) {
      if (!r0[s].allFinite()) return ArraySelfCalError::kBadArguments;
      r_[I(s)] = ArrayPositionResult<S>{};
      r_[I(s)].r_array_m = r0[s];
      mean0_ += r0[s] / static_cast<S>(n);
    }
    StartPass();
    return ArraySelfCalError::kNone;
  }

  /// Optional, before the passes: the accelerometers' calibration (matrix[s], a = matrix (raw - bias)) and
  /// its joint covariance (AccelArrayStillCal::covariance()), carried into the positions' standard errors.
  void SetAccelErrors(const Mat3<S>* matrix, const Eigen::Matrix<S, 12 * NMax, 12 * NMax>& cov) {
    for (int s = 0; s < n_; ++s) m_[I(s)] = matrix[s];
    acc_cov_ = &cov;
  }

  /// Adds one motion sample: every sensor's calibrated specific force a[s] (array frame, m/s^2) and the
  /// array's angular rate omega (array frame, rad/s, e.g. the gyros' consensus).
  void Add(const Vec3<S>* a, const Vec3<S>& omega) {
    const Mat3<S> o = math::Skew(omega);
    const Mat3<S> o2 = o * o;
    // Nuisance (a_c, alpha): a_s - Omega^2 r_s = a_c - [r_s]x alpha.
    Mat6 h = Mat6::Zero();
    Vec6 z = Vec6::Zero();
    for (int s = 0; s < n_; ++s) {
      Eigen::Matrix<S, 3, 6> j;
      j << Mat3<S>::Identity(), -math::Skew(r_[I(s)].r_array_m);
      h.noalias() += j.transpose() * j;
      z.noalias() += j.transpose() * (a[s] - o2 * r_[I(s)].r_array_m);
    }
    const Vec6 x = h.ldlt().solve(z);
    const Vec3<S> a_c = x.template head<3>();
    const Mat3<S> w = math::Skew(Vec3<S>(x.template tail<3>())) + o2;
    if (!x.allFinite() || !omega.allFinite()) {
      this->MarkNonFinite();
      return;
    }
    ww_.noalias() += omega * omega.transpose();
    for (int s = 0; s < n_; ++s) {
      const Vec3<S> d = a[s] - a_c;
      wtw_[I(s)].noalias() += w.transpose() * w;
      wtd_[I(s)].noalias() += w.transpose() * d;
      rss_[I(s)] += (d - w * r_[I(s)].r_array_m).cwiseAbs2();
      if (acc_cov_ == nullptr) continue;
      // d a_s = -M_s (dT a_s + db): sum_t W^T M_s d(T(i,:) a + b_i)/d theta.
      for (int i = 0; i < 3; ++i) {
        const Vec3<S> v = w.transpose() * m_[I(s)].col(i);
        for (int j = 0; j < 3; ++j) g_[I(s)].col(3 * i + j) += v * a[s](j);
        g_[I(s)].col(9 + i) += v;
      }
    }
    this->CountSample();
  }

  /// Ends the pass: solves every position, holds the mean at the nominal mean, fills the results and starts
  /// the next pass. *change (optional): the largest position change, m. Errors: kTooFewSamples, kSingular
  /// (the motion does not turn about three axes), kNonFinite.
  [[nodiscard]] ArraySelfCalError EndPass(S* change = nullptr) {
    const ArraySelfCalError check = this->CheckPass(ww_, ArraySelfCalError::kSingular);
    if (check != ArraySelfCalError::kNone) return check;
    std::array<Vec3<S>, NMax> r{};
    Vec3<S> mean = Vec3<S>::Zero();
    // The nuisance takes 6 of the 3n equations of each sample.
    const S dof = static_cast<S>(this->samples()) * static_cast<S>(3 * n_ - 6) / static_cast<S>(3 * n_);
    for (int s = 0; s < n_; ++s) {
      const Eigen::FullPivLU<Mat3<S>> lu(wtw_[I(s)]);
      if (!lu.isInvertible()) return ArraySelfCalError::kSingular;
      const Mat3<S> inv = lu.inverse();
      r[I(s)] = inv * wtd_[I(s)];
      if (!r[I(s)].allFinite()) return ArraySelfCalError::kNonFinite;
      mean += r[I(s)] / static_cast<S>(n_);
      ArrayPositionResult<S>& out = r_[I(s)];
      out.residual_rms_mps2 = (rss_[I(s)] / dof).cwiseSqrt();
      const S sigma = std::sqrt(rss_[I(s)].sum() / (S(3) * dof));
      // The per-sample nuisance (6 of the 3n equations) also takes that share of the information on r_s.
      Mat3<S> cov = sigma * sigma * inv * (static_cast<S>(3 * n_) / static_cast<S>(3 * n_ - 6));
      if (acc_cov_ != nullptr) {
        // d r_s = -inv (G_s d theta_s - mean_s' G_s' d theta_s'): a common error is taken by a_c.
        Eigen::Matrix<S, 3, 12 * NMax> l = Eigen::Matrix<S, 3, 12 * NMax>::Zero();
        for (int q = 0; q < n_; ++q) l.template middleCols<12>(12 * q) = -g_[I(q)] / static_cast<S>(n_);
        l.template middleCols<12>(12 * s) += g_[I(s)];
        const Eigen::Matrix<S, 3, 12 * NMax> il = inv * l;
        cov.noalias() += il * (*acc_cov_) * il.transpose();
      }
      for (int i = 0; i < 3; ++i) out.r_std_m(i) = std::sqrt(std::max(cov(i, i), S(0)));
    }
    S worst = S(0);
    for (int s = 0; s < n_; ++s) {
      const Vec3<S> rs = r[I(s)] - mean + mean0_;
      worst = std::max(worst, (rs - r_[I(s)].r_array_m).cwiseAbs().maxCoeff());
      r_[I(s)].r_array_m = rs;
    }
    if (change != nullptr) *change = worst;
    this->CountPass();
    StartPass();
    return ArraySelfCalError::kNone;
  }

  const ArrayPositionResult<S>& result(int s) const { return r_[I(s)]; }

 private:
  static std::size_t I(int i) { return static_cast<std::size_t>(i); }
  void StartPass() {
    ww_.setZero();
    for (int s = 0; s < NMax; ++s) {
      wtw_[I(s)].setZero();
      wtd_[I(s)].setZero();
      rss_[I(s)].setZero();
      g_[I(s)].setZero();
    }
    this->ResetPass();
  }

  Vec3<S> mean0_ = Vec3<S>::Zero();
  Mat3<S> ww_ = Mat3<S>::Zero();
  std::array<Mat3<S>, NMax> wtw_{};
  std::array<Vec3<S>, NMax> wtd_{};
  std::array<Vec3<S>, NMax> rss_{};
  std::array<Eigen::Matrix<S, 3, 12>, NMax> g_{};  // accelerometer-error sensitivities
  std::array<Mat3<S>, NMax> m_{};
  const Eigen::Matrix<S, 12 * NMax, 12 * NMax>* acc_cov_ = nullptr;
  std::array<ArrayPositionResult<S>, NMax> r_{};
};

}  // namespace tn::calib
