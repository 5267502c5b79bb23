// WMM2025 against NOAA's official test values (tests/data/wmm/WMM2025_TEST_VALUES.txt, public domain, from
// the WMM2025 release by NOAA NCEI / BGS; see tests/data/wmm/README.md): all 100 rows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "math/magnetic_model.hpp"

namespace {

using tn::math::EvaluateMagneticModel;
using tn::math::MagneticModelId;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Row {
  double year, alt_km, lat_deg, lon_deg, d_deg, i_deg, h, x, y, z, f, dd, di, dh, dx, dy, dz, df;
};

std::vector<Row> LoadRows() {
  std::ifstream in(std::string(TETRANAV_TEST_DATA_DIR) + "/wmm/WMM2025_TEST_VALUES.txt");
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    Row r{};
    ss >> r.year >> r.alt_km >> r.lat_deg >> r.lon_deg >> r.d_deg >> r.i_deg >> r.h >> r.x >> r.y >> r.z >>
        r.f >> r.dd >> r.di >> r.dh >> r.dx >> r.dy >> r.dz >> r.df;
    if (ss.fail()) ADD_FAILURE() << "malformed row: " << line;
    rows.push_back(r);
  }
  return rows;
}

TEST(WmmOfficial, TableHasAllHundredRows) { EXPECT_EQ(LoadRows().size(), 100u); }

// The table prints D and I to two decimals only (0.005 deg rounding), so the 0.01 deg requirement is checked
// against D, I recomputed from the table's own X, Y, Z (printed to 1e-6 nT) as well as the rounded columns.
TEST(WmmOfficial, DoubleMatchesEveryRow) {
  int n = 0;
  for (const Row& r : LoadRows()) {
    SCOPED_TRACE(::testing::Message() << "row " << n << ": " << r.year << " " << r.alt_km << " km "
                                      << r.lat_deg << " " << r.lon_deg);
    const auto res = EvaluateMagneticModel<double>(MagneticModelId::kWmm2025, r.lat_deg * kDeg,
                                                   r.lon_deg * kDeg, r.alt_km * 1000.0, r.year);
    ASSERT_TRUE(res.ok());
    const auto& e = *res;
    EXPECT_NEAR(e.x_nt, r.x, 0.1);
    EXPECT_NEAR(e.y_nt, r.y, 0.1);
    EXPECT_NEAR(e.z_nt, r.z, 0.1);
    EXPECT_NEAR(e.h_nt, r.h, 0.1);
    EXPECT_NEAR(e.f_nt, r.f, 0.1);
    EXPECT_NEAR(e.decl_rad / kDeg, r.d_deg, 0.01);
    EXPECT_NEAR(e.incl_rad / kDeg, r.i_deg, 0.01);
    EXPECT_NEAR(e.decl_rad / kDeg, std::atan2(r.y, r.x) / kDeg, 1e-4);
    EXPECT_NEAR(e.incl_rad / kDeg, std::atan2(r.z, r.h) / kDeg, 1e-4);
    EXPECT_NEAR(e.x_dot_ntpy, r.dx, 0.1);
    EXPECT_NEAR(e.y_dot_ntpy, r.dy, 0.1);
    EXPECT_NEAR(e.z_dot_ntpy, r.dz, 0.1);
    EXPECT_NEAR(e.h_dot_ntpy, r.dh, 0.1);
    EXPECT_NEAR(e.f_dot_ntpy, r.df, 0.1);
    // Angular rates printed to 1e-6 deg/yr.
    EXPECT_NEAR(e.decl_dot_radpy / kDeg, r.dd, 1e-4);
    EXPECT_NEAR(e.incl_dot_radpy / kDeg, r.di, 1e-4);
    // Every row lies in 2025.0..2029.5 and -1..100 km: no validity warnings.
    EXPECT_EQ(e.warnings & (tn::math::magnetic_warning::kDateOutsideValidity |
                            tn::math::magnetic_warning::kHeightOutsideValidity),
              0u);
    ++n;
  }
  EXPECT_EQ(n, 100);
}

// The float instantiation that runs on the board: within 5 nT and 0.02 deg of the official values.
TEST(WmmOfficial, FloatMatchesEveryRow) {
  double worst_nt = 0.0, worst_deg = 0.0;
  for (const Row& r : LoadRows()) {
    SCOPED_TRACE(::testing::Message()
                 << r.year << " " << r.alt_km << " km " << r.lat_deg << " " << r.lon_deg);
    const auto res =
        EvaluateMagneticModel<float>(MagneticModelId::kWmm2025, float(r.lat_deg * kDeg),
                                     float(r.lon_deg * kDeg), float(r.alt_km * 1000.0), float(r.year));
    ASSERT_TRUE(res.ok());
    const auto& e = *res;
    const double dn[] = {e.x_nt - r.x, e.y_nt - r.y, e.z_nt - r.z, e.h_nt - r.h, e.f_nt - r.f};
    for (double d : dn) worst_nt = std::max(worst_nt, std::fabs(d));
    EXPECT_NEAR(e.x_nt, r.x, 5.0);
    EXPECT_NEAR(e.y_nt, r.y, 5.0);
    EXPECT_NEAR(e.z_nt, r.z, 5.0);
    EXPECT_NEAR(e.h_nt, r.h, 5.0);
    EXPECT_NEAR(e.f_nt, r.f, 5.0);
    const double dd = e.decl_rad / kDeg - std::atan2(r.y, r.x) / kDeg;
    const double di = e.incl_rad / kDeg - std::atan2(r.z, r.h) / kDeg;
    worst_deg = std::max(worst_deg, std::max(std::fabs(dd), std::fabs(di)));
    EXPECT_NEAR(dd, 0.0, 0.02);
    EXPECT_NEAR(di, 0.0, 0.02);
    EXPECT_NEAR(e.decl_rad / kDeg, r.d_deg, 0.02);
    EXPECT_NEAR(e.incl_rad / kDeg, r.i_deg, 0.02);
    EXPECT_NEAR(e.x_dot_ntpy, r.dx, 0.5);
    EXPECT_NEAR(e.z_dot_ntpy, r.dz, 0.5);
  }
  std::printf("float vs official table: worst %.4f nT, %.5f deg\n", worst_nt, worst_deg);
}

}  // namespace
