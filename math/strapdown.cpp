// Strapdown mechanization (see math/strapdown.hpp for the algorithm and the frame choice).
#include "math/strapdown.hpp"

#include <cmath>

#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::math {
namespace {

// Kahan compensated addition: (hi, lo) += d.
template <typename T>
void CompensatedAdd(T* hi, T* lo, T d) {
  const T y = d - *lo;
  const T t = *hi + y;
  *lo = (t - *hi) - y;
  *hi = t;
}

}  // namespace

template <typename T>
StrapdownStatus Strapdown<T>::Init(const Geodetic<T>& pos, const Vec3<T>& vel_ned_mps,
                                   const Quat<T>& q_ned_from_body) {
  if (!std::isfinite(pos.lat_rad) || !std::isfinite(pos.lon_rad) || !std::isfinite(pos.h_m) ||
      !AllFinite(vel_ned_mps) || !std::isfinite(q_ned_from_body.w()) || !AllFinite(q_ned_from_body.vec())) {
    return Fault(StrapdownStatus::kNonFinite);
  }
  const T qn = q_ned_from_body.norm();
  if (std::fabs(pos.lat_rad) > T(kMaxLatitude_rad) || pos.h_m < T(kMinNavHeight_m) ||
      pos.h_m > T(kMaxNavHeight_m) || std::fabs(qn - T(1)) > T(1e-3)) {
    return Fault(StrapdownStatus::kOutOfRange);
  }
  lat_hi_ = pos.lat_rad;
  lat_lo_ = T(0);
  lon_hi_ = std::remainder(pos.lon_rad, T(2 * kPi));
  lon_lo_ = T(0);
  h_m_ = pos.h_m;
  vel_ned_mps_ = vel_ned_mps;
  dvel_prev_ned_mps_.setZero();
  q_ned_from_body_ = q_ned_from_body;
  q_ned_from_body_.normalize();
  have_prev_ = false;
  have_prev_rate_ = false;
  have_prev_oa_ = false;
  initialized_ = true;
  return StrapdownStatus::kOk;
}

template <typename T>
StrapdownStatus Strapdown<T>::UpdateIncrements(const Vec3<T>& dtheta_body_rad, const Vec3<T>& dv_body_mps,
                                               T dt_s) {
  return Step(dtheta_body_rad, dv_body_mps, dt_s, nullptr);
}

template <typename T>
StrapdownStatus Strapdown<T>::UpdateRates(const Vec3<T>& omega_body_radps, const Vec3<T>& accel_body_mps2,
                                          T dt_s) {
  // NaN/inf in any input reaches dtheta or dv, which Step() checks before it changes anything.
  Vec3<T> dtheta, dv;
  if (have_prev_rate_) {
    dtheta = (T(0.5) * dt_s) * (omega_prev_ + omega_body_radps);
    dv = (T(0.5) * dt_s) * (accel_prev_ + accel_body_mps2);
  } else {
    dtheta = dt_s * omega_body_radps;
    dv = dt_s * accel_body_mps2;
  }
  const StrapdownStatus s = Step(dtheta, dv, dt_s, nullptr);
  if (s == StrapdownStatus::kOk) KeepRates(omega_body_radps, accel_body_mps2, nullptr);
  return s;
}

template <typename T>
StrapdownStatus Strapdown<T>::UpdateOmegaAlpha(const Vec3<T>& omega_body_radps,
                                               const Vec3<T>& alpha_body_radps2,
                                               const Vec3<T>& accel_body_mps2, T dt_s) {
  // NaN/inf in any input reaches dtheta, the coning term or dv, which Step() checks first.
  Vec3<T> dtheta, dv, coning;
  if (have_prev_oa_) {
    // Cubic Hermite quadrature of omega over the interval (exact for a cubic rate profile) ...
    const T h = dt_s;
    dtheta =
        (T(0.5) * h) * (omega_prev_ + omega_body_radps) + (h * h / T(12)) * (alpha_prev_ - alpha_body_radps2);
    // ... and the coning term (h^3/12) omega x alpha evaluated at mid-interval.
    const Vec3<T> omega_mid =
        T(0.5) * (omega_prev_ + omega_body_radps) + (h / T(8)) * (alpha_prev_ - alpha_body_radps2);
    const Vec3<T> alpha_mid = T(0.5) * (alpha_prev_ + alpha_body_radps2);
    coning = (h * h * h / T(12)) * omega_mid.cross(alpha_mid);
    dv = (T(0.5) * h) * (accel_prev_ + accel_body_mps2);
  } else {
    dtheta = dt_s * omega_body_radps - (T(0.5) * dt_s * dt_s) * alpha_body_radps2;
    coning = (dt_s * dt_s * dt_s / T(12)) * omega_body_radps.cross(alpha_body_radps2);
    dv = dt_s * accel_body_mps2;
  }
  const StrapdownStatus s = Step(dtheta, dv, dt_s, &coning);
  if (s == StrapdownStatus::kOk) KeepRates(omega_body_radps, accel_body_mps2, &alpha_body_radps2);
  return s;
}

