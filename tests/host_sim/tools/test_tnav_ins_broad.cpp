// `tnav ins --imu-format broad` and `tnav ins score --broad` (host_sim/tools/tnav_ins_broad.cpp), called as
// functions: the BROAD reader on an excerpt of a real trial (tests/data/imu), its errors on broken files, the
// scorer on closed-form quaternions, and the attitude filter on all nine shared BROAD trials against the
// peers' published numbers (../shared/data/imu/broad/peer_results.json; skipped when that folder is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "host_sim/tools/tnav_ins_broad.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/host_sim/tools/call_subcommand.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::JsonNumbers;
using tn::test::ReadWholeFile;
using tn::test::TempPath;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

const std::string kExcerpt = std::string(TETRANAV_TEST_DATA_DIR) + "/imu/broad_02_excerpt.csv";
const std::string kBroadDir = std::string(TETRANAV_SOURCE_DIR) + "/../shared/data/imu/broad";
const char* kHeader =
    "t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,mag_x_ut,mag_y_ut,mag_z_ut,"
    "opt_qw,opt_qx,opt_qy,opt_qz,opt_x_m,opt_y_m,opt_z_m,movement\n";

using tn::test::Call;
using tn::test::CallResult;

void Write(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// A sensor row at rest (FLU: +g on z) at time t with the given truth cells and movement flag.
std::string Row(double t, const std::string& q = "1,0,0,0", int movement = 1,
                const std::string& gx = "0.001") {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.6f,%s,0,0,0.05,0.02,9.81,16,0,-42,%s,0,0,1,%d\n", t, gx.c_str(),
                q.c_str(), movement);
  return buf;
}

TEST(TnavInsBroad, ReaderStreamsTheExcerpt) {
  tn::host::BroadReader r;
  ASSERT_EQ(r.Open(kExcerpt), "");
  EXPECT_TRUE(r.has_truth_columns());
  tn::host::BroadRow row;
  ASSERT_EQ(r.Next(&row), 1);
  // First data row of the file (line 2), as written in it.
  EXPECT_EQ(row.line, 2);
  EXPECT_DOUBLE_EQ(row.t_s, 37.5025);
  EXPECT_DOUBLE_EQ(row.gyr_radps.x(), 0.005326745);
  EXPECT_DOUBLE_EQ(row.acc_mps2.z(), 9.836527);
  EXPECT_DOUBLE_EQ(row.mag_ut.z(), -40.68284);
  EXPECT_TRUE(row.has_truth);
  EXPECT_FALSE(row.movement);
  EXPECT_NEAR(row.q_enu_from_sensor.w(), 0.999913, 1e-6);
  long n = 1, moving = 0;
  double last_t = row.t_s;
  int k;
  while ((k = r.Next(&row)) == 1) {
    ++n;
    moving += row.movement ? 1 : 0;
    last_t = row.t_s;
  }
  EXPECT_EQ(k, 0) << r.error();
  EXPECT_EQ(n, 1000);
  EXPECT_EQ(moving, 266);
  EXPECT_DOUBLE_EQ(last_t, 40.999);
}

TEST(TnavInsBroad, ReaderNamesTheBadLine) {
  struct Case {
    const char* name;
    std::string body;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"nan_gyro", Row(0.0) + Row(0.0035, "1,0,0,0", 1, "nan"), "line 3: non-finite"},
      {"text", Row(0.0) + Row(0.0035) + Row(0.007, "1,0,0,0", 1, "abc"), "line 4: column 2 is not a number"},
      {"short", Row(0.0) + "0.0035,1,2,3\n", "line 3: 4 columns, the header has 18"},
      {"long", Row(0.0) + "0.0035,0,0,0,0,0,9.8,16,0,-42,1,0,0,0,0,0,1,1,7\n",
       "line 3: more than the header's 18"},
      {"unsorted", Row(0.0) + Row(0.007) + Row(0.0035),
       "line 4: time 0.003500 s is not after the previous row's"},
      {"repeated", Row(0.0) + Row(0.0), "line 3: time 0.000000 s is not after"},
  };
  for (const Case& c : cases) {
    const std::string path = TempPath(std::string(c.name) + ".csv");
    Write(path, kHeader + c.body);
    tn::host::BroadReader r;
    ASSERT_EQ(r.Open(path), "") << c.name;
    tn::host::BroadRow row;
    int k;
    while ((k = r.Next(&row)) == 1) {
    }
    EXPECT_EQ(k, -1) << c.name;
    EXPECT_NE(r.error().find(c.expect), std::string::npos) << c.name << ": " << r.error();
    EXPECT_NE(r.error().find(path), std::string::npos) << c.name;
  }
  // Not a BROAD file at all.
  const std::string other = TempPath("other.csv");
  Write(other, "t,a,b\n1,2,3\n");
  tn::host::BroadReader r;
  EXPECT_NE(r.Open(other).find("line 1: no t_s column"), std::string::npos);
  tn::host::BroadReader missing;
  EXPECT_NE(missing.Open(TempPath("does_not_exist.csv")).find("cannot open"), std::string::npos);
}

