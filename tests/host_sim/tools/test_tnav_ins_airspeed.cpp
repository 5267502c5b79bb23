// tnav ins --airspeed end to end: the flags' rules, a bad airspeed row, and the shared ArduPlane text set
// (../shared/data/flight/autoflpy, which looks simulated; skipped without ../shared) with and without
// airspeed through its three 30 s GNSS outages, scored here by an independent reader of the solution and the
// withheld fixes (the largest horizontal distance inside each window, RMS over the windows).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kData = TETRANAV_TEST_DATA_DIR "/ins/";
const std::string kPlane = TETRANAV_SOURCE_DIR "/../shared/data/flight/autoflpy/";

std::string Excerpt() {
  return kTnav + " ins --imu " + kData + "navego_imu_10s.txt --gnss " + kData + "navego_gnss_10s.txt";
}

TEST(TnavInsAirspeed, FlagRules) {
  const std::string out = " --out " + TempPath("air_flags.nav");
  EXPECT_EQ(RunCommand(Excerpt() + out + " --sideslip").exit_code, 2);
  EXPECT_EQ(RunCommand(Excerpt() + out + " --airspeed-scale-state").exit_code, 2);
  for (const char* f : {" --float", " --scale-factors", " --smooth"}) {
    const auto r = RunCommand(Excerpt() + out + " --airspeed " + kData + "navego_gnss_10s.txt" + f);
    EXPECT_EQ(r.exit_code, 2) << f;
    EXPECT_NE(r.err.find("--airspeed does not go with"), std::string::npos) << r.err;
  }
}

TEST(TnavInsAirspeed, BadRowNamed) {
  const std::string as = TempPath("air_bad.txt");
  {
    std::ofstream f(as);
    f << "# t ias_mps diff_pressure_pa\n0.5 20.0 250.0\n1.0 -4.0 0.0\n";
  }
  const auto r = RunCommand(Excerpt() + " --out " + TempPath("air_bad.nav") + " --airspeed " + as);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("air_bad.txt:3: airspeed IAS outside"), std::string::npos) << r.err;
}

struct Pos {
  double t, lat, lon;
};

std::vector<Pos> ReadNav(const std::string& path) {
  std::vector<Pos> v;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string week, t, lat, lon;
    s >> week >> t >> lat >> lon;
    if (lat == "nan" || lon == "nan") continue;
    v.push_back({std::stod(t), std::stod(lat), std::stod(lon)});
  }
  return v;
}

// RMS over the windows of the largest horizontal distance between the solution (linear in time) and the
// fixes.
double OutageDrift(const std::vector<Pos>& sol, const std::vector<Pos>& fixes,
                   std::vector<double>* per_window) {
  const std::pair<double, double> windows[] = {{95, 125}, {154, 184}, {209, 239}};  // outages.txt
  double sum2 = 0;
  for (const auto& w : windows) {
    double worst = 0;
    size_t i = 1;
    for (const Pos& g : fixes) {
      if (g.t < w.first || g.t > w.second) continue;
      while (i + 1 < sol.size() && sol[i].t < g.t) ++i;
      const Pos& a = sol[i - 1];
      const Pos& b = sol[i];
      const double u = (g.t - a.t) / (b.t - a.t);
      const double lat = a.lat + u * (b.lat - a.lat), lon = a.lon + u * (b.lon - a.lon);
      const double dn = (lat - g.lat) * 111132.0;
      const double de = (lon - g.lon) * 111320.0 * std::cos(lat * 3.14159265358979 / 180.0);
      worst = std::max(worst, std::hypot(dn, de));
    }
    per_window->push_back(worst);
    sum2 += worst * worst;
  }
  return std::sqrt(sum2 / 3.0);
}

TEST(TnavInsAirspeed, ArduPlaneOutagesHalvedWithAirspeedAndSideslip) {
  if (!std::ifstream(kPlane + "imu.txt")) GTEST_SKIP() << "no " << kPlane << " (needs the shared data)";
  // The set's noise figures and initial state (peer_results.json: as the peers were run).
  const std::string run =
      kTnav + " ins --imu " + kPlane + "imu.txt --gnss " + kPlane + "gnss_outage.txt --baro " + kPlane +
      "baro.txt --imu-rate-hz 50 --arw-deg-rt-h 0.9 --vrw-mps-rt-h 0.2"
      " --gyro-bias-std-deg-h 30 --accel-bias-std-mgal 10000 --bias-corr-time-s 3600"
      " --gyro-bias-init-std-deg-h 30 --accel-bias-init-std-mgal 10000"
      " --init-lla-deg-m 49.954879317,-6.368830100,13.850 --init-vel-ned-mps 25.4161,-0.0612,-5.0141"
      " --init-att-deg -0.5300,7.5400,0.2900 --start-s 34.2338 --json";
  const std::string plain = TempPath("plane_plain.nav"), air = TempPath("plane_air.nav");
  ASSERT_EQ(RunCommand(run + " --out " + plain).exit_code, 0);
  const auto r = RunCommand(run + " --out " + air + " --airspeed " + kPlane +
                            "airspeed.txt --airspeed-scale-state --sideslip");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<Pos> fixes = ReadNav(kPlane + "gnss_truth.nav");
  std::vector<double> w_plain, w_air;
  const double d_plain = OutageDrift(ReadNav(plain), fixes, &w_plain);
  const double d_air = OutageDrift(ReadNav(air), fixes, &w_air);
  std::printf("ArduPlane outages: %.1f m (%.1f %.1f %.1f) without airspeed, %.1f m (%.1f %.1f %.1f) with\n",
              d_plain, w_plain[0], w_plain[1], w_plain[2], d_air, w_air[0], w_air[1], w_air[2]);
  EXPECT_GT(d_plain, 60.0);         // 89.6 m
  EXPECT_LE(d_air, 0.5 * d_plain);  // 35.7 m
  // The run's JSON: the air block and the new kinds of the measurement table.
  const std::vector<double> k = tn::test::JsonNumbers(r.out, "airspeed_scale", 1);
  ASSERT_EQ(k.size(), 1u) << r.out;
  EXPECT_NEAR(k[0], 1.0, 0.02);  // the set's IAS is the autopilot's calibrated airspeed (SITL)
  EXPECT_NE(r.out.find("\"airspeed\": {\"dim\": 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"sideslip\": {\"dim\": 1"), std::string::npos) << r.out;
  const std::vector<double> used =
      tn::test::JsonNumbers(r.out.substr(r.out.find("\"airspeed\": {\"dim\"")), "used", 1);
  ASSERT_EQ(used.size(), 1u);
  EXPECT_GT(used[0], 1500.0);
  // The side file ends in the wind and the scale.
  std::ifstream err(air + ".err");
  std::string header;
  std::getline(err, header);
  EXPECT_NE(header.find("wind_n_mps wind_e_mps airspeed_scale"), std::string::npos) << header;
}

}  // namespace
