// `tnav log import` against the shared text set of log171 (made by an independent converter from the same
// .bin:
// ../shared/data/flight/log171/, README there), `tnav log info` on the excerpt against the independent
// reader's counts, and `tnav ins --log` in one step, scored against the onboard solution.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/flightlog/flight_import.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_head.bin";
const std::string kSharedDir = TETRANAV_SOURCE_DIR "/../shared/data/flight/log171/";
const std::string kShared = kSharedDir + "log171.bin";
const std::string kReference =
    "python3 " TETRANAV_SOURCE_DIR "/tests/host_sim/flightlog/dataflash_reference.py";

bool Exists(const std::string& p) { return static_cast<bool>(std::ifstream(p)); }

using Rows = std::vector<std::vector<double>>;

// Numeric rows of a text file ('#' comments skipped; "nan" read as NaN).
Rows ReadRows(const std::string& path) {
  Rows rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (ss >> cell) v.push_back(cell == "nan" ? std::nan("") : std::stod(cell));
    rows.push_back(v);
  }
  return rows;
}

// The shared meta.json's GNSS time shift ("gnss_time_shift": {"lag_s": 0.28, ...}).
double SharedLag_s() {
  const std::string meta = tn::test::ReadWholeFile(kSharedDir + "meta.json");
  const std::size_t at = meta.find("\"lag_s\":", meta.find("\"gnss_time_shift\""));
  return at == std::string::npos ? std::nan("") : std::stod(meta.substr(at + 8));
}

// Same rows, every value within one unit of its printed last digit (decimals[k] per column; < 0: that many
// significant digits after the leading one, as %.9e prints; one unit, not a half: the two converters round a
// product of a float and a time difference computed in double, whose last bit may differ).
void ExpectRowsEqual(const Rows& got, const Rows& want, const std::vector<int>& decimals,
                     const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t r = 0; r < want.size(); ++r) {
    ASSERT_EQ(got[r].size(), want[r].size()) << what << " row " << r;
    for (std::size_t k = 0; k < want[r].size(); ++k) {
      const int d = decimals[k];
      const double tol =
          d >= 0 ? 1.01 * std::pow(10.0, -d) : 1.01 * std::pow(10.0, d) * std::fabs(want[r][k]) + 1e-300;
      ASSERT_NEAR(got[r][k], want[r][k], tol) << what << " row " << r << " column " << k;
    }
  }
}

class SharedImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!Exists(kShared)) return;
    dir_ = tn::test::TempPath("log171_import");
    const tn::test::ToolResult r =
        tn::test::RunCommand(kTnav + " log import '" + kShared + "' '" + dir_ + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  void SetUp() override {
    if (!Exists(kShared)) GTEST_SKIP() << "no " << kShared << " (needs ../shared)";
  }
  static std::string dir_;
};
std::string SharedImport::dir_;

TEST_F(SharedImport, ImuMagBaroEqualTheIndependentTextSet) {
  ExpectRowsEqual(ReadRows(dir_ + "/imu.txt"), ReadRows(kSharedDir + "imu.txt"), {4, -9, -9, -9, -9, -9, -9},
                  "imu");
  ExpectRowsEqual(ReadRows(dir_ + "/mag.txt"), ReadRows(kSharedDir + "mag.txt"), {4, 3, 3, 3}, "mag");
  ExpectRowsEqual(ReadRows(dir_ + "/baro.txt"), ReadRows(kSharedDir + "baro.txt"), {4, 3}, "baro");
}