template <typename T>
void Strapdown<T>::KeepRates(const Vec3<T>& omega_body_radps, const Vec3<T>& accel_body_mps2,
                             const Vec3<T>* alpha_body_radps2) {
  omega_prev_ = omega_body_radps;
  accel_prev_ = accel_body_mps2;
  if (alpha_body_radps2 != nullptr) alpha_prev_ = *alpha_body_radps2;
  have_prev_oa_ = alpha_body_radps2 != nullptr;
  have_prev_rate_ = alpha_body_radps2 == nullptr;
}

template <typename T>
StrapdownStatus Strapdown<T>::Step(const Vec3<T>& dtheta, const Vec3<T>& dv, T dt,
                                   const Vec3<T>* coning_override) {
  if (!initialized_) return Fault(StrapdownStatus::kNotInitialized);
  if (!AllFinite(dtheta) || !AllFinite(dv) || !std::isfinite(dt) ||
      (coning_override != nullptr && !AllFinite(*coning_override))) {
    return Fault(StrapdownStatus::kNonFinite);
  }
  if (!(dt > T(0)) || dt > T(kMaxTimeStep_s)) return Fault(StrapdownStatus::kBadTimeStep);

  // --- Local geometry at the start of the interval.
  const T sl = std::sin(lat_hi_), cl = std::cos(lat_hi_);
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h_m_;
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h_m_;
  const Vec3<T> w_ie = EarthRateNed_radps<T>(sl, cl);
  const Vec3<T> v_old = vel_ned_mps_;
  const Vec3<T> v_mid = v_old + T(0.5) * dvel_prev_ned_mps_;  // extrapolated to mid-interval
  const Vec3<T> w_en = TransportRateNed_radps<T>(sl, cl, rn, rm, v_mid);
  const Vec3<T> zeta = dt * (w_ie + w_en);  // NED frame rotation over the interval (relative to inertial)
  const Mat3<T> c_nb = q_ned_from_body_.toRotationMatrix();

  // --- Velocity.
  Vec3<T> dv_body = dv;
  if (params_.sculling_correction) {
    // Rotation compensation to second order: int C(t) f dt with C = I + [theta x] + [theta x]^2 / 2 and theta
    // linear over the interval gives dv + 1/2 dtheta x dv + 1/6 dtheta x (dtheta x dv). The second-order term
    // matters when a large specific force (the 1 g gravity reaction) meets an oscillating tilt.
    const Vec3<T> rot1 = dtheta.cross(dv);
    dv_body += T(0.5) * rot1 + (T(1) / T(6)) * dtheta.cross(rot1);
    if (have_prev_) dv_body += (T(1) / T(12)) * (dtheta_prev_.cross(dv) + dv_prev_.cross(dtheta));
  }
  const Vec3<T> dv_sf_n0 = c_nb * dv_body;
  const Vec3<T> dv_sf_n = dv_sf_n0 - T(0.5) * zeta.cross(dv_sf_n0);
  const Vec3<T> g_ned = NormalGravityNed_mps2<T>(sl, cl, h_m_);
  const Vec3<T> v_new = v_old + dv_sf_n + dt * (g_ned - (T(2) * w_ie + w_en).cross(v_mid));

  // --- Position (trapezoid).
  const Vec3<T> v_avg = T(0.5) * (v_old + v_new);
  const T dlat = dt * v_avg.x() / rm;
  const T dlon = dt * v_avg.y() / (rn * cl);
  const T h_new = h_m_ - dt * v_avg.z();
  if (std::fabs(lat_hi_ + dlat) > T(kMaxLatitude_rad) || h_new < T(kMinNavHeight_m) ||
      h_new > T(kMaxNavHeight_m) || !std::isfinite(h_new) || !AllFinite(v_new)) {
    return Fault(StrapdownStatus::kOutOfRange);
  }

  // --- Attitude: body rotation with coning, NED rotation expressed in the body frame, composed first.
  Vec3<T> phi = dtheta;
  if (coning_override != nullptr) {
    if (params_.coning_correction) phi += *coning_override;
  } else if (params_.coning_correction && have_prev_) {
    phi += (T(1) / T(12)) * dtheta_prev_.cross(dtheta);
  }
  const Vec3<T> zeta_body = c_nb.transpose() * zeta;
  const Quat<T> q_step = QuatFromRotationVector<T>(-zeta_body) * QuatFromRotationVector<T>(phi);
  Quat<T> q = q_ned_from_body_ * q_step;
  // First-order renormalization (q is within rounding of unit length).
  q.coeffs() *= T(0.5) * (T(3) - q.squaredNorm());

  // --- Commit.
  CompensatedAdd<T>(&lat_hi_, &lat_lo_, dlat);
  CompensatedAdd<T>(&lon_hi_, &lon_lo_, dlon);
  if (lon_hi_ > T(kPi)) lon_hi_ -= T(2 * kPi);
  if (lon_hi_ <= T(-kPi)) lon_hi_ += T(2 * kPi);
  h_m_ = h_new;
  dvel_prev_ned_mps_ = v_new - v_old;
  vel_ned_mps_ = v_new;
  q_ned_from_body_ = q;
  dtheta_prev_ = dtheta;
  dv_prev_ = dv;
  have_prev_ = true;
  return StrapdownStatus::kOk;
}

