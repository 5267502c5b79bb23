// Pressure-sensor handling for the air-data computer: zero-offset calibration of the differential
// (pitot-static) sensor at power-up, and temperature-compensation hooks for the static and differential
// sensors. Pure math: samples arrive as arguments, no clock, no bus.
#pragma once

#include <cstdint>

#include "math/result.hpp"

namespace tn::math::air {

enum class ZeroCalError : uint8_t {
  kNotFinite = 1,         // a sample was NaN/inf (it is rejected; calibration continues)
  kNotEnoughSamples = 2,  // Finish() before min_samples were collected
  kNotSteady = 3,         // standard deviation above max_std_Pa: air moving over the pitot (wind, prop wash,
                          // taxiing) or a leaking line; zero not taken, cover the pitot and retry
  kDrifting = 4,          // mean of the second half differs from the first half by more than max_drift_Pa
                          // (sensor still warming up or a gust built up): retry later
  kOffsetTooLarge = 5,    // |mean| above max_offset_Pa: beyond the sensor's offset specification, suspect a
                          // blocked/pressurised line or a faulty sensor
  kFull = 6,              // more than kMaxSamples offered; extra samples ignored (call Finish())
};

template <typename T>
struct ZeroCalParams {
  uint32_t min_samples = 100;  // e.g. 2 s at 50 Hz
  T max_std_Pa = T(3);         // steadiness: sample standard deviation limit, Pa
  T max_drift_Pa = T(2);       // steadiness: |mean(second half) - mean(first half)| limit, Pa
  T max_offset_Pa = T(200);    // MPXV7002DP: offset spec 2.5 V +-6.25% of 4 kPa span = +-250 Pa; a bit inside
};

/// Result of a successful zero calibration.
template <typename T>
struct ZeroCalResult {
  T offset_Pa;  // subtract from every raw differential reading
  T std_Pa;     // sample standard deviation during calibration
  uint32_t samples;
};

/// Power-up zero-offset calibration of the differential sensor with still air: averages readings (Welford),
/// checks they were steady (standard deviation and first-half/second-half drift) and that the offset is
/// plausible. Bounded: at most kMaxSamples samples are used; no heap.
template <typename T>
class ZeroOffsetCalibrator {
 public:
  static constexpr uint32_t kMaxSamples = 4096;

  explicit ZeroOffsetCalibrator(const ZeroCalParams<T>& params = ZeroCalParams<T>{}) : params_(params) {}

  /// Adds one raw differential-pressure sample (Pa). Errors: kNotFinite (sample ignored), kFull (ignored).
  [[nodiscard]] ZeroCalError AddSample(T raw_diff_Pa);

  /// Finishes: offset on success; on error no offset is produced (keep the stored one). The drift check
  /// compares the mean of the first half of the 64-sample blocks with that of the second half (needs >= 65
  /// samples).
  Result<ZeroCalResult<T>, ZeroCalError> Finish() const;

  void Reset();
  uint32_t count() const { return n_; }

 private:
  ZeroCalParams<T> params_;
  uint32_t n_ = 0;
  // Welford accumulators in double even on target: 4096 samples of ~1e2 Pa summed in float would lose the
  // sub-pascal mean; this runs once at power-up, so the double cost does not matter.
  double mean_ = 0.0;
  double m2_ = 0.0;
  // Per-block sums (64 samples a block) so the drift check can split the run in halves after the fact.
  static constexpr uint32_t kBlocks = 64;
  double block_sum_[kBlocks] = {};
  uint32_t block_n_[kBlocks] = {};
};

extern template class ZeroOffsetCalibrator<float>;
extern template class ZeroOffsetCalibrator<double>;

/// Human-readable warning for a zero-calibration error.
const char* ZeroCalErrorMessage(ZeroCalError e);

/// Temperature compensation of a pressure sensor, linear in sensor temperature about a reference:
///   p = (p_raw - (offset_Pa + offset_tc_PapK (Ts - ref_K))) / (1 + gain_tc_perK (Ts - ref_K)).
/// The default is the identity. Fill it from a calibration run, or replace the whole model by a hook.
template <typename T>
struct PressureTempComp {
  T ref_K = T(298.15);      // reference temperature of the calibration, K
  T offset_Pa = T(0);       // offset at ref_K, Pa
  T offset_tc_PapK = T(0);  // offset temperature coefficient, Pa/K
  T gain_tc_perK = T(0);    // span (gain) temperature coefficient, 1/K
};

/// Hook type for a user-supplied compensation model: returns compensated pressure from raw pressure and
/// sensor temperature; `ctx` is the user's model state. Must be pure (no I/O).
template <typename T>
using PressureCompHook = T (*)(T raw_Pa, T sensor_temp_K, const void* ctx);

/// Applies the linear model above. Non-finite inputs are passed through as NaN for the caller's checks.
template <typename T>
T ApplyTempComp_Pa(const PressureTempComp<T>& comp, T raw_Pa, T sensor_temp_K);

/// Compensates with `hook` if given, else with `comp`.
template <typename T>
T CompensatePressure_Pa(const PressureTempComp<T>& comp, PressureCompHook<T> hook, const void* ctx, T raw_Pa,
                        T sensor_temp_K);

}  // namespace tn::math::air
