// WGS84 normal gravity (gravitation of the level ellipsoid plus centrifugal acceleration).
//  - NormalGravitySimple_mps2 (math/wgs84.hpp): the original design's Somigliana + (1 - 2h/r) magnitude.
//  - NormalGravityNed_mps2: the full normal-gravity vector at any height, from the zonal expansion of the
//    normal potential with J2, J4, J6, J8 of the WGS84 level ellipsoid (Heiskanen & Moritz 1967, eq. 2-92),
//    plus the centrifugal term. Series truncation below 1e-9 m/s^2 above the ellipsoid; tested against
//    GeographicLib::NormalGravity (closed-form ellipsoidal-harmonic field). No trig inside: only sqrt.
#pragma once

#include <cmath>

#include "math/geodesy.hpp"
#include "math/rotation.hpp"
#include "math/wgs84.hpp"

namespace tn::math {

namespace gravity_detail {
// WGS84 normal-field dynamic form factor J2 = -sqrt(5) C20, C20 = -0.484166774985e-3 (TR8350.2 table 3.1).
inline constexpr double kJ2 = 1.082629821313e-3;
// J_2n = (-1)^(n+1) 3 e^2n / ((2n+1)(2n+3)) (1 - n + 5 n J2 / e^2)   (Heiskanen & Moritz eq. 2-92)
inline constexpr double kE2 = wgs84::kEccentricitySquared;
inline constexpr double kJ4 = -3.0 * kE2 * kE2 / (5.0 * 7.0) * (1.0 - 2.0 + 10.0 * kJ2 / kE2);
inline constexpr double kJ6 = 3.0 * kE2 * kE2 * kE2 / (7.0 * 9.0) * (1.0 - 3.0 + 15.0 * kJ2 / kE2);
inline constexpr double kJ8 = -3.0 * kE2 * kE2 * kE2 * kE2 / (9.0 * 11.0) * (1.0 - 4.0 + 20.0 * kJ2 / kE2);
}  // namespace gravity_detail

/// Normal gravity in the meridian plane at a point with horizontal distance p_m from the spin axis and
/// height z_m above the equatorial plane: returns (g_p, g_z), ECEF components along the outward horizontal
/// radius and along the spin axis (m/s^2), centrifugal term included.
template <typename T>
void NormalGravityMeridian_mps2(T p_m, T z_m, T* g_p, T* g_z) {
  using namespace gravity_detail;
  const T r2 = p_m * p_m + z_m * z_m;
  const T inv_r = T(1) / std::sqrt(r2);
  const T t = z_m * inv_r;  // sin of geocentric latitude
  const T c = p_m * inv_r;  // cos of geocentric latitude
  const T q = T(wgs84::kSemiMajorAxis_m) * inv_r;
  const T q2 = q * q, q4 = q2 * q2, q6 = q4 * q2, q8 = q4 * q4;
  const T t2 = t * t, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
  // Legendre polynomials P_n(t) and their t-derivatives P_n'(t).
  const T p2 = T(1.5) * t2 - T(0.5);
  const T p4 = (T(35) * t4 - T(30) * t2 + T(3)) * T(0.125);
  const T p6 = (T(231) * t6 - T(315) * t4 + T(105) * t2 - T(5)) * T(0.0625);
  const T p8 = (T(6435) * t8 - T(12012) * t6 + T(6930) * t4 - T(1260) * t2 + T(35)) * T(1.0 / 128.0);
  const T d2 = T(3) * t;
  const T d4 = (T(35) * t2 * t - T(15) * t) * T(0.5);
  const T d6 = (T(1386) * t4 * t - T(1260) * t2 * t + T(210) * t) * T(0.0625);
  const T d8 = (T(51480) * t6 * t - T(72072) * t4 * t + T(27720) * t2 * t - T(2520) * t) * T(1.0 / 128.0);
  const T j2 = T(kJ2) * q2, j4 = T(kJ4) * q4, j6 = T(kJ6) * q6, j8 = T(kJ8) * q8;
  const T gm_r2 = T(wgs84::kGM_m3ps2) * inv_r * inv_r;
  // V = GM/r (1 - sum J_n q^n P_n(t)); g_r = dV/dr, g_lat = (1/r) dV/dlat_c
  const T g_r = -gm_r2 * (T(1) - T(3) * j2 * p2 - T(5) * j4 * p4 - T(7) * j6 * p6 - T(9) * j8 * p8);
  const T g_lat = -gm_r2 * (j2 * d2 + j4 * d4 + j6 * d6 + j8 * d8) * c;
  const T w2 = T(wgs84::kEarthRate_radps * wgs84::kEarthRate_radps);
  *g_p = g_r * c - g_lat * t + w2 * p_m;
  *g_z = g_r * t + g_lat * c;
}

/// Normal gravity vector (m/s^2) in NED at geodetic latitude (given as sin, cos) and ellipsoidal height h_m.
/// The east component is zero by symmetry; north is the small deflection of the normal field (~1e-5 m/s^2 per
/// km of height at 45 deg), down is the magnitude (~9.8).
template <typename T>
Vec3<T> NormalGravityNed_mps2(T sin_lat, T cos_lat, T h_m) {
  const T n = PrimeVerticalRadiusFromSin_m<T>(sin_lat);
  const T p = (n + h_m) * cos_lat;
  const T z = (n * T(1.0 - wgs84::kEccentricitySquared) + h_m) * sin_lat;
  T g_p, g_z;
  NormalGravityMeridian_mps2<T>(p, z, &g_p, &g_z);
  return Vec3<T>(-sin_lat * g_p + cos_lat * g_z, T(0), -cos_lat * g_p - sin_lat * g_z);
}

template <typename T>
Vec3<T> NormalGravityNed_mps2(T lat_rad, T h_m) {
  return NormalGravityNed_mps2<T>(std::sin(lat_rad), std::cos(lat_rad), h_m);
}

/// Normal gravity vector (m/s^2) in ECEF at ECEF position r_ecef_m (|r| > 1,000 km).
template <typename T>
Vec3<T> NormalGravityEcef_mps2(const Vec3<T>& r_ecef_m) {
  const T p = std::sqrt(r_ecef_m.x() * r_ecef_m.x() + r_ecef_m.y() * r_ecef_m.y());
  T g_p, g_z;
  NormalGravityMeridian_mps2<T>(p, r_ecef_m.z(), &g_p, &g_z);
  if (p <= T(0)) return Vec3<T>(T(0), T(0), g_z);
  return Vec3<T>(g_p * r_ecef_m.x() / p, g_p * r_ecef_m.y() / p, g_z);
}

}  // namespace tn::math
