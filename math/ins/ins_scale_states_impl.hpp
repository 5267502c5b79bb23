// The optional scale-factor states (S = kNumStatesScale only: member templates, never instantiated
// with 16 states).
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// Model: omega_meas = (I + diag(kg)) omega + bg, f_meas = (I + diag(ka)) f + ba, corrected as the biases are,
// omega = (omega_meas - bg) / (1 + kg) per axis (the same for f). With k_true = k_est + dk the corrected rate
// and specific force err by diag(omega) dkg and diag(f) dka (first order), which enter the error dynamics
// beside the biases' -C dbg and -C dba (the same sign convention, docs/estimator.md):
//   phi' += -C diag(omega_body) dkg      dv' += -C diag(f_body) dka      dk' = -dk / tau + w

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::ResetScaleCovariance() {
  static_assert(W, "scale states only");
  const InsScaleParams<T>& sp = this->scale_params;
  for (int i = 0; i < 3; ++i) {
    P_(kGyroScale + i, kGyroScale + i) = sp.init_gyro_scale_std * sp.init_gyro_scale_std;
    P_(kAccelScale + i, kAccelScale + i) = sp.init_accel_scale_std * sp.init_accel_scale_std;
  }
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::AccumulateScaleInputs(const Vec3<T>& rate_body, const Vec3<T>& f_body, T dt) {
  static_assert(W, "scale states only");
  this->cov_dtheta_body_rad += rate_body * dt;
  this->cov_dv_body_mps += f_body * dt;
}

// The scale rows and columns of F X (see PredictCovariance), with the mean body rate and specific force of
// the steps this prediction covers (dt: their summed interval).
template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::ApplyScaleF(const StateMat<T, S>& x, const Mat3<T>& c, T dt,
                                     StateMat<T, S>* fx) const {
  static_assert(W, "scale states only");
  const Mat3<T> c_rate = c * (this->cov_dtheta_body_rad / dt).asDiagonal();
  const Mat3<T> c_f = c * (this->cov_dv_body_mps / dt).asDiagonal();
  fx->template block<3, S>(kVel, 0).noalias() -= c_f * x.template block<3, S>(kAccelScale, 0);
  fx->template block<3, S>(kAtt, 0).noalias() -= c_rate * x.template block<3, S>(kGyroScale, 0);
  const InsScaleParams<T>& sp = this->scale_params;
  const T beta_g = sp.gyro_scale_tau_s > T(0) ? T(-1) / sp.gyro_scale_tau_s : T(0);
  const T beta_a = sp.accel_scale_tau_s > T(0) ? T(-1) / sp.accel_scale_tau_s : T(0);
  fx->template block<3, S>(kGyroScale, 0) = beta_g * x.template block<3, S>(kGyroScale, 0);
  fx->template block<3, S>(kAccelScale, 0) = beta_a * x.template block<3, S>(kAccelScale, 0);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::AddScaleProcessNoise(T dt) {
  static_assert(W, "scale states only");
  const InsScaleParams<T>& sp = this->scale_params;
  const T q_kg = detail::BiasPsd<T>(sp.gyro_scale_std, sp.gyro_scale_tau_s) * dt;
  const T q_ka = detail::BiasPsd<T>(sp.accel_scale_std, sp.accel_scale_tau_s) * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kGyroScale + i, kGyroScale + i) += q_kg;
    P_(kAccelScale + i, kAccelScale + i) += q_ka;
  }
  this->cov_dtheta_body_rad.setZero();  // consumed by this prediction
  this->cov_dv_body_mps.setZero();
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::InjectScale(const StateVec<T, S>& dx) {
  static_assert(W, "scale states only");
  this->scale_g += dx.template segment<3>(kGyroScale);
  this->scale_a += dx.template segment<3>(kAccelScale);
}

}  // namespace tn::math::ins
