// Vertical speed from static pressure: pressure altitude through a critically damped second-order tracker
// (continuous form h' = v + 2 w e, v' = w^2 e, e = h_measured - h), natural frequency w = 2 / lag_s.
//
// Stated lag: the transfer function from measured altitude to vertical speed is s w^2 / (s + w)^2, whose low-
// frequency group delay is 2/w = lag_s. So a constant climb rate is reproduced without error once settled
// (about 5 lag_s), and during a constant vertical acceleration a the indication trails the true rate by
// a * lag_s (i.e. it shows the rate of lag_s seconds ago). Noise on pressure altitude is attenuated by
// w^2 / (s + w)^2 on altitude and by s w^2/(s+w)^2 on rate. Default lag 1 s.
// Discretisation: semi-implicit Euler per sample; keep dt_s below lag_s / 10 (checked: kBadDt otherwise).
#pragma once

#include <cstdint>

#include "math/result.hpp"

namespace tn::math::air {

enum class VerticalSpeedError : uint8_t {
  kNotFinite = 1,
  kPressureOutOfRange = 2,  // pressure not positive or outside the standard atmosphere
  kBadDt = 3,               // dt_s <= 0 or > lag_s / 10
  kBadParams = 4,           // lag_s not positive
};

template <typename T>
struct VerticalSpeedParams {
  T lag_s = T(1);  // stated lag (group delay of the rate output), s
};

template <typename T>
struct VerticalSpeedOutput {
  T alt_m;               // filtered pressure altitude, m (geopotential, standard atmosphere)
  T vertical_speed_mps;  // positive up, m/s
};

template <typename T>
class VerticalSpeedFilter {
 public:
  explicit VerticalSpeedFilter(const VerticalSpeedParams<T>& params = VerticalSpeedParams<T>{});

  /// Feeds one static-pressure sample taken dt_s after the previous one (the first sample initialises the
  /// filter, its dt_s is ignored). Errors leave the state unchanged.
  Result<VerticalSpeedOutput<T>, VerticalSpeedError> Update(T static_Pa, T dt_s);

  /// Forgets the state; the next sample re-initialises.
  void Reset() { initialised_ = false; }

  bool initialised() const { return initialised_; }
  T lag_s() const { return params_.lag_s; }

 private:
  VerticalSpeedParams<T> params_;
  T alt_m_ = T(0);
  T vs_mps_ = T(0);
  bool initialised_ = false;
};

extern template class VerticalSpeedFilter<float>;
extern template class VerticalSpeedFilter<double>;

}  // namespace tn::math::air
