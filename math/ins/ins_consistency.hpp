// Consistency monitor of one measurement kind: a windowed normalised innovation squared (NIS) against its
// chi-square band, and the innovation-based adaptive estimation (IAE) of the kind's noise scale.
// Internal to InsFilter (FuseVector and FuseArrayWindow call UpdateConsistency once per update, accepted or
// rejected); pure float arithmetic, no state but the kind's MeasStats. docs/estimator.md, "Consistency".
//
// Monitor: nis_mean is an exponentially weighted mean, over about `window` updates (weight 1/window), of
// NIS / m (m the update's dimension), so 1 is consistent. Over a window of n independent updates n m NIS/m is
// chi-square with n m degrees of freedom; its two-sided 0.2 % band (z = 3.09 on each side) by the
// Wilson-Hilferty approximation, chi2_k(z) / k = (1 - 2/(9k) + z sqrt(2/(9k)))^3 with k = n m (an
// exponential mean of weight 1/n has the variance of a 2n - 1 window: n is the wider band). Above it the
// source is overconfident (its noise is larger than stated, time-correlated, or a lever-arm or latency error
// is in it): verdict kVerdictHigh; below it the stated noise is pessimistic: kVerdictLow. A rejected update
// enters with NIS equal to the gate (a source whose updates are mostly rejected reads above any band: it
// is inconsistent, not consistent) and its innovation scaled down to that NIS in the noise estimate.
//
// Adaptation (Mohamed & Schwarz 1999, "Adaptive Kalman filtering for INS/GPS", J. Geodesy 73: the IAE
// estimate R = C_nu - H P H^T, with C_nu the windowed innovation covariance; Mehra 1972 for the innovation
// approach), reduced to one scale per kind on the stated noise: scale_est = E[(nu^T nu - tr H P H^T) /
// tr R_stated], the mean exponentially weighted like nis_mean. The scale in force rises to the
// estimate only while the verdict is kVerdictHigh, and falls towards it (never below 1: a source is never
// trusted beyond its stated noise) otherwise; bounded to [1, scale_max]. A common cause is not adapted away:
// while a kind of another sensor is high too, the innovations of independent sensors share only the
// prediction (an overconfident INS, unmodelled IMU errors), not a wrong measurement noise: no scale rises,
// and a raised one returns towards 1 over about a window. The estimate does not depend on the scale in force
// (only through P), so the scale settles where the NIS is back in its band.
#pragma once

#include <cmath>
#include <cstdint>

namespace tn::math::ins {

/// The band verdict of a kind's windowed NIS (MeasStats::verdict).
enum MeasVerdict : uint8_t {
  kVerdictConsistent = 0,  // inside its chi-square band (or fewer updates than the window yet)
  kVerdictHigh,            // above: the source is noisier than its stated noise (the filter is overconfident)
  kVerdictLow,             // below: the stated noise is pessimistic
};
/// Its word in the console, the CSV and the JSON.
inline const char* MeasVerdictName(uint8_t v) {
  return v == kVerdictHigh ? "high" : (v == kVerdictLow ? "low" : "ok");
}

namespace detail {

// The band of nis_mean for dimension m over `window` updates: lower and upper bound on NIS / m.
inline void NisBand(int m, int window, float* lo, float* hi) {
  const float k = static_cast<float>(m) * static_cast<float>(window > 0 ? window : 1);
  const float a = 2.0f / (9.0f * k);
  const float z = 3.09f * std::sqrt(a);
  const float u = 1.0f - a + z;
  const float l = 1.0f - a - z;
  *hi = u * u * u;
  *lo = l > 0.0f ? l * l * l : 0.0f;
}

// One update of kind statistics `st` (MeasStats): nis with the noise in force, the gate it was tested on,
// nu^T nu, trace(H P H^T) and trace of the stated noise R. adapt false: monitor only (scale stays 1).
// may_raise false: the scale returns towards 1 (another sensor is high as well: see
// InsFilter::MonitorUpdate).
template <typename Stats>
void UpdateConsistency(Stats* st, int m, float nis, float gate, float innov_sq, float tr_hph, float tr_r,
                       int window, float scale_max, bool adapt, bool may_raise) {
  if (!(nis >= 0.0f) || !std::isfinite(nis)) nis = gate;
  if (nis > gate) {
    innov_sq *= gate / nis;  // a rejected update weighs as one at the gate
    nis = gate;
  }
  const float w = 1.0f / static_cast<float>(window > 0 ? window : 1);
  st->nis_mean += w * (nis / static_cast<float>(m) - st->nis_mean);
  if (tr_r > 0.0f && std::isfinite(innov_sq) && std::isfinite(tr_hph)) {
    st->scale_est += w * ((innov_sq - tr_hph) / tr_r - st->scale_est);
  }
  uint8_t verdict = kVerdictConsistent;
  if (st->used + st->rejected >= static_cast<uint32_t>(window)) {
    float lo, hi;
    NisBand(m, window, &lo, &hi);
    if (st->nis_mean > hi) {
      verdict = kVerdictHigh;
    } else if (st->nis_mean < lo) {
      verdict = kVerdictLow;
    }
  }
  st->verdict = verdict;
  if (!adapt) return;
  const float est = st->scale_est;
  float scale = st->noise_scale;
  if (!may_raise) {
    scale += w * (1.0f - scale);  // a common cause: back towards the stated noise over about a window
  } else if (verdict == kVerdictHigh) {
    if (est > scale) scale = est;
  } else if (est < scale) {
    scale = est;
  }
  if (!(scale >= 1.0f)) scale = 1.0f;
  if (scale > scale_max) scale = scale_max;
  st->noise_scale = scale;
}

}  // namespace detail
}  // namespace tn::math::ins
