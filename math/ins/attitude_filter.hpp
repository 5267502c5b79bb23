// Attitude and heading reference: an error-state Kalman filter of attitude error and gyro bias (6 states) fed
// by a 3-axis gyro, accelerometer and magnetometer. Pure: no clock, no I/O, no heap; templated on the scalar
// type (float on the target, double in host tools). docs/estimator_attitude.md describes it and its results
// on BROAD.
//
// Frames (docs/conventions.md): earth NED (x magnetic north when there is no declination, z down), body FRD,
// attitude q_ned_from_body (Hamilton, v_ned = q * v_body). Gyro in rad/s, specific force in m/s^2 (at rest
// and level the accelerometer reads (0, 0, -g)), magnetic field in any unit (only its direction, norm ratio
// and dip are used; uT in the host tools).
//
// States and conventions (the GNSS/INS filter's, restricted to attitude):
//   nominal  q_ned_from_body, gyro bias b_body_radps (the gyro reads omega_true + b + noise);
//   error    dtheta_ned (rad): q_true = Exp(dtheta_ned) (x) q_est, an earth-frame rotation error, so its z
//            component is the heading error and x, y the inclination error; db_body_radps = b_true - b_est.
//   dynamics dtheta' = -C_ned_from_body db + w_arw, db' = -db / tau + w_bias (first-order Gauss-Markov bias).
//   Covariance in Joseph form after every update (kept symmetric; 6x6 is cheap, float keeps it positive).
//
// Measurements (each gated by its normalised innovation; each rejection is counted):
//   * Inclination (after Laidig & Seel 2023, VQF): the accelerometer rotated into the estimated earth frame
//   is
//     low-passed there with time constant acc_tau_s. Linear acceleration integrates to a velocity change,
//     which is bounded for a hand-held or body-worn sensor, so its low-passed mean in an (almost) inertial
//     frame is small while gravity stays: the filtered direction observes dtheta_x, dtheta_y (H =
//     Skew(-e_down)). Every correction of the attitude also rotates the low-pass state, so it always lives in
//     the current earth frame. The measurement noise grows with the energy of the high-passed acceleration
//     (adaptive noise), and a gate on the normalised innovation rejects what is left; after acc_recovery_s of
//     continuous rejections the measurement is accepted again with a widened noise so a wrong attitude cannot
//     lock itself out.
//   * Heading: the magnetometer rotated into the estimated earth frame and low-passed (mag_tau_s); its
//   horizontal
//     direction is the heading measurement psi = atan2(m_e, m_n) (0 when the estimate is right). Its Jacobian
//     includes the tilt coupling (a dipping field seen through a tilt error shifts the heading), so the
//     innovation covariance accounts for the tilt uncertainty, but the gain on the tilt states is set to zero
//     (a Schmidt or "consider" update, Joseph form): the magnetometer never changes roll and pitch.
//   * Magnetic disturbance rejection: a reference field norm and dip angle are learned while the field is
//     undisturbed; a sample whose short-low-passed norm differs by more than mag_norm_rel_th (relative) or
//     whose dip differs by more than mag_dip_th_rad is disturbed and the heading update is skipped (gyro-only
//     heading, bias held by the filter). A new homogeneous field (norm and dip steady for mag_new_field_s
//     while the sensor turns by at least mag_new_field_min_rot_rad) becomes the new reference; a field
//     attached to the sensor (a magnet on the housing) changes norm and dip as the sensor turns and is never
//     accepted.
//   * Rest: when gyro and accelerometer stay within rest_gyro_th_radps / rest_acc_th_mps2 of their short mean
//     for rest_min_s, the low-passed gyro is a direct measurement of the bias (zero angular rate update).
//
// Alignment: the first accelerometer and magnetometer samples give roll, pitch (gravity) and magnetic yaw
// (levelled field); the covariance starts at init_att_std_rad / gyro_bias_init_std_radps.
//
// Inputs: Update() takes one sample at a time with its own dt_s; samples with a non-finite value or dt_s
// outside (0, max_dt_s] are rejected (counted, the state is unchanged). Missing magnetometer: pass has_mag =
// false.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::math::ins {

