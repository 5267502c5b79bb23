// WGS84 geodesy against GeographicLib (Geocentric, Ellipsoid, NormalGravity).
#include <gtest/gtest.h>

#include <GeographicLib/Ellipsoid.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "math/geodesy.hpp"
#include "math/gravity.hpp"
#include "tests/math/test_geodesy_reference.hpp"

namespace {

using tn::math::GeodesyError;
using tn::math::Geodetic;
using tn::test::kDeg;

const double kHeights_m[] = {-1000.0, 0.0, 100.0, 1.0e4, 1.0e5, 1.0e6, 2.0e7, 3.6e7};

std::vector<double> Latitudes() {
  std::vector<double> v;
  for (double lat = -90.0; lat <= 90.0; lat += 2.5) v.push_back(lat);
  for (double lat : {-89.999999, -89.99, -0.0001, 0.0001, 45.0001, 89.99, 89.999999}) v.push_back(lat);
  return v;
}
std::vector<double> Longitudes() {
  std::vector<double> v;
  for (double lon = -180.0; lon <= 180.0; lon += 15.0) v.push_back(lon);
  for (double lon : {-179.999999, 179.999999, -0.000001, 0.000001, 90.0, -90.0}) v.push_back(lon);
  return v;
}

void Report(const char* name, double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  ::testing::Test::RecordProperty(name, buf);
  std::printf("%s = %s\n", name, buf);
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

// GIVEN the whole globe (poles, antimeridian, -1 km .. 36,000 km) THEN ECEF matches GeographicLib within 1
// mm.
TEST(Geodesy, EcefFromGeodeticMatchesGeographicLibDouble) {
  double worst = 0.0;
  for (double h : kHeights_m)
    for (double lat : Latitudes())
      for (double lon : Longitudes()) {
        const auto r = tn::math::EcefFromGeodetic<double>({lat * kDeg, lon * kDeg, h});
        ASSERT_TRUE(r.ok());
        const double err = (*r - tn::test::RefEcef(lat, lon, h)).norm();
        worst = std::max(worst, err);
        ASSERT_LT(err, 1e-3) << lat << " " << lon << " " << h;
      }
  Report("worst_ecef_err_m", worst);
}

// GIVEN GeographicLib ECEF points over the globe THEN the inverse is within 1e-10 rad and 1 mm.
TEST(Geodesy, GeodeticFromEcefMatchesGeographicLibDouble) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  double worst_ang = 0.0, worst_h = 0.0;
  for (double h : kHeights_m)
    for (double lat : Latitudes())
      for (double lon : Longitudes()) {
        const Eigen::Vector3d x = tn::test::RefEcef(lat, lon, h);
        double lat_ref, lon_ref, h_ref;
        geo.Reverse(x.x(), x.y(), x.z(), lat_ref, lon_ref, h_ref);
        const auto g = tn::math::GeodeticFromEcef<double>(x);
        ASSERT_TRUE(g.ok());
        const double dlat = std::fabs(g->lat_rad - lat_ref * kDeg);
        // Longitude is undefined at the poles; compare it where the parallel has a radius.
        const double dlon =
            std::fabs(lat_ref) < 90.0 ? std::fabs(AngleDiff(g->lon_rad, lon_ref * kDeg)) : 0.0;
        const double dh = std::fabs(g->h_m - h_ref);
        worst_ang = std::max({worst_ang, dlat, dlon});
        worst_h = std::max(worst_h, dh);
        ASSERT_LT(dlat, 1e-10) << lat << " " << lon << " " << h;
        ASSERT_LT(dlon, 1e-10) << lat << " " << lon << " " << h;
        ASSERT_LT(dh, 1e-3) << lat << " " << lon << " " << h;
        // And against the input point itself (GeographicLib's own round trip is ~1e-9 m).
        ASSERT_LT(std::fabs(g->h_m - h), 1e-3);
      }
  Report("worst_angle_err_rad", worst_ang);
  Report("worst_h_err_m", worst_h);
}

// Random ECEF points in the shell -1 km .. 36,000 km, including points on the axis and the equatorial plane.
TEST(Geodesy, GeodeticFromEcefRandomShell) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), uh(-1000.0, 3.6e7);
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (i % 100 == 0) d.x() = d.y() = 0.0;  // on the spin axis
    if (i % 100 == 1) d.z() = 0.0;          // equatorial plane
    if (d.norm() < 1e-3) continue;
    double lat0, lon0, h0;
    geo.Reverse(d.x(), d.y(), d.z(), lat0, lon0, h0);  // direction -> a latitude/longitude
    const double h = uh(rng);
    const Eigen::Vector3d x = tn::test::RefEcef(lat0, lon0, h);
    double lat_ref, lon_ref, h_ref;
    geo.Reverse(x.x(), x.y(), x.z(), lat_ref, lon_ref, h_ref);
    const auto g = tn::math::GeodeticFromEcef<double>(x);
    ASSERT_TRUE(g.ok());
    ASSERT_LT(std::fabs(g->lat_rad - lat_ref * kDeg), 1e-10);
    if (std::fabs(lat_ref) < 90.0) {
      ASSERT_LT(std::fabs(AngleDiff(g->lon_rad, lon_ref * kDeg)), 1e-10);
    }
    ASSERT_LT(std::fabs(g->h_m - h_ref), 1e-3);
  }
}

