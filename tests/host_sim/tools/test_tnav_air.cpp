// End-to-end: `tnav air` against published tables (see tests/math/test_air_data.cpp for the full citations).
//  [ISEN]  Isentropic flow table, gamma 1.4, M vs p/p0 and T/T0: Matthews, "Aeronautical Engineer's Data
//  Book",
//          Appendix 4, Table A4.1 (same digits as NACA TN 1592 and textbook Table A.1).
//  [US76]  U.S. Standard Atmosphere 1976 rows, tests/data/atmosphere/us1976_table.csv.
//  [RP1046] ASI calibration table, knots vs mm H2O with NASA RP-1046 constants (p0 = 10350.8 mm H2O), K.
//  Horton.
// Must show: CAS and TAS within 0.1 kt, Mach within 0.001, pressure altitude within 0.5 m.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

constexpr double kKtPerMps = 3600.0 / 1852.0;

struct ToolRun {
  int status;
  std::string out;
};

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }

ToolRun RunTnav(const std::string& args) {
  const tn::test::ToolResult r = tn::test::RunShell(Tnav() + " air " + args + " 2>&1");
  return {r.exit_code, r.out};
}

double Field(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const size_t pos = json.find(k);
  if (pos == std::string::npos) return NAN;
  return std::stod(json.substr(pos + k.size()));
}

std::string Num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

class TnavAir : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st {};
    ASSERT_EQ(stat(Tnav().c_str(), &st), 0) << "build tnav first: " << Tnav();
  }
};

struct IsenRow {
  double mach, p_over_p0, t_over_t0;
};
// [ISEN] rows with M >= 0.5 (rounding of p/p0 limits the reference to <= 1e-4 in M there).
constexpr IsenRow kIsen[] = {{0.50, 0.8430, 0.9524}, {0.56, 0.8082, 0.9410}, {0.60, 0.7840, 0.9328},
                             {0.64, 0.7591, 0.9243}, {0.82, 0.6430, 0.8815}, {0.86, 0.6170, 0.8711},
                             {0.90, 0.5913, 0.8606}, {0.94, 0.5658, 0.8498}, {0.98, 0.5407, 0.8389}};

}  // namespace

TEST_F(TnavAir, JsonHasAllKeys) {
  const ToolRun r = RunTnav("--static-pa 101325 --diff-pa 1000 --oat-c 15 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* k : {"pressure_alt_m", "baro_alt_m", "density_alt_m", "ias_mps", "cas_mps", "eas_mps",
                        "tas_mps", "mach", "rho_kgpm3", "oat_c"}) {
    EXPECT_FALSE(std::isnan(Field(r.out, k))) << k << " in " << r.out;
  }
  EXPECT_NE(r.out.find("\"warnings\": ["), std::string::npos);
}

TEST_F(TnavAir, SeaLevelCasTasMachMatchIsentropicTable) {
  for (const IsenRow& row : kIsen) {
    const double qc = 101325.0 * (1.0 / row.p_over_p0 - 1.0);
    const ToolRun r = RunTnav("--static-pa 101325 --diff-pa " + Num(qc) + " --oat-c 15 --json");
    ASSERT_EQ(r.status, 0) << r.out;
    const double ref_kt = row.mach * 340.294 * kKtPerMps;  // [US76] a0 = 340.294 m/s
    EXPECT_NEAR(Field(r.out, "cas_mps") * kKtPerMps, ref_kt, 0.1) << row.mach;
    EXPECT_NEAR(Field(r.out, "tas_mps") * kKtPerMps, ref_kt, 0.1) << row.mach;
    EXPECT_NEAR(Field(r.out, "mach"), row.mach, 0.001);
  }
}

