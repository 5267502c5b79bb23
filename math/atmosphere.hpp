// U.S. Standard Atmosphere 1976 (identical to the ICAO/ISA standard atmosphere below 32 km geopotential),
// from -5 km geometric to 84.852 km geopotential (86 km geometric), the seven lower layers of the 1976 model.
// Source: U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562), section 1.2: eq. 18 (geopotential), eq. 23 and
// Table 4 (layers and base values), eq. 33a/33b (pressure), eq. 42 (density), eq. 50 (speed of sound).
//
// Simplification: above 80 km geometric the 1976 model's kinetic temperature differs from the molecular-scale
// temperature by the molecular-weight ratio M/M0 (>= 0.99961 at 86 km). This model returns the
// molecular-scale temperature everywhere, so T is off by at most 0.04% at 86 km and by less than 0.002% at 81
// km; p and rho are unaffected (they depend on the molecular-scale temperature only).
#pragma once

#include <cstdint>

#include "math/result.hpp"
#include "math/units.hpp"

namespace tn::math::atmosphere {

// Constants of the 1976 model (Table 2 and section 1.2.1).
inline constexpr double kG0_mps2 = kStandardGravity_mps2;  // standard gravity g0' (math/units.hpp)
inline constexpr double kRStar_JpkmolK = 8314.32;  // universal gas constant R* as the 1976 model uses it
inline constexpr double kM0_kgpkmol = 28.9644;     // sea-level mean molecular weight of dry air
inline constexpr double kRAir_JpkgK = kRStar_JpkmolK / kM0_kgpkmol;  // 287.05307 J/(kg K)
inline constexpr double kGamma = 1.4;                                // ratio of specific heats of air
inline constexpr double kEarthRadius_m = 6356766.0;  // r0, effective Earth radius for geopotential (eq. 18)
inline constexpr double kP0_Pa = 101325.0;           // sea-level pressure
inline constexpr double kT0_K = 288.15;              // sea-level temperature
inline constexpr double kRho0_kgpm3 = kP0_Pa / (kRAir_JpkgK * kT0_K);  // 1.2249992 (tables: 1.225)
inline constexpr double kA0_mps = 340.2941078;                         // sqrt(gamma R T0) = 661.4788 kt
inline constexpr double kZeroCelsius_K = 273.15;

inline constexpr double kMinGeopotential_m = -5004.0;  // lowest height of the 1976 tables (-5 km geometric)
inline constexpr double kMaxGeopotential_m = 84852.0;  // top of the seventh layer (86 km geometric)

enum class AtmosphereError : uint8_t {
  kNotFinite = 1,   // an argument is NaN or infinite
  kOutOfRange = 2,  // outside -5 km .. 84.852 km geopotential (or the equivalent pressure/density range)
};

/// Standard-atmosphere state at one height.
template <typename T>
struct AtmosphereState {
  T temperature_K;       // molecular-scale temperature, K
  T pressure_Pa;         // static pressure, Pa
  T density_kgpm3;       // density, kg/m^3
  T speed_of_sound_mps;  // sqrt(gamma R T), m/s
};

/// Standard atmosphere at geopotential height `h_geopotential_m` (m').
/// Errors: kNotFinite, kOutOfRange (outside kMinGeopotential_m..kMaxGeopotential_m).
template <typename T>
Result<AtmosphereState<T>, AtmosphereError> StandardAtmosphere(T h_geopotential_m);

/// Geopotential height H = r0 z / (r0 + z) from geometric height z (1976 eq. 18). No range check.
template <typename T>
T GeopotentialFromGeometric_m(T z_geometric_m);

/// Geometric height z = r0 H / (r0 - H) from geopotential height H. No range check.
template <typename T>
T GeometricFromGeopotential_m(T h_geopotential_m);

/// Pressure altitude: the standard-atmosphere geopotential height at which the pressure equals `pressure_Pa`
/// (this is what an altimeter set to 1013.25 hPa reads). Errors: kNotFinite, kOutOfRange (pressure not
/// positive or outside the model's range, 177.7 kPa .. 0.37 Pa).
template <typename T>
Result<T, AtmosphereError> PressureAltitude_m(T pressure_Pa);

/// Baro-corrected altitude for altimeter setting `qnh_Pa`: PressureAltitude(p) - PressureAltitude(qnh), i.e.
/// the reading of a standard altimeter whose subscale is set to QNH (the subscale shifts the
/// pressure-altitude scale). Errors: as PressureAltitude_m for either argument.
template <typename T>
Result<T, AtmosphereError> BaroAltitude_m(T pressure_Pa, T qnh_Pa);

/// Density altitude: the standard-atmosphere geopotential height at which the density equals `density_kgpm3`.
/// Errors: kNotFinite, kOutOfRange (density not positive or outside the model's range).
template <typename T>
Result<T, AtmosphereError> DensityAltitude_m(T density_kgpm3);

}  // namespace tn::math::atmosphere