/// Tunables (one set for all runs). Defaults are the documented consumer-MEMS set used on BROAD;
/// acc_dyn_gain, mag_std_rad and mag_norm_rel_th are the choice of `tnav ins broad-cv` (leave-one-out
/// cross-validation over the shared trials, docs/estimator_attitude.md).
template <typename T>
struct AttitudeFilterParams {
  T gyro_arw_radps_rthz = T(0.003);           // gyro white noise density (rad/s/sqrt(Hz)), 10.3 deg/sqrt(h)
  T gyro_bias_std_radps = T(0.003);           // in-run bias Gauss-Markov std (rad/s), 0.17 deg/s
  T gyro_bias_corr_time_s = T(200);           // bias correlation time (s)
  T gyro_bias_init_std_radps = T(0.0087);     // turn-on bias std (rad/s), 0.5 deg/s
  T init_att_std_rad = T(0.1);                // attitude std after the coarse alignment (rad)
  T gravity_mps2 = T(kStandardGravity_mps2);  // only its ratio to |a| is used (rest detection)
  T acc_tau_s = T(3);                         // low-pass time constant of the earth-frame accelerometer (s)
  T acc_std_rad = T(0.01);                    // noise of the low-passed gravity direction (rad) per update
  T acc_dyn_gain = T(0.15);                   // added noise (rad) per g of RMS high-passed acceleration
  T acc_gate = T(4);                          // gate on the normalised innovation (sigma)
  T acc_recovery_s = T(10);            // rejections for this long force an update with widened noise (s)
  T mag_tau_s = T(1);                  // low-pass time constant of the earth-frame magnetometer (s)
  T mag_std_rad = T(0.4);              // heading noise of the low-passed field (rad) per update
  T mag_gate = T(4);                   // gate on the normalised heading innovation (sigma)
  T mag_norm_rel_th = T(0.15);         // disturbed when | |m| - ref | > th * ref
  T mag_dip_th_rad = T(0.1745);        // disturbed when |dip - ref| > th (10 deg)
  T mag_dist_tau_s = T(0.5);           // low-pass of norm and dip for the disturbance test (s)
  T mag_ref_tau_s = T(60);             // learning time constant of the reference norm and dip (s)
  T mag_min_undisturbed_s = T(0.5);    // the field must pass the test this long before it is used (s)
  T mag_recovery_s = T(20);            // gate rejections this long force an update with widened noise (s)
  T mag_new_field_s = T(20);           // a steady new field is accepted after this long (s)
  T mag_new_field_min_rot_rad = T(1);  // ... and this much rotation (rad) seen in it
  T rest_gyro_th_radps = T(0.035);     // rest: |gyro - mean| below this (2 deg/s)
  T rest_acc_th_mps2 = T(0.5);         // rest: |acc - mean| below this
  T rest_min_s = T(1.5);               // rest declared after this long quiet (s)
  T rest_tau_s = T(0.5);               // low-pass of gyro and accelerometer for rest detection (s)
  T rest_bias_std_radps = T(0.0005);   // noise of the rest bias measurement (rad/s) per update
  T update_period_s = T(0.02);         // accelerometer, magnetometer and rest updates run at this period
  T max_dt_s = T(0.5);                 // a sample with a larger dt_s is rejected
};

/// Counters and flags, for logs and tests.
struct AttitudeFilterStatus {
  uint32_t samples = 0;            // accepted samples
  uint32_t bad_samples = 0;        // rejected: non-finite value or dt out of range
  uint32_t acc_updates = 0;        // inclination updates used
  uint32_t acc_rejected = 0;       // inclination updates rejected by the gate
  uint32_t mag_updates = 0;        // heading updates used
  uint32_t mag_rejected = 0;       // heading updates rejected by the gate
  uint32_t mag_disturbed = 0;      // heading updates skipped because the field was disturbed
  uint32_t mag_new_fields = 0;     // new reference fields accepted
  uint32_t rest_updates = 0;       // zero-rate bias updates
  uint32_t covariance_resets = 0;  // health check found a non-finite or non-positive covariance and reset it
  bool aligned = false;            // coarse alignment done
  bool at_rest = false;            // rest detected at the last sample
  bool mag_disturbed_now = false;  // the field was disturbed at the last sample
};