TEST(TnavInsBroad, BadInputLeavesTheOutputAlone) {
  const std::string bad = TempPath("bad.csv");
  Write(bad, kHeader + Row(0.0) + Row(0.0035) + Row(0.0035));
  const std::string out = TempPath("keep.nav");
  Write(out, "good solution\n");
  const CallResult r =
      Call(tn::host::RunInsBroad, {"ins", "--imu", bad, "--imu-format", "broad", "--out", out});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("tnav ins: error: " + bad + " line 4:"), std::string::npos) << r.err;
  EXPECT_EQ(ReadWholeFile(out), "good solution\n");
  // No temporary beside it (host_io.hpp's OutputFile names them keep.nav.tmp.XXXXXX).
  for (const auto& entry : std::filesystem::directory_iterator(tn::test::ProcessTempDir())) {
    EXPECT_EQ(entry.path().filename().string().rfind("keep.nav.tmp.", 0), std::string::npos) << entry.path();
  }
}

TEST(TnavInsBroad, ArgumentErrors) {
  const std::string out = TempPath("args.nav");
  struct Case {
    std::vector<std::string> args;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--frobnicate", "1"},
       "unknown option"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--gnss", "g.txt"},
       "does not apply"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad"}, "--out FILE.nav is required"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--arw-deg-rt-h", "nan"},
       "not a finite"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--arw-deg-rt-h", "-1"},
       "must be > 0"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--imu-frame", "enu"}, "flu or frd"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--init-att-deg", "1,2"},
       "ROLL,PITCH,YAW"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--start-s", "5", "--end-s", "4"},
       "--end-s must be after"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--json", "--start-s"},
       "needs a value"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", out, "--smooth"},
       "--smooth does not apply"},
      {{"ins", "--imu", kExcerpt, "--imu-format", "broad", "--smooth", "--out", out},
       "--smooth does not apply"},
  };
  for (const Case& c : cases) {
    const CallResult r = Call(tn::host::RunInsBroad, c.args);
    EXPECT_EQ(r.rc, 2) << c.expect;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  }
  // A config key that does not exist is an error too, naming the file.
  const std::string cfg = TempPath("bad_config.json");
  Write(cfg, "{\"arw_deg_rt_h\": 10, \"no_such_key\": 1}");
  const CallResult r = Call(tn::host::RunInsBroad, {"ins", "--imu", kExcerpt, "--imu-format", "broad",
                                                    "--out", out, "--config", cfg});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find(cfg), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown config key 'no_such_key'"), std::string::npos) << r.err;
}

