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
//
// Persistence: the scale rises only after the verdict has been high for adapt_after updates in a row
// (MeasStats::high_run): a source that is high for less than that (the start of a common cause whose other
// sensor has not crossed its own band yet, a manoeuvre) is monitored, not adapted.
//
// Time-correlated errors (InnovCorrelation): an error that is correlated from one update to the next (a
// receiver's velocity filtered over a second, at 20 Hz) is worth far fewer independent updates than the
// filter counts: over n updates with lag-one correlation rho, an AR(1) error's mean has the variance of n
// white errors of variance sigma^2 (1 + rho) / (1 - rho) (Box, Jenkins & Reinsel, "Time Series Analysis",
// the variance of the mean of an AR(1) process; the effective sample size of Bayley & Hammersley 1946). The
// estimate of the scale is multiplied by that factor, rho the windowed lag-one correlation of the kind's
// innovations over their stated sigma (the whiteness test of Mehra 1970, "On the identification of variances
// and adaptive Kalman filtering", IEEE Trans. Automatic Control 15), clamped to [0, rho_max].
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

/// Lag-one correlation of one kind's innovations (InsFilter keeps one per kind beside its MeasStats).
struct InnovCorrelation {
  float prev[3] = {0.0f, 0.0f, 0.0f};  // the last update's innovation over its stated sigma, per axis
  float cross = 0.0f;                  // windowed mean of z_k . z_(k-1)
  float power = 0.0f;                  // windowed mean of z_k . z_k
  bool have_prev = false;
};

namespace detail {

// One update of `c` with z, the innovation over the stated sigma (its first min(m, 3) components; z null:
// the kind is not tracked, factor 1). Returns the white-equivalent variance factor (1 + rho) / (1 - rho),
// rho the windowed lag-one correlation clamped to [0, rho_max].
inline float UpdateCorrelation(InnovCorrelation* c, int m, const float* z, int window, float rho_max) {
  if (z == nullptr || !(rho_max > 0.0f)) return 1.0f;
  const int n = m < 3 ? m : 3;
  float zz = 0.0f, zp = 0.0f;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(z[i])) return 1.0f;
    zz += z[i] * z[i];
    zp += z[i] * c->prev[i];
  }
  for (int i = 0; i < n; ++i) c->prev[i] = z[i];
  const float w = 1.0f / static_cast<float>(window > 0 ? window : 1);
  if (c->have_prev) c->cross += w * (zp - c->cross);
  c->power += w * (zz - c->power);
  c->have_prev = true;
  if (!(c->power > 0.0f)) return 1.0f;
  float rho = c->cross / c->power;
  if (!(rho > 0.0f)) rho = 0.0f;
  if (rho > rho_max) rho = rho_max;
  return (1.0f + rho) / (1.0f - rho);
}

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
// InsFilter::MonitorUpdate). corr: the white-equivalent factor of UpdateCorrelation; adapt_after: the
// updates in a row judged high before the scale may rise.
template <typename Stats>
void UpdateConsistency(Stats* st, int m, float nis, float gate, float innov_sq, float tr_hph, float tr_r,
                       int window, float scale_max, bool adapt, bool may_raise, float corr = 1.0f,
                       int adapt_after = 0) {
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
  if (verdict != kVerdictHigh) {
    st->high_run = 0;
  } else if (st->high_run != UINT16_MAX) {
    ++st->high_run;
  }
  if (!adapt) return;
  const float est = st->scale_est * corr;
  float scale = st->noise_scale;
  if (!may_raise) {
    scale += w * (1.0f - scale);  // a common cause: back towards the stated noise over about a window
  } else if (verdict == kVerdictHigh) {
    if (est > scale && st->high_run >= static_cast<uint32_t>(adapt_after)) scale = est;
  } else if (est < scale) {
    scale = est;
  }
  if (!(scale >= 1.0f)) scale = 1.0f;
  if (scale > scale_max) scale = scale_max;
  st->noise_scale = scale;
}

}  // namespace detail
}  // namespace tn::math::ins
