// The pass bookkeeping the array self-calibrations share (calib/array_selfcal.hpp's ArrayPositionCal,
// calib/gyro_array_selfcal.hpp's GyroArraySelfCal): each reads its samples again once per iteration, counts
// them, marks a pass that met a non-finite sample, and before it solves checks that the pass holds enough
// samples and turned about every axis (the smallest eigenvalue of the mean of omega omega^T against the
// minimum rate squared).
//
// Target use: float or double, fixed size, no heap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Sensor count, pass count and the current pass's sample count of a multi-pass self-calibration.
template <typename S>
class SelfCalPasses {
 public:
  /// Fewest samples a pass must hold before it is solved.
  static constexpr long kMinSamples = 8;

  int sensors() const { return n_; }
  int passes() const { return passes_; }

 protected:
  /// Begin(): `n` sensors, the rate every axis must reach (rad/s RMS), no pass done yet.
  void BeginPasses(int n, S min_rate_radps) {
    n_ = n;
    min_rate2_ = min_rate_radps * min_rate_radps;
    passes_ = 0;
  }
  /// Add(): one more sample in the pass.
  void CountSample() { ++count_; }
  /// Add(): the sample held NaN/Inf; the pass fails with kNonFinite.
  void MarkNonFinite() { non_finite_ = true; }
  /// EndPass(), before solving: Error::kNonFinite, Error::kTooFewSamples, `no_rotation` when the mean of
  /// omega omega^T (`rate_outer_sum` / samples) has an eigenvalue below the minimum rate squared, else
  /// Error::kNone.
  template <typename Error>
  Error CheckPass(const Mat3<S>& rate_outer_sum, Error no_rotation) const {
    if (non_finite_) return Error::kNonFinite;
    if (count_ < kMinSamples) return Error::kTooFewSamples;
    const Eigen::SelfAdjointEigenSolver<Mat3<S>> es(rate_outer_sum / static_cast<S>(count_),
                                                    Eigen::EigenvaluesOnly);
    if (!(es.eigenvalues()(0) >= min_rate2_)) return no_rotation;
    return Error::kNone;
  }
  /// EndPass(), after solving: one pass more.
  void CountPass() { ++passes_; }
  /// StartPass(): no sample in the new pass yet.
  void ResetPass() {
    count_ = 0;
    non_finite_ = false;
  }
  long samples() const { return count_; }

  int n_ = 0;  ///< sensors in the array (2..NMax)

 private:
  int passes_ = 0;
  long count_ = 0;
  bool non_finite_ = false;
  S min_rate2_ = S(0.25);  ///< (rad/s)^2
};

}  // namespace tn::calib
