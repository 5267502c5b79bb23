#include "math/humidity.hpp"

#include <cmath>

namespace tn::math::humidity {
namespace {
template <typename T>
HumidityError CheckPTE(T p_Pa, T t_K, T e_Pa) {
  if (!std::isfinite(p_Pa) || !std::isfinite(t_K) || !std::isfinite(e_Pa)) return HumidityError::kNotFinite;
  if (!(t_K > T(0))) return HumidityError::kTemperatureOutOfRange;
  if (!(p_Pa > T(0)) || e_Pa < T(0) || !(e_Pa < p_Pa)) return HumidityError::kPressureOutOfRange;
  return HumidityError{};
}
}  // namespace

template <typename T>
Result<T, HumidityError> SaturationVapourPressure_Pa(T t_K) {
  if (!std::isfinite(t_K)) return HumidityError::kNotFinite;
  if (t_K < static_cast<T>(kMinTemperature_K) || t_K > static_cast<T>(kMaxTemperature_K)) {
    return HumidityError::kTemperatureOutOfRange;
  }
  const T t_c = t_K - T(273.15);
  return T(611.21) * std::exp((T(18.678) - t_c / T(234.5)) * t_c / (T(257.14) + t_c));
}

template <typename T>
Result<T, HumidityError> VapourPressure_Pa(T p_Pa, T t_K, T rh_pct) {
  if (!std::isfinite(p_Pa) || !std::isfinite(rh_pct)) return HumidityError::kNotFinite;
  if (!(rh_pct >= T(0)) || !(rh_pct <= T(100))) return HumidityError::kHumidityOutOfRange;
  if (!(p_Pa > T(0))) return HumidityError::kPressureOutOfRange;
  const Result<T, HumidityError> ew = SaturationVapourPressure_Pa(t_K);
  if (!ew.ok()) return ew.error();
  const T f = T(1.0007) + T(3.46e-8) * p_Pa;  // Buck (1981) enhancement factor, p in Pa
  const T e = rh_pct / T(100) * f * *ew;
  if (!(e < p_Pa)) return HumidityError::kPressureOutOfRange;  // boiling: not air any more
  return e;
}

template <typename T>
Result<T, HumidityError> MoistAirDensity_kgpm3(T p_Pa, T t_K, T e_Pa) {
  const HumidityError err = CheckPTE(p_Pa, t_K, e_Pa);
  if (err != HumidityError{}) return err;
  return (p_Pa - e_Pa) / (static_cast<T>(kRDry_JpkgK) * t_K) + e_Pa / (static_cast<T>(kRVapour_JpkgK) * t_K);
}

template <typename T>
Result<T, HumidityError> VirtualTemperature_K(T p_Pa, T t_K, T e_Pa) {
  const HumidityError err = CheckPTE(p_Pa, t_K, e_Pa);
  if (err != HumidityError{}) return err;
  return t_K / (T(1) - e_Pa / p_Pa * (T(1) - static_cast<T>(kEpsilon)));
}

#define TN_HUMIDITY_INSTANTIATE(T)                                     \
  template Result<T, HumidityError> SaturationVapourPressure_Pa<T>(T); \
  template Result<T, HumidityError> VapourPressure_Pa<T>(T, T, T);     \
  template Result<T, HumidityError> MoistAirDensity_kgpm3<T>(T, T, T); \
  template Result<T, HumidityError> VirtualTemperature_K<T>(T, T, T);

TN_HUMIDITY_INSTANTIATE(float)
TN_HUMIDITY_INSTANTIATE(double)
#undef TN_HUMIDITY_INSTANTIATE

}  // namespace tn::math::humidity
