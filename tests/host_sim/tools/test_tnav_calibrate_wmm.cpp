// End-to-end test of `tnav calibrate mag --lat-deg L --lon-deg L [--alt-m H] --year Y`: the reference field
// strength comes from the WMM2025 model at the given position and date instead of a user-typed --field-nt.
// Oracle: the official NOAA WMM2025 test table (tests/data/wmm/WMM2025_TEST_VALUES.txt, field 11 = F). The
// test writes a synthetic magnetometer session from a field vector of exactly that magnitude, rotated through
// many orientations and distorted by a hard-iron offset, a soft-iron matrix and white noise (forward model
// written here), runs the tool, and checks that the calibrated magnitudes |M (raw - b)| match the table F
// within the noise, that the hard-iron offset is recovered, and that the JSON reports the WMM reference it
// used. Bad positions and dates must give a clear error (exit 2) and no fit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using RunResult = tn::test::ToolResult;
using tn::test::TempPath;

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }
RunResult RunTnav(const std::string& args) { return tn::test::RunCommand(Tnav() + " calibrate " + args); }

using tn::test::JsonNumbers;

struct TableRow {
  double year, alt_km, lat_deg, lon_deg, x_nt, y_nt, z_nt, f_nt;
};

std::vector<TableRow> ReadWmmTable() {
  std::vector<TableRow> rows;
  std::ifstream f(std::string(TETRANAV_TEST_DATA_DIR) + "/wmm/WMM2025_TEST_VALUES.txt");
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double v[18];
    int n = 0;
    while (n < 18 && (ss >> v[n])) ++n;
    if (n < 11) continue;
    rows.push_back({v[0], v[1], v[2], v[3], v[7], v[8], v[9], v[10]});
  }
  return rows;
}

// Uniformly distributed rotation (Shoemake's method) from three uniforms.
Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const Eigen::Quaterniond q(
      std::sqrt(u1) * std::cos(2 * M_PI * u3), std::sqrt(1 - u1) * std::sin(2 * M_PI * u2),
      std::sqrt(1 - u1) * std::cos(2 * M_PI * u2), std::sqrt(u1) * std::sin(2 * M_PI * u3));
  return q.normalized().toRotationMatrix();
}

// Hard/soft iron forward model: raw = S^-1 * field_body + b (raw counts), where S maps raw - b back to nT.
struct Distortion {
  Eigen::Matrix3d raw_from_nt;  // soft iron and gain: raw counts per nT
  Eigen::Vector3d bias_raw;     // hard iron, raw counts
};

Distortion MakeDistortion() {
  Distortion d;
  // ~1.09 counts/uT-ish gain (HMC5883L at 1.3 Ga: 1090 LSB/G = 0.109 LSB/nT), axis gains differing by a few
  // per cent, and symmetric soft-iron coupling.
  d.raw_from_nt << 0.1090, 0.0040, -0.0025,  //
      0.0040, 0.1035, 0.0030,                //
      -0.0025, 0.0030, 0.1150;
  d.bias_raw = Eigen::Vector3d(35.0, -60.0, 22.0);
  return d;
}

// Writes a pose session: `n_poses` random orientations, `samples` noisy samples each.
void WriteSession(const std::string& path, const Eigen::Vector3d& field_ned_nt, const Distortion& d,
                  double noise_raw, int n_poses, int samples, unsigned seed) {
  std::ofstream o(path);
  o << "pose,x,y,z\n";
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, noise_raw);
  for (int k = 0; k < n_poses; ++k) {
    const Eigen::Matrix3d r_body_from_ned = RandomRotation(rng);
    const Eigen::Vector3d m_body = r_body_from_ned * field_ned_nt;
    for (int s = 0; s < samples; ++s) {
      const Eigen::Vector3d raw =
          d.raw_from_nt * m_body + d.bias_raw + Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
      char line[160];
      std::snprintf(line, sizeof line, "p%d,%.3f,%.3f,%.3f\n", k, raw.x(), raw.y(), raw.z());
      o << line;
    }
  }
}

