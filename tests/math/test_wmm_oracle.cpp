// WMM2025 and IGRF-14 against an independent implementation (GeographicLib::MagneticModel fed with the
// published coefficient files, see test_wmm_geographiclib.hpp) at random points and dates drawn at test time,
// the geographic poles, the antimeridian, validity warnings and bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <GeographicLib/Utility.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "math/magnetic_model.hpp"
#include "tests/math/test_wmm_geographiclib.hpp"

namespace {

using tn::math::EvaluateMagneticModel;
using tn::math::MagneticError;
using tn::math::MagneticModelId;
namespace warn = tn::math::magnetic_warning;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string TempDir(const char* tag) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (std::string("tetranav_") + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Seed: fresh each run (std::random_device) and printed; set TETRANAV_TEST_SEED to replay a run.
uint64_t TestSeed() {
  if (const char* s = std::getenv("TETRANAV_TEST_SEED")) return std::strtoull(s, nullptr, 10);
  std::random_device rd;
  return (uint64_t(rd()) << 32) ^ rd();
}

class WmmOracle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string src = TETRANAV_SOURCE_DIR;
    const std::string wdir = TempDir("wmm"), idir = TempDir("igrf");
    wmm_ = tn_test::MakeWmmOracle(src + "/math/data/WMM2025.COF", wdir).release();
    igrf_ = tn_test::MakeIgrfOracle(src + "/math/data/IGRF14.SHC", idir).release();
    std::filesystem::remove_all(wdir);  // GeographicLib reads the files in its constructor
    std::filesystem::remove_all(idir);
  }
  static void TearDownTestSuite() {
    delete wmm_;
    delete igrf_;
  }
  static GeographicLib::MagneticModel* wmm_;
  static GeographicLib::MagneticModel* igrf_;
};
GeographicLib::MagneticModel* WmmOracle::wmm_ = nullptr;
GeographicLib::MagneticModel* WmmOracle::igrf_ = nullptr;

// Angle difference wrapped to (-180, 180] degrees.
double AngleDiffDeg(double a, double b) { return std::remainder(a - b, 360.0); }

TEST_F(WmmOracle, OracleReproducesOfficialRowZero) {
  // Guards the oracle itself: NOAA table row 1 (2025.0, 28 km, 89N 121W): X -255.388723, Y -1482.460628,
  // Z 56194.288771 nT.
  ASSERT_NE(wmm_, nullptr);
  const auto o = tn_test::EvalOracle(*wmm_, 2025.0, 89, -121, 28000);
  EXPECT_NEAR(o.x, -255.388723, 0.01);
  EXPECT_NEAR(o.y, -1482.460628, 0.01);
  EXPECT_NEAR(o.z, 56194.288771, 0.01);
}

