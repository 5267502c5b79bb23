// The measurement update every source uses: the chi-square gate and the sequential scalar Joseph
// updates (FuseVector, FuseScalarJoseph), the direct rows, and the recovery rule after consistent rejections.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// One scalar update z = H x + v, var(v) = r, with H sparse (row.n entries). With h = P H^T, s = H h + r and
// K = h / s, the Joseph form (I - K H) P (I - K H)^T + K r K^T expands, for ANY gain K, to
//   P' = P - K h^T - h K^T + s K K^T = P + K u^T + u K^T,   u = (s / 2) K - h,
// a symmetric rank-two update: one triangle (136 entries, two multiply-adds each) is computed and mirrored,
// O(n^2) instead of the dense 16x16 products (about 8,000 -> 1,500 instructions per scalar on the M4F). It is
// still the Joseph form, not P - K h^T: a rounding error dK in the float gain only adds dK s dK^T (second
// order, positive semi-definite) where the short form would take it to first order, and P stays exactly
// symmetric. The per-entry rounding left (a few ulp of each entry) is what the health check after every
// update guards against (non-positive or non-finite variances reset P, correlations beyond +-1 are clamped).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseScalarJoseph(const Row& row, T r, T innov_eff, StateVec<T, S>* dx,
                                          uint32_t no_gain_mask) {
  TapOpen();
  StateVec<T, S> h = StateVec<T, S>::Zero();  // P H^T
  for (int k = 0; k < row.n; ++k) h += P_.col(row.idx[k]) * row.val[k];
  T s = r;
  for (int k = 0; k < row.n; ++k) s += row.val[k] * h(row.idx[k]);
  if (!(s > T(0)) || !std::isfinite(s)) return;
  StateVec<T, S> k_gain = h / s;
  for (int j = 0; no_gain_mask != 0u && j < S; ++j) {
    if ((no_gain_mask >> j) & 1u) k_gain(j) = T(0);
  }
  *dx += k_gain * innov_eff;
  const StateVec<T, S> u = (T(0.5) * s) * k_gain - h;
  for (int j = 0; j < S; ++j) {
    const T kj = k_gain(j);
    const T uj = u(j);
    for (int i = 0; i <= j; ++i) {
      const T pij = P_(i, j) + (k_gain(i) * uj + u(i) * kj);
      P_(i, j) = pij;
      P_(j, i) = pij;
    }
  }
}

