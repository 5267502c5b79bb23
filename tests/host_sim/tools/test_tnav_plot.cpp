// End-to-end tests of `tnav plot calibration|replay|ins` (docs/plots.md): every plot is a valid, non-empty
// PNG (signature and IHDR size) or an SVG that parses; the printed figures are checked against forward models
// (a sensor model applied to known directions; a truth trajectory displaced by known errors, with
// GeographicLib's LocalCartesian), against `tnav calibrate` on the real imucal session and against
// GeographicLib's geodesic path length of the replay solution; bad input gives a clear error and leaves an
// existing plot untouched.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kSim = std::string(TETRANAV_BIN_DIR) + "/tetranav-sim";
const std::string kData = TETRANAV_TEST_DATA_DIR;

std::string Tmp(const std::string& name) { return tn::test::TempPath(name); }

tn::test::ToolResult Tnav(const std::string& args) { return tn::test::RunCommand(kTnav + " " + args); }

/// A number after `key` in the tool's summary line (NaN if absent).
double After(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return NAN;
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

/// PNG signature, an IHDR chunk with the given size, at least `min_bytes`.
void ExpectPng(const std::string& path, unsigned width, unsigned height) {
  const std::string b = tn::test::ReadWholeFile(path);
  ASSERT_GT(b.size(), 2000u) << path;
  EXPECT_EQ(b.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  EXPECT_EQ(b.substr(12, 4), "IHDR");
  const auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned>(static_cast<unsigned char>(b[o])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[o + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[o + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(b[o + 3]));
  };
  EXPECT_EQ(be32(16), width);
  EXPECT_EQ(be32(20), height);
  EXPECT_EQ(b.substr(b.size() - 8, 4), "IEND");
}

/// The SVG parses as XML (Python's expat via xml.etree) and has an <svg> root with drawn paths.
void ExpectSvg(const std::string& path) {
  const std::string b = tn::test::ReadWholeFile(path);
  ASSERT_GT(b.size(), 2000u) << path;
  const tn::test::ToolResult r = tn::test::RunShell(
      "python3 -c \"import sys, xml.etree.ElementTree as E; t = E.parse(sys.argv[1]).getroot(); "
      "print(t.tag.endswith('svg'), sum(1 for e in t.iter() if e.tag.endswith('path')))\" '" +
      path + "' 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.substr(0, 4), "True") << r.out;
  EXPECT_GT(After(r.out, "True "), 10.0) << r.out;
}

TEST(TnavPlot, Help) {
  const auto r = Tnav("plot --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("tnav plot calibration"), std::string::npos);
}

// ---- calibration --------------------------------------------------------------------------------------

// Forward model: raw = A^-1 (g dir) + b for 26 directions (faces, edges, corners of a cube), A upper
// triangular (what a magnitude-only fit determines). The fit must find it: calibrated magnitudes equal g.
TEST(TnavPlot, CalibrationForwardModel) {
  const std::string csv = Tmp("cal.csv"), png = Tmp("cal.png"), svg = Tmp("cal.svg");
  Eigen::Matrix3d a;
  a << 0.0049, 0.00004, -0.00003, 0, 0.0047, 0.00006, 0, 0, 0.0051;  // m/s^2 per count
  const Eigen::Vector3d bias(-40.0, 25.0, 60.0);
  const double g = 9.80665;
  std::ofstream o(csv);
  o.precision(12);
  o << "pose,x,y,z\n";
  int n = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      for (int k = -1; k <= 1; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const Eigen::Vector3d raw = a.inverse() * (g * Eigen::Vector3d(i, j, k).normalized()) + bias;
        for (int s = 0; s < 3; ++s)
          o << "p" << n << "," << raw.x() << "," << raw.y() << "," << raw.z() << "\n";
        ++n;
      }
    }
  }
  o.close();
  const auto r = Tnav("plot calibration " + csv + " --out " + png + " --out " + svg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("26 poses"), std::string::npos) << r.out;
  EXPECT_LT(After(r.out, "residual_rms "), 1e-5) << r.out;
  EXPECT_NEAR(After(r.out, "calibrated magnitude "), g, 1e-4) << r.out;
  EXPECT_NEAR(After(r.out, ".."), g, 1e-4) << r.out;
  EXPECT_NE(r.out.find("usable fit"), std::string::npos);
  ExpectPng(png, 1100, 480);
  ExpectSvg(svg);
  ASSERT_EQ(Tnav("plot calibration " + csv + " --size 640,300 --out " + png).exit_code, 0);
  ExpectPng(png, 640, 300);
  EXPECT_EQ(Tnav("plot calibration " + csv + " --size 64x30 --out " + png).exit_code, 2);
}

// The real imucal session (6 static poses with known directions, 4 chunks each): the same fit as tnav
// calibrate.
TEST(TnavPlot, CalibrationImucalMatchesTnavCalibrate) {
  std::ifstream in(kData + "/calib/imucal/annotated_session.csv");
  ASSERT_TRUE(in.good());
  const std::map<std::string, std::string> dir = {{"x_p", "1,0,0"},  {"x_a", "-1,0,0"}, {"y_p", "0,1,0"},
                                                  {"y_a", "0,-1,0"}, {"z_p", "0,0,1"},  {"z_a", "0,0,-1"}};
  std::vector<std::pair<std::string, std::string>> rows;  // part, "x,y,z"
  std::map<std::string, int> count, seen;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string part, samples, x, y, z;
    std::getline(ss, part, ',');
    std::getline(ss, samples, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    if (dir.count(part) == 0) continue;
    rows.emplace_back(part, x + "," + y + "," + z);
    ++count[part];
  }
  const std::string csv = Tmp("imucal.csv"), png = Tmp("imucal.png");
  std::ofstream o(csv);
  o << "pose,x,y,z,ref_x,ref_y,ref_z\n";
  for (const auto& r : rows) {
    const int chunk = 4 * seen[r.first]++ / count[r.first];
    o << r.first << "#" << chunk << "," << r.second << "," << dir.at(r.first) << "\n";
  }
  o.close();
  const auto p = Tnav("plot calibration " + csv + " --g-mps2 9.81 --out " + png);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto c = Tnav("calibrate accel --input " + csv + " --g-mps2 9.81 --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const std::vector<double> rv = tn::test::JsonNumbers(c.out, "residual_rms", 1);
  ASSERT_EQ(rv.size(), 1u) << c.out;
  const double rms = rv[0];
  EXPECT_NEAR(After(p.out, "residual_rms "), rms, 1e-5 * rms) << p.out;
  EXPECT_NE(p.out.find("24 poses"), std::string::npos);
  ExpectPng(png, 1100, 480);
}

TEST(TnavPlot, CalibrationBadInput) {
  const std::string keep = Tmp("keep.png");
  std::ofstream(keep) << "previous plot";
  const std::string few = Tmp("few.csv"), nan = Tmp("nan.csv"), nocol = Tmp("nocol.csv"),
                    many = Tmp("many.csv");
  std::ofstream(few) << "x,y,z\n1,0,0\n0,1,0\n0,0,1\n";
  std::ofstream(nan) << "x,y,z\n1,0,0\nnan,1,0\n";
  std::ofstream(nocol) << "a,b,c\n1,2,3\n";
  {
    std::ofstream m(many);
    m << "x,y,z\n";
    for (int i = 0; i < 300; ++i) m << std::cos(i) << "," << std::sin(i) << "," << std::cos(3 * i) << "\n";
  }
  const std::pair<std::string, std::string> cases[] = {
      {few, "at least 9"},
      {nan, "line 3"},
      {nocol, "missing column 'x'"},
      {many, "more than 256"},
      {Tmp("none.csv"), "cannot open"},
  };
  for (const auto& c : cases) {
    const auto r = Tnav("plot calibration " + c.first + " --out " + keep);
    EXPECT_EQ(r.exit_code, 1) << c.first;
    EXPECT_NE(r.err.find("tnav plot: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.second), std::string::npos) << r.err;
  }
  EXPECT_EQ(tn::test::ReadWholeFile(keep), "previous plot");
  EXPECT_EQ(Tnav("plot calibration " + few + " --sensor mag").exit_code, 2);  // mag needs --field-nt
  EXPECT_EQ(Tnav("plot calibration " + few + " --out x.jpg").exit_code, 2);
  EXPECT_EQ(Tnav("plot histogram " + few).exit_code, 2);
  EXPECT_EQ(Tnav("plot").exit_code, 2);
}

// ---- replay --------------------------------------------------------------------------------------------

TEST(TnavPlot, ReplayPathMatchesGeodesic) {
  const std::string rec = Tmp("drive.tnr"), nav = Tmp("nav.csv"), png = Tmp("replay.png"),
                    svg = Tmp("replay.svg");
  ASSERT_EQ(Tnav("log synth " + rec + " --duration-s 60 --seed 4").exit_code, 0);
  ASSERT_EQ(
      tn::test::RunShell(kSim + " --replay " + rec + " --out " + nav + " </dev/null >/dev/null").exit_code,
      0);
  const auto r = Tnav("plot replay " + nav + " --out " + png + " --out " + svg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Path length of the aligned rows by GeographicLib's geodesic (the tool uses local radii).
  std::ifstream in(nav);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream h(line);
    std::string n;
    while (std::getline(h, n, ',')) names.push_back(n);
  }
  const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
  double path = 0, plat = NAN, plon = NAN, max_innov = 0;
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string v;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; std::getline(ss, v, ',') && i < names.size(); ++i) row[names[i]] = v;
    ++rows;
    if (!row["pos_innovation_m"].empty()) max_innov = std::max(max_innov, std::stod(row["pos_innovation_m"]));
    if (row["aligned"] != "1") continue;
    const double lat = std::stod(row["lat_deg"]), lon = std::stod(row["lon_deg"]);
    if (!std::isnan(plat)) {
      double s12 = 0;
      geod.Inverse(plat, plon, lat, lon, s12);
      path += s12;
    }
    plat = lat;
    plon = lon;
  }
  EXPECT_GT(path, 100.0);
  EXPECT_NEAR(After(r.out, "path "), path, 0.002 * path + 0.1) << r.out;
  EXPECT_EQ(After(r.out, "replay: "), rows) << r.out;
  EXPECT_NEAR(After(r.out, "max innovation "), max_innov, 1e-3) << r.out;
  EXPECT_GT(After(r.out, "rows, "), 20.0) << r.out;  // GPS fixes drawn
  ExpectPng(png, 1200, 860);
  ExpectSvg(svg);
}

TEST(TnavPlot, ReplayBadInput) {
  const std::string bad = Tmp("bad_nav.csv"), back = Tmp("back_nav.csv");
  const std::string head =
      "t_s,aligned,lat_deg,lon_deg,alt_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg\n";
  std::ofstream(bad) << head << "0.1,1,45,7,100,0,0,0,0,0,10\n0.2,1,45,7,100,x,0,0,0,0,10\n";
  std::ofstream(back) << head << "0.2,1,45,7,100,0,0,0,0,0,10\n0.1,1,45,7,100,0,0,0,0,0,10\n";
  auto r = Tnav("plot replay " + bad + " --out " + Tmp("r.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("line 3: column 'vn_mps' is not a finite number"), std::string::npos) << r.err;
  r = Tnav("plot replay " + back + " --out " + Tmp("r.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("t_s must increase"), std::string::npos) << r.err;
  std::ofstream(Tmp("cols.csv")) << "t_s,x\n1,2\n";
  r = Tnav("plot replay " + Tmp("cols.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing column 'aligned'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(Tmp("r.png")).good());
  // No gnuplot on PATH: a clear error, exit 1.
  const std::string good = Tmp("good_nav.csv");
  std::ofstream(good) << head << "0.1,1,45,7,100,0,0,0,0,0,10\n0.2,1,45,7,100,0,0,0,0,0,10\n";
  const tn::test::ToolResult g =
      tn::test::RunCommand("env PATH=/nonexistent " + kTnav + " plot replay " + good);
  EXPECT_EQ(g.exit_code, 1);
  EXPECT_NE(g.err.find("gnuplot"), std::string::npos) << g.err;
}

// ---- ins -----------------------------------------------------------------------------------------------

// A closed-form truth (a 200 m circle at 10 m/s, 100 Hz, heading through 360/0) and a solution at 10 Hz,
// 3.7 ms off the truth epochs, displaced by known errors (3 m north, -2 m east, +1 m up through
// GeographicLib's LocalCartesian; velocity, roll, pitch and yaw offsets).
struct Circle {
  static constexpr double kLat0 = 45.0, kLon0 = 7.0, kH0 = 300.0, kR = 200.0, kV = 10.0;
  static void At(double t, double& lat, double& lon, double& h, double v[3], double att[3]) {
    const GeographicLib::LocalCartesian lc(kLat0, kLon0, kH0);
    const double w = kV / kR, a = w * t;
    // East/north on the circle: starts heading east and turns north (left, counter-clockwise).
    const double e = kR * std::sin(a), n = kR * (1 - std::cos(a));
    lc.Reverse(e, n, 0.0, lat, lon, h);
    v[0] = kV * std::sin(a);  // north
    v[1] = kV * std::cos(a);  // east
    v[2] = 0.0;
    att[0] = 5.0;
    att[1] = 1.0;
    att[2] = std::fmod(90.0 - a * 180.0 / M_PI + 3600.0, 360.0);  // course of (vN, vE)
  }
};

TEST(TnavPlot, InsErrorsAgainstClosedFormTruth) {
  const std::string truth = Tmp("truth.nav"), sol = Tmp("sol.nav"), outages = Tmp("outages.txt");
  const std::string png = Tmp("ins.png"), svg = Tmp("ins.svg");
  {
    std::FILE* f = std::fopen(truth.c_str(), "w");
    for (int i = 0; i <= 12000; ++i) {
      const double t = i * 0.01;
      double lat, lon, h, v[3], att[3];
      Circle::At(t, lat, lon, h, v, att);
      std::fprintf(f, "2300 %.4f %.10f %.10f %.4f %.5f %.5f %.5f %.6f %.6f %.6f\n", 100.0 + t, lat, lon, h,
                   v[0], v[1], v[2], att[0], att[1], att[2]);
    }
    std::fclose(f);
  }
  std::ofstream(outages) << "# GNSS outages\n130 160\n";
  int in_outage = 0, epochs = 0;
  {
    std::FILE* f = std::fopen(sol.c_str(), "w");
    for (int i = 0; i < 1199; ++i) {
      const double t = 0.0037 + i * 0.1;
      double lat, lon, h, v[3], att[3];
      Circle::At(t, lat, lon, h, v, att);
      const GeographicLib::LocalCartesian lc(lat, lon, h);
      lc.Reverse(-2.0, 3.0, 1.0, lat, lon, h);
      double yaw = att[2] + 1.5;
      if (yaw > 180.0) yaw -= 360.0;  // solution in (-180, 180], truth in [0, 360)
      std::fprintf(f, "2300 %.4f %.10f %.10f %.4f %.5f %.5f %.5f %.6f %.6f %.6f\n", 100.0 + t, lat, lon, h,
                   v[0] + 0.1, v[1] - 0.2, v[2] + 0.05, att[0] + 0.3, att[1] - 0.2, yaw);
      ++epochs;
      if (100.0 + t >= 130.0 && 100.0 + t <= 160.0) ++in_outage;
    }
    std::fclose(f);
  }
  const auto r =
      Tnav("plot ins " + sol + " " + truth + " --outages " + outages + " --out " + png + " --out " + svg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(After(r.out, "ins: "), epochs) << r.out;
  EXPECT_NEAR(After(r.out, "mean error north "), 3.0, 0.005) << r.out;
  EXPECT_NEAR(After(r.out, " east "), -2.0, 0.005) << r.out;
  EXPECT_NEAR(After(r.out, " up "), 1.0, 0.005) << r.out;
  EXPECT_NEAR(After(r.out, "vN "), 0.1, 1e-3) << r.out;
  EXPECT_NEAR(After(r.out, "vE "), -0.2, 1e-3) << r.out;
  EXPECT_NEAR(After(r.out, "vD "), 0.05, 1e-3) << r.out;
  EXPECT_NEAR(After(r.out, "roll "), 0.3, 1e-3) << r.out;
  EXPECT_NEAR(After(r.out, "pitch "), -0.2, 1e-3) << r.out;
  EXPECT_NEAR(After(r.out, "yaw "), 1.5, 1e-3) << r.out;  // across the 360/0 wrap
  EXPECT_NEAR(After(r.out, "horizontal error rms "), std::sqrt(13.0), 0.005) << r.out;
  EXPECT_EQ(After(r.out, "m over "), epochs - in_outage) << r.out;
  const std::size_t during = r.out.find("during outages ");
  ASSERT_NE(during, std::string::npos);
  EXPECT_EQ(After(r.out.substr(during), "m over "), in_outage) << r.out;
  ExpectPng(png, 1000, 900);
  ExpectSvg(svg);
  // Without the truth: the solution itself.
  const auto s = Tnav("plot ins " + sol + " --out " + Tmp("sol.png"));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  ExpectPng(Tmp("sol.png"), 1000, 760);
}

// NaveGo's synthetic ADIS16405 run (/work/shared): the truth decimated to 10 Hz against itself, exact epochs.
TEST(TnavPlot, InsNaveGoTruthAgainstItself) {
  const std::string dir = std::string(TETRANAV_SOURCE_DIR) + "/../shared/data/ins/navego-synth-adis16405";
  if (!std::ifstream(dir + "/truth.nav").good()) GTEST_SKIP() << dir << " not present";
  const std::string sol = Tmp("navego_sol.nav");
  ASSERT_EQ(tn::test::RunShell("awk 'NR % 20 == 1' " + dir + "/truth.nav > " + sol).exit_code, 0);
  const auto r = Tnav("plot ins " + sol + " " + dir + "/truth.nav --outages " + dir + "/outages.txt --out " +
                      Tmp("navego.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(After(r.out, "horizontal error rms "), 1e-6) << r.out;
  EXPECT_NEAR(After(r.out, "yaw "), 0.0, 1e-6) << r.out;
  // 5 ms truth, every 20th row: 0.1 s epochs; the outages 120-180 s and 300-360 s hold 601 + 601 of them.
  const std::size_t during = r.out.find("during outages ");
  ASSERT_NE(during, std::string::npos);
  EXPECT_EQ(After(r.out.substr(during), "m over "), 1202) << r.out;
  ExpectPng(Tmp("navego.png"), 1000, 900);
}

TEST(TnavPlot, InsBadInput) {
  const std::string good = Tmp("g.nav"), short_row = Tmp("s.nav"), nan = Tmp("n.nav"), back = Tmp("b.nav");
  const std::string row1 = "0 1.0 45 7 100 0 0 0 0 0 10\n", row2 = "0 1.1 45 7 100 0 0 0 0 0 10\n";
  std::ofstream(good) << row1 << row2;
  std::ofstream(short_row) << row1 << "0 1.1 45 7 100 0 0 0 0 0\n";
  std::ofstream(nan) << row1 << "0 1.1 45 nan 100 0 0 0 0 0 10\n";
  std::ofstream(back) << row2 << row1;
  std::ofstream(Tmp("o.txt")) << "10 5\n";
  const std::pair<std::string, std::string> cases[] = {
      {short_row, "s.nav line 2: expected 11 numbers"},
      {nan, "n.nav line 2: not a finite number"},
      {back, "b.nav line 2: time must increase"},
      {good + " " + good + " --outages " + Tmp("o.txt"), "line 1: expected 'start end'"},
      {good + " " + Tmp("missing.nav"), "cannot open"},
  };
  for (const auto& c : cases) {
    const auto r = Tnav("plot ins " + c.first + " --out " + Tmp("bad.png"));
    EXPECT_EQ(r.exit_code, 1) << c.first;
    EXPECT_NE(r.err.find(c.second), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::ifstream(Tmp("bad.png")).good());
  // Truth and solution that do not overlap in time.
  const std::string later = Tmp("later.nav");
  std::ofstream(later) << "0 50 45 7 100 0 0 0 0 0 10\n0 51 45 7 100 0 0 0 0 0 10\n";
  const auto r = Tnav("plot ins " + good + " " + later + " --out " + Tmp("bad.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no solution epoch lies within the truth's time span"), std::string::npos) << r.err;
}

// A self-aligned tnav ins run (no --init-*): its rows before alignment are "nan" in every state column. They
// are skipped and counted, the rest is plotted (before, the first such row was "not a finite number" and no
// self-aligned run could be plotted).
TEST(TnavPlot, InsSelfAlignedRunIsPlotted) {
  const std::string ins = std::string(TETRANAV_TEST_DATA_DIR) + "/ins/";
  const std::string sol = Tmp("self.nav");
  const auto run = Tnav("ins --imu " + ins + "navego_imu_10s.txt --gnss " + ins +
                        "navego_gnss_10s.txt --imu-rate-hz 200"
                        " --out " +
                        sol);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  long rows = 0, without = 0;
  {
    std::istringstream in(tn::test::ReadWholeFile(sol));
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      ++rows;
      if (line.find("nan") != std::string::npos) ++without;
    }
  }
  ASSERT_GT(without, 0) << "the run aligned at once: no rows before alignment to skip";
  ASSERT_GT(rows, without);
  auto r = Tnav("plot ins " + sol + " " + ins + "navego_truth_10s.nav --out " + Tmp("self.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(After(r.out, "ins: "), rows - without) << r.out;
  EXPECT_EQ(After(r.out, "outside the truth skipped, "), without) << r.out;
  ExpectPng(Tmp("self.png"), 1000, 900);
  r = Tnav("plot ins " + sol + " --out " + Tmp("self_only.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(After(r.out, "ins: "), rows - without) << r.out;
  ExpectPng(Tmp("self_only.png"), 1000, 760);
  // Only rows without a solution: nothing to plot, said so.
  const std::string none = Tmp("none.nav");
  std::ofstream(none)
      << "0 1.0 nan nan nan nan nan nan nan nan nan\n0 1.1 nan nan nan nan nan nan nan nan nan\n";
  r = Tnav("plot ins " + none + " --out " + Tmp("none.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no rows with a solution (2 without)"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// GIVEN a decode output omega = (sin t, cos t, 0.5) rad/s and a reference offset by a known (0.1, -0.2, 0.2)
// rad/s (vector RMS 0.3 rad/s = 17.19 deg/s); THEN the plot is a PNG and the summary prints that RMS over the
// window
// (--from/--to select 201 of the 1001 rows); bad input is an error.
TEST(TnavPlot, DecodeAgainstReference) {
  const std::string dec = Tmp("plot_decode.csv"), ref = Tmp("plot_decode_ref.csv"),
                    png = Tmp("plot_decode.png");
  {
    std::ofstream d(dec), r(ref);
    d << "t_s,acx_mps2,acy_mps2,acz_mps2,alphax_radps2,alphay_radps2,alphaz_radps2,omegax_radps,omegay_radps,"
         "omegaz_radps\n";
    r << "t_s,omegax_radps,omegay_radps,omegaz_radps,saturated\n";
    d.precision(12);
    r.precision(12);
    for (int k = 0; k <= 1000; ++k) {
      const double t = 0.01 * k;
      d << t << ",0,0,-9.8,0,0,0," << std::sin(t) << "," << std::cos(t) << ",0.5\n";
      r << t << "," << std::sin(t) + 0.1 << "," << std::cos(t) - 0.2 << "," << 0.7 << ",0\n";
    }
  }
  auto run = Tnav("plot decode " + dec + " " + ref + " --from 2 --to 4 --out " + png + " --size 900,600");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_EQ(After(run.out, "decode plot: "), 201);
  EXPECT_NEAR(After(run.out, "reference "), 0.3 * 180 / 3.14159265358979, 0.05);
  ExpectPng(png, 900, 600);
  run = Tnav("plot decode " + dec + " --out " + png);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::string no_omega = Tmp("plot_decode_no_omega.csv");
  std::ofstream(no_omega) << "t_s,omegax_radps\n0,1\n";
  run = Tnav("plot decode " + no_omega + " --out " + png);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("missing column 'omegay_radps'"), std::string::npos) << run.err;
  run = Tnav("plot decode " + dec + " " + dec.substr(0, dec.size() - 4) + "_missing.csv --out " + png);
  EXPECT_EQ(run.exit_code, 1);
  run = Tnav("plot decode " + dec + " --from 5 --to 4");
  EXPECT_EQ(run.exit_code, 2);
  const std::string shifted = Tmp("plot_decode_shifted.csv");
  {
    std::ofstream s(shifted);
    s << "t_s,omegax_radps,omegay_radps,omegaz_radps\n0.5,0,0,0\n";
  }
  run = Tnav("plot decode " + dec + " " + shifted + " --out " + png);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("must have the times"), std::string::npos) << run.err;
}

}  // namespace