// GNSS at log time: the shared set is shifted back by its documented lag. Every shared fix is here (two more
// after the 2 s IMU gap at 74.6 s, which the shared converter left out) with the same position and velocity.
// The accuracies: the shared converter paired each fix with the UBX3 record nearest its shifted time (the one
// of the fix before); here each fix takes the UBX3 of its own epoch (logged with it). So the shared sigmas of
// fix k are ours of fix k-1 (where fixes follow 0.2 s apart; not across the 2 s gap).
TEST_F(SharedImport, GnssEqualsTheIndependentTextSetAfterItsTimeShift) {
  const double lag = SharedLag_s();
  ASSERT_NEAR(lag, 0.28, 1e-12);
  const Rows got = ReadRows(dir_ + "/gnss.txt"), want = ReadRows(kSharedDir + "gnss.txt");
  ASSERT_GE(got.size(), want.size());
  EXPECT_LE(got.size(), want.size() + 2);
  std::map<long long, std::size_t> by_time;  // 0.1 ms ticks
  for (std::size_t r = 0; r < got.size(); ++r) by_time[std::llround(got[r][0] * 1e4)] = r;
  std::size_t sigma_checked = 0;
  const std::vector<int> decimals = {4, 9, 9, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3};
  for (std::size_t r = 0; r < want.size(); ++r) {
    const auto it = by_time.find(std::llround((want[r][0] + lag) * 1e4));
    ASSERT_NE(it, by_time.end()) << "shared fix at " << want[r][0] << " s";
    const std::vector<double>& g = got[it->second];
    for (const std::size_t k : {1, 2, 3, 7, 8, 9}) {
      EXPECT_NEAR(g[k], want[r][k], 0.51 * std::pow(10.0, -decimals[k])) << "row " << r << " column " << k;
    }
    if (r > 0 && it->second > 0 &&
        std::llround((want[r - 1][0] + lag) * 1e4) == std::llround(got[it->second - 1][0] * 1e4) &&
        g[0] - got[it->second - 1][0] < 0.5) {
      for (const std::size_t k : {4, 5, 6, 10, 11, 12})
        EXPECT_NEAR(got[it->second - 1][k], want[r][k], 0.0051) << r;
      ++sigma_checked;
    }
  }
  EXPECT_GT(sigma_checked, 1000u);
  // The import says how the times were written.
  const std::string meta = tn::test::ReadWholeFile(dir_ + "/meta.json");
  EXPECT_NE(meta.find("\"gnss_time_shift\": {\"lag_s\": 0"), std::string::npos);
}

// The onboard solution: EKF1's attitude and velocity as the shared reference.nav has them; its position from
// an origin fitted to the GNSS fixes (the shared converter fitted a median, this import a mean): within 0.5
// m.
TEST_F(SharedImport, ReferenceIsTheOnboardEkf) {
  const Rows got = ReadRows(dir_ + "/reference.nav"), want = ReadRows(kSharedDir + "reference.nav");
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t r = 0; r < want.size(); ++r) {
    for (const std::size_t k : {0, 1, 5, 6, 7, 8, 9, 10})
      ASSERT_NEAR(got[r][k], want[r][k], 1e-9) << r << " " << k;
    EXPECT_NEAR((got[r][2] - want[r][2]) * 111.0e3, 0.0, 0.5) << r;
    EXPECT_NEAR((got[r][3] - want[r][3]) * 111.0e3 * std::cos(want[r][2] * M_PI / 180.0), 0.0, 0.5) << r;
    EXPECT_NEAR(got[r][4], want[r][4], 0.5) << r;
  }
}