template <typename T>
class AttitudeFilter {
 public:
  using Vec3T = Vec3<T>;
  using Mat3T = Mat3<T>;
  using QuatT = Quat<T>;
  using Mat6 = Eigen::Matrix<T, 6, 6>;
  using Vec6 = Eigen::Matrix<T, 6, 1>;

  explicit AttitudeFilter(const AttitudeFilterParams<T>& p = AttitudeFilterParams<T>()) : p_(p) { Reset(); }

  /// Back to the unaligned state; counters cleared.
  void Reset() {
    q_ = QuatT::Identity();
    bias_.setZero();
    P_.setZero();
    st_ = AttitudeFilterStatus();
    acc_lp_.setZero();
    acc_lp1_.setZero();
    acc_lp_init_ = false;
    mag_lp_.setZero();
    mag_lp_valid_ = false;
    norm_lp_ = dip_lp_ = norm_ref_ = dip_ref_ = T(0);
    cand_norm_ = cand_dip_ = cand_t_ = cand_rot_ = T(0);
    acc_hp_energy_ = T(0);
    acc_reject_t_ = mag_reject_t_ = T(0);
    mag_pass_t_ = T(1e9);
    since_update_ = T(0);
    rest_gyro_lp_.setZero();
    rest_acc_lp_.setZero();
    rest_quiet_t_ = T(0);
    rest_lp_init_ = false;
  }

  /// One IMU sample. omega_body_radps: gyro (raw, bias included); accel_body_mps2: specific force; mag_body:
  /// field (any unit) when has_mag. dt_s: time since the previous sample. Returns false (state unchanged,
  /// bad_samples counted) for a non-finite input or dt_s outside (0, max_dt_s]; the first call only aligns.
  bool Update(T dt_s, const Vec3T& omega_body_radps, const Vec3T& accel_body_mps2, const Vec3T& mag_body,
              bool has_mag) {
    if (!(dt_s > T(0)) || !(dt_s <= p_.max_dt_s) || !omega_body_radps.allFinite() ||
        !accel_body_mps2.allFinite() || (has_mag && !mag_body.allFinite())) {
      ++st_.bad_samples;
      return false;
    }
    if (!st_.aligned) {
      if (accel_body_mps2.norm() < T(1e-3) || (has_mag && mag_body.norm() <= T(0))) {
        ++st_.bad_samples;
        return false;
      }
      Align(accel_body_mps2, mag_body, has_mag);
      ++st_.samples;
      return true;
    }
    ++st_.samples;
    Predict(dt_s, omega_body_radps);
    const Mat3T C = q_.toRotationMatrix();

    // Earth-frame accelerometer low-pass and the energy of what the low-pass removes (adaptive noise).
    const Vec3T acc_ned = C * accel_body_mps2;
    // Two cascaded first-order stages of acc_tau_s / 2 each: the same delay as one stage of acc_tau_s, but
    // zero-mean accelerations are attenuated by 1/(1 + (w tau/2)^2) instead of 1/sqrt(1 + (w tau)^2).
    const T a_acc = Alpha(dt_s, T(0.5) * p_.acc_tau_s);
    if (!acc_lp_init_) {
      acc_lp1_ = acc_lp_ = acc_ned;
      acc_lp_init_ = true;
    }
    acc_lp1_ += a_acc * (acc_ned - acc_lp1_);
    acc_lp_ += a_acc * (acc_lp1_ - acc_lp_);
    const T hp2 = (acc_ned - acc_lp_).squaredNorm();
    acc_hp_energy_ += a_acc * (hp2 - acc_hp_energy_);

    UpdateRestDetector(dt_s, omega_body_radps, accel_body_mps2);
    if (has_mag) TrackMagnetic(dt_s, C * mag_body, omega_body_radps);

    since_update_ += dt_s;
    if (since_update_ >= p_.update_period_s) {
      const T period = since_update_;
      since_update_ = T(0);
      if (st_.at_rest) RestUpdate();
      AccUpdate(period);
      if (has_mag && mag_lp_valid_ && !st_.mag_disturbed_now) MagUpdate(period);
      HealthCheck();
    }
    return true;
  }

