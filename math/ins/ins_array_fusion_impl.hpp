// Accelerometer-array rate aiding of the gyro bias: the window sums (AddArrayRate) and the 6-dof
// update of a closed window (FuseArrayWindow).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddArrayRate(const ArrayRateSample<T>& s) {
  if (!s.omega_outer_radps2.allFinite() || !std::isfinite(s.w_std_radps2)) return InsStatus::kNonFinite;
  if (!(s.w_std_radps2 > T(0)) || !(s.omega_outer_radps2.cwiseAbs().maxCoeff() <= T(1e4))) {
    return InsStatus::kOutOfRange;
  }
  if (!aligned_) return InsStatus::kNotAligned;
  if (s.t_us > last_imu_t_us_) return InsStatus::kBadTime;
  // The raw gyro rate of the IMU interval covering the sample: a pending (delayed) IMU sample, or the last
  // filtered step. Raw rates do not depend on the bias estimate, so the window's sums can be formed now.
  Vec3<T> g;
  T dt;
  if (s.t_us <= filter_t_us_) {
    // In T (float on target: no software double in the array-sample path); the difference is a few intervals.
    if (static_cast<T>(filter_t_us_ - s.t_us) >= last_dt_s_ * T(1e6)) {
      CountSaturating(&stats_[kMeasArray].too_late);
      return InsStatus::kTooLate;
    }
    g = last_gyro_radps_;
    dt = last_dt_s_;
  } else {
    int k = 0;
    while (k < imu_buf_.size() && imu_buf_[k].t_us < s.t_us) ++k;
    if (k == imu_buf_.size()) return InsStatus::kBadTime;  // not reachable while s.t_us <= last_imu_t_us_
    const ImuSample<T>& imu = imu_buf_[k];
    g = imu.dtheta_body_rad / imu.dt_s;
    dt = imu.dt_s;
  }
  ArrayWindow& w = arr_acc_;
  if (w.n > 0 &&
      (detail::Seconds<T>(s.t_us, w.t_first_us) > T(1) || detail::Seconds<T>(w.t_first_us, s.t_us) > T(1)))
    w.n = 0;
  if (w.n == 0) w = ArrayWindow{};
  if (w.n == 0 || s.t_us < w.t_first_us) w.t_first_us = s.t_us;
  if (s.t_us > w.t_last_us) w.t_last_us = s.t_us;
  const Mat3<T> m = T(0.5) * (s.omega_outer_radps2 + s.omega_outer_radps2.transpose());
  w.ws_sum += m - m.trace() * Mat3<T>::Identity();
  w.g_sum += g;
  w.gg_sum.noalias() += g * g.transpose();
  w.var_sum += s.w_std_radps2 * s.w_std_radps2;
  w.dt_sum += dt;
  if (++w.n < (params_.array_fuse_samples > 0 ? params_.array_fuse_samples : 1)) return InsStatus::kOk;
  InsStatus st = InsStatus::kOk;
  if (arr_ready_.PushDropOldest(w)) {
    CountSaturating(&stats_[kMeasArray].buffer_full);
    st = InsStatus::kBufferFull;
  }
  w.n = 0;
  if (arr_ready_.front().t_last_us <= filter_t_us_) {
    FuseDue(filter_t_us_);
    if (params_.fusion_delay_s > T(0)) SyncOutputToFilter();
  }
  return st;
}