TEST_F(TnavAir, TasMachAndTatAt11kmMatchTables) {
  // [US76] 11 km geopotential: 22632.0 Pa, -56.5 C, a = 295.069 m/s. OAT given as total temperature T /
  // (T/T0).
  for (const IsenRow& row : kIsen) {
    const double qc = 22632.0 * (1.0 / row.p_over_p0 - 1.0);
    const double tat_c = 216.65 / row.t_over_t0 - 273.15;
    const ToolRun r =
        RunTnav("--static-pa 22632 --diff-pa " + Num(qc) + " --oat-c " + Num(tat_c) + " --tat --json");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NEAR(Field(r.out, "tas_mps") * kKtPerMps, row.mach * 295.069 * kKtPerMps, 0.1) << row.mach;
    EXPECT_NEAR(Field(r.out, "mach"), row.mach, 0.001);
    EXPECT_NEAR(Field(r.out, "oat_c"), -56.5, 0.05);
    EXPECT_NEAR(Field(r.out, "pressure_alt_m"), 11000.0, 0.5);
  }
}

TEST_F(TnavAir, LowSpeedCasMatchesManometerTable) {
  const double rows[][2] = {{30, 14.9}, {50, 41.5}, {70, 81.4}, {95, 150.2}};  // [RP1046] kt, mm H2O
  for (const auto& row : rows) {
    const double qc = row[1] / 10350.8 * 101325.0;
    const ToolRun r = RunTnav("--static-pa 95000 --diff-pa " + Num(qc) + " --oat-c 25 --json");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NEAR(Field(r.out, "cas_mps") * kKtPerMps, row[0], 0.1) << row[0];
    EXPECT_NEAR(Field(r.out, "ias_mps"), Field(r.out, "cas_mps"), 1e-9);  // no position-error table
  }
}

TEST_F(TnavAir, PressureAltitudeMatchesUs1976Table) {
  std::ifstream f(std::string(TETRANAV_TEST_DATA_DIR) + "/atmosphere/us1976_table.csv");
  ASSERT_TRUE(f.good());
  std::string line;
  std::getline(f, line);
  int n = 0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    const double z = v[0], h_table = v[1], t_c = v[3], p = v[4];
    // Rows with a round geometric height carry H rounded to 1 m; use the exact H from the 1976 eq. 18 then.
    const double h = std::fmod(std::fabs(h_table), 1000.0) == 0.0 ? h_table : 6356766.0 * z / (6356766.0 + z);
    const ToolRun r = RunTnav("--static-pa " + Num(p) + " --diff-pa 0 --oat-c " + Num(t_c) + " --json");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NEAR(Field(r.out, "pressure_alt_m"), h, 0.5) << "p " << p;
    EXPECT_NEAR(Field(r.out, "baro_alt_m"), h, 0.5) << "p " << p;
    EXPECT_NEAR(Field(r.out, "rho_kgpm3") / v[5], 1.0, 2e-4) << "p " << p;  // table T, p -> table rho
    EXPECT_NE(r.out.find("airspeed_below_minimum"), std::string::npos);
    ++n;
  }
  EXPECT_EQ(n, 21);
}