  /// Starts from a given attitude instead of the coarse alignment (attitude std init_att_std_rad); the
  /// magnetic reference is then taken from the first magnetometer sample. Returns false for a non-finite q.
  bool SetAttitude(const QuatT& q_ned_from_body) {
    if (!q_ned_from_body.coeffs().allFinite() || q_ned_from_body.norm() < T(1e-6)) return false;
    Reset();
    q_ = q_ned_from_body.normalized();
    InitCovariance();
    st_.aligned = true;
    return true;
  }
  /// Sets the gyro bias estimate (rad/s, body), e.g. from a datasheet or an earlier run; its std is
  /// unchanged.
  bool SetGyroBias(const Vec3T& b_body_radps) {
    if (!b_body_radps.allFinite()) return false;
    bias_ = b_body_radps;
    return true;
  }

  const QuatT& q_ned_from_body() const { return q_; }
  const Vec3T& gyro_bias_body_radps() const { return bias_; }
  const Mat6& covariance() const { return P_; }
  /// Standard deviations: attitude error (rad, NED axes) and gyro bias (rad/s, body axes).
  Vec3T att_std_ned_rad() const { return P_.diagonal().template head<3>().cwiseMax(T(0)).cwiseSqrt(); }
  Vec3T bias_std_body_radps() const { return P_.diagonal().template tail<3>().cwiseMax(T(0)).cwiseSqrt(); }
  const AttitudeFilterStatus& status() const { return st_; }
  const AttitudeFilterParams<T>& params() const { return p_; }
  /// Learned reference field norm (input unit) and dip (rad, positive down).
  T mag_ref_norm() const { return norm_ref_; }
  T mag_ref_dip_rad() const { return dip_ref_; }
  /// Short-low-passed field norm and dip (rad) that the disturbance test compares with the reference.
  T mag_norm_lp() const { return norm_lp_; }
  T mag_dip_lp_rad() const { return dip_lp_; }

 private:
  static T Alpha(T dt, T tau) { return tau > T(0) ? T(1) - std::exp(-dt / tau) : T(1); }

  void Align(const Vec3T& f_body, const Vec3T& m_body, bool has_mag) {
    // Gravity points down: the specific force at rest is -g along body z of a level unit.
    const Vec3T up_body = f_body.normalized();  // -down in body
    Euler<T> e;
    e.roll_rad = std::atan2(-up_body.y(), -up_body.z());
    e.pitch_rad = std::atan2(up_body.x(), std::sqrt(up_body.y() * up_body.y() + up_body.z() * up_body.z()));
    e.yaw_rad = T(0);
    q_ = QuatFromEuler<T>(e);
    if (has_mag) {
      const Vec3T m_ned = q_ * m_body;
      e.yaw_rad = std::atan2(-m_ned.y(), m_ned.x());
      q_ = QuatFromEuler<T>(e);
      const Vec3T m = q_ * m_body;
      norm_ref_ = norm_lp_ = m.norm();
      dip_ref_ = dip_lp_ = Dip(m);
      mag_lp_ = m;
      mag_lp_valid_ = true;
    }
    acc_lp_ = acc_lp1_ = q_ * f_body;
    acc_lp_init_ = true;
    InitCovariance();
    st_.aligned = true;
  }

  void InitCovariance() {
    P_.setZero();
    P_.template topLeftCorner<3, 3>().diagonal().setConstant(p_.init_att_std_rad * p_.init_att_std_rad);
    P_.template bottomRightCorner<3, 3>().diagonal().setConstant(p_.gyro_bias_init_std_radps *
                                                                 p_.gyro_bias_init_std_radps);
  }

  static T Dip(const Vec3T& m_ned) {
    return std::atan2(m_ned.z(), std::sqrt(m_ned.x() * m_ned.x() + m_ned.y() * m_ned.y()));
  }

