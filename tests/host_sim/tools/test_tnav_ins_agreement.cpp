// `tnav ins --imu X.tnr` (the unit's parameter set, its default for a recording) against `tetranav-sim
// --replay X.tnr` (NavSystem itself) on the demo drive and on a recording with faults, as
// toolchain/qemu_agreement.sh compares the QEMU image with the host replay: both must run the same estimator.
// The faults recording is also scored against the truth of host_sim's independent forward model (`tnav log
// synth --truth`): no yaw reset from the magnetometer disturbance, and the GNSS outage's drift within 1.5x
// the unit's. And IMU dropouts of 1 s and 5 s in a recording are bridged as the unit bridges them.
#include <gtest/gtest.h>

#include <algorithm>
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

using tn::test::RunCommand;
using tn::test::TempPath;

const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
constexpr double kPi = 3.14159265358979323846;
constexpr double kEarthR_m = 6371000.0;  // a sphere: the differences compared are centimetres over metres

struct Pose {
  double lat_deg = 0, lon_deg = 0, h_m = 0, roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
};
using Track = std::map<long, Pose>;  // key: time in ms

long Ms(double t_s) { return std::lround(t_s * 1000.0); }

std::vector<std::string> Split(const std::string& line, char sep) { return tn::test::SplitCells(line, sep); }

// A CSV with a header naming its columns (tetranav-sim --out; tnav log synth --truth): rows with a position.
Track ReadCsv(const std::string& path, const char* lat, const char* lon, const char* h) {
  std::ifstream in(path);
  std::string line;
  Track tr;
  if (!std::getline(in, line)) return tr;
  const std::vector<std::string> head = Split(line, ',');
  auto col = [&](const char* name) { return tn::test::ColumnOf(head, name); };
  const std::size_t ct = col("t_s"), ca = col("aligned"), cla = col(lat), clo = col(lon), ch = col(h);
  const std::size_t cr = col("roll_deg"), cp = col("pitch_deg"), cy = col("yaw_deg");
  while (std::getline(in, line)) {
    const std::vector<std::string> v = Split(line, ',');
    if (v.size() != head.size() || v[cla].empty()) continue;
    if (ca < head.size() && v[ca] != "1") continue;
    Pose p{std::stod(v[cla]), std::stod(v[clo]), std::stod(v[ch]),
           std::stod(v[cr]),  std::stod(v[cp]),  std::stod(v[cy])};
    tr[Ms(std::stod(v[ct]))] = p;
  }
  return tr;
}

// tnav ins's FILE.nav: week t lat lon h vN vE vD roll pitch yaw (nan before alignment).
Track ReadNav(const std::string& path) {
  Track tr;
  tn::test::ForEachNavRow(path, [&](const std::vector<std::string>& v) {
    tr[Ms(std::stod(v[1]))] = Pose{std::stod(v[2]), std::stod(v[3]), std::stod(v[4]),
                                   std::stod(v[8]), std::stod(v[9]), std::stod(v[10])};
  });
  return tr;
}

double Horizontal_m(const Pose& a, const Pose& b) {
  const double dn = (a.lat_deg - b.lat_deg) * kPi / 180.0 * kEarthR_m;
  const double de = (a.lon_deg - b.lon_deg) * kPi / 180.0 * kEarthR_m * std::cos(a.lat_deg * kPi / 180.0);
  return std::hypot(dn, de);
}
double AngleDiff_deg(double a, double b) { return std::fabs(std::remainder(a - b, 360.0)); }

struct Agreement {
  std::size_t rows = 0;
  double pos_m = 0, att_deg = 0;
};

Agreement Compare(const Track& unit, const Track& tool) {
  Agreement g;
  for (const auto& [t, u] : unit) {
    const auto it = tool.find(t);
    if (it == tool.end()) continue;
    const Pose& p = it->second;
    ++g.rows;
    g.pos_m = std::max({g.pos_m, Horizontal_m(u, p), std::fabs(u.h_m - p.h_m)});
    g.att_deg = std::max({g.att_deg, AngleDiff_deg(u.roll_deg, p.roll_deg),
                          AngleDiff_deg(u.pitch_deg, p.pitch_deg), AngleDiff_deg(u.yaw_deg, p.yaw_deg)});
  }
  return g;
}

Agreement ExpectAgree(const Track& unit, const Track& tool) {
  const Agreement g = Compare(unit, tool);
  EXPECT_GT(g.rows, 2800u);
  EXPECT_LE(g.pos_m, 0.05);
  EXPECT_LE(g.att_deg, 0.05);
  return g;
}