class TnavCalibrateWmm : public testing::Test {
 protected:
  void SetUp() override {
    std::ifstream f(Tnav());
    if (!f) FAIL() << "tnav binary missing at " << Tnav() << " (build the tnav target first)";
    table_ = ReadWmmTable();
    ASSERT_GE(table_.size(), 12u) << "WMM2025 test table not found";
  }
  std::vector<TableRow> table_;
};

// Two table points with very different field strength (38.4 uT in the South Pacific, 46.2 uT over India) and
// both test-table dates: the fitted scale must follow the model's F, not a fixed constant.
TEST_F(TnavCalibrateWmm, CalibratedMagnitudesMatchOfficialWmmFieldStrength) {
  const Distortion d = MakeDistortion();
  const double noise_raw = 0.5;  // counts (~4.6 nT)
  for (const std::size_t idx : {std::size_t{6}, std::size_t{11}}) {
    const TableRow& t = table_[idx];
    SCOPED_TRACE("WMM2025 test row " + std::to_string(idx + 1) + ", F = " + std::to_string(t.f_nt) + " nT");
    const Eigen::Vector3d field_ned_nt(t.x_nt, t.y_nt, t.z_nt);
    ASSERT_NEAR(field_ned_nt.norm(), t.f_nt, 1e-3);  // the table is self-consistent
    const std::string path = TempPath("session_" + std::to_string(idx) + ".csv");
    WriteSession(path, field_ned_nt, d, noise_raw, 40, 20, 100u + static_cast<unsigned>(idx));

    char args[512];
    std::snprintf(args, sizeof args,
                  "mag --input %s --lat-deg %.6f --lon-deg %.6f --alt-m %.1f --year %.6f --json",
                  path.c_str(), t.lat_deg, t.lon_deg, t.alt_km * 1000.0, t.year);
    const RunResult r = RunTnav(args);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

    // The reference the tool used is the model's F at that point and date (the table gives F to 1e-6 nT; the
    // implementation is specified to agree with the NOAA software to well under 1 nT).
    const std::vector<double> ref = JsonNumbers(r.out, "reference_magnitude", 1);
    ASSERT_EQ(ref.size(), 1u) << r.out;
    EXPECT_NEAR(ref[0], t.f_nt, 0.5);
    EXPECT_NE(r.out.find("WMM2025"), std::string::npos) << r.out;
    const std::vector<double> rf = JsonNumbers(r.out, "reference_field", 5);
    ASSERT_EQ(rf.size(), 5u) << r.out;  // lat, lon, alt_m, year, f_nt
    EXPECT_NEAR(rf[0], t.lat_deg, 1e-6);
    EXPECT_NEAR(rf[1], t.lon_deg, 1e-6);
    EXPECT_NEAR(rf[2], t.alt_km * 1000.0, 1e-3);
    EXPECT_NEAR(rf[3], t.year, 1e-6);
    EXPECT_NEAR(rf[4], t.f_nt, 0.5);

    const std::vector<double> b = JsonNumbers(r.out, "bias", 3);
    const std::vector<double> m = JsonNumbers(r.out, "matrix", 9);
    ASSERT_EQ(b.size(), 3u);
    ASSERT_EQ(m.size(), 9u);
    const Eigen::Vector3d bias(b[0], b[1], b[2]);
    Eigen::Matrix3d mat;
    mat << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
    // Hard iron: the pose means average 20 samples of 0.5 counts noise; 40 poses fix the centre to ~0.1
    // count.
    EXPECT_LT((bias - d.bias_raw).norm(), 1.0) << "bias " << bias.transpose();

    // Fresh orientations (not the fitted ones): calibrated magnitude vs the table F. Per-sample noise is
    // ~4.6 nT per axis, so the noise-free magnitude error must stay well below that: allow 0.1 % of F (~40
    // nT) per point and 0.02 % (~8 nT) on the mean.
    std::mt19937 rng(999u + static_cast<unsigned>(idx));
    double sum_err = 0.0;
    const int n_check = 200;
    for (int k = 0; k < n_check; ++k) {
      const Eigen::Vector3d raw = d.raw_from_nt * (RandomRotation(rng) * field_ned_nt) + d.bias_raw;
      const double f_cal = (mat * (raw - bias)).norm();
      EXPECT_NEAR(f_cal, t.f_nt, 1e-3 * t.f_nt) << "orientation " << k;
      sum_err += f_cal - t.f_nt;
    }
    EXPECT_LT(std::abs(sum_err / n_check), 2e-4 * t.f_nt);
  }
}