  void Predict(T dt, const Vec3T& omega_meas) {
    const Mat3T C = q_.toRotationMatrix();
    q_ = (q_ * QuatFromRotationVector<T>((omega_meas - bias_) * dt)).normalized();
    // F = [I, -C dt; 0, phi I], phi = exp(-dt/tau).
    const T phi = p_.gyro_bias_corr_time_s > T(0) ? std::exp(-dt / p_.gyro_bias_corr_time_s) : T(1);
    const Mat3T G = -C * dt;
    Mat6 P = P_;
    // P' = F P F' written out by blocks (avoids a 6x6 product of mostly zeros).
    const Mat3T Paa = P.template topLeftCorner<3, 3>();
    const Mat3T Pab = P.template topRightCorner<3, 3>();
    const Mat3T Pbb = P.template bottomRightCorner<3, 3>();
    const Mat3T Pab_new = (Pab + G * Pbb) * phi;
    P_.template topLeftCorner<3, 3>() =
        Paa + G * Pab.transpose() + Pab * G.transpose() + G * Pbb * G.transpose();
    P_.template topRightCorner<3, 3>() = Pab_new;
    P_.template bottomLeftCorner<3, 3>() = Pab_new.transpose();
    P_.template bottomRightCorner<3, 3>() = Pbb * (phi * phi);
    const T qa = p_.gyro_arw_radps_rthz * p_.gyro_arw_radps_rthz * dt;
    const T qb = p_.gyro_bias_std_radps * p_.gyro_bias_std_radps * (T(1) - phi * phi);
    P_.template topLeftCorner<3, 3>().diagonal().array() += qa;
    P_.template bottomRightCorner<3, 3>().diagonal().array() += qb;
  }

  // Joseph-form update with an optional mask on the gain (Schmidt update of "consider" states). Returns the
  // normalised innovation squared (NIS) per measurement dimension, or -1 when rejected by the gate.
  template <int M>
  T KalmanUpdate(const Eigen::Matrix<T, M, 1>& y, const Eigen::Matrix<T, M, 6>& H,
                 const Eigen::Matrix<T, M, M>& R, T gate, const Vec6& gain_mask, bool force) {
    const Eigen::Matrix<T, M, M> S = H * P_ * H.transpose() + R;
    const Eigen::Matrix<T, M, M> S_inv = S.inverse();
    const T nis = (y.transpose() * S_inv * y)(0, 0);
    if (!std::isfinite(nis)) return T(-1);
    if (!force && nis > gate * gate * T(M)) return T(-1);
    Eigen::Matrix<T, 6, M> K = P_ * H.transpose() * S_inv;
    K = gain_mask.asDiagonal() * K;
    const Vec6 dx = K * y;
    const Mat6 IKH = Mat6::Identity() - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
    P_ = T(0.5) * (P_ + P_.transpose());
    Inject(dx);
    return nis / T(M);
  }

  void Inject(const Vec6& dx) {
    const QuatT dq = QuatFromRotationVector<T>(Vec3T(dx.template head<3>()));
    q_ = (dq * q_).normalized();
    bias_ += dx.template tail<3>();  // db = b_true - b_est
    // The earth-frame low-pass states were accumulated in the old estimated frame: carry them along.
    acc_lp_ = dq * acc_lp_;
    acc_lp1_ = dq * acc_lp1_;
    mag_lp_ = dq * mag_lp_;
  }

  // Counts a gated update (nis < 0: rejected) and keeps the time of continuous rejection that triggers the
  // recovery. A forced update keeps the recovery on until an innovation passes the gate again.
  static void CountGate(T nis, T gate, T period, uint32_t* used, uint32_t* rejected, T* reject_t) {
    if (nis < T(0)) {
      ++*rejected;
      *reject_t += period;
    } else {
      ++*used;
      if (nis <= gate * gate) *reject_t = T(0);
    }
  }

  void AccUpdate(T period) {
    const T n = acc_lp_.norm();
    if (!(n > T(1e-3))) return;
    const Vec3T u = acc_lp_ / n;  // estimated "up" specific-force direction in NED (expected (0, 0, -1))
    Eigen::Matrix<T, 2, 1> y(u.x(), u.y());
    Eigen::Matrix<T, 2, 6> H = Eigen::Matrix<T, 2, 6>::Zero();
    // u_est = u_true + u_true x dtheta with u_true = (0,0,-1): (dtheta_y, -dtheta_x).
    H(0, 1) = T(1);
    H(1, 0) = T(-1);
    // RMS of the acceleration the low-pass removed, as a fraction of g: what leaks through grows with it.
    const T dyn = p_.acc_dyn_gain * std::sqrt(acc_hp_energy_) / p_.gravity_mps2;
    T sigma = p_.acc_std_rad + dyn;
    const bool force = acc_reject_t_ >= p_.acc_recovery_s;
    if (force) sigma *= T(3);
    const Eigen::Matrix<T, 2, 2> R = Eigen::Matrix<T, 2, 2>::Identity() * (sigma * sigma);
    Vec6 mask;
    mask << T(1), T(1), T(0), T(1), T(1), T(1);  // gravity says nothing about heading
    CountGate(KalmanUpdate<2>(y, H, R, p_.acc_gate, mask, force), p_.acc_gate, period, &st_.acc_updates,
              &st_.acc_rejected, &acc_reject_t_);
  }

