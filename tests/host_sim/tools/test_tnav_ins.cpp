// tnav ins and tnav ins score end to end: the NaveGo excerpt (tests/data/ins), the full shared NaveGo dataset
// against the peers' published figures (skipped without ../shared), and every kind of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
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
const std::string kShared = TETRANAV_SOURCE_DIR "/../shared/data/ins/navego-synth-adis16405/";

// meta.json of the dataset: ADIS16405 noise, static biases, truth initial state (as KF-GINS and NaveGo were
// run).
const std::string kNavegoFlags =
    " --imu-rate-hz 200 --arw-deg-rt-h 2 --vrw-mps-rt-h 0.2 --gyro-bias-std-deg-h 25.2 --accel-bias-std-mgal "
    "196.133"
    " --bias-corr-time-s 100 --gyro-bias-init-deg-h 10800,10800,10800 --gyro-bias-init-std-deg-h 623.5"
    " --accel-bias-init-mps2 0.4903325,0.4903325,0.4903325 --accel-bias-init-std-mgal 2831"
    " --init-lla-deg-m -32.830773999564556,-68.7927820001382,700.0000000009271"
    " --init-vel-ned-mps 0.019318516525781367,-0.005176380902050415,0 --init-att-deg 0,0,-15";

// tnav ins on the NaveGo excerpt with the dataset's flags (append --out and options).
std::string ExcerptRun() {
  return kTnav + " ins --imu " + kData + "navego_imu_10s.txt --gnss " + kData + "navego_gnss_10s.txt" +
         kNavegoFlags;
}