TEST_F(TnavAir, BadInputGivesClearErrorAndNonZeroExit) {
  const struct {
    const char* args;
    int status;
    const char* text;
  } cases[] = {
      {"--static-pa 0 --diff-pa 100 --oat-c 15", 1, "static pressure must be positive"},
      {"--static-pa -5 --diff-pa 100 --oat-c 15", 1, "static pressure must be positive"},
      // nan is not a number, like abc (one exit code for both, 2 = bad arguments).
      {"--static-pa nan --diff-pa 100 --oat-c 15", 2, "not a decimal number"},
      {"--static-pa 101325 --diff-pa nan --oat-c 15", 2, "not a decimal number"},
      {"--static-pa 101325 --diff-pa 100 --oat-c 15 --rh-pct 120", 1, "relative humidity"},
      {"--static-pa 101325 --diff-pa 100 --oat-c 15 --rh-pct -3", 1, "relative humidity"},
      // [ISEN] M = 1: p/p0 = 0.5283 -> qc = 0.8929 p.
      {"--static-pa 22632 --diff-pa 20210 --oat-c -56.5", 1, "supersonic"},
      {"--static-pa 101325 --diff-pa 100", 2, "required"},
      {"--static-pa abc --diff-pa 100 --oat-c 15", 2, "not a decimal number"},
      {"--static-pa 101325 --diff-pa 100 --oat-c 15 --bogus", 2, "unknown option"},
      {"--static-pa 101325 --diff-pa 100 --oat-c", 2, "needs a value"},
      {"--static-pa 101325 --diff-pa 100 --oat-c 15 --qnh-hpa 500", 1, "QNH"},
      {"--static-pa 101325 --diff-pa 100 --oat-c 15 --pec 40:1,30:2", 1, "position-error"},
  };
  for (const auto& c : cases) {
    const ToolRun r = RunTnav(c.args);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find("tnav air: error: "), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.text), std::string::npos) << c.args << "\n" << r.out;
  }
  // Negative differential pressure from noise is not an error: zero airspeed, flagged, never NaN.
  const ToolRun r = RunTnav("--static-pa 101325 --diff-pa -3.5 --oat-c 15 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(Field(r.out, "cas_mps"), 0.0);
  EXPECT_EQ(Field(r.out, "tas_mps"), 0.0);
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  EXPECT_NE(r.out.find("negative_diff_pressure_clamped"), std::string::npos);
  EXPECT_NE(r.out.find("\"airspeed_valid\": false"), std::string::npos);
  EXPECT_EQ(RunTnav("--help").status, 0);
}

TEST_F(TnavAir, PositionErrorTableAndQnh) {
  // [RP1046] 50 kt row (41.5 mm H2O) as IAS; a flat +1.5 m/s position error gives CAS = IAS + 1.5 m/s.
  const double qc = 41.5 / 10350.8 * 101325.0;
  const ToolRun r =
      RunTnav("--static-pa 101325 --diff-pa " + Num(qc) + " --oat-c 15 --pec 10:1.5,80:1.5 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NEAR(Field(r.out, "ias_mps") * kKtPerMps, 50.0, 0.1);
  EXPECT_NEAR(Field(r.out, "cas_mps") - Field(r.out, "ias_mps"), 1.5, 1e-4);
  // [US76] QNH = the 1000 m row pressure (898.763 hPa); static = the 2000 m row: baro altitude is the
  // geopotential difference of the two rows.
  const ToolRun q = RunTnav("--static-pa 79501.4 --diff-pa 0 --oat-c 2.004 --qnh-hpa 898.763 --json");
  ASSERT_EQ(q.status, 0) << q.out;
  const double h1 = 6356766.0 * 1000.0 / (6356766.0 + 1000.0), h2 = 6356766.0 * 2000.0 / (6356766.0 + 2000.0);
  EXPECT_NEAR(Field(q.out, "baro_alt_m"), h2 - h1, 0.5);
  EXPECT_NEAR(Field(q.out, "pressure_alt_m"), h2, 0.5);
}

TEST_F(TnavAir, HumidityLowersDensityAndRaisesTas) {
  const ToolRun dry = RunTnav("--static-pa 101325 --diff-pa 2000 --oat-c 35 --json");
  const ToolRun wet = RunTnav("--static-pa 101325 --diff-pa 2000 --oat-c 35 --rh-pct 90 --json");
  ASSERT_EQ(dry.status, 0);
  ASSERT_EQ(wet.status, 0);
  EXPECT_LT(Field(wet.out, "rho_kgpm3"), Field(dry.out, "rho_kgpm3") * 0.99);
  EXPECT_GT(Field(wet.out, "tas_mps"), Field(dry.out, "tas_mps"));
  EXPECT_GT(Field(wet.out, "density_alt_m"), Field(dry.out, "density_alt_m") + 150.0);
}