TEST_F(WmmOracle, RandomPointsAndDatesDoubleAndFloat) {
  ASSERT_NE(wmm_, nullptr);
  const uint64_t seed = TestSeed();
  std::printf("WmmOracle seed: %llu (TETRANAV_TEST_SEED=%llu to replay)\n", (unsigned long long)seed,
              (unsigned long long)seed);
  RecordProperty("seed", std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_d = 0, worst_f = 0;
  for (int i = 0; i < 3000; ++i) {
    const double lat = std::asin(u(rng)) / kDeg;  // uniform over the sphere
    const double lon = 180.0 * u(rng);
    const double h_m = 1000.0 * (-1.0 + 851.0 * 0.5 * (u(rng) + 1.0));
    const double year = 2025.0 + 2.5 * (u(rng) + 1.0);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " i " << i << ": " << year << " " << lat << " "
                                      << lon << " " << h_m << " m");
    const auto o = tn_test::EvalOracle(*wmm_, year, lat, lon, h_m);
    const auto r =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, lon * kDeg, h_m, year);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->x_nt, o.x, 1e-6);
    EXPECT_NEAR(r->y_nt, o.y, 1e-6);
    EXPECT_NEAR(r->z_nt, o.z, 1e-6);
    EXPECT_NEAR(r->x_dot_ntpy, o.xd, 1e-7);
    EXPECT_NEAR(r->y_dot_ntpy, o.yd, 1e-7);
    EXPECT_NEAR(r->z_dot_ntpy, o.zd, 1e-7);
    worst_d =
        std::max({worst_d, std::fabs(r->x_nt - o.x), std::fabs(r->y_nt - o.y), std::fabs(r->z_nt - o.z)});
    // GeographicLib's own derived elements.
    double H, F, D, I, Ht, Ft, Dt, It;
    GeographicLib::MagneticModel::FieldComponents(o.y, o.x, -o.z, o.yd, o.xd, -o.zd, H, F, D, I, Ht, Ft, Dt,
                                                  It);
    EXPECT_NEAR(r->h_nt, H, 1e-6);
    EXPECT_NEAR(r->f_nt, F, 1e-6);
    EXPECT_NEAR(r->h_dot_ntpy, Ht, 1e-6);
    EXPECT_NEAR(r->f_dot_ntpy, Ft, 1e-6);
    // GeographicLib's inclination is positive downward like ours (atan2(-Bup, H)).
    EXPECT_NEAR(r->incl_rad / kDeg, I, 1e-8);
    EXPECT_NEAR(r->incl_dot_radpy / kDeg, It, 1e-8);
    if (H > 100.0) {
      EXPECT_NEAR(AngleDiffDeg(r->decl_rad / kDeg, D), 0.0, 1e-6);
      EXPECT_NEAR(r->decl_dot_radpy / kDeg, Dt, 1e-6);
    }
    // Blackout/caution flags follow the oracle's H (away from the thresholds by more than rounding).
    if (std::fabs(H - 2000.0) > 1e-3) {
      EXPECT_EQ((r->warnings & warn::kHorizontalFieldBlackout) != 0, H < 2000.0);
    }
    if (std::fabs(H - 6000.0) > 1e-3) {
      EXPECT_EQ((r->warnings & warn::kHorizontalFieldWeak) != 0, H < 6000.0);
    }
    EXPECT_EQ(r->warnings & (warn::kDateOutsideValidity | warn::kHeightOutsideValidity), 0u);

    // The board's float instantiation: within 5 nT and 0.02 deg (D only where a compass means anything).
    const auto f = EvaluateMagneticModel<float>(MagneticModelId::kWmm2025, float(lat * kDeg),
                                                float(lon * kDeg), float(h_m), float(year));
    ASSERT_TRUE(f.ok());
    EXPECT_NEAR(f->x_nt, o.x, 5.0);
    EXPECT_NEAR(f->y_nt, o.y, 5.0);
    EXPECT_NEAR(f->z_nt, o.z, 5.0);
    EXPECT_NEAR(f->f_nt, F, 5.0);
    EXPECT_NEAR(f->incl_rad / kDeg, I, 0.02);
    if (H > 2000.0) {
      EXPECT_NEAR(AngleDiffDeg(f->decl_rad / kDeg, D), 0.0, 0.02);
    }
    worst_f =
        std::max({worst_f, std::fabs(f->x_nt - o.x), std::fabs(f->y_nt - o.y), std::fabs(f->z_nt - o.z)});
  }
  std::printf("WMM vs GeographicLib over 3000 random points: double worst %.3g nT, float worst %.3g nT\n",
              worst_d, worst_f);
}

TEST_F(WmmOracle, Igrf14RandomDatesSince1900) {
  ASSERT_NE(igrf_, nullptr);
  const uint64_t seed = TestSeed();
  std::printf("Igrf oracle seed: %llu\n", (unsigned long long)seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1500; ++i) {
    const double lat = std::asin(u(rng)) / kDeg;
    const double lon = 180.0 * u(rng);
    const double h_m = 1000.0 * 425.0 * (u(rng) + 1.0);
    const double year = 1900.0 + 65.0 * (u(rng) + 1.0);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " i " << i << ": " << year << " " << lat << " "
                                      << lon << " " << h_m << " m");
    const auto o = tn_test::EvalOracle(*igrf_, year, lat, lon, h_m);
    const auto r = EvaluateMagneticModel<double>(MagneticModelId::kIgrf14, lat * kDeg, lon * kDeg, h_m, year);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->x_nt, o.x, 1e-6);
    EXPECT_NEAR(r->y_nt, o.y, 1e-6);
    EXPECT_NEAR(r->z_nt, o.z, 1e-6);
    EXPECT_NEAR(r->x_dot_ntpy, o.xd, 1e-7);
    EXPECT_NEAR(r->y_dot_ntpy, o.yd, 1e-7);
    EXPECT_NEAR(r->z_dot_ntpy, o.zd, 1e-7);
    EXPECT_EQ(r->warnings & warn::kDateOutsideValidity, 0u);
    const auto f = EvaluateMagneticModel<float>(MagneticModelId::kIgrf14, float(lat * kDeg),
                                                float(lon * kDeg), float(h_m), float(year));
    ASSERT_TRUE(f.ok());
    // float(year) rounds the date by up to 1e-4 yr: at most ~0.02 nT of secular change.
    EXPECT_NEAR(f->x_nt, o.x, 5.0);
    EXPECT_NEAR(f->y_nt, o.y, 5.0);
    EXPECT_NEAR(f->z_nt, o.z, 5.0);
  }
}