template <typename T, int N, int S>
bool InsFilter<T, N, S>::FuseVector(int m, const Row* rows, const T* innov, const T* r, T chi2_gate,
                                    MeasKind kind, StateVec<T, S>* dx_out, uint32_t no_gain_mask) {
  MeasStats& st = stats_[kind];
  // The noise in force: the stated noise times the kind's adapted scale (ins_consistency.hpp).
  const T scale = static_cast<T>(st.noise_scale);
  T rs[3] = {};
  T tr_r = T(0);
  for (int i = 0; i < m; ++i) {
    rs[i] = r[i] * scale;
    tr_r += r[i];
  }
  // Innovation covariance S = H P H^T + R, padded to 3x3 with identity (same NIS).
  Mat3<T> s_mat = Mat3<T>::Identity();
  Vec3<T> nu = Vec3<T>::Zero();
  T tr_s = T(0);
  for (int i = 0; i < m; ++i) {
    nu(i) = innov[i];
    for (int j = 0; j < m; ++j) {
      T sij = (i == j) ? rs[i] : T(0);
      for (int a = 0; a < rows[i].n; ++a) {
        for (int b = 0; b < rows[j].n; ++b)
          sij += rows[i].val[a] * P_(rows[i].idx[a], rows[j].idx[b]) * rows[j].val[b];
      }
      s_mat(i, j) = sij;
    }
    tr_s += s_mat(i, i);
  }
  const Eigen::LDLT<Mat3<T>> ldlt(s_mat);
  T nis = (ldlt.info() == Eigen::Success) ? nu.dot(ldlt.solve(nu)) : T(1e30);
  if (!std::isfinite(nis) || nis < T(0)) nis = T(1e30);
  const T ratio = nis / chi2_gate;
  st.test_ratio = static_cast<float>(ratio);
  float z[3] = {0.0f, 0.0f, 0.0f};
  for (int i = 0; i < m; ++i) z[i] = static_cast<float>(innov[i] / std::sqrt(r[i]));
  MonitorUpdate(&st, m, nis, chi2_gate, nu.squaredNorm(), tr_s - scale * tr_r, tr_r, z);
  if (!(ratio <= T(1))) {
    ++st.rejected;
    ++st.consecutive_rejected;
    return false;
  }
  ++st.used;
  st.consecutive_rejected = 0;
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  for (int i = 0; i < m; ++i) {
    T hdx = T(0);
    for (int a = 0; a < rows[i].n; ++a) hdx += rows[i].val[a] * dx(rows[i].idx[a]);
    FuseScalarJoseph(rows[i], rs[i], innov[i] - hdx, &dx, no_gain_mask);
  }
  HealthCheck(true);
  if (dx_out != nullptr) *dx_out = dx;
  return true;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::MonitorUpdate(MeasStats* st, int m, T nis, T gate, T innov_sq, T tr_hph, T tr_r,
                                       const float* z) {
  // A kind of another sensor (GNSS position and velocity are one receiver) judged high as well: a common
  // cause. The constraints (still, NHC) are no other sensor: their innovation is the filter's own velocity,
  // which an overconfident source drags with it.
  const int kind = static_cast<int>(st - stats_);
  const bool gnss = kind == kMeasGnssPos || kind == kMeasGnssVel;
  bool other_high = false;
  for (int k = 0; k < kNumOwnKinds; ++k) {  // the kinds this build keeps statistics for
    if (k == kind || k == kMeasStill || k == kMeasNhc) continue;
    if (gnss && (k == kMeasGnssPos || k == kMeasGnssVel)) continue;
    if (stats_[k].verdict == kVerdictHigh) other_high = true;
  }
  // A rejected update enters at the gate (ins_consistency.hpp): its innovation scaled like innov_sq.
  float zs[3] = {0.0f, 0.0f, 0.0f};
  if (z != nullptr) {
    const float shrink = (nis > gate && std::isfinite(nis)) ? std::sqrt(static_cast<float>(gate / nis))
                                                            : (nis > gate ? 0.0f : 1.0f);
    for (int i = 0; i < m && i < 3; ++i) zs[i] = z[i] * shrink;
  }
  const float corr = detail::UpdateCorrelation(&innov_corr_[kind], m, z != nullptr ? zs : nullptr,
                                               params_.nis_window, static_cast<float>(params_.adapt_rho_max));
  detail::UpdateConsistency(st, m, static_cast<float>(nis), static_cast<float>(gate),
                            static_cast<float>(innov_sq), static_cast<float>(tr_hph),
                            static_cast<float>(tr_r), params_.nis_window,
                            static_cast<float>(params_.noise_scale_max), params_.adapt_noise, !other_high,
                            corr, params_.adapt_after);
}

// Plausible biases (InsParams::bias_hold_sigmas): a component beyond its bound from its initial value (the
// barometer's: from its reference) is set to the bound and its covariance row and column decoupled (the
// variance kept), so that no update moves it further through a correlation; kFlagBiasHeld while any is held,
// bias_holds() counts the components newly held.
template <typename T, int N, int S>
void InsFilter<T, N, S>::HoldBiases() {
  const T k = params_.bias_hold_sigmas;
  if (!(k > T(0)) || in_hold_) return;
  const T bound_g = k * std::sqrt(params_.init_gyro_bias_std_radps * params_.init_gyro_bias_std_radps +
                                  params_.gyro_bias_std_radps * params_.gyro_bias_std_radps);
  const T bound_a = k * std::sqrt(params_.init_accel_bias_std_mps2 * params_.init_accel_bias_std_mps2 +
                                  params_.accel_bias_std_mps2 * params_.accel_bias_std_mps2);
  const T baro_t_s = detail::Seconds<T>(filter_t_us_, baro_ref_t_us_);
  const T bound_b = k * std::sqrt(params_.init_baro_bias_std_m * params_.init_baro_bias_std_m +
                                  params_.baro_bias_rw_m_rt_s * params_.baro_bias_rw_m_rt_s * baro_t_s);
  auto hold = [this](T* b, T centre, T bound, int idx) {
    const T d = *b - centre;
    const uint8_t bit = static_cast<uint8_t>(1u << (idx - kGyroBias));
    if (std::fabs(d) > bound) {
      const T excess = d - (d > T(0) ? bound : -bound);
      const T var = P_(idx, idx);
      if (params_.bias_hold_project && var > T(0)) {
        // The constrained estimate closest in the metric of P^-1 (estimate projection, Simon 2010, "Kalman
        // filtering with state constraints: a survey of linear and nonlinear algorithms", IET Control Theory
        // & Applications 4(8), with W = P^-1): x - P e_i (x_i - bound) / P_ii. P is kept.
        const StateVec<T, S> dx = P_.col(idx) * (-excess / var);
        in_hold_ = true;
        Inject(dx);
        in_hold_ = false;
        *b = centre + (d > T(0) ? bound : -bound);  // exactly at the bound (the rounding of the projection)
      } else {
        *b = centre + (d > T(0) ? bound : -bound);
        P_.row(idx).setZero();
        P_.col(idx).setZero();
        P_(idx, idx) = var;
      }
      if ((bias_held_ & bit) == 0u) ++bias_holds_;
      bias_held_ = static_cast<uint8_t>(bias_held_ | bit);
    } else if (std::fabs(d) < bound) {
      bias_held_ = static_cast<uint8_t>(bias_held_ & ~bit);
    }
  };
  for (int i = 0; i < 3; ++i) {
    hold(&gyro_bias_radps_(i), params_.init_gyro_bias_radps(i), bound_g, kGyroBias + i);
    hold(&accel_bias_mps2_(i), params_.init_accel_bias_mps2(i), bound_a, kAccelBias + i);
  }
  if (baro_init_) hold(&baro_bias_m_, baro_ref_m_, bound_b, kBaroBias);
  if (bias_held_ != 0u) {
    flags_ |= kFlagBiasHeld;
  } else {
    flags_ &= ~static_cast<uint32_t>(kFlagBiasHeld);
  }
}

// Recovery rule: a run of rejected samples whose innovations agree with each other within tol (the sensor,
// not one bad sample, says the estimate is elsewhere, e.g. after a tunnel) resets the 3-state block at
// `first` to the measurement, with the measurement's variance and no correlations. Returns true when it
// reset.
template <typename T, int N, int S>
bool InsFilter<T, N, S>::RecoverAfterRejections(int first, const Vec3<T>& nu, const T* r, T tol,
                                                Vec3<T>* last_nu, MeasStats* st) {
  if (st->consecutive_rejected > 1 && (nu - *last_nu).norm() > tol) st->consecutive_rejected = 1;
  *last_nu = nu;
  if (st->consecutive_rejected < static_cast<uint32_t>(params_.reset_after_rejections)) return false;
  StateVec<T, S> dx_reset = StateVec<T, S>::Zero();
  dx_reset.template segment<3>(first) = nu;
  TapCut();
  Inject(dx_reset);
  ResetBlock3(first, r);
  ++st->resets;
  st->consecutive_rejected = 0;
  return true;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetBlock3(int first, const T* var) {
  P_.template block<3, S>(first, 0).setZero();
  P_.template block<S, 3>(0, first).setZero();
  for (int i = 0; i < 3; ++i) P_(first + i, first + i) = var[i];
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::DirectRows3(int first, const Vec3<T>& nu, const Vec3<T>& var, Row* rows, T* innov,
                                     T* r) {
  for (int i = 0; i < 3; ++i) {
    rows[i].n = 1;
    rows[i].idx[0] = first + i;
    rows[i].val[0] = T(1);
    innov[i] = nu(i);
    r[i] = var(i);
  }
}

}  // namespace tn::math::ins