// Float bounds (docs/navigation.md): ECEF within 2.5e-7 |r|; latitude/longitude within 4e-7 rad (pole
// longitude excluded), height within 2.5e-7 |r| + 0.5 m. These follow from float's 6e-8 relative rounding on
// 6.4e6..4.2e7 m coordinates (a few roundings each), not from the algorithm (which is exact to 1e-11 in
// double).
TEST(Geodesy, FloatErrorBounds) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  double worst_rel = 0.0, worst_ang = 0.0, worst_h_rel = 0.0;
  for (double h : kHeights_m)
    for (double lat : Latitudes())
      for (double lon : Longitudes()) {
        const Eigen::Vector3d ref = tn::test::RefEcef(lat, lon, h);
        const double rn = ref.norm();
        const auto r = tn::math::EcefFromGeodetic<float>(
            {static_cast<float>(lat * kDeg), static_cast<float>(lon * kDeg), static_cast<float>(h)});
        ASSERT_TRUE(r.ok());
        // Compare against the reference at the float-rounded input (input rounding is not the algorithm's).
        const double latf = std::clamp(static_cast<float>(lat * kDeg) / kDeg, -90.0, 90.0);
        const double lonf = static_cast<float>(lon * kDeg) / kDeg;
        const Eigen::Vector3d ref_f = tn::test::RefEcef(latf, lonf, static_cast<float>(h));
        const double rel = (r->cast<double>() - ref_f).norm() / rn;
        worst_rel = std::max(worst_rel, rel);
        EXPECT_LT(rel, 2.5e-7) << lat << " " << lon << " " << h;

        const Eigen::Vector3f xf = ref.cast<float>();
        double lat_ref, lon_ref, h_ref;
        geo.Reverse(xf.x(), xf.y(), xf.z(), lat_ref, lon_ref, h_ref);  // reference at the float point
        const auto g = tn::math::GeodeticFromEcef<float>(xf);
        ASSERT_TRUE(g.ok());
        const double dlat = std::fabs(g->lat_rad - lat_ref * kDeg);
        const double dlon =
            std::fabs(lat_ref) < 89.99 ? std::fabs(AngleDiff(g->lon_rad, lon_ref * kDeg)) : 0.0;
        const double dh = std::fabs(g->h_m - h_ref);
        worst_ang = std::max({worst_ang, dlat, dlon});
        worst_h_rel = std::max(worst_h_rel, (dh - 0.5) / rn);
        EXPECT_LT(dlat, 4e-7) << lat << " " << lon << " " << h;
        EXPECT_LT(dlon, 4e-7) << lat << " " << lon << " " << h;
        EXPECT_LT(dh, 2.5e-7 * rn + 0.5) << lat << " " << lon << " " << h;
      }
  Report("float_worst_rel_ecef", worst_rel);
  Report("float_worst_angle_rad", worst_ang);
  Report("float_worst_h_rel", worst_h_rel);
  std::printf("float: ecef rel %.3g, angle %.3g rad, h rel %.3g\n", worst_rel, worst_ang, worst_h_rel);
}

