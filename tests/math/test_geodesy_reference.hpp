// Reference helpers for the navigation tests, built only on GeographicLib (not on the code under test).
#pragma once

#include <Eigen/Core>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <vector>

namespace tn::test {

inline constexpr double kDeg = M_PI / 180.0;

/// C_ecef_from_ned at (lat, lon) from GeographicLib's ENU->ECEF matrix (Geocentric::Forward with M).
inline Eigen::Matrix3d RefEcefFromNed(double lat_deg, double lon_deg, double h_m = 0.0) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  std::vector<double> m(9);
  double x, y, z;
  geo.Forward(lat_deg, lon_deg, h_m, x, y, z, m);
  Eigen::Matrix3d enu;  // columns: east, north, up in ECEF (row-major M)
  enu << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  Eigen::Matrix3d ned;
  ned.col(0) = enu.col(1);
  ned.col(1) = enu.col(0);
  ned.col(2) = -enu.col(2);
  return ned;
}

inline Eigen::Vector3d RefEcef(double lat_deg, double lon_deg, double h_m) {
  double x, y, z;
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, h_m, x, y, z);
  return {x, y, z};
}

/// Normal gravity (gravitation + centrifugal) in ECEF from GeographicLib::NormalGravity::U.
inline Eigen::Vector3d RefGravityEcef(const Eigen::Vector3d& r) {
  double gx, gy, gz;
  GeographicLib::NormalGravity::WGS84().U(r.x(), r.y(), r.z(), gx, gy, gz);
  return {gx, gy, gz};
}

/// Normal gravity in NED (north, east, down) from GeographicLib::NormalGravity::Gravity.
inline Eigen::Vector3d RefGravityNed(double lat_deg, double h_m) {
  double gy, gz;
  GeographicLib::NormalGravity::WGS84().Gravity(lat_deg, h_m, gy, gz);
  return {gy, 0.0, -gz};
}

}  // namespace tn::test