  void MagUpdate(T period) {
    const Vec3T& m = mag_lp_;
    const T h2 = m.x() * m.x() + m.y() * m.y();
    if (!(h2 > T(1e-12) * m.squaredNorm()) || !(h2 > T(0))) return;
    const T psi = std::atan2(m.y(), m.x());
    // dpsi/dm = (-m_y, m_x, 0) / h^2 and dm/ddtheta = Skew(m) (m_est = m_true + m_true x dtheta).
    const Eigen::Matrix<T, 1, 3> dpsi_dm(-m.y() / h2, m.x() / h2, T(0));
    Eigen::Matrix<T, 1, 6> H = Eigen::Matrix<T, 1, 6>::Zero();
    H.template head<3>() = dpsi_dm * Skew<T>(m);
    Eigen::Matrix<T, 1, 1> y;
    y(0) = psi;
    Eigen::Matrix<T, 1, 1> R;
    const bool force = mag_reject_t_ >= p_.mag_recovery_s;
    R(0) = p_.mag_std_rad * p_.mag_std_rad * (force ? T(9) : T(1));
    Vec6 mask;
    mask << T(0), T(0), T(1), T(1), T(1), T(1);  // consider the tilt states, never correct them
    CountGate(KalmanUpdate<1>(y, H, R, p_.mag_gate, mask, force), p_.mag_gate, period, &st_.mag_updates,
              &st_.mag_rejected, &mag_reject_t_);
  }

  void RestUpdate() {
    Eigen::Matrix<T, 3, 6> H = Eigen::Matrix<T, 3, 6>::Zero();
    // z = mean gyro = b_true; residual z - b_est = db.
    H.template rightCols<3>().setIdentity();
    const Vec3T y = rest_gyro_lp_ - bias_;
    const Eigen::Matrix<T, 3, 3> R =
        Eigen::Matrix<T, 3, 3>::Identity() * (p_.rest_bias_std_radps * p_.rest_bias_std_radps);
    Vec6 mask = Vec6::Ones();
    if (KalmanUpdate<3>(y, H, R, T(1e9), mask, true) >= T(0)) ++st_.rest_updates;
  }

  void UpdateRestDetector(T dt, const Vec3T& omega, const Vec3T& acc) {
    if (!rest_lp_init_) {
      rest_gyro_lp_ = omega;
      rest_acc_lp_ = acc;
      rest_lp_init_ = true;
    }
    const T a = Alpha(dt, p_.rest_tau_s);
    rest_gyro_lp_ += a * (omega - rest_gyro_lp_);
    rest_acc_lp_ += a * (acc - rest_acc_lp_);
    const bool quiet = (omega - rest_gyro_lp_).norm() < p_.rest_gyro_th_radps &&
                       (rest_gyro_lp_ - bias_).norm() < p_.rest_gyro_th_radps &&
                       (acc - rest_acc_lp_).norm() < p_.rest_acc_th_mps2 &&
                       std::fabs(rest_acc_lp_.norm() - p_.gravity_mps2) < p_.rest_acc_th_mps2;
    rest_quiet_t_ = quiet ? rest_quiet_t_ + dt : T(0);
    st_.at_rest = rest_quiet_t_ >= p_.rest_min_s;
  }

