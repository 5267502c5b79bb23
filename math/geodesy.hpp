// WGS84 geodesy: geodetic <-> ECEF, NED frame rotations, radii of curvature, Earth rate and transport rate.
// Templated on the scalar type: double on the host (reference accuracy), float on target (bounds in
// docs/navigation.md). No heap, no I/O. Constants from math/wgs84.hpp (NIMA TR8350.2).
#pragma once

#include <cmath>

#include "math/result.hpp"
#include "math/rotation.hpp"
#include "math/wgs84.hpp"

namespace tn::math {

enum class GeodesyError {
  kNonFinite,   // an input is NaN or infinite
  kOutOfRange,  // latitude outside [-pi/2, pi/2] or height outside [kMinHeight_m, kMaxHeight_m]
  kNearCenter,  // ECEF point closer than kMinRadius_m to the Earth's centre: geodetic latitude ill-defined
};

/// Geodetic position on the WGS84 ellipsoid.
template <typename T>
struct Geodetic {
  T lat_rad{};  // geodetic latitude, [-pi/2, pi/2]
  T lon_rad{};  // longitude, (-pi, pi]
  T h_m{};      // height above the ellipsoid
};

inline constexpr double kMinHeight_m = -1.0e6;  // accepted by EcefFromGeodetic
inline constexpr double kMaxHeight_m = 1.0e9;
inline constexpr double kMinRadius_m = 1.0e6;  // GeodeticFromEcef rejects points closer to the centre
inline constexpr double kSecondEccentricitySquared =
    wgs84::kEccentricitySquared / (1.0 - wgs84::kEccentricitySquared);

/// Prime-vertical (east-west) radius of curvature N (m) from sin(lat).
template <typename T>
T PrimeVerticalRadiusFromSin_m(T sin_lat) {
  return T(wgs84::kSemiMajorAxis_m) / std::sqrt(T(1) - T(wgs84::kEccentricitySquared) * sin_lat * sin_lat);
}

/// Meridian (north-south) radius of curvature M (m) from sin(lat).
template <typename T>
T MeridianRadiusFromSin_m(T sin_lat) {
  const T w2 = T(1) - T(wgs84::kEccentricitySquared) * sin_lat * sin_lat;
  return T(wgs84::kSemiMajorAxis_m * (1.0 - wgs84::kEccentricitySquared)) / (w2 * std::sqrt(w2));
}

template <typename T>
T PrimeVerticalRadius_m(T lat_rad) {
  return PrimeVerticalRadiusFromSin_m<T>(std::sin(lat_rad));
}
template <typename T>
T MeridianRadius_m(T lat_rad) {
  return MeridianRadiusFromSin_m<T>(std::sin(lat_rad));
}

/// ECEF position (m) of a geodetic point, without argument checks (hot path; inputs assumed valid).
template <typename T>
Vec3<T> EcefFromGeodeticUnchecked(const Geodetic<T>& g) {
  const T sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const T so = std::sin(g.lon_rad), co = std::cos(g.lon_rad);
  const T n = PrimeVerticalRadiusFromSin_m<T>(sl);
  const T p = (n + g.h_m) * cl;
  return Vec3<T>(p * co, p * so, (n * T(1.0 - wgs84::kEccentricitySquared) + g.h_m) * sl);
}

/// ECEF position (m) of a geodetic point. Exact closed form; errors: kNonFinite, kOutOfRange (latitude beyond
/// +-pi/2 or height outside [kMinHeight_m, kMaxHeight_m]). Longitude may be any finite angle.
template <typename T>
Result<Vec3<T>, GeodesyError> EcefFromGeodetic(const Geodetic<T>& g) {
  if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.h_m)) {
    return GeodesyError::kNonFinite;
  }
  const T half_pi = T(1.57079632679489661923);
  if (g.lat_rad > half_pi || g.lat_rad < -half_pi || g.h_m < T(kMinHeight_m) || g.h_m > T(kMaxHeight_m)) {
    return GeodesyError::kOutOfRange;
  }
  return EcefFromGeodeticUnchecked<T>(g);
}

