// US Standard Atmosphere 1976 against the published table rows in tests/data/atmosphere/us1976_table.csv
// (U.S. Standard Atmosphere 1976 values, via the ambiance package's test tables, Apache-2.0).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "math/atmosphere.hpp"

namespace atm = tn::math::atmosphere;

namespace {

struct Row {
  double z_m, h_m, t_K, p_Pa, rho_kgpm3, a_mps;
};

std::vector<Row> LoadTable() {
  std::ifstream f(std::string(TETRANAV_TEST_DATA_DIR) + "/atmosphere/us1976_table.csv");
  std::vector<Row> rows;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() < 8) continue;
    rows.push_back(Row{v[0], v[1], v[2], v[4], v[5], v[7]});
  }
  return rows;
}

// Each table row is given at a round geometric or a round geopotential height; the other one is rounded to 1
// m. Use the exact one: round geopotential as is, round geometric through the code's conversion.
bool GeopotentialIsExact(const Row& r) { return std::fmod(std::fabs(r.h_m), 1000.0) == 0.0; }

}  // namespace

TEST(Atmosphere, TableLoads) {
  const std::vector<Row> rows = LoadTable();
  ASSERT_EQ(rows.size(), 21u) << "tests/data/atmosphere/us1976_table.csv missing or changed";
}

TEST(Atmosphere, MatchesUs1976TableTo0p01Percent) {
  int checked = 0;
  for (const Row& r : LoadTable()) {
    const double h = GeopotentialIsExact(r) ? r.h_m : atm::GeopotentialFromGeometric_m(r.z_m);
    const auto s = atm::StandardAtmosphere(h);
    ASSERT_TRUE(s.ok()) << "H " << h;
    EXPECT_NEAR(s->temperature_K / r.t_K - 1.0, 0.0, 1e-4) << "T at H " << h;
    EXPECT_NEAR(s->pressure_Pa / r.p_Pa - 1.0, 0.0, 1e-4) << "p at H " << h;
    EXPECT_NEAR(s->density_kgpm3 / r.rho_kgpm3 - 1.0, 0.0, 1e-4) << "rho at H " << h;
    EXPECT_NEAR(s->speed_of_sound_mps / r.a_mps - 1.0, 0.0, 1e-4) << "a at H " << h;
    ++checked;
  }
  EXPECT_EQ(checked, 21);
}

TEST(Atmosphere, GeometricGeopotentialConversionMatchesTable) {
  for (const Row& r : LoadTable()) {
    // The table's heights are rounded to 1 m, so agreement is to 0.5 m.
    EXPECT_NEAR(atm::GeopotentialFromGeometric_m(r.z_m), r.h_m, 0.5 + 1e-9) << "z " << r.z_m;
    EXPECT_NEAR(atm::GeometricFromGeopotential_m(r.h_m), r.z_m, 0.5 + 1e-9) << "H " << r.h_m;
    EXPECT_NEAR(atm::GeometricFromGeopotential_m(atm::GeopotentialFromGeometric_m(r.z_m)), r.z_m, 1e-6);
  }
}

TEST(Atmosphere, PressureAltitudeInvertsTablePressureWithinHalfMetre) {
  for (const Row& r : LoadTable()) {
    const double h = GeopotentialIsExact(r) ? r.h_m : atm::GeopotentialFromGeometric_m(r.z_m);
    const auto hp = atm::PressureAltitude_m(r.p_Pa);
    ASSERT_TRUE(hp.ok()) << r.p_Pa;
    EXPECT_NEAR(*hp, h, 0.5) << "p " << r.p_Pa;
    const auto hd = atm::DensityAltitude_m(r.rho_kgpm3);
    ASSERT_TRUE(hd.ok()) << r.rho_kgpm3;
    EXPECT_NEAR(*hd, h, 1.0) << "rho " << r.rho_kgpm3;
  }
}

TEST(Atmosphere, BaroAltitudeShiftsByQnh) {
  // A standard altimeter set to QNH reads 0 at the QNH pressure level and pressure altitude at 1013.25 hPa.
  const auto zero = atm::BaroAltitude_m(102000.0, 102000.0);
  ASSERT_TRUE(zero.ok());
  EXPECT_NEAR(*zero, 0.0, 1e-9);
  // US-1976 row: p = 89876.3 Pa at 1000 m; with QNH 1013.25 hPa the baro altitude is the pressure altitude.
  const auto std_set = atm::BaroAltitude_m(89876.3, 101325.0);
  ASSERT_TRUE(std_set.ok());
  EXPECT_NEAR(*std_set, 1000.0, 0.5);
  // With QNH equal to the table's pressure at -2500 m (135205 Pa... outside settings) use the 1000 m row as
  // QNH: a static pressure equal to the 2000 m row reads 2000 - 1000 (geopotential) m.
  const auto shifted = atm::BaroAltitude_m(79501.4, 89876.3);
  ASSERT_TRUE(shifted.ok());
  EXPECT_NEAR(*shifted, atm::GeopotentialFromGeometric_m(2000.0) - 1000.0, 0.5);
}

TEST(Atmosphere, FloatInstantiationWithinStatedTolerance) {
  // Stated float tolerance: T, p, rho, a within 2e-6 relative; pressure altitude within 0.05 m up to 20 km
  // and within 0.5 m up to 84 km.
  for (double h = -5000.0; h <= 84000.0; h += 250.0) {
    const auto d = atm::StandardAtmosphere(h);
    const auto f = atm::StandardAtmosphere(static_cast<float>(h));
    ASSERT_TRUE(d.ok() && f.ok());
    EXPECT_NEAR(f->temperature_K / d->temperature_K - 1.0, 0.0, 2e-6) << h;
    EXPECT_NEAR(f->pressure_Pa / d->pressure_Pa - 1.0, 0.0, 2e-6) << h;
    EXPECT_NEAR(f->density_kgpm3 / d->density_kgpm3 - 1.0, 0.0, 2e-6) << h;
    EXPECT_NEAR(f->speed_of_sound_mps / d->speed_of_sound_mps - 1.0, 0.0, 2e-6) << h;
    const auto hp = atm::PressureAltitude_m(static_cast<float>(d->pressure_Pa));
    ASSERT_TRUE(hp.ok());
    EXPECT_NEAR(*hp, h, h <= 20000.0 ? 0.05 : 0.5) << h;
  }
}

TEST(Atmosphere, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(atm::StandardAtmosphere(nan).error(), atm::AtmosphereError::kNotFinite);
  EXPECT_EQ(atm::StandardAtmosphere(inf).error(), atm::AtmosphereError::kNotFinite);
  EXPECT_EQ(atm::StandardAtmosphere(-5005.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::StandardAtmosphere(84853.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::PressureAltitude_m(nan).error(), atm::AtmosphereError::kNotFinite);
  EXPECT_EQ(atm::PressureAltitude_m(0.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::PressureAltitude_m(-100.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::PressureAltitude_m(0.3).error(), atm::AtmosphereError::kOutOfRange);       // above 84.852 km
  EXPECT_EQ(atm::PressureAltitude_m(200000.0).error(), atm::AtmosphereError::kOutOfRange);  // below -5 km
  EXPECT_EQ(atm::DensityAltitude_m(0.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::DensityAltitude_m(nan).error(), atm::AtmosphereError::kNotFinite);
  EXPECT_EQ(atm::DensityAltitude_m(3.0).error(), atm::AtmosphereError::kOutOfRange);
  EXPECT_EQ(atm::BaroAltitude_m(90000.0, nan).error(), atm::AtmosphereError::kNotFinite);
}
