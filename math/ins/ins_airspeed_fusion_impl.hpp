// The optional air-data states (S = kNumStatesAir only: member templates, never instantiated with 16 or 22
// states): horizontal wind, the pitot's scale, true airspeed and synthetic sideslip as measurements, and the
// wind hold while GNSS is lost (docs/estimator.md, "Airspeed and wind").
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_air.cpp through
// ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

// Model (the standard one, PX4 EKF2's and ArduPilot EKF3's FuseAirspeed, plus the scale k of ARSPD_AUTOCAL):
//   v_rel = v_ned - (w_n, w_e, 0)       TAS_meas = k |v_rel| + noise
// With v_true = v + dv, w_true = w + dw, k_true = k + dk the first-order row is
//   H_v = k v_rel^T / |v_rel|     H_w = -k v_rel_ne^T / |v_rel|     H_k = |v_rel|.
// Synthetic sideslip (fixed wing): the lateral body airspeed y = e_y^T C^T v_rel is zero, with
//   C_true^T = C^T (I - [phi x]):   H_v = e_y^T C^T   H_w = -(e_y^T C^T)_ne   H_phi = e_y^T C^T [v_rel x].
// Wind and scale are random walks (F rows zero): dw' = q_w, dk' = q_k; q_w = 0 while GNSS is lost.

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::ResetAirCovariance() {
  static_assert(W, "air states only");
  const InsAirParams<T>& ap = this->air_params;
  P_(kWindN, kWindN) = P_(kWindE, kWindE) = ap.init_wind_std_mps * ap.init_wind_std_mps;
  // Without use_scale k is a constant known to this tiny variance (zero would be a degenerate P).
  P_(kAirspeedScale, kAirspeedScale) = ap.use_scale ? ap.init_scale_std * ap.init_scale_std : T(1e-12);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::StartAir() {
  static_assert(W, "air states only");
  this->wind_ned_mps = this->air_params.init_wind_ned_mps;
  this->wind_ned_mps(2) = T(0);
  this->airspeed_k = this->air_params.init_scale;
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::AddAirProcessNoise(T dt) {
  static_assert(W, "air states only");
  const InsAirParams<T>& ap = this->air_params;
  const bool held = detail::Seconds<T>(filter_t_us_, last_gnss_fused_us_) > ap.wind_hold_after_s;
  if (!held) {
    const T q_w = ap.wind_psd_mps2_rt_hz * ap.wind_psd_mps2_rt_hz * dt;
    P_(kWindN, kWindN) += q_w;
    P_(kWindE, kWindE) += q_w;
  }
  if (ap.use_scale) P_(kAirspeedScale, kAirspeedScale) += ap.scale_rw_rt_s * ap.scale_rw_rt_s * dt;
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::InjectAir(const StateVec<T, S>& dx) {
  static_assert(W, "air states only");
  this->wind_ned_mps(0) += dx(kWindN);
  this->wind_ned_mps(1) += dx(kWindE);
  if (this->air_params.use_scale) this->airspeed_k += dx(kAirspeedScale);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::FuseDueAir(uint64_t t_end_us) {
  static_assert(W, "air states only");
  this->air_buf.DrainDue(t_end_us, [this](const AirspeedSample<T>& a) { FuseAirspeed(a); });
}

template <typename T, int N, int S>
template <bool W, typename>
InsStatus InsFilter<T, N, S>::AddAirspeed(const AirspeedSample<T>& s) {
  if (!std::isfinite(s.tas_mps) || !std::isfinite(s.tas_std_mps)) {
    ++this->airspeed_invalid;
    return InsStatus::kNonFinite;
  }
  if (s.tas_mps < T(0) || s.tas_std_mps < T(0)) {
    ++this->airspeed_invalid;
    return InsStatus::kOutOfRange;
  }
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(&this->air_buf, s, kMeasAirspeed);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::FuseAirspeed(const AirspeedSample<T>& a) {
  static_assert(W, "air states only");
  const InsAirParams<T>& ap = this->air_params;
  if (a.tas_mps < ap.min_tas_mps) return;
  const Vec3<T> v_rel = nav_.vel_ned_mps() - this->wind_ned_mps;
  const T speed = v_rel.norm();
  if (!(speed > T(1))) return;  // the direction of v_rel (the row) is undefined near zero
  const T k = this->airspeed_k;
  Row row;
  row.n = ap.use_scale ? 6 : 5;
  for (int j = 0; j < 3; ++j) {
    row.idx[j] = kVel + j;
    row.val[j] = k * v_rel(j) / speed;
  }
  row.idx[3] = kWindN;
  row.val[3] = -k * v_rel(0) / speed;
  row.idx[4] = kWindE;
  row.val[4] = -k * v_rel(1) / speed;
  row.idx[5] = kAirspeedScale;
  row.val[5] = speed;
  const T nu = a.tas_mps - k * speed;
  const T sd = a.tas_std_mps > T(0) ? a.tas_std_mps : ap.tas_std_mps;
  FuseGatedScalar(row, nu, sd * sd, kMeasAirspeed);
  if (ap.use_sideslip) FuseSideslip(a.tas_mps);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::FuseSideslip(T tas_mps) {
  static_assert(W, "air states only");
  const InsAirParams<T>& ap = this->air_params;
  const Vec3<T> v_rel = nav_.vel_ned_mps() - this->wind_ned_mps;
  const Mat3<T> ct = nav_.q_ned_from_body().toRotationMatrix().transpose();
  const Vec3<T> ey_ct = ct.row(1).transpose();                     // e_y^T C^T, as a column
  const Vec3<T> h_att = (ct * Skew<T>(v_rel)).row(1).transpose();  // e_y^T C^T [v_rel x]
  Row row;
  row.n = 8;
  for (int j = 0; j < 3; ++j) {
    row.idx[j] = kVel + j;
    row.val[j] = ey_ct(j);
    row.idx[3 + j] = kAtt + j;
    row.val[3 + j] = h_att(j);
  }
  row.idx[6] = kWindN;
  row.val[6] = -ey_ct(0);
  row.idx[7] = kWindE;
  row.val[7] = -ey_ct(1);
  const T nu = -ey_ct.dot(v_rel);
  const T sd = ap.sideslip_std_rad * tas_mps;
  FuseGatedScalar(row, nu, sd * sd, kMeasSideslip);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::FuseGatedScalar(const Row& row, T nu, T r, MeasKind kind) {
  static_assert(W, "air states only");
  const uint32_t flag = kMeasKindTable[kind].reject_flag;
  StateVec<T, S> dx;
  if (FuseVector(1, &row, &nu, &r, params_.gate_chi2_1, kind, &dx)) {
    Inject(dx);
    flags_ &= ~flag;
  } else {
    flags_ |= flag;
  }
}

template <typename T, int N, int S>
template <bool W, typename>
void InsFilter<T, N, S>::SetAirParams(const InsAirParams<T>& air) {
  this->air_params = air;
  P_.template bottomRows<S - kNumStates>().setZero();
  P_.template rightCols<S - kNumStates>().setZero();
  ResetAirCovariance();
  StartAir();
}

template <typename T, int N, int S>
template <bool W, typename>
InsAirOutput<T> InsFilter<T, N, S>::AirOutput() const {
  InsAirOutput<T> o;
  o.wind_n_mps = this->wind_ned_mps(0);
  o.wind_e_mps = this->wind_ned_mps(1);
  o.wind_n_std_mps = std::sqrt(P_(kWindN, kWindN));
  o.wind_e_std_mps = std::sqrt(P_(kWindE, kWindE));
  o.airspeed_scale = this->airspeed_k;
  o.airspeed_scale_std = std::sqrt(P_(kAirspeedScale, kAirspeedScale));
  o.wind_held =
      aligned_ && detail::Seconds<T>(filter_t_us_, last_gnss_fused_us_) > this->air_params.wind_hold_after_s;
  o.airspeed_invalid = this->airspeed_invalid;
  return o;
}

}  // namespace tn::math::ins
