// GNSS fusion: the first fix of an attitude-only start, velocity and position (with lever arm) updates,
// at once or spread over work slots (RunGnssStage).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
void InsFilter<T, N, S>::TakeFirstFix(const GnssSample<T>& g) {
  const Vec3<T> lever_ned = nav_.q_ned_from_body().toRotationMatrix() * params_.lever_arm_body_m;
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  dx.template segment<3>(kPos) = detail::NedDelta<T>(nav_.lat_rad_precise(), nav_.lon_rad_precise(),
                                                     nav_.alt_m(), g.lat_rad, g.lon_rad, g.h_m) -
                                 lever_ned;
  if (g.has_vel) dx.template segment<3>(kVel) = GnssVelInnovation(g);
  TapCut();
  Inject(dx);
  const Vec3<T> var_p = g.pos_std_ned_m.cwiseProduct(g.pos_std_ned_m);
  ResetBlock3(kPos, var_p.data());
  if (g.has_vel) {
    const Vec3<T> var_v = g.vel_std_ned_mps.cwiseProduct(g.vel_std_ned_mps);
    ResetBlock3(kVel, var_v.data());
  }
  pos_known_ = true;
  last_gnss_fused_us_ = g.t_us;
  ++stats_[kMeasGnssPos].used;
  if (g.has_vel) ++stats_[kMeasGnssVel].used;
}

template <typename T, int N, int S>
Vec3<T> InsFilter<T, N, S>::GnssVelInnovation(const GnssSample<T>& g) const {
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> v_ant = nav_.vel_ned_mps() + c * last_rate_radps_.cross(params_.lever_arm_body_m);
  return g.vel_ned_mps - v_ant;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnss(const GnssSample<T>& g) {
  if (!pos_known_) {
    TakeFirstFix(g);
    return;
  }
  if (!params_.spread_gnss_update) {
    // Velocity first (it carries the attitude information in motion), then the position.
    if (g.has_vel) FuseGnssVel(g, GnssVelInnovation(g));
    FuseGnssPos(g, T(0));
    return;
  }
  // Spread: stage the fix; RunGnssStage fuses it over the next work slots. A fix that finds the previous one
  // still staged (fixes closer than a few filter steps) finishes that one first.
  while (gnss_stage_ != 0) RunGnssStage();
  gnss_stage_fix_.t_us = g.t_us;
  gnss_stage_fix_.lat_rad = g.lat_rad;
  gnss_stage_fix_.lon_rad = g.lon_rad;
  gnss_stage_fix_.h_m = g.h_m;
  gnss_stage_fix_.pos_std_ned_m = g.pos_std_ned_m;
  gnss_stage_fix_.vel_std_ned_mps = g.vel_std_ned_mps;
  if (g.has_vel) {
    gnss_stage_vel_nu_ned_mps_ = GnssVelInnovation(g);
    gnss_stage_dv_ned_mps_.setZero();
    gnss_stage_ = 1;
  } else {
    gnss_stage_ = 2;
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::RunGnssStage() {
  if (gnss_stage_ == 1) {
    gnss_stage_ = 0;  // before fusing: Inject must not count this update's own correction
    FuseGnssVel(StagedFix(), gnss_stage_vel_nu_ned_mps_ - gnss_stage_dv_ned_mps_);
    gnss_stage_ = 2;
  } else if (gnss_stage_ == 2) {
    gnss_stage_ = 0;
    FuseGnssPos(StagedFix(), detail::Seconds<T>(filter_t_us_, gnss_stage_fix_.t_us));
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnssVel(const GnssSample<T>& g, const Vec3<T>& nu) {
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kVel, nu, g.vel_std_ned_mps.cwiseProduct(g.vel_std_ned_mps), rows, innov, r);
  StateVec<T, S> dx;
  MeasStats& st = stats_[kMeasGnssVel];
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasGnssVel, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagGnssVelRejected);
  } else {
    flags_ |= kFlagGnssVelRejected;
    const T tol = params_.reset_consistency_m * T(0.1) + T(3) * g.vel_std_ned_mps.norm();
    (void)RecoverAfterRejections(kVel, nu, r, tol, &rej_vel_innov_ned_mps_, &st);
  }
}

// Position of the antenna at the fix's time of validity; elapsed_s > 0: the filter state is that much later
// and is moved back by its velocity (spread updates).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnssPos(const GnssSample<T>& g, T elapsed_s) {
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> lever_ned = c * params_.lever_arm_body_m;
  const Vec3<T> nu = detail::NedDelta<T>(nav_.lat_rad_precise(), nav_.lon_rad_precise(), nav_.alt_m(),
                                         g.lat_rad, g.lon_rad, g.h_m) -
                     lever_ned + nav_.vel_ned_mps() * elapsed_s;
  const Mat3<T> h_att = -Skew<T>(lever_ned);  // d(C l) = phi x (C l)
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kPos, nu, g.pos_std_ned_m.cwiseProduct(g.pos_std_ned_m), rows, innov, r);
  for (int i = 0; i < 3; ++i) {
    rows[i].n = 4;
    for (int j = 0; j < 3; ++j) {
      rows[i].idx[1 + j] = kAtt + j;
      rows[i].val[1 + j] = h_att(i, j);
    }
  }
  // The height innovation for the overconfidence rule's barometer test (ins_recovery_impl.hpp); a 2D fix's
  // placeholder height (a huge sigma) says nothing.
  if (g.pos_std_ned_m(2) < T(100)) {
    gnss_up_nu_m_ = -nu(2);
    gnss_up_nu_us_ = g.t_us;
  }
  StateVec<T, S> dx;
  MeasStats& st = stats_[kMeasGnssPos];
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasGnssPos, &dx)) {
    Inject(dx);
    last_gnss_fused_us_ = g.t_us;
    pos_known_ = true;
    flags_ &= ~static_cast<uint32_t>(kFlagGnssPosRejected);
    return;
  }
  flags_ |= kFlagGnssPosRejected;
  NoteRejection(kMeasGnssPos, g.t_us, nu);
  const auto n_common = static_cast<uint32_t>(params_.common_cause_rejections);
  if (st.consecutive_rejected >= n_common && RejectingToo(kMeasBaro, g.t_us, n_common)) {
    ResetOverconfident(g.t_us, nu, r);  // ins_recovery_impl.hpp
    flags_ |= kFlagGnssPosReset;
    return;
  }
  const T tol = params_.reset_consistency_m + T(3) * g.pos_std_ned_m.norm();
  if (RecoverAfterRejections(kPos, nu, r, tol, &rej_pos_innov_ned_m_, &st)) {
    last_gnss_fused_us_ = g.t_us;
    pos_known_ = true;
    flags_ |= kFlagGnssPosReset;
  }
}

}  // namespace tn::math::ins