// The scorer against hand-made truth: the estimate differs from the optical quaternion by known rotations, so
// BROAD's three errors are known in closed form. The truth is the identity (sensor FLU = ENU: facing east,
// level), which in NED/FRD is roll 0, pitch 0, yaw 90 deg. An estimate turned 3 deg about ENU up faces 3 deg
// north of east (yaw 87); one turned 4 deg about ENU east drops the right (south) side (roll +4); one turned
// 4 deg about ENU north drops the nose (pitch -4).
TEST(TnavInsBroad, ScorerOnClosedFormQuaternions) {
  const std::string trial = TempPath("score_trial.csv");
  const std::string nav = TempPath("score.nav");
  std::string csv = kHeader;
  std::string sol;
  const char* att[] = {"0 0 87", "0 0 87", "4 0 90", "0 -4 90", "50 20 10", "50 20 10"};
  for (int i = 0; i < 6; ++i) {
    const double t = i * 0.0035;
    // Rows 4 and 5 carry a 50 deg error but are not scored: one is not a movement sample, one has no truth.
    csv += Row(t, i == 5 ? "nan,nan,nan,nan" : "1,0,0,0", i == 4 ? 0 : 1);
    char buf[128];
    std::snprintf(buf, sizeof buf, "0 %.6f nan nan nan nan nan nan %s\n", t, att[i]);
    sol += buf;
  }
  Write(trial, csv);
  Write(nav, "# week t lat lon h vN vE vD roll pitch yaw\n" + sol);
  const CallResult r = Call(tn::host::RunInsScoreBroad, {"score", nav, trial, "--broad", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(JsonNumbers(r.out, "samples", 1).at(0), 4);
  // total: 3, 3, 4, 4 deg; heading 3, 3, 0, 0; inclination 0, 0, 4, 4.
  EXPECT_NEAR(JsonNumbers(r.out, "total_rms_deg", 1).at(0), std::sqrt((9 + 9 + 16 + 16) / 4.0), 1e-3);
  EXPECT_NEAR(JsonNumbers(r.out, "heading_rms_deg", 1).at(0), std::sqrt(18 / 4.0), 1e-3);
  EXPECT_NEAR(JsonNumbers(r.out, "inclination_rms_deg", 1).at(0), std::sqrt(32 / 4.0), 1e-3);

  // BroadErrorOf alone: a rotation of 10 deg about an axis tilted 60 deg from up splits by the closed form.
  const Eigen::Quaterniond q_opt(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d axis(std::sin(60 * kDeg), 0, std::cos(60 * kDeg));
  const Eigen::Quaterniond q_est = Eigen::Quaterniond(Eigen::AngleAxisd(10 * kDeg, axis)) * q_opt;
  const tn::host::BroadError e = tn::host::BroadErrorOf(q_est, q_opt);
  const double w = std::cos(5 * kDeg), z = std::sin(5 * kDeg) * std::cos(60 * kDeg);
  EXPECT_NEAR(e.total_rad, 10 * kDeg, 1e-9);
  EXPECT_NEAR(e.heading_rad, 2 * std::atan(z / w), 1e-9);
  EXPECT_NEAR(e.inclination_rad, 2 * std::acos(std::sqrt(w * w + z * z)), 1e-9);
  // The frame change there and back is the identity.
  EXPECT_LT(tn::host::EnuFluFromNedFrd(tn::host::NedFrdFromEnuFlu(q_opt)).angularDistance(q_opt), 1e-12);
}

TEST(TnavInsBroad, ScorerErrors) {
  const std::string trial = TempPath("s_trial.csv");
  Write(trial, kHeader + Row(0.0) + Row(0.0035));
  const std::string nav = TempPath("s.nav");
  Write(nav, "0 0.0 nan nan nan nan nan nan 0 0 90\n0 0.0035 nan nan nan nan nan nan 0 0\n");
  CallResult r = Call(tn::host::RunInsScoreBroad, {"score", nav, trial, "--broad"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(nav + " line 2: 10 columns"), std::string::npos) << r.err;
  Write(nav, "0 5.0 nan nan nan nan nan nan 0 0 90\n");
  r = Call(tn::host::RunInsScoreBroad, {"score", nav, trial, "--broad"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no movement sample"), std::string::npos) << r.err;
  r = Call(tn::host::RunInsScoreBroad, {"score", nav, trial, "--broad", "--skip-s", "3"});
  EXPECT_EQ(r.rc, 2);
}

// The filter on the real excerpt: it aligns on the first (still) sample and follows the first 0.9 s of
// motion. The optical truth is independent of the IMU; the bounds are what an aligned AHRS must meet at rest
// (tilt from gravity within half a degree, heading from a calibrated magnetometer within a few degrees).
TEST(TnavInsBroad, ExcerptRunAndScore) {
  const std::string nav = TempPath("excerpt.nav");
  for (const char* precision : {"--json", "--float"}) {
    const CallResult r = Call(tn::host::RunInsBroad, {"ins", "--imu", kExcerpt, "--imu-format", "broad",
                                                      "--out", nav, "--json", precision});
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(JsonNumbers(r.out, "samples", 1).at(0), 1000);
    const std::string text = ReadWholeFile(nav);
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1000);
    EXPECT_EQ(text.rfind("0 37.502500 nan nan nan nan nan nan ", 0), 0u) << text.substr(0, 80);
    const CallResult s = Call(tn::host::RunInsScoreBroad, {"score", nav, kExcerpt, "--broad", "--json"});
    ASSERT_EQ(s.rc, 0) << s.err;
    EXPECT_EQ(JsonNumbers(s.out, "samples", 1).at(0), 266);
    EXPECT_LT(JsonNumbers(s.out, "inclination_rms_deg", 1).at(0), 0.5) << precision << s.out;
    EXPECT_LT(JsonNumbers(s.out, "heading_rms_deg", 1).at(0), 3.0) << precision << s.out;
  }
}

// All nine shared BROAD trials with the default parameters (one set for all), against VQF's and Madgwick's
// numbers measured on exactly these files (peer_results.json).
TEST(TnavInsBroad, AllNineTrialsBeatVqf) {
  const std::string peers_path = kBroadDir + "/peer_results.json";
  const std::string peers = ReadWholeFile(peers_path);
  if (peers.empty()) GTEST_SKIP() << "no " << peers_path << " (shared BROAD data absent)";
  const char* trials[] = {"02_undisturbed_slow_rotation_B",
                          "05_undisturbed_slow_rotation_with_breaks_B",
                          "09_undisturbed_fast_rotation_with_breaks_B",
                          "11_undisturbed_slow_translation_B",
                          "12_undisturbed_slow_translation_C",
                          "16_undisturbed_fast_translation_B",
                          "25_disturbed_tapping_B",
                          "33_disturbed_attached_magnet_2cm",
                          "35_disturbed_attached_magnet_4cm"};
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  std::printf("%-44s %8s %8s %8s %8s\n", "trial", "total", "heading", "incl", "VQF");
  for (const char* t : trials) {
    const std::string csv = kBroadDir + "/" + t + ".csv";
    const std::string nav = TempPath(std::string(t) + ".nav");
    const CallResult r =
        Call(tn::host::RunInsBroad, {"ins", "--imu", csv, "--imu-format", "broad", "--out", nav});
    ASSERT_EQ(r.rc, 0) << r.err;
    const CallResult s = Call(tn::host::RunInsScoreBroad, {"score", nav, csv, "--broad", "--json"});
    ASSERT_EQ(s.rc, 0) << s.err;
    std::remove(nav.c_str());
    const double total = JsonNumbers(s.out, "total_rms_deg", 1).at(0);
    std::size_t pos = peers.find(std::string("\"") + t + "\"");
    ASSERT_NE(pos, std::string::npos) << t;
    const double vqf = JsonNumbers(peers, "total_deg", 1, &pos).at(0);
    std::printf("%-44s %8.3f %8.3f %8.3f %8.3f\n", t, total, JsonNumbers(s.out, "heading_rms_deg", 1).at(0),
                JsonNumbers(s.out, "inclination_rms_deg", 1).at(0), vqf);
    const int g = std::string(t).find("undisturbed") != std::string::npos ? 0 : 1;
    sum[g] += total;
    ++n[g];
  }
  ASSERT_EQ(n[0], 6);
  ASSERT_EQ(n[1], 3);
  std::size_t pu = peers.find("\"undisturbed\"");
  std::size_t pd = peers.find("\"disturbed\"");
  const double vqf_u = JsonNumbers(peers, "vqf_9d_total_deg", 1, &pu).at(0);
  const double vqf_d = JsonNumbers(peers, "vqf_9d_total_deg", 1, &pd).at(0);
  EXPECT_NEAR(vqf_u, 1.142, 1e-9);  // the published means the goal names
  EXPECT_NEAR(vqf_d, 2.152, 1e-9);
  const double mean_u = sum[0] / n[0], mean_d = sum[1] / n[1];
  std::printf("mean undisturbed %.3f (VQF %.3f), disturbed %.3f (VQF %.3f)\n", mean_u, vqf_u, mean_d, vqf_d);
  EXPECT_LT(mean_u, vqf_u);
  EXPECT_LT(mean_d, vqf_d);
}

}  // namespace
