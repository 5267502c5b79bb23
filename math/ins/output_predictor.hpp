// The estimator's output predictor (PX4 EKF2's output_predictor, after Khosravian et al.'s idea of a
// predictor at "now" beside a delayed filter): a second strapdown integrates every IMU sample at the newest
// time, and keeps its own past states in a ring so that, after the delayed filter fused something, the
// difference between the filter and the predictor's state at the filter's time corrects the predictor and
// every buffered state after it. Pure, no heap; owned by InsFilter (math/ins/ins_filter.hpp).
#pragma once

#include <cstdint>

#include "math/ins/ins_detail.hpp"
#include "math/ins/time_ring.hpp"
#include "math/rotation.hpp"
#include "math/strapdown.hpp"

namespace tn::math::ins {

/// N: the history's capacity in IMU samples (InsFilter's N).
template <typename T, int N>
class OutputPredictor {
 public:
  /// Restarts the predictor from the filter's state, with an empty history.
  void Reset(const Strapdown<T>& nav) {
    out_ = nav;
    hist_.clear();
  }
  /// Appends the predictor's state at t_us to its history (the oldest entry goes when full).
  void PushState(uint64_t t_us);
  /// Integrates one IMU interval ending at t_us (bias- and scale-corrected increments over dt_s). An interval
  /// that starts more than gap_threshold_s (and less than 1 s) after the newest history entry is first
  /// bridged with the held rates hold_rate_radps and hold_accel_mps2; then the state is pushed.
  void Advance(uint64_t t_us, T dt_s, const Vec3<T>& dtheta_rad, const Vec3<T>& dv_mps,
               const Vec3<T>& hold_rate_radps, const Vec3<T>& hold_accel_mps2, T gap_threshold_s);
  /// Pulls the predictor onto the delayed filter's state `nav` at filter_t_us: drops older history entries;
  /// with *pending (the filter's state changed by more than the common IMU integration) and `correct`,
  /// applies the difference to the predictor (extrapolated to now_us by the velocity difference) and to every
  /// buffered state, and clears *pending. With no history entry at filter_t_us (lost track), restarts from
  /// `nav`.
  void Sync(uint64_t filter_t_us, const Strapdown<T>& nav, uint64_t now_us, bool correct, bool* pending);

  const Strapdown<T>& nav() const { return out_; }

 private:
  struct State {
    uint64_t t_us = 0;
    T lat_hi = T(0), lat_lo = T(0);  // latitude = hi - lo (compensated pair, see Sync)
    T lon_hi = T(0), lon_lo = T(0);
    T h_m = T(0);
    Vec3<T> vel_ned_mps = Vec3<T>::Zero();
    Quat<T> q = Quat<T>::Identity();
  };
  static double Lat(const State& h) { return static_cast<double>(h.lat_hi) - static_cast<double>(h.lat_lo); }
  static double Lon(const State& h) { return static_cast<double>(h.lon_hi) - static_cast<double>(h.lon_lo); }

  Strapdown<T> out_;         // the predictor at "now"
  TimeRing<State, N> hist_;  // its past states, oldest first
};

template <typename T, int N>
void OutputPredictor<T, N>::PushState(uint64_t t_us) {
  bool dropped = false;  // the oldest state is no longer needed once N newer ones exist
  State& h = hist_.PushSlot(&dropped);
  h.t_us = t_us;
  detail::SplitCompensated<T>(out_.lat_rad_precise(), &h.lat_hi, &h.lat_lo);
  detail::SplitCompensated<T>(out_.lon_rad_precise(), &h.lon_hi, &h.lon_lo);
  h.h_m = out_.alt_m();
  h.vel_ned_mps = out_.vel_ned_mps();
  h.q = out_.q_ned_from_body();
}

template <typename T, int N>
void OutputPredictor<T, N>::Advance(uint64_t t_us, T dt_s, const Vec3<T>& dtheta_rad, const Vec3<T>& dv_mps,
                                    const Vec3<T>& hold_rate_radps, const Vec3<T>& hold_accel_mps2,
                                    T gap_threshold_s) {
  const T gap = detail::Seconds<T>(t_us, !hist_.empty() ? hist_.back().t_us : t_us) - dt_s;
  if (gap > gap_threshold_s && gap < T(1)) {
    (void)out_.UpdateIncrements(hold_rate_radps * gap, hold_accel_mps2 * gap, gap);
  }
  (void)out_.UpdateIncrements(dtheta_rad, dv_mps, dt_s);
  PushState(t_us);
}

template <typename T, int N>
void OutputPredictor<T, N>::Sync(uint64_t filter_t_us, const Strapdown<T>& nav, uint64_t now_us, bool correct,
                                 bool* pending) {
  // Drop output states older than the filter time; the one at the filter time gives the correction.
  while (!hist_.empty() && hist_.front().t_us < filter_t_us) hist_.PopFront();
  if (hist_.empty() || hist_.front().t_us != filter_t_us) {
    out_ = nav;  // lost track (should not happen): restart the predictor from the filter
    hist_.clear();
    *pending = false;
    return;
  }
  // Nothing was injected into the filter's state since the last correction: the filter and the predictor
  // integrated the same samples with the same biases, so there is nothing to correct (and the N-entry loop
  // below, the dominant cost on a Cortex-M4 in float, is skipped).
  if (!*pending || !correct) return;
  *pending = false;
  const State& ref = hist_.front();
  const double ref_lat_rad = Lat(ref), ref_lon_rad = Lon(ref);
  const Vec3<T> dp = detail::NedDelta<T>(ref_lat_rad, ref_lon_rad, ref.h_m, nav.lat_rad_precise(),
                                         nav.lon_rad_precise(), nav.alt_m());
  const Vec3<T> dv = nav.vel_ned_mps() - ref.vel_ned_mps;
  const Vec3<T> dth = RotationVectorFromQuat<T>(nav.q_ned_from_body() * ref.q.normalized().conjugate());
  const T lead = detail::Seconds<T>(now_us, filter_t_us);
  (void)out_.ApplyCorrection(dp + dv * lead, dv, dth);
  const Quat<T> qc = QuatFromRotationVector<T>(dth);
  // The buffered states span fusion_delay_s (metres of travel): the radii at the reference serve them all
  // (in T, as in NedDelta).
  const T ref_lat = static_cast<T>(ref_lat_rad);
  const T sl = std::sin(ref_lat);
  const T rm = MeridianRadiusFromSin_m<T>(sl) + ref.h_m;
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + ref.h_m;
  const T inv_rm = T(1) / rm;
  const T inv_rn_cos = T(1) / (rn * std::cos(ref_lat));
  for (int k = 0; k < hist_.size(); ++k) {
    State& h = hist_[k];
    // Entries are at most N samples after the filter time: a 32-bit microsecond difference.
    const T ahead_s = static_cast<T>(static_cast<int32_t>(h.t_us - filter_t_us)) * T(1e-6);
    const Vec3<T> dpk = dp + dv * ahead_s;
    detail::AddCompensated<T>(&h.lat_hi, &h.lat_lo, dpk.x() * inv_rm);
    detail::AddCompensated<T>(&h.lon_hi, &h.lon_lo, dpk.y() * inv_rn_cos);
    h.h_m -= dpk.z();
    h.vel_ned_mps += dv;
    h.q = qc * h.q;  // qc is a unit rotation: no renormalisation per entry (the reference is, when used)
  }
}

}  // namespace tn::math::ins
