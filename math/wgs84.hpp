// WGS84 constants and the original design's normal-gravity formula.
// Source: NIMA TR8350.2, "Department of Defense World Geodetic System 1984", 3rd ed., tables 3.1-3.4.
#pragma once

#include <cmath>

namespace tn::math::wgs84 {

inline constexpr double kSemiMajorAxis_m = 6378137.0;
inline constexpr double kInverseFlattening = 298.257223563;
inline constexpr double kFlattening = 1.0 / kInverseFlattening;
inline constexpr double kSemiMinorAxis_m = kSemiMajorAxis_m * (1.0 - kFlattening);
inline constexpr double kEccentricitySquared = kFlattening * (2.0 - kFlattening);  // 6.69437999014e-3
inline constexpr double kEarthRate_radps = 7.292115e-5;                            // omega_ie
inline constexpr double kGM_m3ps2 = 3.986004418e14;

// Somigliana closed form as the original design states it: g = g0 (1 + g1 sin^2 lat) / sqrt(1 - e^2 sin^2
// lat), with the simple free-air correction g(h) = g (1 - 2h/r), r = 6371 km.
inline constexpr double kSomiglianaG0_mps2 = 9.7803267714;
inline constexpr double kSomiglianaG1 = 1.93185139e-3;
inline constexpr double kSomiglianaE2 = 6.694378e-3;
inline constexpr double kMeanRadius_m = 6371000.0;

/// Normal gravity magnitude (m/s^2) at geodetic latitude `lat_rad` and height `h_m` above the ellipsoid,
/// by the original design's formula. Accuracy: the Somigliana part is exact on the ellipsoid; the 1 - 2h/r
/// height term is good to about 0.01% below 10 km.
template <typename T>
T NormalGravitySimple_mps2(T lat_rad, T h_m) {
  const T s = std::sin(lat_rad);
  const T s2 = s * s;
  const T g_surface =
      T(kSomiglianaG0_mps2) * (T(1) + T(kSomiglianaG1) * s2) / std::sqrt(T(1) - T(kSomiglianaE2) * s2);
  return g_surface * (T(1) - T(2) * h_m / T(kMeanRadius_m));
}

}  // namespace tn::math::wgs84
