// Covariance prediction: the strapdown step of the delayed filter, the error dynamics F and process
// noise Q (P += dt (F P + P F^T) + dt^2 F P F^T + Q dt), the covariance reset and the health check.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// Unnamed namespace in a header: the *_impl.hpp files are included only by the three instantiation files.
namespace {

// Caps of the variances the health check enforces (units of each state squared).
template <typename T, int S = kNumStates>
T MaxVariance(int i) {
  if constexpr (S == kNumStatesScale) {
    if (i >= kNumStates) return T(1e-2);  // scale factors: 10 %
  }
  if constexpr (S == kNumStatesAir) {
    if (i == kAirspeedScale) return T(1e-2);  // airspeed scale: 10 %
    if (i >= kNumStates) return T(2500);      // wind: 50 m/s
  }
  if (i < kVel) return T(1e14);
  if (i < kAtt) return T(1e6);
  if (i < kGyroBias) return T(10);
  if (i < kAccelBias) return T(1);
  if (i < kBaroBias) return T(100);
  return T(1e8);
}

}  // namespace

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetCovariance() {
  const InsParams<T>& p = params_;
  P_.setZero();
  for (int i = 0; i < 3; ++i) {
    P_(kPos + i, kPos + i) = p.init_pos_std_m * p.init_pos_std_m;
    P_(kVel + i, kVel + i) = p.init_vel_std_mps * p.init_vel_std_mps;
    P_(kAtt + i, kAtt + i) =
        (i < 2 ? p.init_tilt_std_rad * p.init_tilt_std_rad : p.init_yaw_std_rad * p.init_yaw_std_rad);
    P_(kGyroBias + i, kGyroBias + i) = p.init_gyro_bias_std_radps * p.init_gyro_bias_std_radps;
    P_(kAccelBias + i, kAccelBias + i) = p.init_accel_bias_std_mps2 * p.init_accel_bias_std_mps2;
  }
  P_(kBaroBias, kBaroBias) = p.init_baro_bias_std_m * p.init_baro_bias_std_m;
  if constexpr (kWithScale) ResetScaleCovariance();
  if constexpr (kWithAir) ResetAirCovariance();
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::Predict(const Vec3<T>& dtheta, const Vec3<T>& dv, T dt, T extra_att_var,
                                 T extra_vel_var) {
  const Vec3<T> dth = dtheta - gyro_bias_radps_ * dt;
  const Vec3<T> dvc = dv - accel_bias_mps2_ * dt;
  last_gyro_radps_ = dtheta / dt;
  last_dt_s_ = dt;
  last_rate_radps_ = Scaled<0>(dth) / dt;
  last_accel_mps2_ = Scaled<1>(dvc) / dt;
  if constexpr (kWithScale) AccumulateScaleInputs(last_rate_radps_, last_accel_mps2_, dt);
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> f_ned = c * last_accel_mps2_;
  last_f_ned_mps2_ = f_ned;
  const T lat = nav_.lat_rad();
  const T h = nav_.alt_m();
  const Vec3<T> v = nav_.vel_ned_mps();
  if (nav_.UpdateIncrements(Scaled<0>(dth), Scaled<1>(dvc), dt) != StrapdownStatus::kOk) {
    flags_ |= kFlagMechanizationFault;
  }
  // Covariance prediction every cov_predict_every-th step over the steps' summed interval, with their mean
  // specific force (the error dynamics change little in 10 ms; the mechanization above runs every step).
  if (params_.cov_predict_every > 1) {
    cov_dt_s_ += dt;
    cov_f_dt_ned_mps_ += f_ned * dt;
    cov_extra_att_var_rad2_ += extra_att_var;
    cov_extra_vel_var_m2ps2_ += extra_vel_var;
    if (++cov_count_ < params_.cov_predict_every) return;
    PredictCovariance(cov_dt_s_, cov_f_dt_ned_mps_ / cov_dt_s_, c, lat, h, v, cov_extra_att_var_rad2_,
                      cov_extra_vel_var_m2ps2_);
    cov_count_ = 0;
    cov_dt_s_ = T(0);
    cov_f_dt_ned_mps_.setZero();
    cov_extra_att_var_rad2_ = cov_extra_vel_var_m2ps2_ = T(0);
    return;
  }
  PredictCovariance(dt, f_ned, c, lat, h, v, extra_att_var, extra_vel_var);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::PredictCovariance(T dt, const Vec3<T>& f_ned, const Mat3<T>& c, T lat, T h,
                                           const Vec3<T>& v, T extra_att_var, T extra_vel_var) {
  // --- Error dynamics F (block-sparse), P += dt (F P + P F^T) + Q dt.
  const T sl = std::sin(lat), cl = std::cos(lat);
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h;
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h;
  const Vec3<T> w_ie = EarthRateNed_radps<T>(sl, cl);
  const Vec3<T> w_en = TransportRateNed_radps<T>(sl, cl, rn, rm, v);
  Mat3<T> dwen_dv = Mat3<T>::Zero();  // d(w_en)/d(v)
  dwen_dv(0, 1) = T(1) / rn;
  dwen_dv(1, 0) = T(-1) / rm;
  dwen_dv(2, 1) = -(sl / cl) / rn;
  const Mat3<T> f_vv = -Skew<T>(T(2) * w_ie + w_en) + Skew<T>(v) * dwen_dv;
  const Mat3<T> f_va = -Skew<T>(f_ned);
  const Mat3<T> f_aa = -Skew<T>(w_ie + w_en);
  const T g_over_r =
      T(2) * T(kStandardGravity_mps2) / rm;  // d(g_down)/d(dp_down): the vertical channel's instability

  const T kg = params_.gyro_bias_tau_s > T(0) ? T(-1) / params_.gyro_bias_tau_s : T(0);
  const T ka = params_.accel_bias_tau_s > T(0) ? T(-1) / params_.accel_bias_tau_s : T(0);
  // F X for the block-sparse F (rows: position, velocity, attitude, biases).
  auto apply_f = [&](const StateMat<T, S>& x, StateMat<T, S>* fx) {
    fx->template block<3, S>(kPos, 0) = x.template block<3, S>(kVel, 0);
    fx->template block<3, S>(kVel, 0).noalias() = f_vv * x.template block<3, S>(kVel, 0) +
                                                  f_va * x.template block<3, S>(kAtt, 0) -
                                                  c * x.template block<3, S>(kAccelBias, 0);
    fx->row(kVel + 2) += g_over_r * x.row(kPos + 2);
    fx->template block<3, S>(kAtt, 0).noalias() = f_aa * x.template block<3, S>(kAtt, 0) -
                                                  dwen_dv * x.template block<3, S>(kVel, 0) -
                                                  c * x.template block<3, S>(kGyroBias, 0);
    fx->template block<3, S>(kGyroBias, 0) = kg * x.template block<3, S>(kGyroBias, 0);
    fx->template block<3, S>(kAccelBias, 0) = ka * x.template block<3, S>(kAccelBias, 0);
    fx->row(kBaroBias).setZero();
  };
  // Phi P Phi^T with Phi = I + F dt, expanded: P + dt (F P + (F P)^T) + dt^2 F (F P)^T. The dt^2 term is
  // kept: without it a nearly singular P (a tightly known initial state) turns indefinite within seconds.
  StateMat<T, S> fp, fpf;
  apply_f(P_, &fp);
  if constexpr (kWithScale) ApplyScaleF(P_, c, dt, &fp);  // the scale states' terms of F (not in the lambda:
  if constexpr (kWithAir) fp.template bottomRows<S - kNumStates>().setZero();  // wind, airspeed scale: F = 0
  apply_f(fp.transpose(), &fpf);  // its captures would change the 16-state code)
  if constexpr (kWithScale) ApplyScaleF(fp.transpose(), c, dt, &fpf);
  if constexpr (kWithAir) fpf.template bottomRows<S - kNumStates>().setZero();
  // Upper triangle only, mirrored: P stays exactly symmetric at half the cost of an average.
  for (int j = 0; j < S; ++j) {
    for (int i = 0; i <= j; ++i) {
      const T pij = P_(i, j) + dt * (fp(i, j) + fp(j, i)) + (dt * dt) * fpf(i, j);
      P_(i, j) = pij;
      P_(j, i) = pij;
    }
  }
  if constexpr (kWithTap) {
    // Smoother: phi <- (I + F dt) phi, the same F as P's prediction above.
    if (this->smoother_tap != nullptr && this->smoother_tap->chained) {
      StateMat<T, S>& phi = this->smoother_tap->node.phi;
      apply_f(phi, &fp);
      if constexpr (kWithScale) ApplyScaleF(phi, c, dt, &fp);
      if constexpr (kWithAir) fp.template bottomRows<S - kNumStates>().setZero();
      phi += dt * fp;
    }
  }

  const T q_att = params_.arw_rad_rt_s * params_.arw_rad_rt_s * dt + extra_att_var;
  const T q_vel = params_.vrw_mps_rt_s * params_.vrw_mps_rt_s * dt + extra_vel_var;
  const T q_bg = detail::BiasPsd<T>(params_.gyro_bias_std_radps, params_.gyro_bias_tau_s) * dt;
  const T q_ba = detail::BiasPsd<T>(params_.accel_bias_std_mps2, params_.accel_bias_tau_s) * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kVel + i, kVel + i) += q_vel;
    P_(kAtt + i, kAtt + i) += q_att;
    P_(kGyroBias + i, kGyroBias + i) += q_bg;
    P_(kAccelBias + i, kAccelBias + i) += q_ba;
  }
  P_(kBaroBias, kBaroBias) += params_.baro_bias_rw_m_rt_s * params_.baro_bias_rw_m_rt_s * dt;
  if constexpr (kWithScale) AddScaleProcessNoise(dt);
  if constexpr (kWithAir) AddAirProcessNoise(dt);
  // The diagonal is checked every step, the correlations every 16th (and after every update).
  HealthCheck((++predict_count_ & 15u) == 0);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::HealthCheck(bool full) {
  bool bad = false;
  for (int i = 0; i < S; ++i) {
    const T d = P_(i, i);
    if (!std::isfinite(d) || !(d > T(0))) {
      bad = true;
      break;
    }
    if (d > MaxVariance<T, S>(i)) {
      TapCut();
      // Scale the row and column so correlations are kept and the variance is capped.
      const T s = std::sqrt(MaxVariance<T, S>(i) / d);
      P_.row(i) *= s;
      P_.col(i) *= s;
    }
  }
  if (!bad && full) {
    // Correlations beyond +-1 (float rounding after many updates) are pulled back; a non-finite entry resets.
    for (int i = 0; i < S && !bad; ++i) {
      for (int j = i + 1; j < S; ++j) {
        const T pij = P_(i, j);
        if (!std::isfinite(pij)) {
          bad = true;
          break;
        }
        // |pij| > sqrt(Pii Pjj) tested squared: the sqrt (most of this loop's cost on the M4F, which runs it
        // after every update) only for an entry that is pulled back.
        const T pii_pjj = P_(i, i) * P_(j, j);
        if (pij * pij > pii_pjj && std::fabs(pij) > std::sqrt(pii_pjj)) {
          const T lim = std::sqrt(pii_pjj);
          const T c = pij > T(0) ? lim * T(0.999) : -lim * T(0.999);
          P_(i, j) = P_(j, i) = c;
        }
      }
    }
  }
  if (bad) {
    TapCut();
    ResetCovariance();
    ++cov_resets_;
    flags_ |= kFlagCovarianceReset;
  }
}

}  // namespace tn::math::ins