// Accelerometer-array rate aiding. The array measures the symmetric part of W = [alpha]x + [omega]x^2,
// Ws = omega omega^T - |omega|^2 I (= M - trace(M) I for the decoder's M = omega omega^T), linearly in its
// readings. The model is omega = g - b with g the raw gyro rate of the IMU interval covering the sample and b
// the gyro bias, so Ws depends on b quadratically and on the sign of omega not at all. Over a window of n
// samples the mean prediction is exact in b: mean((g - b)(g - b)^T) = mean(g g^T) - mean(g) b^T - b mean(g)^T
// + b b^T (minus the gyro white-noise variance on the diagonal), so the window is fused once, with
// d(mean Ws)/d(dbg) from w_m = mean(g) - b:  diagonal k: +2 w_m,i (i != k);  off-diagonal jk: -w_m,k at i =
// j, -w_m,j at i = k. Noise of the means: var(W)/n on the diagonal, var(W)/(2n) off it, plus the gyro noise
// through H. One 6-dof chi-square gate (gate_chi2_6).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseArrayWindow(const ArrayWindow& w) {
  const T n = static_cast<T>(w.n);
  const Vec3<T> gm = w.g_sum / n;
  const Vec3<T> wm = gm - gyro_bias_radps_;
  const T var_g = params_.arw_rad_rt_s * params_.arw_rad_rt_s * n / w.dt_sum;
  const Mat3<T> q = w.gg_sum / n - gm * gyro_bias_radps_.transpose() - gyro_bias_radps_ * gm.transpose() +
                    gyro_bias_radps_ * gyro_bias_radps_.transpose() - var_g * Mat3<T>::Identity();
  const Mat3<T> ws_pred = q - q.trace() * Mat3<T>::Identity();
  const Mat3<T> ws_meas = w.ws_sum / n;
  const T var_w = w.var_sum / n;
  static constexpr int kJ[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int kK[6] = {0, 1, 2, 1, 2, 2};
  Eigen::Matrix<T, 6, 3> h = Eigen::Matrix<T, 6, 3>::Zero();
  Eigen::Matrix<T, 6, 1> nu, r;
  for (int i = 0; i < 6; ++i) {
    const int j = kJ[i], k = kK[i];
    nu(i) = ws_meas(j, k) - ws_pred(j, k);
    if (j == k) {
      for (int c = 0; c < 3; ++c) h(i, c) = (c == k) ? T(0) : T(2) * wm(c);
      r(i) = var_w / n;
    } else {
      h(i, j) = -wm(k);
      h(i, k) = -wm(j);
      r(i) = var_w / (T(2) * n);
    }
    r(i) += var_g * h.row(i).squaredNorm() / n;
  }
  const Mat3<T> pbb = P_.template block<3, 3>(kGyroBias, kGyroBias);
  Eigen::Matrix<T, 6, 6> s_mat = h * pbb * h.transpose();
  MeasStats& st = stats_[kMeasArray];
  const T tr_hph = s_mat.trace();
  const T tr_r = r.sum();
  r *= static_cast<T>(st.noise_scale);  // the noise in force (ins_consistency.hpp)
  s_mat.diagonal() += r;
  const Eigen::LDLT<Eigen::Matrix<T, 6, 6>> ldlt(s_mat);
  T nis = (ldlt.info() == Eigen::Success) ? nu.dot(ldlt.solve(nu)) : T(1e30);
  if (!std::isfinite(nis) || nis < T(0)) nis = T(1e30);
  const T ratio = nis / params_.gate_chi2_6;
  st.test_ratio = static_cast<float>(ratio);
  MonitorUpdate(&st, 6, nis, params_.gate_chi2_6, nu.squaredNorm(), tr_hph, tr_r);
  if (!(ratio <= T(1))) {
    ++st.rejected;
    ++st.consecutive_rejected;
    flags_ |= kFlagArrayRejected;
    return;
  }
  ++st.used;
  st.consecutive_rejected = 0;
  flags_ &= ~static_cast<uint32_t>(kFlagArrayRejected);
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  for (int i = 0; i < 6; ++i) {
    Row row;
    row.n = 3;
    for (int c = 0; c < 3; ++c) {
      row.idx[c] = kGyroBias + c;
      row.val[c] = h(i, c);
    }
    FuseScalarJoseph(row, r(i), nu(i) - h.row(i).dot(dx.template segment<3>(kGyroBias)), &dx);
  }
  HealthCheck(true);
  Inject(dx);
}

}  // namespace tn::math::ins