TEST_F(WmmOracle, Igrf14AndWmm2025AgreeAtTheCommonEpoch) {
  // Two models fitted to the same satellite data: a few tens of nT apart at 2025.0 (IGRF-14 and WMM2025
  // reports). A gross table or indexing error would be thousands of nT.
  for (double lat = -80; lat <= 80; lat += 20)
    for (double lon = -180; lon < 180; lon += 45) {
      const auto w =
          EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, lon * kDeg, 0.0, 2025.0);
      const auto g =
          EvaluateMagneticModel<double>(MagneticModelId::kIgrf14, lat * kDeg, lon * kDeg, 0.0, 2025.0);
      ASSERT_TRUE(w.ok() && g.ok());
      EXPECT_NEAR(w->x_nt, g->x_nt, 150.0);
      EXPECT_NEAR(w->y_nt, g->y_nt, 150.0);
      EXPECT_NEAR(w->z_nt, g->z_nt, 150.0);
    }
}

TEST_F(WmmOracle, GeographicPolesAreFiniteAndMatchTheOracle) {
  ASSERT_NE(wmm_, nullptr);
  for (double pole : {90.0, -90.0}) {
    double gv0 = 0.0, h0 = 0.0, z0 = 0.0;
    bool first = true;
    for (double lon = -180.0; lon <= 180.0; lon += 22.5) {
      SCOPED_TRACE(::testing::Message() << "pole " << pole << " lon " << lon);
      const auto r =
          EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, pole * kDeg, lon * kDeg, 0.0, 2027.0);
      ASSERT_TRUE(r.ok());
      for (double v : {r->x_nt, r->y_nt, r->z_nt, r->h_nt, r->f_nt, r->decl_rad, r->incl_rad, r->gv_rad,
                       r->x_dot_ntpy, r->y_dot_ntpy, r->decl_dot_radpy, r->incl_dot_radpy}) {
        EXPECT_TRUE(std::isfinite(v));
      }
      const auto o = tn_test::EvalOracle(*wmm_, 2027.0, pole, lon, 0.0);
      EXPECT_NEAR(r->x_nt, o.x, 1e-6);
      EXPECT_NEAR(r->y_nt, o.y, 1e-6);
      EXPECT_NEAR(r->z_nt, o.z, 1e-6);
      EXPECT_NEAR(r->y_dot_ntpy, o.yd, 1e-7);
      // At the pole, D depends on which meridian defines north; H, Z and the grid variation do not.
      ASSERT_TRUE(r->gv_defined);
      if (first) {
        gv0 = r->gv_rad;
        h0 = r->h_nt;
        z0 = r->z_nt;
        first = false;
      }
      EXPECT_NEAR(r->h_nt, h0, 1e-6);
      EXPECT_NEAR(r->z_nt, z0, 1e-6);
      EXPECT_NEAR(AngleDiffDeg(r->gv_rad / kDeg, gv0 / kDeg), 0.0, 1e-6);
      // GV = D -/+ lon (WMM report eq. 19 / NOAA MAG_CalculateGridVariation).
      EXPECT_NEAR(AngleDiffDeg(r->gv_rad / kDeg, r->decl_rad / kDeg - (pole > 0 ? lon : -lon)), 0.0, 1e-9);
      // Float at float(pi/2), which is a hair beyond the pole.
      const float lat_f = pole > 0 ? float(kPi / 2) : -float(kPi / 2);
      const auto f =
          EvaluateMagneticModel<float>(MagneticModelId::kWmm2025, lat_f, float(lon * kDeg), 0.0f, 2027.0f);
      ASSERT_TRUE(f.ok());
      EXPECT_NEAR(f->x_nt, o.x, 5.0);
      EXPECT_NEAR(f->y_nt, o.y, 5.0);
      EXPECT_NEAR(f->z_nt, o.z, 5.0);
    }
    // Continuity: a millionth of a degree off the pole gives the same field.
    const double lat_near = pole > 0 ? pole - 1e-6 : pole + 1e-6;
    const auto a = EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, pole * kDeg, 0.3, 0.0, 2027.0);
    const auto b =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat_near * kDeg, 0.3, 0.0, 2027.0);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(a->x_nt, b->x_nt, 0.01);
    EXPECT_NEAR(a->y_nt, b->y_nt, 0.01);
    EXPECT_NEAR(a->z_nt, b->z_nt, 0.01);
  }
}