TEST(FlightLogImport, InfoCountsEqualTheIndependentReader) {
  const tn::test::ToolResult py = tn::test::RunCommand(kReference + " '" + kExcerpt + "'");
  ASSERT_EQ(py.exit_code, 0) << py.err;
  const tn::test::ToolResult r = tn::test::RunCommand(kTnav + " log info '" + kExcerpt + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(py.out);
  std::string kind, name;
  long long n = 0, imu3 = 0;
  int types = 0;
  while (in >> kind >> name) {
    if (kind != "COUNT") {
      std::string rest;
      std::getline(in, rest);
      continue;
    }
    in >> n;
    ++types;
    const std::string key = "\"" + name + "\":" + std::to_string(n);
    EXPECT_TRUE(r.out.find(key + ",") != std::string::npos || r.out.find(key + "}") != std::string::npos)
        << key;
    if (name == "IMU3") imu3 = n;
  }
  EXPECT_GT(types, 30);
  EXPECT_NE(r.out.find("\"vehicle\":\"Copter\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"firmware\":\"APM:Copter V3.3-dev (ae3192b8)\""), std::string::npos);
  EXPECT_NE(r.out.find("\"AHRS_ORIENTATION\":12"), std::string::npos);
  EXPECT_NE(r.out.find("\"gps_fix\":{\"n\":0"), std::string::npos);  // the excerpt ends before the first fix
  const tn::test::ToolResult text = tn::test::RunCommand(kTnav + " log info '" + kExcerpt + "'");
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("imu        #2: " + std::to_string(imu3) + " records"), std::string::npos)
      << text.out;
}

TEST(FlightLogImport, ToolErrors) {
  const std::string out = tn::test::TempPath("import_err");
  EXPECT_EQ(tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "'").exit_code, 2);
  EXPECT_EQ(tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "' '" + out + "' --imu x").exit_code,
            2);
  const tn::test::ToolResult missing =
      tn::test::RunCommand(kTnav + " log import /nonexistent.bin '" + out + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("tnav log: error: cannot open '/nonexistent.bin'"), std::string::npos)
      << missing.err;
  const tn::test::ToolResult mag =
      tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "' '" + out + "' --mag 3");
  EXPECT_EQ(mag.exit_code, 1);
  EXPECT_NE(mag.err.find("--mag 3: the log has magnetometer instances 0 1 2"), std::string::npos) << mag.err;
  // The second magnetometer and barometer on request.
  const tn::test::ToolResult ok =
      tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "' '" + out + "' --mag 1 --baro 1 --imu 2");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find("no GPS fix"), std::string::npos) << ok.err;
  EXPECT_NE(tn::test::ReadWholeFile(out + "/meta.json")
                .find("\"mag\": {\"file\": \"mag.txt\", \"columns\": \"t mx my mz "
                      "(uT, body FRD)\", \"instance\": 1"),
            std::string::npos);
  // An output that is the input.
  const std::string self = tn::test::TempPath("self");
  EXPECT_EQ(tn::test::RunCommand("mkdir -p '" + self + "' && cp '" + kExcerpt + "' '" + self + "/imu.txt'")
                .exit_code,
            0);
  EXPECT_EQ(tn::test::RunCommand(kTnav + " log import '" + self + "/imu.txt' '" + self + "'").exit_code, 2);
}

TEST(FlightLogImport, InsLogRunsAndScoresAgainstTheOnboardSolution) {
  if (!Exists(kShared)) GTEST_SKIP() << "no " << kShared << " (needs ../shared)";
  const std::string out = tn::test::TempPath("log171.nav");
  const tn::test::ToolResult r =
      tn::test::RunCommand(kTnav + " ins --log '" + kShared + "' --out '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("IMU #0 (11916 rows), GNSS 1038 fixes, magnetometer #0 (2384 rows), baro 2383 rows, "
                       "onboard EKF1"),
            std::string::npos)
      << r.err;
  const std::size_t at = r.out.find("\"pos_h_rms_m\": ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(at + 15)), 10.0);  // GNSS throughout: within metres of the onboard EKF
  EXPECT_EQ(ReadRows(out + ".onboard.nav").size(), 2383u);
  EXPECT_EQ(
      tn::test::RunCommand(kTnav + " ins --log '" + kShared + "' --gnss x --out '" + out + "'").exit_code, 2);
  const tn::test::ToolResult head =
      tn::test::RunCommand(kTnav + " ins --log '" + kExcerpt + "' --out '" + out + "'");
  EXPECT_EQ(head.exit_code, 1);
  EXPECT_NE(head.err.find("holds no GPS fix"), std::string::npos) << head.err;
}

}  // namespace