template <typename T>
NavOutput<T> Strapdown<T>::Output() const {
  NavOutput<T> out;
  out.lat_rad = lat_rad();
  out.lon_rad = lon_rad();
  out.alt_m = h_m_;
  Geodetic<T> g;
  g.lat_rad = out.lat_rad;
  g.lon_rad = out.lon_rad;
  g.h_m = h_m_;
  out.pos_ecef_m = EcefFromGeodeticUnchecked<T>(g);
  out.vel_ned_mps = vel_ned_mps_;
  out.q_ned_from_body = q_ned_from_body_;
  out.euler = EulerFromQuat<T>(q_ned_from_body_);
  return out;
}

template <typename T>
StrapdownStatus Strapdown<T>::ApplyCorrection(const Vec3<T>& dpos_ned_m, const Vec3<T>& dvel_ned_mps,
                                              const Vec3<T>& dtheta_ned_rad) {
  if (!initialized_) return Fault(StrapdownStatus::kNotInitialized);
  if (!AllFinite(dpos_ned_m) || !AllFinite(dvel_ned_mps) || !AllFinite(dtheta_ned_rad)) {
    return Fault(StrapdownStatus::kNonFinite);
  }
  const T sl = std::sin(lat_hi_), cl = std::cos(lat_hi_);
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h_m_;
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h_m_;
  const T dlat = dpos_ned_m.x() / rm;
  const T dlon = dpos_ned_m.y() / (rn * cl);
  const T h_new = h_m_ - dpos_ned_m.z();
  if (std::fabs(lat_hi_ + dlat) > T(kMaxLatitude_rad) || h_new < T(kMinNavHeight_m) ||
      h_new > T(kMaxNavHeight_m)) {
    return Fault(StrapdownStatus::kOutOfRange);
  }
  CompensatedAdd<T>(&lat_hi_, &lat_lo_, dlat);
  CompensatedAdd<T>(&lon_hi_, &lon_lo_, dlon);
  if (lon_hi_ > T(kPi)) lon_hi_ -= T(2 * kPi);
  if (lon_hi_ <= T(-kPi)) lon_hi_ += T(2 * kPi);
  h_m_ = h_new;
  vel_ned_mps_ += dvel_ned_mps;
  Quat<T> q = QuatFromRotationVector<T>(dtheta_ned_rad) * q_ned_from_body_;
  q.normalize();
  q_ned_from_body_ = q;
  return StrapdownStatus::kOk;
}

template class Strapdown<float>;
template class Strapdown<double>;

}  // namespace tn::math