TEST_F(WmmOracle, AntimeridianIsContinuous) {
  ASSERT_NE(wmm_, nullptr);
  for (double lat : {-70.0, -10.0, 0.0, 35.0, 65.0}) {
    SCOPED_TRACE(lat);
    const auto east =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, 180.0 * kDeg, 5e3, 2026.0);
    const auto west =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, -180.0 * kDeg, 5e3, 2026.0);
    const auto just_e =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, 179.9999999 * kDeg, 5e3, 2026.0);
    const auto just_w = EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg,
                                                      -179.9999999 * kDeg, 5e3, 2026.0);
    const auto wrapped =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, 200.0 * kDeg, 5e3, 2026.0);
    const auto minus160 =
        EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat * kDeg, -160.0 * kDeg, 5e3, 2026.0);
    ASSERT_TRUE(east.ok() && west.ok() && just_e.ok() && just_w.ok() && wrapped.ok() && minus160.ok());
    EXPECT_NEAR(east->x_nt, west->x_nt, 1e-8);
    EXPECT_NEAR(east->y_nt, west->y_nt, 1e-8);
    EXPECT_NEAR(east->z_nt, west->z_nt, 1e-8);
    EXPECT_NEAR(just_e->y_nt, just_w->y_nt, 0.01);
    EXPECT_NEAR(wrapped->y_nt, minus160->y_nt, 1e-8);
    const auto o = tn_test::EvalOracle(*wmm_, 2026.0, lat, 180.0, 5e3);
    EXPECT_NEAR(east->y_nt, o.y, 1e-6);
    EXPECT_NEAR(west->x_nt, o.x, 1e-6);
    EXPECT_NEAR(AngleDiffDeg(east->decl_rad / kDeg, west->decl_rad / kDeg), 0.0, 1e-9);
  }
}

TEST(WmmWarnings, DateAndHeightValidityFlags) {
  auto eval = [](double year, double h_m) {
    return EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, 0.7, 0.2, h_m, year);
  };
  for (double y : {2025.0, 2027.3, 2030.0}) {
    EXPECT_EQ(eval(y, 0)->warnings & warn::kDateOutsideValidity, 0u) << y;
  }
  for (double y : {2024.99, 2030.01, 1950.0, 2099.0}) {
    const auto r = eval(y, 0);
    ASSERT_TRUE(r.ok()) << y;  // still computed
    EXPECT_NE(r->warnings & warn::kDateOutsideValidity, 0u) << y;
    EXPECT_TRUE(std::isfinite(r->f_nt));
  }
  for (double h : {-1000.0, 0.0, 850000.0}) {
    EXPECT_EQ(eval(2026, h)->warnings & warn::kHeightOutsideValidity, 0u) << h;
  }
  for (double h : {-1001.0, 850001.0, 2e7}) {
    const auto r = eval(2026, h);
    ASSERT_TRUE(r.ok()) << h;
    EXPECT_NE(r->warnings & warn::kHeightOutsideValidity, 0u) << h;
  }
  // IGRF: 1900-2030 is valid.
  const auto igrf = EvaluateMagneticModel<double>(MagneticModelId::kIgrf14, 0.7, 0.2, 0.0, 1950.0);
  ASSERT_TRUE(igrf.ok());
  EXPECT_EQ(igrf->warnings & warn::kDateOutsideValidity, 0u);
  EXPECT_NE(EvaluateMagneticModel<double>(MagneticModelId::kIgrf14, 0.7, 0.2, 0.0, 2031.0)->warnings &
                warn::kDateOutsideValidity,
            0u);
}

