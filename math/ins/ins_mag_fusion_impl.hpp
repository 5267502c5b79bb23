// Magnetometer fusion: the field's strength and dip test, the heading update, the innovation monitor
// of the z gyro bias and the yaw recovery.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseMag(const MagSample<T>& m) {
  MeasStats& st = stats_[kMeasMag];
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> m_ned = c * m.mag_body_nt;
  const T strength = m.mag_body_nt.norm();
  const T horiz = std::sqrt(m_ned.x() * m_ned.x() + m_ned.y() * m_ned.y());
  const T dip = std::atan2(m_ned.z(), horiz);
  if (!(mag_ref_strength_nt_ > T(0)))
    mag_ref_strength_nt_ = params_.mag_ref_strength_nt > T(0) ? params_.mag_ref_strength_nt : strength;
  if (!mag_ref_dip_known_) {
    mag_ref_dip_rad_ = dip;
    mag_ref_dip_known_ = true;
  }
  // A magnet or steel nearby changes the field's strength and dip: such a sample never reaches the attitude.
  if (std::fabs(strength / mag_ref_strength_nt_ - T(1)) > params_.mag_strength_tol ||
      std::fabs(dip - mag_ref_dip_rad_) > params_.mag_dip_tol_rad || horiz < T(0.05) * strength) {
    flags_ |= kFlagMagDisturbed;
    ++st.rejected;
    st.test_ratio = 99.0f;
    return;
  }
  flags_ &= ~static_cast<uint32_t>(kFlagMagDisturbed);
  // Heading measurement (not the 3-axis field): no field model or body-bias states, and one scalar gate
  // covers it (docs/estimator.md).
  const T nu = tn::math::WrapPi<T>(params_.mag_declination_rad - std::atan2(m_ned.y(), m_ned.x()));
  const T d = c(0, 0) * c(0, 0) + c(1, 0) * c(1, 0);
  if (d < T(1e-3)) return;
  Row row;
  row.n = 3;
  row.idx[0] = kAtt;
  row.val[0] = -c(2, 0) * c(0, 0) / d;
  row.idx[1] = kAtt + 1;
  row.val[1] = -c(2, 0) * c(1, 0) / d;
  row.idx[2] = kAtt + 2;
  row.val[2] = T(1);
  const T r = params_.mag_heading_std_rad * params_.mag_heading_std_rad;
  // Innovation monitor: heading innovations that keep one sign (their 40-sample low-pass beyond 0.6
  // sigma, 3.7 sigma of that low-pass for white innovations) mean the z-gyro bias moves faster than its
  // process noise allows (a temperature ramp): reopen its variance by 20% per sample until the innovations
  // are white again.
  T s_yaw = r;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) s_yaw += row.val[a] * P_(row.idx[a], row.idx[b]) * row.val[b];
  }
  yaw_innov_lp_ += T(0.05) * (nu / std::sqrt(s_yaw) - yaw_innov_lp_);
  if (std::fabs(yaw_innov_lp_) > T(0.6)) {
    const int bz = kGyroBias + 2;
    const T k = std::sqrt(T(1.2));
    // Smoother: P -> K P K (K = I with k at bz) is the transition x -> K x, not added noise: it joins phi
    // (so that P_prior = phi P_post phi^T + Q still holds), or the node's update block if one is open.
    if constexpr (kWithTap) {
      if (this->smoother_tap != nullptr && !this->smoother_tap->open && this->smoother_tap->chained) {
        this->smoother_tap->node.phi.row(bz) *= k;
      }
    }
    P_.row(bz) *= k;
    P_.col(bz) *= k;
  }
  StateVec<T, S> dx;
  // Heading only: roll and pitch get no gain (Schmidt's "consider" states; the Joseph form keeps their
  // covariance right for that gain). The innovation is the azimuth of the field projected with the estimated
  // tilt, so a tilt error enters it times tan(dip) (2.2 at a dip of 66 deg), and a consumer magnetometer's
  // errors (body biases, motor currents) go the same way: with a gain on the tilt the compass moved roll and
  // pitch that the accelerometers and GNSS know better (docs/estimator.md "Magnetometer on flights"). The row
  // keeps its tilt terms, so the gate and the heading's gain see the tilt's share of the heading variance.
  constexpr uint32_t kTiltStates = (1u << kAtt) | (1u << (kAtt + 1));
  if (FuseVector(1, &row, &nu, &r, params_.gate_chi2_1, kMeasMag, &dx, kTiltStates)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagMagRejected);
    return;
  }
  flags_ |= kFlagMagRejected;
  // Recovery: the undisturbed compass consistently disagrees (the heading ran away, e.g. an unmodelled gyro
  // bias ramp): take its heading and reopen the yaw and z-gyro-bias uncertainty.
  if (st.consecutive_rejected > 1 &&
      std::fabs(tn::math::WrapPi<T>(nu - rej_yaw_innov_rad_)) > T(5) * params_.mag_heading_std_rad) {
    st.consecutive_rejected = 1;
  }
  rej_yaw_innov_rad_ = nu;
  if (st.consecutive_rejected >= static_cast<uint32_t>(params_.reset_after_rejections)) {
    StateVec<T, S> dx_reset = StateVec<T, S>::Zero();
    dx_reset(kAtt + 2) = nu;
    TapCut();
    Inject(dx_reset);
    P_.row(kAtt + 2).setZero();
    P_.col(kAtt + 2).setZero();
    P_(kAtt + 2, kAtt + 2) = r;
    const int bz = kGyroBias + 2;
    const T vb = params_.init_gyro_bias_std_radps * params_.init_gyro_bias_std_radps;
    if (P_(bz, bz) < vb) {
      const T s = std::sqrt(vb / P_(bz, bz));
      P_.row(bz) *= s;
      P_.col(bz) *= s;
    }
    ++st.resets;
    st.consecutive_rejected = 0;
    flags_ |= kFlagYawReset;
  }
}

}  // namespace tn::math::ins