/// Geodetic position of an ECEF point (m): Bowring's (1976) iteration on the parametric latitude, three fixed
/// iterations, all algebraic except one atan2 per iteration, with the height from the form
/// h = p cos(lat) + z sin(lat) - a sqrt(1 - e^2 sin^2 lat), which is well conditioned at the poles.
/// Accuracy in double (tested against GeographicLib::Geocentric over the globe, -1 km .. 36,000 km):
/// worst 4.4e-16 rad and 1.5e-8 m (three iterations are converged). Float bounds: docs/navigation.md and
/// tests/math/test_geodesy.cpp.
/// Errors: kNonFinite, kNearCenter (|r| < kMinRadius_m).
template <typename T>
Result<Geodetic<T>, GeodesyError> GeodeticFromEcef(const Vec3<T>& r_ecef_m) {
  if (!std::isfinite(r_ecef_m.x()) || !std::isfinite(r_ecef_m.y()) || !std::isfinite(r_ecef_m.z())) {
    return GeodesyError::kNonFinite;
  }
  const T x = r_ecef_m.x(), y = r_ecef_m.y(), z = r_ecef_m.z();
  const T p = std::sqrt(x * x + y * y);
  if (p * p + z * z < T(kMinRadius_m * kMinRadius_m)) return GeodesyError::kNearCenter;
  const T a = T(wgs84::kSemiMajorAxis_m);
  const T b = T(wgs84::kSemiMinorAxis_m);
  const T e2a = T(wgs84::kEccentricitySquared * wgs84::kSemiMajorAxis_m);
  const T ep2b = T(kSecondEccentricitySquared * wgs84::kSemiMinorAxis_m);
  // Parametric latitude u of the start point: tan u = a z / (b p).
  T su = a * z, cu = b * p;
  T inv = T(1) / std::sqrt(su * su + cu * cu);
  su *= inv;
  cu *= inv;
  T num = T(0), den = T(1);
  for (int i = 0; i < 3; ++i) {
    num = z + ep2b * su * su * su;
    den = p - e2a * cu * cu * cu;
    // tan u = (1 - f) tan lat
    su = T(1.0 - wgs84::kFlattening) * num;
    cu = den;
    inv = T(1) / std::sqrt(su * su + cu * cu);
    su *= inv;
    cu *= inv;
  }
  const T inv_d = T(1) / std::sqrt(num * num + den * den);
  const T sl = num * inv_d, cl = den * inv_d;
  Geodetic<T> g;
  g.lat_rad = std::atan2(num, den);
  g.lon_rad = std::atan2(y, x);
  g.h_m = p * cl + z * sl - a * std::sqrt(T(1) - T(wgs84::kEccentricitySquared) * sl * sl);
  return g;
}

/// C_ned_from_ecef at geodetic latitude/longitude: rows are the north, east, down unit vectors in ECEF.
template <typename T>
Mat3<T> DcmNedFromEcef(T lat_rad, T lon_rad) {
  const T sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const T so = std::sin(lon_rad), co = std::cos(lon_rad);
  Mat3<T> c;
  c << -sl * co, -sl * so, cl,  //
      -so, co, T(0),            //
      -cl * co, -cl * so, -sl;
  return c;
}

/// q_ned_from_ecef: the same rotation as DcmNedFromEcef as a unit quaternion.
template <typename T>
Quat<T> QuatNedFromEcef(T lat_rad, T lon_rad) {
  return Quat<T>(DcmNedFromEcef<T>(lat_rad, lon_rad));
}

/// Earth rotation rate omega_ie expressed in NED (rad/s).
template <typename T>
Vec3<T> EarthRateNed_radps(T sin_lat, T cos_lat) {
  return Vec3<T>(T(wgs84::kEarthRate_radps) * cos_lat, T(0), -T(wgs84::kEarthRate_radps) * sin_lat);
}
template <typename T>
Vec3<T> EarthRateNed_radps(T lat_rad) {
  return EarthRateNed_radps<T>(std::sin(lat_rad), std::cos(lat_rad));
}

/// Transport rate omega_en (rotation of NED relative to ECEF) in NED (rad/s) for NED velocity `vel_ned_mps`
/// at latitude (sin, cos given) and height h_m; radii r_n_m = N + h, r_m_m = M + h precomputed by the caller.
/// Singular at the poles (cos_lat = 0), like every latitude/longitude mechanization.
template <typename T>
Vec3<T> TransportRateNed_radps(T sin_lat, T cos_lat, T rn_plus_h_m, T rm_plus_h_m,
                               const Vec3<T>& vel_ned_mps) {
  const T ve_over_rn = vel_ned_mps.y() / rn_plus_h_m;
  return Vec3<T>(ve_over_rn, -vel_ned_mps.x() / rm_plus_h_m, -ve_over_rn * sin_lat / cos_lat);
}
template <typename T>
Vec3<T> TransportRateNed_radps(T lat_rad, T h_m, const Vec3<T>& vel_ned_mps) {
  const T sl = std::sin(lat_rad);
  return TransportRateNed_radps<T>(sl, std::cos(lat_rad), PrimeVerticalRadiusFromSin_m<T>(sl) + h_m,
                                   MeridianRadiusFromSin_m<T>(sl) + h_m, vel_ned_mps);
}

}  // namespace tn::math