TEST(Geodesy, BadInputsRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({nan, 0.0, 0.0}).error(), GeodesyError::kNonFinite);
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({0.0, inf, 0.0}).error(), GeodesyError::kNonFinite);
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({0.0, 0.0, nan}).error(), GeodesyError::kNonFinite);
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({1.6, 0.0, 0.0}).error(), GeodesyError::kOutOfRange);
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({-1.6, 0.0, 0.0}).error(), GeodesyError::kOutOfRange);
  EXPECT_EQ(tn::math::EcefFromGeodetic<double>({0.0, 0.0, -2.0e6}).error(), GeodesyError::kOutOfRange);
  EXPECT_EQ(tn::math::EcefFromGeodetic<float>({0.0f, 0.0f, 2.0e9f}).error(), GeodesyError::kOutOfRange);
  EXPECT_EQ(tn::math::GeodeticFromEcef<double>(Eigen::Vector3d(nan, 0, 0)).error(), GeodesyError::kNonFinite);
  EXPECT_EQ(tn::math::GeodeticFromEcef<double>(Eigen::Vector3d(0, 0, inf)).error(), GeodesyError::kNonFinite);
  EXPECT_EQ(tn::math::GeodeticFromEcef<double>(Eigen::Vector3d(0, 0, 0)).error(), GeodesyError::kNearCenter);
  EXPECT_EQ(tn::math::GeodeticFromEcef<float>(Eigen::Vector3f(1e5f, 0, 1e5f)).error(),
            GeodesyError::kNearCenter);
}

TEST(Geodesy, RadiiOfCurvatureMatchGeographicLib) {
  const GeographicLib::Ellipsoid& ell = GeographicLib::Ellipsoid::WGS84();
  for (double lat = -90.0; lat <= 90.0; lat += 1.0) {
    EXPECT_NEAR(tn::math::MeridianRadius_m<double>(lat * kDeg), ell.MeridionalCurvatureRadius(lat), 1e-6);
    EXPECT_NEAR(tn::math::PrimeVerticalRadius_m<double>(lat * kDeg), ell.TransverseCurvatureRadius(lat),
                1e-6);
    EXPECT_NEAR(tn::math::MeridianRadius_m<float>(static_cast<float>(lat * kDeg)),
                ell.MeridionalCurvatureRadius(lat), 2.0);
  }
}

TEST(Geodesy, NedRotationMatchesGeographicLib) {
  for (double lat = -90.0; lat <= 90.0; lat += 15.0)
    for (double lon = -180.0; lon <= 180.0; lon += 30.0) {
      const Eigen::Matrix3d ref = tn::test::RefEcefFromNed(lat, lon).transpose();
      const Eigen::Matrix3d c = tn::math::DcmNedFromEcef<double>(lat * kDeg, lon * kDeg);
      EXPECT_LT((c - ref).cwiseAbs().maxCoeff(), 1e-15);
      const Eigen::Quaterniond q = tn::math::QuatNedFromEcef<double>(lat * kDeg, lon * kDeg);
      EXPECT_LT((q.toRotationMatrix() - ref).cwiseAbs().maxCoeff(), 1e-14);
    }
}

// Earth rate: (0, 0, omega) in ECEF rotated into NED by GeographicLib's local frame.
TEST(Geodesy, EarthRateNed) {
  for (double lat = -90.0; lat <= 90.0; lat += 10.0) {
    const Eigen::Vector3d ref =
        tn::test::RefEcefFromNed(lat, 37.0).transpose() * Eigen::Vector3d(0, 0, 7.292115e-5);
    const Eigen::Vector3d w = tn::math::EarthRateNed_radps<double>(lat * kDeg);
    EXPECT_LT((w - ref).norm(), 1e-19);
  }
}

