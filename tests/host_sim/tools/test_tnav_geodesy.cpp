// End-to-end: `tnav geodesy` run as a process, outputs checked against GeographicLib.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

struct RunResult {
  int status = -1;
  std::string out;
};

// Runs tnav with `args`, feeding `input` on stdin (via a scratch file); stderr is discarded.
RunResult RunTnav(const std::string& args, const std::string& input) {
  static int call = 0;
  const std::string path = tn::test::TempPath("stdin_" + std::to_string(++call) + ".txt");
  {
    std::ofstream f(path, std::ios::binary);
    f << input;
  }
  const tn::test::ToolResult r = tn::test::RunShell(kTnav + " " + args + " < '" + path + "' 2>/dev/null");
  std::remove(path.c_str());
  return {r.exit_code, r.out};
}

std::vector<std::vector<double>> ParseCsv(const std::string& text, std::string* header) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, *header);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

class TnavGeodesy : public ::testing::Test {
 protected:
  void SetUp() override {
    if (access(kTnav.c_str(), X_OK) != 0) FAIL() << "tnav not built at " << kTnav;
  }
};

TEST_F(TnavGeodesy, Lla2EcefAndBackMatchGeographicLib) {
  const GeographicLib::Geocentric& geo = GeographicLib::Geocentric::WGS84();
  std::ostringstream in;
  in.precision(17);
  in << "lat_deg,lon_deg,h_m\n# comment line\n\n";
  std::vector<std::vector<double>> pts;
  for (double lat : {-90.0, -45.5, 0.0, 12.25, 89.999, 90.0})
    for (double lon : {-180.0, -0.5, 33.0, 179.9999})
      for (double h : {-1000.0, 0.0, 8848.0, 3.6e7}) pts.push_back({lat, lon, h});
  for (const auto& p : pts) in << p[0] << "," << p[1] << " " << p[2] << "\n";
  const RunResult r = RunTnav("geodesy lla2ecef", in.str());
  ASSERT_EQ(r.status, 0);
  std::string header;
  const auto rows = ParseCsv(r.out, &header);
  EXPECT_EQ(header, "x_m,y_m,z_m");
  ASSERT_EQ(rows.size(), pts.size());
  std::ostringstream back;
  back.precision(17);
  for (size_t i = 0; i < pts.size(); ++i) {
    double x, y, z;
    geo.Forward(pts[i][0], pts[i][1], pts[i][2], x, y, z);
    ASSERT_EQ(rows[i].size(), 3u);
    EXPECT_NEAR(rows[i][0], x, 1e-5);
    EXPECT_NEAR(rows[i][1], y, 1e-5);
    EXPECT_NEAR(rows[i][2], z, 1e-5);
    back << x << "," << y << "," << z << "\n";
  }
  const RunResult r2 = RunTnav("geodesy ecef2lla --no-header", back.str());
  ASSERT_EQ(r2.status, 0);
  const auto rows2 = ParseCsv("h\n" + r2.out, &header);
  ASSERT_EQ(rows2.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    double x, y, z, lat, lon, h;
    geo.Forward(pts[i][0], pts[i][1], pts[i][2], x, y, z);
    geo.Reverse(x, y, z, lat, lon, h);
    EXPECT_NEAR(rows2[i][0], lat, 1e-9);
    if (std::fabs(lat) < 90.0) {
      EXPECT_NEAR(std::remainder(rows2[i][1] - lon, 360.0), 0.0, 1e-9);
    }
    EXPECT_NEAR(rows2[i][2], h, 1e-5);
  }
}

TEST_F(TnavGeodesy, GravityMatchesGeographicLib) {
  const GeographicLib::NormalGravity& grav = GeographicLib::NormalGravity::WGS84();
  std::ostringstream in;
  std::vector<std::pair<double, double>> pts;
  for (double lat : {-90.0, -30.0, 0.0, 45.0, 78.0})
    for (double h : {0.0, 1000.0, 1.0e5}) pts.push_back({lat, h});
  for (const auto& p : pts) in << p.first << ",7.5," << p.second << "\n";
  const RunResult r = RunTnav("geodesy gravity", in.str());
  ASSERT_EQ(r.status, 0);
  std::string header;
  const auto rows = ParseCsv(r.out, &header);
  EXPECT_EQ(header, "g_north_mps2,g_east_mps2,g_down_mps2,g_mps2,g_simple_mps2");
  ASSERT_EQ(rows.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    double gy, gz;
    grav.Gravity(pts[i].first, pts[i].second, gy, gz);  // returns the potential; the vector is (gy, gz)
    const double g = std::hypot(gy, gz);
    EXPECT_NEAR(rows[i][0], gy, 1e-9);
    EXPECT_NEAR(rows[i][1], 0.0, 1e-12);
    EXPECT_NEAR(rows[i][2], -gz, 1e-9);
    EXPECT_NEAR(rows[i][3], g, 1e-9);
    if (pts[i].second <= 1000.0) {
      EXPECT_NEAR(rows[i][4], g, 1e-4 * g);  // simple formula, stated 0.01 %
    }
  }
}

TEST_F(TnavGeodesy, ErrorsAndHelp) {
  EXPECT_EQ(RunTnav("geodesy --help", "").status, 0);
  EXPECT_NE(RunTnav("geodesy --help", "").out.find("lla2ecef"), std::string::npos);
  EXPECT_EQ(RunTnav("geodesy", "").status, 2);
  EXPECT_EQ(RunTnav("geodesy bogus", "").status, 2);
  EXPECT_EQ(RunTnav("geodesy lla2ecef --frobnicate", "").status, 2);
  EXPECT_EQ(RunTnav("geodesy lla2ecef", "45,abc,0\n").status, 1);
  EXPECT_EQ(RunTnav("geodesy lla2ecef", "45,10\n").status, 1);
  EXPECT_EQ(RunTnav("geodesy lla2ecef", "95,10,0\n").status, 1);
  EXPECT_EQ(RunTnav("geodesy lla2ecef", "nan,10,0\n").status, 1);
  EXPECT_EQ(RunTnav("geodesy ecef2lla", "0,0,0\n").status, 1);
  EXPECT_EQ(RunTnav("geodesy gravity", "45\n").status, 1);
  // A bad line after good ones: the good ones are written, then the error.
  const RunResult r = RunTnav("geodesy lla2ecef --no-header", "0,0,0\n1,2,x\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "6378137.000000,0.000000,0.000000\n");
}

}  // namespace