double Num(const std::string& json, const std::string& key) {
  const auto v = tn::test::JsonNumbers(json, key, 1);
  return v.empty() ? std::nan("") : v[0];
}

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(TnavIns, ExcerptRunsAndScores) {
  const std::string out = TempPath("excerpt.nav");
  for (const char* prec : {"", " --float"}) {
    const auto r = RunCommand(kTnav + " ins --imu " + kData + "navego_imu_10s.txt --gnss " + kData +
                              "navego_gnss_10s.txt --out " + out + kNavegoFlags + prec + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(Num(r.out, "samples"), 2001);
    const auto s =
        RunCommand(kTnav + " ins score " + out + " " + kData + "navego_truth_10s.nav --skip-s 1 --json");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    // Started on the truth with 5 m GNSS: within a metre and a degree over the first 10 s.
    EXPECT_LT(Num(s.out, "pos_h_rms_m"), 1.0) << prec;
    EXPECT_LT(Num(s.out, "yaw_rms_deg"), 1.0) << prec;
    EXPECT_LT(Num(s.out, "roll_rms_deg"), 0.5) << prec;
  }
  // The state standard deviations and sensor errors come along.
  EXPECT_FALSE(tn::test::ReadWholeFile(out + ".std").empty());
  EXPECT_FALSE(tn::test::ReadWholeFile(out + ".err").empty());
}

// --json lists every measurement kind of the estimator's table with its counters: the excerpt's 5 Hz GNSS
// (10 s: 50 fixes, the first taken, the rest gated) under gnss_pos and gnss_vel, none refused as late or
// full.
TEST(TnavIns, JsonListsEveryMeasurementKind) {
  const auto r = RunCommand(ExcerptRun() + " --out " + TempPath("kinds.nav") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t meas = r.out.find("\"meas\": {");
  ASSERT_NE(meas, std::string::npos) << r.out;
  const std::string m = r.out.substr(meas);
  for (const char* kind : {"gnss_pos", "gnss_vel", "mag", "baro", "still", "nhc", "array"}) {
    const std::size_t at = m.find(std::string("\"") + kind + "\": {\"dim\": ");
    ASSERT_NE(at, std::string::npos) << kind << "\n" << r.out;
    const std::string one = m.substr(at, m.find('}', at) - at);
    for (const char* key : {"ratio", "used", "rejected", "resets", "too_late", "buffer_full"}) {
      EXPECT_NE(one.find(std::string("\"") + key + "\": "), std::string::npos) << kind << " " << key;
    }
    EXPECT_EQ(Num(one, "too_late"), 0) << kind;
    EXPECT_EQ(Num(one, "buffer_full"), 0) << kind;
  }
  const std::string pos = m.substr(m.find("\"gnss_pos\""));
  EXPECT_EQ(Num(pos, "used") + Num(pos, "rejected"), Num(r.out, "pos_used") + Num(r.out, "pos_rejected"));
  EXPECT_GE(Num(pos, "used"), 45);
}

// The table of docs/estimator.md: KF-GINS 1.80 m / 3.6 deg / 156 m, NaveGo 0.45 m / 9.2 deg / 853 m
// (peer_results.json). Goals: horizontal <= 0.35 m (not met: 0.41 m, see docs), yaw <= 1 deg, outages <= 60
// m.
TEST(TnavIns, NavegoDatasetAgainstPeers) {
  if (!std::ifstream(kShared + "imu.txt")) GTEST_SKIP() << "no " << kShared << " (needs the shared data)";
  const std::string out = TempPath("navego.nav");
  auto r = RunCommand(kTnav + " ins --imu " + kShared + "imu.txt --gnss " + kShared + "gnss.txt --out " +
                      out + kNavegoFlags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto s = RunCommand(kTnav + " ins score " + out + " " + kShared + "truth.nav --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(Num(s.out, "pos_h_rms_m"), 0.45);  // at least NaveGo's 0.448
  EXPECT_LE(Num(s.out, "yaw_rms_deg"), 1.0);
  r = RunCommand(kTnav + " ins --imu " + kShared + "imu.txt --gnss " + kShared + "gnss_outage.txt --out " +
                 out + kNavegoFlags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  s = RunCommand(kTnav + " ins score " + out + " " + kShared + "truth.nav --outages " + kShared +
                 "outages.txt --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(Num(s.out, "outage_h_rms_of_max_m"), 60.0);
}

// --smooth (forward filter, then the RTS backward pass) on the full NaveGo set: the goals of
// docs/estimator.md's table met by the smoothed solution (0.217 m, 0.24 deg, 15.3 m in the outages; forward
// 0.410 m / 0.41 deg / 57.5 m). A smoother uses the whole file: the peers' figures are forward filters (the
// docs label it so).
TEST(TnavIns, NavegoDatasetSmoothed) {
  if (!std::ifstream(kShared + "imu.txt")) GTEST_SKIP() << "no " << kShared << " (needs the shared data)";
  const std::string out = TempPath("navego_smooth.nav");
  auto r = RunCommand(kTnav + " ins --imu " + kShared + "imu.txt --gnss " + kShared + "gnss.txt --out " +
                      out + kNavegoFlags + " --smooth --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Num(r.out, "cuts"), 0) << r.out;
  auto s = RunCommand(kTnav + " ins score " + out + " " + kShared + "truth.nav --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(Num(s.out, "pos_h_rms_m"), 0.35);
  EXPECT_LE(Num(s.out, "yaw_rms_deg"), 1.0);
  r = RunCommand(kTnav + " ins --imu " + kShared + "imu.txt --gnss " + kShared + "gnss_outage.txt --out " +
                 out + kNavegoFlags + " --smooth");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  s = RunCommand(kTnav + " ins score " + out + " " + kShared + "truth.nav --outages " + kShared +
                 "outages.txt --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(Num(s.out, "outage_h_rms_of_max_m"), 30.0);  // the forward filter's 57.5 m bridged from both ends
}

// --scale-factors (22 states) on the full NaveGo set, which has no scale error: the all-GNSS figures stay
// within the same bounds (docs/estimator.md, "Scale factors": 0.410 m, 0.425 deg; outages 68.5 m, not
// asserted).
TEST(TnavIns, NavegoDatasetWithScaleFactors) {
  if (!std::ifstream(kShared + "imu.txt")) GTEST_SKIP() << "no " << kShared << " (needs the shared data)";
  const std::string out = TempPath("navego_sf.nav");
  auto r = RunCommand(kTnav + " ins --imu " + kShared + "imu.txt --gnss " + kShared + "gnss.txt --out " +
                      out + kNavegoFlags + " --scale-factors --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tn::test::JsonNumbers(r.out, "gyro", 3).size(), 3u) << r.out;
  auto s = RunCommand(kTnav + " ins score " + out + " " + kShared + "truth.nav --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_LE(Num(s.out, "pos_h_rms_m"), 0.45);
  EXPECT_LE(Num(s.out, "yaw_rms_deg"), 1.0);
}

// Columns of the first data row of a whitespace table.
size_t FirstRowColumns(const std::string& text) {
  size_t i = 0;
  while (i < text.size() && text[i] == '#') i = text.find('\n', i) + 1;
  const std::string row = text.substr(i, text.find('\n', i) - i);
  size_t n = 0;
  bool in = false;
  for (char ch : row) {
    const bool sp = ch == ' ' || ch == '\t';
    if (!sp && !in) ++n;
    in = !sp;
  }
  return n;
}

// --smooth on the excerpt: the same rows, closer to the truth where the forward filter is still converging
// (velocity and roll: forward 0.041/0.027/0.027 m/s and 0.48 deg); --config "smooth": true is the flag; the
// smoother has no float build (exit 2, nothing written).
TEST(TnavIns, SmoothExcerptConfigAndErrors) {
  const std::string base = ExcerptRun();
  const std::string fwd = TempPath("fwd10.nav"), sm = TempPath("sm10.nav"), smc = TempPath("smc10.nav");
  auto r = RunCommand(base + " --out " + fwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(base + " --out " + sm + " --smooth --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Num(r.out, "samples"), 2001);
  EXPECT_GT(Num(r.out, "nodes"), 45) << r.out;  // the start and 50 GNSS epochs
  const std::string truth = kData + "navego_truth_10s.nav";
  const auto sf = RunCommand(kTnav + " ins score " + fwd + " " + truth + " --skip-s 1 --json");
  const auto ss = RunCommand(kTnav + " ins score " + sm + " " + truth + " --skip-s 1 --json");
  ASSERT_EQ(sf.exit_code, 0) << sf.err;
  ASSERT_EQ(ss.exit_code, 0) << ss.err;
  EXPECT_EQ(Num(ss.out, "rows"), Num(sf.out, "rows"));
  for (const char* k : {"vel_n_rms_mps", "vel_e_rms_mps", "vel_d_rms_mps"}) {
    EXPECT_LT(Num(ss.out, k), 0.6 * Num(sf.out, k)) << k;
  }
  EXPECT_LT(Num(ss.out, "roll_rms_deg"), 0.6 * Num(sf.out, "roll_rms_deg"));
  EXPECT_LT(Num(ss.out, "pos_h_rms_m"), 0.2);
  EXPECT_EQ(FirstRowColumns(tn::test::ReadWholeFile(sm + ".std")), 11u);
  const std::string cfg = TempPath("smooth.json");
  WriteFile(cfg, "{\"smooth\": true}");
  r = RunCommand(base + " --out " + smc + " --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(smc), tn::test::ReadWholeFile(sm));
  const std::string none = TempPath("smooth_float.nav");
  r = RunCommand(base + " --out " + none + " --smooth --float");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--smooth runs in double"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(none).good());
  // No place for the scratch files: a clear error, exit 1, and the solution already at --out left as it was.
  r = RunCommand("TMPDIR=/nonexistent/dir " + base + " --out " + sm + " --smooth");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--smooth: cannot create a scratch file"), std::string::npos) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(smc), tn::test::ReadWholeFile(sm));
}

// --scale-factors adds six columns (ppm) to FILE.nav.err and the estimates to --json; the config file takes
// the same keys; its prior flags need the option and a positive value, and bad values change nothing.
TEST(TnavIns, ScaleFactorsFlagsConfigAndErrors) {
  const std::string base = ExcerptRun();
  const std::string out16 = TempPath("sf16.nav"), out22 = TempPath("sf22.nav"), outc = TempPath("sfc.nav");
  auto r = RunCommand(base + " --out " + out16);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(base + " --out " + out22 + " --scale-factors --gyro-scale-init-std-ppm 2000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"scale_ppm\""), std::string::npos) << r.out;
  const std::vector<double> gstd = tn::test::JsonNumbers(r.out, "gyro_std", 3);
  ASSERT_EQ(gstd.size(), 3u) << r.out;
  for (double v : gstd) EXPECT_LE(v, 2000.0);  // from its 2000 ppm prior, never wider
  const std::string err16 = tn::test::ReadWholeFile(out16 + ".err"),
                    err22 = tn::test::ReadWholeFile(out22 + ".err");
  EXPECT_EQ(FirstRowColumns(err16), 9u);
  EXPECT_EQ(FirstRowColumns(err22), 15u);
  EXPECT_NE(err22.find("sgz_ppm"), std::string::npos);
  EXPECT_EQ(err16.find("ppm"), std::string::npos);
  // The config file: the same run.
  const std::string cfg = TempPath("sf.json");
  WriteFile(cfg, "{\"scale_factors\": true, \"gyro_scale_init_std_ppm\": 2000}\n");
  r = RunCommand(base + " --out " + outc + " --config " + cfg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tn::test::ReadWholeFile(outc + ".err"), err22);
  EXPECT_EQ(tn::test::ReadWholeFile(outc), tn::test::ReadWholeFile(out22));
  // Bad: the prior without the option, a non-positive or non-numeric prior. The good solution stays.
  const std::pair<std::string, std::string> bad[] = {
      {" --gyro-scale-init-std-ppm 1000", "need --scale-factors"},
      {" --scale-factors --accel-scale-init-std-ppm 0",
       "--accel-scale-init-std-ppm needs a 1-sigma in (0, 100000] ppm"},
      {" --scale-factors --gyro-scale-init-std-ppm -5", "--gyro-scale-init-std-ppm needs a 1-sigma"},
      {" --scale-factors --gyro-scale-init-std-ppm abc", "--gyro-scale-init-std-ppm needs a 1-sigma"},
  };
  const std::string good = tn::test::ReadWholeFile(out22);
  for (const auto& b : bad) {
    r = RunCommand(base + " --out " + out22 + b.first);
    EXPECT_EQ(r.exit_code, 2) << b.first;
    EXPECT_NE(r.err.find(b.second), std::string::npos) << b.first << ": " << r.err;
    EXPECT_EQ(tn::test::ReadWholeFile(out22), good) << b.first;
  }
}

// The BROAD path through the tnav binary (the dispatch in tnav_ins.cpp): the commands of docs/estimator.md.
// Same excerpt and numbers as TnavInsBroad.ExcerptRunAndScore, which calls the functions directly.
TEST(TnavIns, BroadThroughTheTool) {
  const std::string csv = TETRANAV_TEST_DATA_DIR "/imu/broad_02_excerpt.csv";
  const std::string out = TempPath("broad.nav");
  const auto r = RunCommand(kTnav + " ins --imu " + csv + " --imu-format broad --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Num(r.out, "samples"), 1000);
  const auto s = RunCommand(kTnav + " ins score " + out + " " + csv + " --broad --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(Num(s.out, "samples"), 266);
  EXPECT_LT(Num(s.out, "inclination_rms_deg"), 0.5) << s.out;
  EXPECT_LT(Num(s.out, "heading_rms_deg"), 3.0) << s.out;
}

TEST(TnavIns, BadInputNamesFileAndLine) {
  const std::string imu_ok = kData + "navego_imu_10s.txt";
  const std::string out = TempPath("bad.nav");
  struct Case {
    const char* name;
    std::string imu, gnss, extra;
    int code;
    std::string expect;  // in stderr
  };
  const std::string unsorted = TempPath("unsorted.txt"), repeated = TempPath("repeated.txt"),
                    cols = TempPath("cols.txt"), nan = TempPath("nan.txt"), late = TempPath("late_gnss.txt"),
                    cfg = TempPath("cfg.json"), gcols = TempPath("gcols.txt");
  WriteFile(unsorted, "0.000 0 0 0 0 0 -0.049\n0.010 0 0 0 0 0 -0.049\n0.005 0 0 0 0 0 -0.049\n");
  WriteFile(repeated, "0.000 0 0 0 0 0 -0.049\n0.005 0 0 0 0 0 -0.049\n0.005 0 0 0 0 0 -0.049\n");
  WriteFile(cols, "0.000 0 0 0 0 0 -0.049\n0.005 0 0 0 0 -0.049\n");
  WriteFile(nan, "0.000 0 0 0 0 0 -0.049\n0.005 0 nan 0 0 0 -0.049\n");
  WriteFile(late, "1000.0 -32.83 -68.79 700 5 5 10\n");
  WriteFile(gcols, "0.2 -32.83 -68.79 700 5 5 10 1 2\n");
  WriteFile(cfg, "{\n  \"arw_deg_rt_h\": 2,\n  \"vrw_typo\": 0.2\n}\n");
  // The same rules for every input file (GNSS, magnetometer, barometer, outages, config values).
  const std::string gunsorted = TempPath("gunsorted.txt"), gnan = TempPath("gnan.txt"),
                    mrep = TempPath("mrep.txt"), mcols = TempPath("mcols.txt"), bcols = TempPath("bcols.txt"),
                    bnan = TempPath("bnan.txt"), win = TempPath("win.txt"), cfgval = TempPath("cfgval.json");
  const std::pair<std::string, const char*> files[] = {
      {gunsorted,
       "0.2 -32.83 -68.79 700 5 5 10\n0.4 -32.83 -68.79 700 5 5 10\n0.3 -32.83 -68.79 700 5 5 10\n"},
      {gnan, "0.2 -32.83 -68.79 700 5 5 10\n0.4 -32.83 NaN 700 5 5 10\n"},
      {mrep, "0.1 20 0 40\n0.1 20 0 40\n"},
      {mcols, "# mag\n0.1 20 0\n"},
      {bcols, "0.1 700 1\n"},
      {bnan, "0.1 700\n0.2 inf\n"},
      {win, "10 20\n40 30\n"},
      {cfgval, "{\"arw_deg_rt_h\": 2,\n \"vrw_mps_rt_h\": abc}\n"},
  };
  for (const auto& f : files) WriteFile(f.first, f.second);
  const Case cases[] = {
      {"unsorted", unsorted, "", "", 1, unsorted + ":3: time goes backwards"},
      {"repeated", repeated, "", "", 1, repeated + ":3: repeated time"},
      {"columns", cols, "", "", 1, cols + ":2: expected 7 columns"},
      {"nan", nan, "", "", 1, nan + ":2: not a finite number 'nan'"},
      {"gnss columns", imu_ok, gcols, "", 1, gcols + ":1: expected 7 or 13 columns"},
      {"no overlap", imu_ok, late, "", 1, "do not overlap"},
      {"config key", imu_ok, "", " --config " + cfg, 1, cfg + ":3: unknown config key 'vrw_typo'"},
      {"partial init", imu_ok, "", " --init-lla-deg-m 1,2,3 --init-att-deg 0,0,0", 2,
       "go together (got 2 of 3)"},
      {"unknown flag", imu_ok, "", " --frobnicate", 2, "unknown option '--frobnicate'"},
      {"gnss unsorted", imu_ok, gunsorted, "", 1, gunsorted + ":3: time goes backwards"},
      {"gnss nan", imu_ok, gnan, "", 1, gnan + ":2: not a finite number 'NaN'"},
      {"mag repeated", imu_ok, "", " --mag " + mrep, 1, mrep + ":2: repeated time"},
      {"mag columns", imu_ok, "", " --mag " + mcols, 1, mcols + ":2: expected 4 columns, got 3"},
      {"baro columns", imu_ok, "", " --baro " + bcols, 1, bcols + ":1: expected 2 columns, got 3"},
      {"baro inf", imu_ok, "", " --baro " + bnan, 1, bnan + ":2: not a finite number 'inf'"},
      {"outage window", imu_ok, "", " --gnss-outages " + win, 1,
       win + ":2: expected 'start_s end_s' with end > start"},
      {"config value", imu_ok, "", " --config " + cfgval, 1,
       cfgval + ":2: 'vrw_mps_rt_h' takes a number or an array of 3 numbers, not a JSON value"},
  };
  // A good solution already at --out: no bad input may replace it.
  WriteFile(out, "good\n");
  for (const Case& c : cases) {
    const auto r = RunCommand(kTnav + " ins --imu " + c.imu + (c.gnss.empty() ? "" : " --gnss " + c.gnss) +
                              " --out " + out + c.extra);
    EXPECT_EQ(tn::test::ReadWholeFile(out), "good\n") << c.name;
    EXPECT_EQ(r.exit_code, c.code) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
  }
  // Score: a truth whose time goes back, a solution with a missing column.
  const std::string tback = TempPath("tback.nav"), scols = TempPath("scols.nav");
  WriteFile(tback, "0 0 0 0 0 0 0 0 0 0 0\n0 2 0 0 0 0 0 0 0 0 0\n0 1 0 0 0 0 0 0 0 0 0\n");
  WriteFile(scols, "0 0 0 0 0 0 0 0 0 0 0\n0 1 0 0 0 0 0 0 0 0\n");
  auto r = RunCommand(kTnav + " ins score " + scols + " " + tback + " --skip-s 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(scols + ":2: expected 11 columns"), std::string::npos) << r.err;
  const std::string sok = TempPath("sok.nav");
  WriteFile(sok, "0 0 0 0 0 0 0 0 0 0 0\n0 1.5 0 0 0 0 0 0 0 0 0\n0 2.5 0 0 0 0 0 0 0 0 0\n");
  r = RunCommand(kTnav + " ins score " + sok + " " + tback + " --skip-s 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(tback + ":3: time not increasing"), std::string::npos) << r.err;
}

TEST(TnavIns, ScoreOutageMetricIsRmsOfWindowMaxima) {
  // Truth at rest on the equator; the solution is off north by 0..10 m: max 4 m in [1, 4] and 10 m in [6,
  // 10].
  const std::string truth = TempPath("t.nav"), sol = TempPath("s.nav"), win = TempPath("w.txt");
  std::string t, s;
  for (int k = 0; k <= 10; ++k) {
    t += "0 " + std::to_string(k) + " 0 0 0 0 0 0 0 0 0\n";
    const double dn_deg = k / 110574.3;  // metres north to degrees at the equator (WGS84 meridian radius)
    char buf[128];
    std::snprintf(buf, sizeof buf, "0 %d %.12f 0 0 0 0 0 0 0 0\n", k, dn_deg);
    s += buf;
  }
  WriteFile(truth, t);
  WriteFile(sol, s);
  WriteFile(win, "1 4\n6 10\n");
  const auto r =
      RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --outages " + win + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(Num(r.out, "pos_h_max_m"), 10.0, 0.01);
  EXPECT_NEAR(Num(r.out, "outage_h_rms_of_max_m"), std::sqrt((16.0 + 100.0) / 2.0), 0.01);
  EXPECT_NEAR(Num(r.out, "pos_h_rms_m"), std::sqrt(385.0 / 11.0), 0.01);  // sum k^2, k = 0..10
}

// An outage window that holds no solution row has no error maximum: "no data" (JSON null, its row count 0),
// not a perfect 0, and it stays out of the RMS of the maxima. Before: "h_max_m 0.0000" for the empty window.
TEST(TnavIns, ScoreWindowWithoutRowsSaysNoData) {
  const std::string truth = TempPath("t2.nav"), sol = TempPath("s2.nav"), win = TempPath("w2.txt"),
                    empty = TempPath("w3.txt");
  std::string t, s;
  for (int k = 0; k <= 10; ++k) {
    t += "0 " + std::to_string(k) + " 0 0 0 0 0 0 0 0 0\n";
    char buf[128];
    std::snprintf(buf, sizeof buf, "0 %d %.12f 0 0 0 0 0 0 0 0\n", k, k / 110574.3);  // k metres north
    s += buf;
  }
  WriteFile(truth, t);
  WriteFile(sol, s);
  WriteFile(win, "1 4\n20 30\n");  // the solution ends at 10 s
  auto r = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --outages " + win);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("outage 20.0-30.0 s no data"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("h_max_m 0.0000"), std::string::npos) << r.out;
  r = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --outages " + win + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(", null], \"outage_rows\": [4, 0]"), std::string::npos) << r.out;
  EXPECT_NEAR(Num(r.out, "outage_h_rms_of_max_m"), 4.0, 0.01);  // the one window with data
  // No window with data: the RMS itself is no data.
  WriteFile(empty, "20 30\n");
  r = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --outages " + empty + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"outage_h_rms_of_max_m\": null, \"outage_v_rms_of_max_m\": null"), std::string::npos)
      << r.out;
  r = RunCommand(kTnav + " ins score " + sol + " " + truth + " --skip-s 0 --outages " + empty);
  EXPECT_NE(r.out.find("outage_h_rms_of_max_m  no data"), std::string::npos) << r.out;
}

// One IMU row with a 1e308 rad increment (finite in double, infinite in float) is dropped and counted in
// --json "imu_rejected" (and warned about without --json), in both precisions; the run goes on. Before:
// double lost it silently (no count), float stopped with "interval outside (0, 1] s".
TEST(TnavIns, ImplausibleIncrementIsCounted) {
  const std::string imu = TempPath("imu_1e308.txt"), out = TempPath("imu_1e308.nav");
  {
    std::ifstream in(kData + "navego_imu_10s.txt");
    std::ofstream o(imu);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (n == 1001) {
        const std::size_t a = line.find(' '), b = line.find(' ', a + 1);
        line = line.substr(0, a + 1) + "1e308" + line.substr(b);
      }
      o << line << "\n";
    }
  }
  for (const char* prec : {"", " --float"}) {
    auto r = RunCommand(kTnav + " ins --imu " + imu + " --gnss " + kData + "navego_gnss_10s.txt --out " +
                        out + kNavegoFlags + prec + " --json");
    ASSERT_EQ(r.exit_code, 0) << prec << r.err;
    EXPECT_EQ(Num(r.out, "imu_rejected"), 1) << prec << r.out;
    EXPECT_EQ(Num(r.out, "samples"), 2000) << prec << r.out;  // 2001 rows, one dropped
    r = RunCommand(kTnav + " ins --imu " + imu + " --gnss " + kData + "navego_gnss_10s.txt --out " + out +
                   kNavegoFlags + prec);
    ASSERT_EQ(r.exit_code, 0) << prec << r.err;
    EXPECT_NE(r.err.find("warning: 1 IMU samples rejected"), std::string::npos) << prec << r.err;
  }
}

}  // namespace
