// Stuck accelerometers on the demo drive, through the unit (`tetranav-sim --replay`) and the tool (`tnav ins
// --imu X.tnr`, the unit's parameter set), with the project's commands:
//   tnav log synth d.tnr --duration-s 75 --seed 5 --truth truth.csv
//   tnav faults d.tnr f.tnr --h48c-stuck 2,30,2        (one H48C at zero for 2 s: named stuck after 1 s)
//   tnav faults d.tnr f.tnr --h48c-stuck all,30,0.3    (all four at zero for 0.3 s: never named)
// Either integrates a wrong specific force (2.5 m/s^2 for 1 s, 9.8 m/s^2 for 0.3 s) into a velocity error the
// filter does not believe in. THEN, from 10 s after the fault's end: the vertical velocity within 0.3 m/s and
// the height within 3 m of host_sim's closed-form truth (`--truth`), GNSS positions and barometer heights
// accepted again (at least 80 % of those offered), and the event reported: for the one sensor, its name in
// the CSV's sensor_faults while stuck (the unit then leaves it out and widens the covariance by what it had
// integrated: InsFilter::AddUnmodelledAccel); for all four, the overconfidence reset (the CSV's ekf_flags bit
// kFlagStateReset, --json state_resets; math/ins/ins_recovery_impl.hpp). The demo drive without a fault has
// no reset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "math/ins/ins_filter.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
constexpr double kFaultStart_s = 30.0;

struct Row {
  double h_m = 0, vd_mps = 0;
  double gnss_used = 0, gnss_rejected = 0, baro_used = 0, baro_rejected = 0;
  unsigned long flags = 0;
  std::string sensor_faults;
};
using Track = std::map<long, Row>;  // key: time in ms

long Ms(double t_s) { return std::lround(t_s * 1000.0); }

std::vector<std::string> Split(const std::string& line, char sep) { return tn::test::SplitCells(line, sep); }

// A CSV with a header naming its columns (tetranav-sim --out, tnav log synth --truth); the counters only
// where the file has them.
Track ReadCsv(const std::string& path, const char* h_col) {
  std::ifstream in(path);
  std::string line;
  Track tr;
  if (!std::getline(in, line)) return tr;
  const std::vector<std::string> head = Split(line, ',');
  auto col = [&](const char* name) { return tn::test::ColumnOf(head, name); };
  const std::size_t ct = col("t_s"), ca = col("aligned"), ch = col(h_col), cv = col("vd_mps");
  const std::size_t cgu = col("gnss_pos_used"), cgr = col("gnss_pos_rejected"), cbu = col("baro_used"),
                    cbr = col("baro_rejected"), cf = col("ekf_flags"), cs = col("sensor_faults");
  const bool counters = cf < head.size();
  while (std::getline(in, line)) {
    const std::vector<std::string> v = Split(line, ',');
    if (v.size() != head.size() || v[ch].empty()) continue;
    if (ca < head.size() && v[ca] != "1") continue;
    Row r;
    r.h_m = std::stod(v[ch]);
    r.vd_mps = std::stod(v[cv]);
    if (counters) {
      r.gnss_used = std::stod(v[cgu]);
      r.gnss_rejected = std::stod(v[cgr]);
      r.baro_used = std::stod(v[cbu]);
      r.baro_rejected = std::stod(v[cbr]);
      r.flags = std::stoul(v[cf]);
      r.sensor_faults = v[cs];
    }
    tr[Ms(std::stod(v[ct]))] = r;
  }
  return tr;
}

// tnav ins's FILE.nav: week t lat lon h vN vE vD roll pitch yaw (nan before alignment).
Track ReadNav(const std::string& path) {
  Track tr;
  tn::test::ForEachNavRow(path, [&](const std::vector<std::string>& v) {
    Row r;
    r.h_m = std::stod(v[4]);
    r.vd_mps = std::stod(v[7]);
    tr[Ms(std::stod(v[1]))] = r;
  });
  return tr;
}

struct Errors {
  std::size_t rows = 0;
  double vd_mps = 0, h_m = 0;
};

// Largest vertical velocity and height errors against the truth from t0 (s) on.
Errors After(const Track& sol, const Track& truth, double t0) {
  Errors e;
  for (auto it = sol.lower_bound(Ms(t0)); it != sol.end(); ++it) {
    const auto tt = truth.find(it->first);
    if (tt == truth.end()) continue;
    ++e.rows;
    e.vd_mps = std::max(e.vd_mps, std::fabs(it->second.vd_mps - tt->second.vd_mps));
    e.h_m = std::max(e.h_m, std::fabs(it->second.h_m - tt->second.h_m));
  }
  return e;
}