TEST_F(TnavCalibrateWmm, DefaultAltitudeIsSeaLevel) {
  // Without --alt-m the reference is F at the ellipsoid (0 m); the test table's row at 3 km (row 7) differs
  // by ~60 nT from F at 0 m, so only check the JSON reports 0 m and an F within the 0-3 km change.
  const TableRow& t = table_[6];
  const std::string path = TempPath("session_alt.csv");
  WriteSession(path, Eigen::Vector3d(t.x_nt, t.y_nt, t.z_nt), MakeDistortion(), 0.5, 30, 10, 7u);
  char args[512];
  std::snprintf(args, sizeof args, "mag --input %s --lat-deg %.6f --lon-deg %.6f --year %.6f --json",
                path.c_str(), t.lat_deg, t.lon_deg, t.year);
  const RunResult r = RunTnav(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<double> rf = JsonNumbers(r.out, "reference_field", 5);
  ASSERT_EQ(rf.size(), 5u) << r.out;
  EXPECT_EQ(rf[2], 0.0);
  // Field strength decreases with height roughly as (a/r)^3: 3 km -> ~0.14 % (~54 nT) stronger at 0 m.
  EXPECT_GT(rf[4], t.f_nt + 20.0);
  EXPECT_LT(rf[4], t.f_nt + 100.0);
}

TEST_F(TnavCalibrateWmm, BadPositionOrDateIsAClearArgumentError) {
  const TableRow& t = table_[6];
  const std::string path = TempPath("session_bad.csv");
  WriteSession(path, Eigen::Vector3d(t.x_nt, t.y_nt, t.z_nt), MakeDistortion(), 0.5, 20, 5, 8u);
  const std::string in = "mag --input " + path + " ";
  struct Bad {
    std::string args;
    std::string expect;  // a fragment of the error message
  };
  const std::vector<Bad> bad = {
      {"--lat-deg 95 --lon-deg 10 --year 2026", "--lat-deg"},
      {"--lat-deg -90.5 --lon-deg 10 --year 2026", "--lat-deg"},
      {"--lat-deg 45 --lon-deg 400 --year 2026", "--lon-deg"},
      {"--lat-deg 45 --lon-deg nan --year 2026", "--lon-deg"},
      {"--lat-deg 45 --year 2026", "--lon-deg"},
      {"--lon-deg 10 --year 2026", "--lat-deg"},
      {"--lat-deg 45 --lon-deg 10 --year 2031", "--year"},
      {"--lat-deg 45 --lon-deg 10 --year 2024.5", "--year"},
      {"--lat-deg 45 --lon-deg 10 --alt-m 2000000 --year 2026", "--alt-m"},
      {"--lat-deg 45 --lon-deg 10 --year 2026 --field-nt 50000", "not both"},
  };
  for (const Bad& b : bad) {
    const RunResult r = RunTnav(in + b.args + " --json");
    EXPECT_EQ(r.exit_code, 2) << b.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("tnav calibrate: error:"), std::string::npos) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.args << ": " << r.err;
    EXPECT_EQ(r.out.find("\"bias\""), std::string::npos) << b.args << ": a fit was printed";
  }
  // --lon-deg / --year make no sense for the accelerometer.
  const RunResult a = RunTnav("accel --input " + path + " --lat-deg 45 --lon-deg 10 --year 2026");
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_NE(a.err.find("for mag"), std::string::npos) << a.err;
}

}  // namespace
