// Still (zero velocity and zero angular rate) updates, at once or spread over work slots.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// The still hint at the step it is due: both updates there, or (spread) what they need of that step staged:
// the velocity (plus what other updates inject before the zero-velocity one is fused) and the raw gyro rate
// of that IMU interval, so that the updates in later work slots still measure the unit at the hint's time (a
// later interval is not covered by the hint, and is another noise sample: the zero-rate update of one 5 ms
// interval carries the gyro's white noise, which would then differ from the unspread filter's).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseStill() {
  if (!params_.spread_still_update) {
    if (FuseZeroVelocity(nav_.vel_ned_mps())) FuseZeroRate(last_rate_radps_);
    return;
  }
  still_stage_vel_ned_mps_ = nav_.vel_ned_mps();
  still_stage_gyro_radps_ = last_gyro_radps_;
  still_stage_ = 1;  // a pending hint is replaced by this newer one
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::RunStillStage() {
  if (still_stage_ == 1) {
    still_stage_ = 0;  // before fusing: Inject must not count this update's own correction
    if (FuseZeroVelocity(still_stage_vel_ned_mps_)) still_stage_ = 2;
  } else if (still_stage_ == 2) {
    still_stage_ = 0;
    FuseZeroRate(still_stage_gyro_radps_ -
                 gyro_bias_radps_);  // the bias as corrected since (the unspread step's rate)
  }
}

template <typename T, int N, int S>
bool InsFilter<T, N, S>::FuseZeroVelocity(const Vec3<T>& v_ned_mps) {
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kVel, -v_ned_mps, Vec3<T>::Constant(params_.zupt_std_mps * params_.zupt_std_mps), rows, innov,
              r);
  StateVec<T, S> dx;
  if (!FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasStill, &dx)) {
    flags_ |= kFlagStillRejected;
    return false;
  }
  flags_ &= ~static_cast<uint32_t>(kFlagStillRejected);
  Inject(dx);
  return true;
}

// Zero angular rate: the measured (bias-corrected) rate is the Earth's rate seen in the body frame, so the
// remainder is gyro bias error.
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseZeroRate(const Vec3<T>& rate_body_radps) {
  Row rows[3];
  T innov[3], r[3];
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> w_ie_body = c.transpose() * EarthRateNed_radps<T>(nav_.lat_rad());
  const Vec3<T> nu_w = rate_body_radps - w_ie_body;
  DirectRows3(kGyroBias, nu_w, Vec3<T>::Constant(params_.zaru_std_radps * params_.zaru_std_radps), rows,
              innov, r);
  StateVec<T, S> dx;
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasStill, &dx)) Inject(dx);
}

}  // namespace tn::math::ins