class ReplayStuckAccel : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    demo_ = TempPath("stuck_d.tnr");
    truth_ = TempPath("stuck_truth.csv");
    const auto s =
        RunCommand(kTnav + " log synth '" + demo_ + "' --duration-s 150 --seed 5 --truth '" + truth_ + "'");
    ok_ = s.exit_code == 0;
  }
  // The recording with `faults` (tnav faults options; empty: the demo drive itself), run by both.
  static void RunBoth(const std::string& faults, const std::string& tag, Track* unit, Track* tool,
                      std::string* json) {
    std::string tnr = demo_;
    if (!faults.empty()) {
      tnr = TempPath("stuck_" + tag + ".tnr");
      const auto f = RunCommand(kTnav + " faults '" + demo_ + "' '" + tnr + "' " + faults);
      ASSERT_EQ(f.exit_code, 0) << f.err;
    }
    const std::string csv = TempPath("stuck_unit_" + tag + ".csv"),
                      nav = TempPath("stuck_tool_" + tag + ".nav");
    const auto u = RunCommand(kSim + " --replay '" + tnr + "' --out '" + csv + "'");
    ASSERT_EQ(u.exit_code, 0) << u.err;
    const auto t = RunCommand(kTnav + " ins --imu '" + tnr + "' --params unit --out '" + nav + "' --json");
    ASSERT_EQ(t.exit_code, 0) << t.err;
    *json = t.out;
    *unit = ReadCsv(csv, "alt_m");
    *tool = ReadNav(nav);
  }
  // The THEN of the file comment for a fault ending at fault_end_s.
  static void ExpectRecovered(const std::string& faults, const std::string& tag, double fault_end_s,
                              bool expect_reset) {
    ASSERT_TRUE(ok_) << "tnav log synth failed";
    Track unit, tool;
    std::string json;
    ASSERT_NO_FATAL_FAILURE(RunBoth(faults, tag, &unit, &tool, &json));
    const Track truth = ReadCsv(truth_, "h_m");
    ASSERT_FALSE(truth.empty());
    const double t_ok = fault_end_s + 10.0;
    const Errors eu = After(unit, truth, t_ok), et = After(tool, truth, t_ok);
    EXPECT_GT(eu.rows, 300u);
    EXPECT_GT(et.rows, 300u);
    EXPECT_LT(eu.vd_mps, 0.3) << "unit";
    EXPECT_LT(et.vd_mps, 0.3) << "tool";
    EXPECT_LT(eu.h_m, 3.0) << "unit";
    EXPECT_LT(et.h_m, 3.0) << "tool";
    // The unit: accepted again within 10 s of the fault's end, and the reset named in ekf_flags.
    ASSERT_FALSE(unit.empty());
    const Row& a = unit.lower_bound(Ms(t_ok))->second;
    const Row& z = unit.rbegin()->second;
    const double gnss_offered = (z.gnss_used - a.gnss_used) + (z.gnss_rejected - a.gnss_rejected);
    const double baro_offered = (z.baro_used - a.baro_used) + (z.baro_rejected - a.baro_rejected);
    EXPECT_GT(gnss_offered, 25.0);
    EXPECT_GT(baro_offered, 50.0);
    EXPECT_GE(z.gnss_used - a.gnss_used, 0.8 * gnss_offered);
    EXPECT_GE(z.baro_used - a.baro_used, 0.8 * baro_offered);
    bool named = false;
    for (const auto& [t, r] : unit) named = named || r.sensor_faults.find(":stuck@") != std::string::npos;
    if (expect_reset) {
      EXPECT_NE(z.flags & tn::math::ins::kFlagStateReset, 0u);
    } else {
      EXPECT_TRUE(named);
    }
    // The tool: the reset counted (all four), and few GNSS rejections over the whole run.
    const auto resets = tn::test::JsonNumbers(json, "state_resets", 1);
    const auto pos_rej = tn::test::JsonNumbers(json, "pos_rejected", 1);
    ASSERT_EQ(resets.size(), 1u) << json;
    ASSERT_EQ(pos_rej.size(), 1u) << json;
    EXPECT_GE(resets[0], expect_reset ? 1.0 : 0.0);
    EXPECT_LE(pos_rej[0], 15.0);
    std::printf(
        "%s: from %.1f s: unit vd error %.3f m/s, h %.2f m; tool vd %.3f m/s, h %.2f m; tool state_resets "
        "%.0f, pos_rejected %.0f; unit gnss %.0f/%.0f, baro %.0f/%.0f accepted\n",
        tag.c_str(), t_ok, eu.vd_mps, eu.h_m, et.vd_mps, et.h_m, resets[0], pos_rej[0],
        z.gnss_used - a.gnss_used, gnss_offered, z.baro_used - a.baro_used, baro_offered);
  }
  static std::string demo_, truth_;
  static bool ok_;
};
std::string ReplayStuckAccel::demo_, ReplayStuckAccel::truth_;
bool ReplayStuckAccel::ok_ = false;

TEST_F(ReplayStuckAccel, OneH48cStuckAtZeroFor2sIsRecovered) {
  ExpectRecovered("--h48c-stuck 2,30,2", "one", kFaultStart_s + 2.0, false);
}

TEST_F(ReplayStuckAccel, AllFourH48cAtZeroFor0p3sIsRecovered) {
  ExpectRecovered("--h48c-stuck all,30,0.3", "all", kFaultStart_s + 0.3, true);
}

TEST_F(ReplayStuckAccel, DemoDriveHasNoStateReset) {
  ASSERT_TRUE(ok_) << "tnav log synth failed";
  Track unit, tool;
  std::string json;
  ASSERT_NO_FATAL_FAILURE(RunBoth("", "none", &unit, &tool, &json));
  ASSERT_FALSE(unit.empty());
  EXPECT_EQ(unit.rbegin()->second.flags & tn::math::ins::kFlagStateReset, 0u);
  const auto resets = tn::test::JsonNumbers(json, "state_resets", 1);
  ASSERT_EQ(resets.size(), 1u) << json;
  EXPECT_EQ(resets[0], 0.0);
}

}  // namespace