  void TrackMagnetic(T dt, const Vec3T& m_ned, const Vec3T& omega) {
    if (!(norm_ref_ > T(0))) {  // aligned by SetAttitude: the first field is the reference
      if (!(m_ned.norm() > T(0))) return;
      norm_ref_ = norm_lp_ = m_ned.norm();
      dip_ref_ = dip_lp_ = Dip(m_ned);
      mag_lp_ = m_ned;
      mag_lp_valid_ = true;
      return;
    }
    const T a = Alpha(dt, p_.mag_dist_tau_s);
    norm_lp_ += a * (m_ned.norm() - norm_lp_);
    dip_lp_ += a * (Dip(m_ned) - dip_lp_);
    const bool failed = std::fabs(norm_lp_ - norm_ref_) > p_.mag_norm_rel_th * norm_ref_ ||
                        std::fabs(dip_lp_ - dip_ref_) > p_.mag_dip_th_rad;
    mag_pass_t_ = failed ? T(0) : mag_pass_t_ + dt;
    const bool disturbed = mag_pass_t_ < p_.mag_min_undisturbed_s;
    if (!disturbed) {
      const T ar = Alpha(dt, p_.mag_ref_tau_s);
      norm_ref_ += ar * (norm_lp_ - norm_ref_);
      dip_ref_ += ar * (dip_lp_ - dip_ref_);
      if (st_.mag_disturbed_now || !mag_lp_valid_) {
        mag_lp_ = m_ned;  // restart the low-pass: what it held was measured before (or in) the disturbance
        mag_lp_valid_ = true;
      } else {
        mag_lp_ += Alpha(dt, p_.mag_tau_s) * (m_ned - mag_lp_);
      }
      cand_t_ = cand_rot_ = T(0);
      st_.mag_disturbed_now = false;
      return;
    }
    if (!st_.mag_disturbed_now) ++st_.mag_disturbed;
    st_.mag_disturbed_now = true;
    // Candidate new reference: steady norm and dip while the sensor turns.
    const bool steady = cand_t_ > T(0) &&
                        std::fabs(norm_lp_ - cand_norm_) < T(0.5) * p_.mag_norm_rel_th * cand_norm_ &&
                        std::fabs(dip_lp_ - cand_dip_) < T(0.5) * p_.mag_dip_th_rad;
    if (!steady) {
      cand_norm_ = norm_lp_;
      cand_dip_ = dip_lp_;
      cand_t_ = dt;
      cand_rot_ = T(0);
      return;
    }
    cand_t_ += dt;
    cand_rot_ += (omega - bias_).norm() * dt;
    const T ac = Alpha(dt, p_.mag_dist_tau_s * T(10));
    cand_norm_ += ac * (norm_lp_ - cand_norm_);
    cand_dip_ += ac * (dip_lp_ - cand_dip_);
    if (cand_t_ >= p_.mag_new_field_s && cand_rot_ >= p_.mag_new_field_min_rot_rad) {
      norm_ref_ = cand_norm_;
      dip_ref_ = cand_dip_;
      ++st_.mag_new_fields;
      cand_t_ = cand_rot_ = T(0);
    }
  }

  void HealthCheck() {
    bool ok = P_.allFinite();
    for (int i = 0; ok && i < 6; ++i) ok = P_(i, i) > T(0);
    if (ok) return;
    ++st_.covariance_resets;
    InitCovariance();
    if (!q_.coeffs().allFinite()) q_ = QuatT::Identity();
    if (!bias_.allFinite()) bias_.setZero();
  }

  AttitudeFilterParams<T> p_;
  QuatT q_;
  Vec3T bias_;
  Mat6 P_;
  AttitudeFilterStatus st_;
  Vec3T acc_lp_;   // output of the second low-pass stage (earth frame)
  Vec3T acc_lp1_;  // first stage
  bool acc_lp_init_ = false;
  Vec3T mag_lp_;
  bool mag_lp_valid_ = false;
  T norm_lp_{}, dip_lp_{}, norm_ref_{}, dip_ref_{};
  T cand_norm_{}, cand_dip_{}, cand_t_{}, cand_rot_{};
  T acc_hp_energy_{};
  T acc_reject_t_{};
  T mag_reject_t_{};
  T mag_pass_t_{};
  T since_update_{};
  Vec3T rest_gyro_lp_;
  Vec3T rest_acc_lp_;
  T rest_quiet_t_{};
  bool rest_lp_init_ = false;
};

}  // namespace tn::math::ins
