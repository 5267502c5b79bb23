#include "math/air_data_sensor.hpp"

#include <cmath>

namespace tn::math::air {

template <typename T>
ZeroCalError ZeroOffsetCalibrator<T>::AddSample(T raw_diff_Pa) {
  if (!std::isfinite(raw_diff_Pa)) return ZeroCalError::kNotFinite;
  if (n_ >= kMaxSamples) return ZeroCalError::kFull;
  const double x = static_cast<double>(raw_diff_Pa);
  ++n_;
  const double d = x - mean_;
  mean_ += d / static_cast<double>(n_);
  m2_ += d * (x - mean_);
  // Block b holds samples [b*kMaxSamples/kBlocks, (b+1)*kMaxSamples/kBlocks).
  const uint32_t b = (n_ - 1) / (kMaxSamples / kBlocks);
  block_sum_[b] += x;
  ++block_n_[b];
  return ZeroCalError{};
}

template <typename T>
Result<ZeroCalResult<T>, ZeroCalError> ZeroOffsetCalibrator<T>::Finish() const {
  if (n_ < params_.min_samples || n_ < 2) return ZeroCalError::kNotEnoughSamples;
  const double var = m2_ / static_cast<double>(n_ - 1);
  const double sd = std::sqrt(var);
  if (!(sd <= static_cast<double>(params_.max_std_Pa))) return ZeroCalError::kNotSteady;
  // Drift: first half of the blocks against the second half.
  const uint32_t block_len = kMaxSamples / kBlocks;
  const uint32_t used_blocks = (n_ + block_len - 1) / block_len;
  double first = 0.0;
  double second = 0.0;
  uint32_t n_first = 0;
  uint32_t n_second = 0;
  if (used_blocks >= 2) {
    for (uint32_t b = 0; b < used_blocks; ++b) {
      if (b < used_blocks / 2) {
        first += block_sum_[b];
        n_first += block_n_[b];
      } else {
        second += block_sum_[b];
        n_second += block_n_[b];
      }
    }
  }
  if (n_first > 0 && n_second > 0) {
    const double drift = second / n_second - first / n_first;
    if (!(std::fabs(drift) <= static_cast<double>(params_.max_drift_Pa))) return ZeroCalError::kDrifting;
  }
  if (!(std::fabs(mean_) <= static_cast<double>(params_.max_offset_Pa))) return ZeroCalError::kOffsetTooLarge;
  return ZeroCalResult<T>{static_cast<T>(mean_), static_cast<T>(sd), n_};
}

template <typename T>
void ZeroOffsetCalibrator<T>::Reset() {
  n_ = 0;
  mean_ = 0.0;
  m2_ = 0.0;
  for (uint32_t b = 0; b < kBlocks; ++b) {
    block_sum_[b] = 0.0;
    block_n_[b] = 0;
  }
}

template class ZeroOffsetCalibrator<float>;
template class ZeroOffsetCalibrator<double>;

const char* ZeroCalErrorMessage(ZeroCalError e) {
  switch (e) {
    case ZeroCalError::kNotFinite:
      return "differential sensor gave a non-finite sample";
    case ZeroCalError::kNotEnoughSamples:
      return "airspeed zero not set: too few samples";
    case ZeroCalError::kNotSteady:
      return "airspeed zero not set: readings not steady (air moving over the pitot?); cover the pitot and "
             "retry";
    case ZeroCalError::kDrifting:
      return "airspeed zero not set: reading drifting (sensor warming up?); retry";
    case ZeroCalError::kOffsetTooLarge:
      return "airspeed zero not set: offset beyond sensor spec (blocked or pressurised line, faulty sensor?)";
    case ZeroCalError::kFull:
      return "zero calibration buffer full";
  }
  return "unknown zero-calibration error";
}

template <typename T>
T ApplyTempComp_Pa(const PressureTempComp<T>& comp, T raw_Pa, T sensor_temp_K) {
  const T dt = sensor_temp_K - comp.ref_K;
  return (raw_Pa - (comp.offset_Pa + comp.offset_tc_PapK * dt)) / (T(1) + comp.gain_tc_perK * dt);
}

template <typename T>
T CompensatePressure_Pa(const PressureTempComp<T>& comp, PressureCompHook<T> hook, const void* ctx, T raw_Pa,
                        T sensor_temp_K) {
  if (hook != nullptr) return hook(raw_Pa, sensor_temp_K, ctx);
  return ApplyTempComp_Pa(comp, raw_Pa, sensor_temp_K);
}

template float ApplyTempComp_Pa<float>(const PressureTempComp<float>&, float, float);
template double ApplyTempComp_Pa<double>(const PressureTempComp<double>&, double, double);
template float CompensatePressure_Pa<float>(const PressureTempComp<float>&, PressureCompHook<float>,
                                            const void*, float, float);
template double CompensatePressure_Pa<double>(const PressureTempComp<double>&, PressureCompHook<double>,
                                              const void*, double, double);

}  // namespace tn::math::air