TEST(WmmWarnings, BadInputIsAnErrorNotAField) {
  const double nan = std::nan("");
  const double inf = INFINITY;
  auto err = [](double lat, double lon, double h, double y) {
    const auto r = EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, lat, lon, h, y);
    return r.ok() ? static_cast<MagneticError>(255) : r.error();
  };
  EXPECT_EQ(err(nan, 0, 0, 2026), MagneticError::kNonFiniteInput);
  EXPECT_EQ(err(0, nan, 0, 2026), MagneticError::kNonFiniteInput);
  EXPECT_EQ(err(0, 0, inf, 2026), MagneticError::kNonFiniteInput);
  EXPECT_EQ(err(0, 0, 0, nan), MagneticError::kNonFiniteInput);
  EXPECT_EQ(err(90.01 * kDeg, 0, 0, 2026), MagneticError::kLatitudeOutOfRange);
  EXPECT_EQ(err(-90.01 * kDeg, 0, 0, 2026), MagneticError::kLatitudeOutOfRange);
  EXPECT_EQ(err(0, 361 * kDeg, 0, 2026), MagneticError::kLongitudeOutOfRange);
  EXPECT_EQ(err(0, 0, -2e6, 2026), MagneticError::kHeightOutOfRange);
  EXPECT_EQ(err(0, 0, 5e7, 2026), MagneticError::kHeightOutOfRange);
  EXPECT_EQ(err(0, 0, 0, 1899), MagneticError::kDateOutOfRange);
  EXPECT_EQ(err(0, 0, 0, 2101), MagneticError::kDateOutOfRange);
  const auto bad_model = EvaluateMagneticModel<float>(static_cast<MagneticModelId>(7), 0.f, 0.f, 0.f, 2026.f);
  ASSERT_FALSE(bad_model.ok());
  EXPECT_EQ(bad_model.error(), MagneticError::kUnknownModel);
  EXPECT_FALSE(tn::math::MagneticFieldStrength_nT(91, 0, 0, 2026).ok());
}

TEST_F(WmmOracle, FieldStrengthForCalibration) {
  // The reference |B| the magnetometer calibration uses, against GeographicLib's F.
  for (auto p : {std::array<double, 4>{47.37, 8.54, 0.4, 2026.2},
                 {-33.9, 151.2, 0.0, 2025.0},
                 {64.1, -21.9, 1.2, 2029.9}}) {
    const auto f = tn::math::MagneticFieldStrength_nT(p[0], p[1], p[2], p[3]);
    ASSERT_TRUE(f.ok());
    const auto o = tn_test::EvalOracle(*wmm_, p[3], p[0], p[1], p[2] * 1000.0);
    EXPECT_NEAR(*f, std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z), 1e-6);
  }
}

TEST(WmmDate, DecimalYearMatchesGeographicLib) {
  for (const char* d : {"2025-01-01", "2025-07-02", "2025-12-31", "2028-02-29", "2028-12-31", "2030-01-01",
                        "1900-03-01", "2000-02-29"}) {
    int y, m, day;
    ASSERT_EQ(std::sscanf(d, "%d-%d-%d", &y, &m, &day), 3);
    const auto r = tn::math::DecimalYear(y, m, day);
    ASSERT_TRUE(r.ok()) << d;
    EXPECT_NEAR(*r, GeographicLib::Utility::fractionalyear<double>(d), 1e-12) << d;
  }
  EXPECT_FALSE(tn::math::DecimalYear(2025, 2, 29).ok());
  EXPECT_FALSE(tn::math::DecimalYear(1900, 2, 29).ok());
  EXPECT_FALSE(tn::math::DecimalYear(2025, 13, 1).ok());
  EXPECT_FALSE(tn::math::DecimalYear(2025, 4, 31).ok());
  EXPECT_FALSE(tn::math::DecimalYear(2025, 0, 1).ok());
}

}  // namespace
