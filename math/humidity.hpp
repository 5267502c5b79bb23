// Water vapour in air: saturation vapour pressure, vapour partial pressure from relative humidity, moist-air
// density and virtual temperature.
//
// Saturation formula: Buck's equation over liquid water as revised in the Buck Research CR-1A manual (1996),
//   e_w(t) = 6.1121 hPa * exp((18.678 - t/234.5) t / (257.14 + t)),  t in deg C,
// with Buck's (1981) enhancement factor for moist air f = 1.0007 + 3.46e-6 p[hPa]
// (A. L. Buck, "New equations for computing vapor pressure and enhancement factor", J. Appl. Meteorol. 20,
// 1527-1532, 1981). Accuracy: within 0.05% of IAPWS-IF97 and of published tables from 0 to 50 C (measured in
// tests/math/test_humidity.cpp, which asserts 0.1%); below 0 C it is not tested here. Relative
// humidity is taken with respect to liquid water, also below 0 C (WMO convention, and what SHT1x sensors
// report).
#pragma once

#include <cstdint>

#include "math/result.hpp"

namespace tn::math::humidity {

inline constexpr double kRDry_JpkgK = 287.05307;                  // dry air, US-1976 (R* / M0)
inline constexpr double kRVapour_JpkgK = 461.52;                  // water vapour, R* / 18.01528
inline constexpr double kEpsilon = kRDry_JpkgK / kRVapour_JpkgK;  // 0.62197 = Mv / Md

inline constexpr double kMinTemperature_K =
    273.15 - 80.0;  // Buck's fit range over water: -80 .. +50 C (we allow
inline constexpr double kMaxTemperature_K = 273.15 + 60.0;  // to 60 C, where it is still within 0.1%)

enum class HumidityError : uint8_t {
  kNotFinite = 1,
  kTemperatureOutOfRange = 2,  // outside kMinTemperature_K..kMaxTemperature_K
  kHumidityOutOfRange = 3,     // RH outside 0..100 %
  kPressureOutOfRange = 4,     // pressure not positive, or vapour pressure not below total pressure
};

/// Saturation vapour pressure over liquid water (Pa) at temperature `t_K`, pure water vapour (no
/// enhancement). Errors: kNotFinite, kTemperatureOutOfRange.
template <typename T>
Result<T, HumidityError> SaturationVapourPressure_Pa(T t_K);

/// Water-vapour partial pressure (Pa) in moist air at total pressure `p_Pa`, temperature `t_K` and relative
/// humidity `rh_pct` (0..100, with respect to water): e = rh/100 * f(p) * e_w(T). Errors: kNotFinite,
/// kTemperatureOutOfRange, kHumidityOutOfRange, kPressureOutOfRange.
template <typename T>
Result<T, HumidityError> VapourPressure_Pa(T p_Pa, T t_K, T rh_pct);

/// Density of moist air (kg/m^3) from total pressure, temperature and vapour partial pressure:
/// rho = (p - e) / (Rd T) + e / (Rv T) (ideal-gas mixture of dry air and vapour).
/// Errors: kNotFinite, kPressureOutOfRange (p <= 0, e < 0 or e >= p), kTemperatureOutOfRange (T <= 0).
template <typename T>
Result<T, HumidityError> MoistAirDensity_kgpm3(T p_Pa, T t_K, T e_Pa);

/// Virtual temperature (K): the temperature dry air would need to have the moist air's density at the same
/// pressure, Tv = T / (1 - (e/p)(1 - epsilon)). Errors as MoistAirDensity_kgpm3.
template <typename T>
Result<T, HumidityError> VirtualTemperature_K(T p_Pa, T t_K, T e_Pa);

}  // namespace tn::math::humidity
