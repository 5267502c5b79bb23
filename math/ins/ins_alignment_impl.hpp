// Alignment: static levelling with the heading from the magnetometer or (in motion) the GNSS track
// (TryAlign), and the start of the filter after it or after Initialize (FinishAlign).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
void InsFilter<T, N, S>::FinishAlign(const Quat<T>& q, T tilt_std, T yaw_std) {
  (void)q;
  gyro_bias_radps_ = params_.init_gyro_bias_radps;
  accel_bias_mps2_ = params_.init_accel_bias_mps2;
  baro_bias_m_ = T(0);
  baro_init_ = false;
  if constexpr (kWithScale) {
    this->scale_g = this->scale_params.init_gyro_scale;
    this->scale_a = this->scale_params.init_accel_scale;
    this->cov_dtheta_body_rad.setZero();
    this->cov_dv_body_mps.setZero();
  }
  if constexpr (kWithAir) StartAir();
  ResetCovariance();
  P_(kAtt, kAtt) = P_(kAtt + 1, kAtt + 1) = tilt_std * tilt_std;
  P_(kAtt + 2, kAtt + 2) = yaw_std * yaw_std;
  aligned_ = true;
  flags_ |= kFlagAligned;
  // The smoother's chain starts here: a node of its own, not linked to anything before, emitted by the next
  // filter step (after the callers' last changes to P: TryAlign's position variance).
  TapEmit(filter_t_us_);
  TapCut();
  predictor_.Reset(nav_);
  imu_buf_.clear();
  arr_acc_.n = 0;
  arr_ready_.clear();
  gnss_stage_ = 0;
  still_stage_ = 0;
  if (params_.fusion_delay_s > T(0)) predictor_.PushState(filter_t_us_);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::TryAlign(const ImuSample<T>& s) {
  const Vec3<T> f = s.dv_body_mps / s.dt_s;
  align_f_sum_body_mps2_ += f * s.dt_s;
  align_w_sum_body_radps_ += s.dtheta_body_rad;
  align_f2_sum_m2ps4_ += f.squaredNorm() * s.dt_s;
  align_time_s_ += s.dt_s;
  if (align_time_s_ < params_.align_time_s) return;
  const Vec3<T> f_mean = align_f_sum_body_mps2_ / align_time_s_;
  const T f_var = align_f2_sum_m2ps4_ / align_time_s_ - f_mean.squaredNorm();
  const bool level_ok = f_mean.norm() > T(8) && f_mean.norm() < T(11.6);
  const bool still = f_var < T(0.04);
  const T speed = have_gnss_ && last_gnss_.has_vel ? last_gnss_.vel_ned_mps.template head<2>().norm() : T(0);
  const bool moving = have_gnss_ && last_gnss_.has_vel && speed > params_.motion_align_speed_mps;
  align_f_sum_body_mps2_.setZero();
  align_w_sum_body_radps_.setZero();
  align_f2_sum_m2ps4_ = T(0);
  align_time_s_ = T(0);
  if (!level_ok) return;
  // Levelling: the mean specific force is -g in the body frame (f = (0, 0, -g) level).
  Euler<T> e;
  e.roll_rad = std::atan2(-f_mean.y(), -f_mean.z());
  e.pitch_rad = std::atan2(f_mean.x(), std::sqrt(f_mean.y() * f_mean.y() + f_mean.z() * f_mean.z()));
  T tilt_std = still ? params_.init_tilt_std_rad : T(3) * params_.init_tilt_std_rad;
  T yaw_std;
  if (moving) {
    // In-motion: a vehicle moves forward, so the GNSS track is the heading to within its noise and the
    // crab angle; the filter's fine alignment takes over from there.
    e.yaw_rad = std::atan2(last_gnss_.vel_ned_mps.y(), last_gnss_.vel_ned_mps.x());
    yaw_std = T(0.1) + last_gnss_.vel_std_ned_mps.norm() / speed;
  } else if (still && have_mag_) {
    e.yaw_rad = T(0);
    const Vec3<T> m_lev = DcmFromEuler<T>(e) * last_mag_body_nt_;
    e.yaw_rad = tn::math::WrapPi<T>(params_.mag_declination_rad - std::atan2(m_lev.y(), m_lev.x()));
    yaw_std = params_.mag_heading_std_rad * T(2);
    mag_ref_strength_nt_ =
        params_.mag_ref_strength_nt > T(0) ? params_.mag_ref_strength_nt : last_mag_body_nt_.norm();
    mag_ref_dip_rad_ = std::atan2(m_lev.z(), std::sqrt(m_lev.x() * m_lev.x() + m_lev.y() * m_lev.y()));
    mag_ref_dip_known_ = true;
  } else {
    return;  // no heading source yet: keep levelling
  }
  Geodetic<T> pos;
  Vec3<T> vel = Vec3<T>::Zero();
  if (have_gnss_) {
    pos.lat_rad = static_cast<T>(last_gnss_.lat_rad);
    pos.lon_rad = static_cast<T>(last_gnss_.lon_rad);
    pos.h_m = last_gnss_.h_m;
    if (last_gnss_.has_vel) vel = last_gnss_.vel_ned_mps;
  }
  const Quat<T> q = QuatFromEuler<T>(e);
  if (nav_.Init(pos, vel, q) != StrapdownStatus::kOk) return;
  if (have_gnss_) {
    const Vec3<T> dpos = detail::NedDelta<T>(nav_.lat_rad_precise(), nav_.lon_rad_precise(), nav_.alt_m(),
                                             last_gnss_.lat_rad, last_gnss_.lon_rad, nav_.alt_m());
    (void)nav_.ApplyCorrection(dpos, Vec3<T>::Zero(), Vec3<T>::Zero());
    pos_known_ = true;
    last_gnss_fused_us_ = s.t_us;
  }
  filter_t_us_ = s.t_us;
  FinishAlign(q, tilt_std, yaw_std);
  if (have_gnss_) {
    const T sp = last_gnss_.pos_std_ned_m.norm();
    for (int i = 0; i < 3; ++i) P_(kPos + i, kPos + i) = sp * sp;
  } else {
    for (int i = 0; i < 3; ++i) P_(kPos + i, kPos + i) = T(1e12);
  }
}

}  // namespace tn::math::ins
