// Overconfidence: the filter notices that its own state, not its sources, is wrong, and re-acquires them.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
//
// A velocity error integrated from a wrong specific force (a stuck accelerometer before its monitor names
// it, all of an array's sensors reading zero for a moment) leaves the filter with a small velocity variance
// and a large error: every later GNSS position, barometer and still update fails its gate, and the per-source
// rules make it worse (the barometer's re-reference takes the wrong height as a datum change). Two
// independent sources, the GNSS position and the barometer, each rejected common_cause_rejections times in
// a row at the same time, mean a common cause: the state. The rule then resets the position to the fix and
// inflates the velocity variance to recover_vel_std_mps^2 plus the square of the rate at which the run's
// innovations drifted (the velocity error that produced them), with no correlations, so that the next fixes,
// barometer and still updates pass their gates and pull the velocity back. It is the innovation-failure reset
// of PX4 EKF2 (velocity and position reset to GNSS when their fusion has failed for reset_timeout_max,
// ekf2 control.cpp / gps_control.cpp) and of ArduPilot EKF3 (ResetVelocity/ResetPosition after
// gpsRetryTime of failed GNSS innovation checks, NavEKF3_PosVelFusion.cpp), triggered earlier by the second
// source's agreement: a lone source's failures keep their own rules (GNSS: RecoverAfterRejections after
// reset_after_rejections consistent fixes; barometer: re-reference).
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
bool InsFilter<T, N, S>::RejectingToo(MeasKind other, uint64_t t_us, uint32_t count) const {
  const RejectionRun& run = other == kMeasBaro ? run_baro_ : run_gnss_;
  if (count == 0 || stats_[other].consecutive_rejected < count || run.last_us == 0) return false;
  const T age_s = detail::Seconds<T>(t_us, run.last_us);
  return age_s > T(-2) && age_s < T(2);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::NoteRejection(MeasKind kind, uint64_t t_us, const Vec3<T>& nu) {
  RejectionRun& run = kind == kMeasBaro ? run_baro_ : run_gnss_;
  if (stats_[kind].consecutive_rejected <= 1 || run.first_us == 0) {
    run.first_us = t_us;
    run.first_nu = nu;
  }
  run.last_us = t_us;
  run.last_nu = nu;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetOverconfident(uint64_t t_us, const Vec3<T>& nu, const T* r) {
  // The innovations' drift over the run: the GNSS position's per axis, and the barometer's for the height
  // (its noise is smaller), as a velocity error (dh up = -dp down).
  Vec3<T> drift_mps = Vec3<T>::Zero();
  const T dt_gnss = detail::Seconds<T>(run_gnss_.last_us, run_gnss_.first_us);
  if (dt_gnss > T(0.5)) drift_mps = (run_gnss_.last_nu - run_gnss_.first_nu) / dt_gnss;
  const T dt_baro = detail::Seconds<T>(run_baro_.last_us, run_baro_.first_us);
  if (dt_baro > T(0.5)) drift_mps(2) = -(run_baro_.last_nu(2) - run_baro_.first_nu(2)) / dt_baro;
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  dx.template segment<3>(kPos) = nu;
  TapCut();
  Inject(dx);
  ResetBlock3(kPos, r);
  T var_v[3];
  for (int i = 0; i < 3; ++i) var_v[i] = RecoveredVelVar(i, drift_mps(i));
  ResetBlock3(kVel, var_v);
  CountStateReset();
  last_gnss_fused_us_ = t_us;
  pos_known_ = true;
}

template <typename T, int N, int S>
T InsFilter<T, N, S>::RecoveredVelVar(int i, T drift_mps) const {
  const T floor = params_.recover_vel_std_mps * params_.recover_vel_std_mps + drift_mps * drift_mps;
  return P_(kVel + i, kVel + i) > floor ? P_(kVel + i, kVel + i) : floor;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::CountStateReset() {
  HealthCheck(true);
  ++state_resets_;
  flags_ |= kFlagStateReset;
  stats_[kMeasGnssPos].consecutive_rejected = 0;
  stats_[kMeasBaro].consecutive_rejected = 0;
  run_gnss_ = RejectionRun{};
  run_baro_ = RejectionRun{};
}

// The barometer rejected while the GNSS is accepted (its height noise is larger: metres of vertical error
// pass its gate): the barometer's datum moved, or the state did. The GNSS height decides: a datum change
// leaves its innovation near 0, a wrong state gives it the barometer's.
template <typename T, int N, int S>
int InsFilter<T, N, S>::GnssHeightVote(uint64_t t_us, T nu) const {
  if (params_.common_cause_rejections <= 0 || gnss_up_nu_us_ == 0) return 0;
  const T age_s = detail::Seconds<T>(t_us, gnss_up_nu_us_);
  if (!(age_s > T(-2) && age_s < T(2))) return 0;
  return std::fabs(gnss_up_nu_m_ - nu) < std::fabs(gnss_up_nu_m_) ? 1 : -1;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetHeightToBaro(T nu) {
  const T dt_baro = detail::Seconds<T>(run_baro_.last_us, run_baro_.first_us);
  const T drift_mps = dt_baro > T(0.5) ? (run_baro_.last_nu(2) - run_baro_.first_nu(2)) / dt_baro : T(0);
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  dx(kPos + 2) = -nu;  // nu = h_baro - (h + b): the height is nu low, the down position nu too far
  TapCut();
  Inject(dx);
  const T var_h = params_.baro_std_m * params_.baro_std_m + P_(kBaroBias, kBaroBias);
  const T var_vd = RecoveredVelVar(2, drift_mps);
  for (const int i : {kPos + 2, kVel + 2}) {
    P_.row(i).setZero();
    P_.col(i).setZero();
  }
  P_(kPos + 2, kPos + 2) = var_h;
  P_(kVel + 2, kVel + 2) = var_vd;
  CountStateReset();
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddUnmodelledAccel(T accel_err_mps2, T duration_s) {
  if (!aligned_) return InsStatus::kNotAligned;
  if (!std::isfinite(accel_err_mps2) || !std::isfinite(duration_s) || accel_err_mps2 < T(0) ||
      duration_s < T(0)) {
    return InsStatus::kOutOfRange;
  }
  const T dv = accel_err_mps2 * duration_s, dp = T(0.5) * dv * duration_s;
  for (int i = 0; i < 3; ++i) {
    P_(kVel + i, kVel + i) += dv * dv;
    P_(kPos + i, kPos + i) += dp * dp;
  }
  return InsStatus::kOk;
}

}  // namespace tn::math::ins