// Largest horizontal error against the truth between t0 and t1 (s).
double MaxError_m(const Track& sol, const Track& truth, double t0, double t1) {
  double m = 0;
  for (auto it = sol.lower_bound(Ms(t0)); it != sol.end() && it->first <= Ms(t1); ++it) {
    const auto tt = truth.find(it->first);
    if (tt != truth.end()) m = std::max(m, Horizontal_m(it->second, tt->second));
  }
  return m;
}

// The demo drive and the faults recording (the project's own commands), made once per process.
class TnavInsAgreement : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    demo_ = TempPath("agree_d.tnr");
    faults_ = TempPath("agree_f.tnr");
    truth_ = TempPath("agree_truth.csv");
    const auto s =
        RunCommand(kTnav + " log synth '" + demo_ + "' --duration-s 300 --seed 5 --truth '" + truth_ + "'");
    const auto f =
        RunCommand(kTnav + " faults '" + demo_ + "' '" + faults_ +
                   "' --gps-jump 100,3,300 --imu-dropout 150,0.5 --mag-disturbance 200,10,8000,-5000,3000"
                   " --gps-outage 220,30");
    ok_ = s.exit_code == 0 && f.exit_code == 0;
  }
  // Runs both on `tnr`; the tool's --json in *json. array_aiding: the unit's ARRAY AIDING ON (a console
  // line at the start) and the tool's --array-aiding on.
  static void RunBoth(const std::string& tnr, const std::string& tag, Track* unit, Track* tool,
                      std::string* json, bool array_aiding = false) {
    const std::string csv = TempPath("agree_unit_" + tag + ".csv"),
                      nav = TempPath("agree_tool_" + tag + ".nav");
    const std::string console = array_aiding ? "printf 'ARRAY AIDING ON\\n' | " : "";
    const auto u = RunCommand(console + kSim + " --replay '" + tnr + "' --out '" + csv + "'" +
                              (array_aiding ? " --line-gap-s 0" : ""));
    ASSERT_EQ(u.exit_code, 0) << u.err;
    const auto t = RunCommand(kTnav + " ins --imu '" + tnr + "' --out '" + nav + "' --json" +
                              (array_aiding ? " --array-aiding on" : ""));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    *json = t.out;
    *unit = ReadCsv(csv, "lat_deg", "lon_deg", "alt_m");
    *tool = ReadNav(nav);
  }
  static std::string demo_, faults_, truth_;
  static bool ok_;
};
std::string TnavInsAgreement::demo_, TnavInsAgreement::faults_, TnavInsAgreement::truth_;
bool TnavInsAgreement::ok_ = false;

TEST_F(TnavInsAgreement, DemoDriveToolAndUnitAgree) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  Track unit, tool;
  std::string json;
  ASSERT_NO_FATAL_FAILURE(RunBoth(demo_, "d", &unit, &tool, &json));
  // THEN every 0.1 s row of the unit (aligned from 10 s on) has the tool's row at the same instant, within
  // 0.05 m and 0.05 deg.
  const Agreement g = ExpectAgree(unit, tool);
  std::printf("demo drive: %zu rows, max difference %.4f m, %.4f deg\n", g.rows, g.pos_m, g.att_deg);
}

// The unit's filter is the air-data build whatever AIR FUSION says (NavSystem: 16 navigation error states +
// wind north, east + the airspeed scale = 19, docs/estimator.md "The unit's airspeed update"); the tool's
// --params unit (the default for a recording) builds the same, in float, and still agrees with the unit.
TEST_F(TnavInsAgreement, ToolFliesTheUnitsAirDataFilter) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  Track unit, tool;
  std::string json;
  ASSERT_NO_FATAL_FAILURE(RunBoth(demo_, "air", &unit, &tool, &json));
  EXPECT_NE(json.find("\"precision\": \"float\", \"error_states\": 19,"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"air\":"), std::string::npos) << "no airspeed fused, none reported: " << json;
  ExpectAgree(unit, tool);
}

// ARRAY AIDING ON on the unit and --array-aiding on in the tool: the same array-rate windows reach the same
// filter, so the two still agree row by row.
TEST_F(TnavInsAgreement, ArrayAidingOnToolAndUnitAgree) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  Track unit, tool;
  std::string json;
  ASSERT_NO_FATAL_FAILURE(RunBoth(demo_, "array", &unit, &tool, &json, true));
  const Agreement g = ExpectAgree(unit, tool);
  EXPECT_NE(json.find("\"array\""), std::string::npos) << json;
  std::printf("demo drive, array aiding on: %zu rows, max difference %.4f m, %.4f deg\n", g.rows, g.pos_m,
              g.att_deg);
}

