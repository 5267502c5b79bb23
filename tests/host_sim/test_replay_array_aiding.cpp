// The array-rate aiding measured through the whole unit (tetranav-sim --replay) on a generated drive: the
// synthetic drive of `tnav log synth` with a LISY300 offset of (0.5, -0.4, 0.3) deg/s and a GPS outage from
// 80 to 140 s, replayed with ARRAY AIDING ON and OFF. Expected numbers come from the generator: the offset it
// added, the heading of its closed-form trajectory (--truth), the array-rate windows its 200 Hz array gives
// (one per 40 samples: every 4th sample fed, 10 per window). Measured: both runs learn the offset to a few
// thousandths of a deg/s (at rest, by the zero-rate updates) and hold the heading in the outage with the
// magnetometer; the aiding's windows all pass their gate and move neither figure measurably (the benefit the
// aiding could bring needs rates this drive does not have: docs/navigation.md, "Array-rate aiding").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
constexpr double kBias_dps[3] = {0.5, -0.4, 0.3};
constexpr double kOutageStart_s = 80.0, kOutageEnd_s = 140.0;

struct Row {
  double yaw_deg = 0, bias_dps[3] = {};
  long array_used = 0, array_rejected = 0;
};
using Rows = std::map<long, Row>;  // key: time in ms

long Ms(double t_s) { return std::lround(t_s * 1000.0); }

// tetranav-sim --out: the rows of the aligned unit by time.
Rows ReadNav(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  Rows rows;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> head = tn::test::SplitCells(line, ',');
  auto col = [&](const char* name) { return tn::test::ColumnOf(head, name); };
  const std::size_t ct = col("t_s"), ca = col("aligned"), cy = col("yaw_deg"), cu = col("array_used"),
                    cr = col("array_rejected");
  const std::size_t cb[3] = {col("gyro_bias_x_dps"), col("gyro_bias_y_dps"), col("gyro_bias_z_dps")};
  while (std::getline(in, line)) {
    const std::vector<std::string> v = tn::test::SplitCells(line, ',');
    if (v.size() != head.size() || v[ca] != "1") continue;
    Row r;
    r.yaw_deg = std::stod(v[cy]);
    for (int k = 0; k < 3; ++k) r.bias_dps[k] = std::stod(v[cb[k]]);
    r.array_used = std::stol(v[cu]);
    r.array_rejected = std::stol(v[cr]);
    rows[Ms(std::stod(v[ct]))] = r;
  }
  return rows;
}

// tnav log synth --truth: heading by time.
std::map<long, double> ReadTruthYaw(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::map<long, double> yaw;
  if (!std::getline(in, line)) return yaw;
  const std::vector<std::string> head = tn::test::SplitCells(line, ',');
  const std::size_t ct = tn::test::ColumnOf(head, "t_s"), cy = tn::test::ColumnOf(head, "yaw_deg");
  while (std::getline(in, line)) {
    const std::vector<std::string> v = tn::test::SplitCells(line, ',');
    if (v.size() == head.size()) yaw[Ms(std::stod(v[ct]))] = std::stod(v[cy]);
  }
  return yaw;
}

double YawError_deg(const Rows& rows, const std::map<long, double>& truth, double t_s) {
  return std::remainder(rows.at(Ms(t_s)).yaw_deg - truth.at(Ms(t_s)), 360.0);
}

class ReplayArrayAiding : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    tnr_ = tn::test::TempPath("array_aiding.tnr");
    truth_ = tn::test::TempPath("array_aiding_truth.csv");
    const auto s =
        tn::test::RunCommand(kTnav + " log synth '" + tnr_ +
                             "' --duration-s 150 --gyro-bias-dps 0.5,-0.4,0.3 --gps-outage-s 80 140"
                             " --truth '" +
                             truth_ + "'");
    ok_ = s.exit_code == 0;
  }
  static Rows Replay(const char* setting) {
    const std::string csv = tn::test::TempPath(std::string("array_aiding_") + setting + ".csv");
    const auto r = tn::test::RunCommand("printf 'ARRAY AIDING " + std::string(setting) + "\\n' | " + kSim +
                                        " --replay '" + tnr_ + "' --line-gap-s 0 --csv-period-s 0.5 --out '" +
                                        csv + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("ARRAY aiding ") + setting), std::string::npos) << r.out;
    return ReadNav(csv);
  }
  static std::string tnr_, truth_;
  static bool ok_;
};
std::string ReplayArrayAiding::tnr_, ReplayArrayAiding::truth_;
bool ReplayArrayAiding::ok_ = false;

TEST_F(ReplayArrayAiding, OnLearnsTheGeneratedBiasAndHoldsTheOutageHeadingAsOff) {
  ASSERT_TRUE(ok_) << "tnav log synth failed";
  const Rows on = Replay("ON"), off = Replay("OFF");
  const std::map<long, double> truth = ReadTruthYaw(truth_);
  ASSERT_TRUE(on.count(Ms(kOutageStart_s)) && on.count(Ms(kOutageEnd_s)) && on.count(Ms(150.0)));
  ASSERT_TRUE(off.count(Ms(kOutageStart_s)) && off.count(Ms(kOutageEnd_s)));
  // THEN the aiding ran: from the alignment (10 s) to the end, 140 s at 200 Hz, one window per 40 samples:
  // 700, less those not yet due when the run ends (fusion delay 0.31 s) and the first ones after alignment.
  const Row& end = on.at(Ms(150.0));
  EXPECT_GE(end.array_used, 690);
  EXPECT_LE(end.array_used, 700);
  EXPECT_EQ(end.array_rejected, 0);
  EXPECT_EQ(off.rbegin()->second.array_used, 0);
  // ... the bias at the outage's start within 0.02 deg/s of the generator's, on every axis, both ways ...
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(on.at(Ms(kOutageStart_s)).bias_dps[k], kBias_dps[k], 0.02) << k;
    EXPECT_NEAR(off.at(Ms(kOutageStart_s)).bias_dps[k], kBias_dps[k], 0.02) << k;
  }
  // ... and the heading drift over the 60 s outage against the trajectory's heading: below 0.5 deg, the
  // aiding's within 0.05 deg of the run without it.
  const double drift_on = YawError_deg(on, truth, kOutageEnd_s) - YawError_deg(on, truth, kOutageStart_s);
  const double drift_off = YawError_deg(off, truth, kOutageEnd_s) - YawError_deg(off, truth, kOutageStart_s);
  EXPECT_LT(std::fabs(drift_on), 0.5);
  EXPECT_LT(std::fabs(drift_off), 0.5);
  EXPECT_NEAR(drift_on, drift_off, 0.05);
  std::printf("outage heading drift: aiding on %.3f deg, off %.3f deg; bias z on %.4f off %.4f deg/s\n",
              drift_on, drift_off, on.at(Ms(kOutageStart_s)).bias_dps[2],
              off.at(Ms(kOutageStart_s)).bias_dps[2]);
}

}  // namespace
