// `tnav ins --adapt-noise on|off`, `--noise-scale-max X`, `--adapt-after N` and `--bias-hold off|on|K`
// (host_sim/tools/tnav_ins_engine.hpp FillConsistencyParams), run as the tool on the log171 excerpt
// (tests/data/flight/log171_text, CC BY-SA 3.0): strict values (exit 2, one line), the adaptation switched
// off leaving every noise scale at 1, and the hold keeping every bias estimate inside its bound computed here
// from the stated figures (InsParams defaults: accelerometer turn-on 0.1 m/s^2, stability 0.5 mg; gyro
// turn-on 0.5 deg/s, stability 0.05 deg/s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::ReadWholeFile;
using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_text/";

std::string Base() {
  return kTnav + " ins --imu " + kExcerpt + "imu.txt --gnss " + kExcerpt + "gnss.txt --baro " + kExcerpt +
         "baro.txt --json";
}

// The last row of FILE.nav.err: week, t, gyro bias (deg/h) xyz, accelerometer bias (mGal) xyz, baro bias (m).
std::vector<double> LastErrRow(const std::string& nav) {
  std::istringstream in(ReadWholeFile(nav + ".err"));
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#') last = line;
  }
  std::istringstream row(last);
  std::vector<double> v;
  double x;
  while (row >> x) v.push_back(x);
  return v;
}

TEST(TnavInsConsistencyFlags, BadValuesAreArgumentErrors) {
  const char* bad[] = {"--adapt-noise maybe", "--adapt-noise ON", "--adapt-noise",
                       "--bias-hold 0",       "--bias-hold -5",   "--bias-hold 5x",
                       "--bias-hold nan",     "--bias-hold 1e9",  "--noise-scale-max 0.5",
                       "--noise-scale-max x", "--adapt-after 0",  "--adapt-after 2.5"};
  for (const char* b : bad) {
    const auto r = RunCommand(Base() + " --out " + TempPath("bad.nav") + " " + b);
    EXPECT_EQ(r.exit_code, 2) << b << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b << ": " << r.err;
  }
}

TEST(TnavInsConsistencyFlags, AdaptNoiseOffKeepsEveryScaleAtOne) {
  const auto r = RunCommand(Base() + " --adapt-noise off --out " + TempPath("off.nav"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t pos = 0;
  int kinds = 0;
  for (;;) {
    const std::vector<double> s = tn::test::JsonNumbers(r.out, "noise_scale", 1, &pos);
    if (s.empty()) break;
    EXPECT_EQ(s[0], 1.0) << r.out;
    ++kinds;
  }
  EXPECT_GE(kinds, 7) << r.out;
  // "on" is the default: the same solution as without the flag.
  const std::string a = TempPath("on.nav"), b = TempPath("default.nav");
  ASSERT_EQ(RunCommand(Base() + " --adapt-noise on --out " + a).exit_code, 0);
  ASSERT_EQ(RunCommand(Base() + " --out " + b).exit_code, 0);
  EXPECT_EQ(ReadWholeFile(a), ReadWholeFile(b));
}

// Without the hold this flight's accelerometer bias estimate runs to about 30,000 mGal (30 mg); with a
// bound of one sigma every component stays within 1 x sqrt(0.1^2 + (0.5e-3 g)^2) m/s^2 = 10,012.0 mGal of its
// initial 0, and at least one sits on it.
TEST(TnavInsConsistencyFlags, BiasHoldKeepsTheBiasesInsideTheirBound) {
  const double g = 9.80665;
  const double accel_bound_mgal = std::sqrt(0.1 * 0.1 + std::pow(0.5e-3 * g, 2)) * 1e5;
  const double gyro_bound_deg_h = std::sqrt(0.5 * 0.5 + 0.05 * 0.05) * 3600.0;
  const std::string free_nav = TempPath("free.nav"), held_nav = TempPath("held.nav");
  ASSERT_EQ(RunCommand(Base() + " --out " + free_nav).exit_code, 0);
  const auto r = RunCommand(Base() + " --bias-hold 1 --out " + held_nav);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(tn::test::JsonNumbers(r.out, "bias_holds", 1).at(0), 0) << r.out;
  const std::vector<double> free_b = LastErrRow(free_nav), held_b = LastErrRow(held_nav);
  ASSERT_GE(free_b.size(), 8u);
  ASSERT_GE(held_b.size(), 8u);
  double free_max = 0, held_max = 0;
  for (int k = 0; k < 3; ++k) {
    free_max = std::max(free_max, std::fabs(free_b[5 + static_cast<std::size_t>(k)]));
    held_max = std::max(held_max, std::fabs(held_b[5 + static_cast<std::size_t>(k)]));
    EXPECT_LE(std::fabs(held_b[2 + static_cast<std::size_t>(k)]), gyro_bound_deg_h + 0.01);
  }
  std::printf("accelerometer bias, largest component: %.1f mGal free, %.1f mGal held (bound %.1f)\n",
              free_max, held_max, accel_bound_mgal);
  EXPECT_GT(free_max, accel_bound_mgal);
  EXPECT_LE(held_max, accel_bound_mgal + 0.01);
  EXPECT_GT(held_max, accel_bound_mgal - 0.1);
}

}  // namespace