TEST_F(TnavInsAgreement, ArrayAidingFlagIsStrict) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  const std::string nav = TempPath("agree_flag.nav");
  const auto bad = RunCommand(kTnav + " ins --imu '" + demo_ + "' --out '" + nav + "' --array-aiding yes");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--array-aiding takes on or off"), std::string::npos) << bad.err;
  const auto consumer = RunCommand(kTnav + " ins --imu '" + demo_ + "' --out '" + nav +
                                   "' --params consumer --array-aiding on");
  EXPECT_EQ(consumer.exit_code, 2);
}

TEST_F(TnavInsAgreement, FaultsRecordingAgreesWithoutYawResetAndWithTheUnitsOutageDrift) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  Track unit, tool;
  std::string json;
  ASSERT_NO_FATAL_FAILURE(RunBoth(faults_, "f", &unit, &tool, &json));
  const Agreement g = ExpectAgree(unit, tool);
  // No yaw reset from the disturbed field (200..210 s) nor after it.
  const auto resets = tn::test::JsonNumbers(json, "yaw_resets", 1);
  ASSERT_EQ(resets.size(), 1u) << json;
  EXPECT_EQ(resets[0], 0.0);
  // The truth (host_sim's forward model): the heading stays within 2 deg of it after the disturbance, and the
  // outage's (220..250 s) drift is within 1.5x the unit's.
  const Track truth = ReadCsv(truth_, "lat_deg", "lon_deg", "h_m");
  ASSERT_FALSE(truth.empty());
  double yaw_err = 0;
  for (auto it = tool.lower_bound(Ms(200)); it != tool.end(); ++it) {
    const auto tt = truth.find(it->first);
    if (tt != truth.end()) yaw_err = std::max(yaw_err, AngleDiff_deg(it->second.yaw_deg, tt->second.yaw_deg));
  }
  EXPECT_LT(yaw_err, 2.0);
  const double drift_unit = MaxError_m(unit, truth, 220, 250), drift_tool = MaxError_m(tool, truth, 220, 250);
  EXPECT_LE(drift_tool, 1.5 * drift_unit);
  std::printf(
      "faults: %zu rows, max difference %.4f m, %.4f deg; yaw error after 200 s %.2f deg; outage drift tool "
      "%.2f m, unit %.2f m\n",
      g.rows, g.pos_m, g.att_deg, yaw_err, drift_tool, drift_unit);
}

// GIVEN the demo drive with one IMU dropout of 1 s or 5 s at 50 s (tnav faults --imu-dropout)
// WHEN tnav ins reads the recording
// THEN it bridges the gap as the unit does (no error; the filter counts one IMU gap) and stays within metres
// of the truth after the dropout.
TEST_F(TnavInsAgreement, BridgesOneAndFiveSecondImuDropouts) {
  ASSERT_TRUE(ok_) << "tnav log synth / tnav faults failed";
  const Track truth = ReadCsv(truth_, "lat_deg", "lon_deg", "h_m");
  for (const char* dropout : {"50,1", "50,5"}) {
    SCOPED_TRACE(dropout);
    const std::string tnr = TempPath(std::string("agree_drop_") + dropout + ".tnr");
    const auto f = RunCommand(kTnav + " faults '" + demo_ + "' '" + tnr + "' --imu-dropout " + dropout);
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const std::string nav = TempPath(std::string("agree_drop_") + dropout + ".nav");
    const auto t = RunCommand(kTnav + " ins --imu '" + tnr + "' --out '" + nav + "' --json");
    ASSERT_EQ(t.exit_code, 0) << t.err;
    const auto gaps = tn::test::JsonNumbers(t.out, "imu_gaps", 1);
    ASSERT_EQ(gaps.size(), 1u) << t.out;
    EXPECT_GE(gaps[0], 1.0);
    const Track tool = ReadNav(nav);
    EXPECT_LT(MaxError_m(tool, truth, 60, 300), 5.0);
    // The consumer path of a recording bridges it too.
    const auto c =
        RunCommand(kTnav + " ins --imu '" + tnr + "' --out '" + nav + "' --params consumer --json");
    EXPECT_EQ(c.exit_code, 0) << c.err;
  }
}

}  // namespace