// Transport rate: move a point along v_ned with GeographicLib (ECEF forward/back), differentiate the NED
// frame numerically (central difference) and read omega_en from C_ned_from_ecef(t) dC_ecef_from_ned/dt =
// [w_en x].
TEST(Geodesy, TransportRateMatchesNumericalFrameRotation) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  const double dt = 0.5;
  for (double lat : {-70.0, -30.0, 0.0, 20.0, 45.0, 80.0})
    for (double h : {0.0, 1.0e4, 3.0e5}) {
      const Eigen::Vector3d v_ned(120.0, -80.0, 15.0);
      const Eigen::Vector3d r0 = tn::test::RefEcef(lat, 10.0, h);
      const Eigen::Matrix3d c_en0 = tn::test::RefEcefFromNed(lat, 10.0);
      const Eigen::Vector3d v_e = c_en0 * v_ned;
      Eigen::Matrix3d c[2];
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d r = r0 + (k == 0 ? -dt : dt) * v_e;
        double la, lo, hh;
        geo.Reverse(r.x(), r.y(), r.z(), la, lo, hh);
        c[k] = tn::test::RefEcefFromNed(la, lo);
      }
      const Eigen::Matrix3d skew = c_en0.transpose() * (c[1] - c[0]) / (2.0 * dt);
      const Eigen::Vector3d ref(0.5 * (skew(2, 1) - skew(1, 2)), 0.5 * (skew(0, 2) - skew(2, 0)),
                                0.5 * (skew(1, 0) - skew(0, 1)));
      const Eigen::Vector3d w = tn::math::TransportRateNed_radps<double>(lat * kDeg, h, v_ned);
      EXPECT_LT((w - ref).norm(), 1e-4 * ref.norm() + 1e-12)
          << lat << " " << h << " " << w.transpose() << " vs " << ref.transpose();
    }
}

// Accurate normal-gravity vector with height against GeographicLib::NormalGravity (closed form).
TEST(Gravity, NormalGravityNedMatchesGeographicLib) {
  double worst = 0.0;
  for (double h : {-1000.0, 0.0, 1000.0, 1.0e4, 1.0e5, 1.0e6, 3.6e7})
    for (double lat = -90.0; lat <= 90.0; lat += 2.5) {
      const Eigen::Vector3d ref = tn::test::RefGravityNed(lat, h);
      const Eigen::Vector3d g = tn::math::NormalGravityNed_mps2<double>(lat * kDeg, h);
      worst = std::max(worst, (g - ref).norm());
      EXPECT_LT((g - ref).norm(), 1e-8)
          << lat << " " << h << " " << g.transpose() << " vs " << ref.transpose();
      const Eigen::Vector3f gf =
          tn::math::NormalGravityNed_mps2<float>(static_cast<float>(lat * kDeg), static_cast<float>(h));
      EXPECT_LT((gf.cast<double>() - ref).norm(), 2e-5) << lat << " " << h;
    }
  std::printf("gravity NED worst double error %.3g m/s^2\n", worst);
}

TEST(Gravity, NormalGravityEcefMatchesGeographicLib) {
  for (double h : {0.0, 5000.0, 2.0e7})
    for (double lat = -90.0; lat <= 90.0; lat += 10.0)
      for (double lon = -180.0; lon < 180.0; lon += 45.0) {
        const Eigen::Vector3d r = tn::test::RefEcef(lat, lon, h);
        const Eigen::Vector3d ref = tn::test::RefGravityEcef(r);
        EXPECT_LT((tn::math::NormalGravityEcef_mps2<double>(r) - ref).norm(), 1e-8) << lat << " " << lon;
      }
}

// The original design's simple formula with the 1 - 2h/r height term: within 0.01 % of the true normal
// gravity below 10 km (its stated accuracy), and clearly worse far above (so the accurate model is needed).
TEST(Gravity, SimpleFormulaWithHeightWithinStatedAccuracy) {
  for (double h : {0.0, 1000.0, 5000.0, 10000.0})
    for (double lat = -90.0; lat <= 90.0; lat += 5.0) {
      const double ref = tn::test::RefGravityNed(lat, h).norm();
      EXPECT_NEAR(tn::math::wgs84::NormalGravitySimple_mps2<double>(lat * kDeg, h), ref, 1e-4 * ref);
    }
  const double ref = tn::test::RefGravityNed(45.0, 1.0e6).norm();
  EXPECT_GT(std::fabs(tn::math::wgs84::NormalGravitySimple_mps2<double>(45.0 * kDeg, 1.0e6) - ref),
            1e-2 * ref);
}

}  // namespace
