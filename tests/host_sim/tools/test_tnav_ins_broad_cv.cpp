// `tnav ins broad-cv DIR` (host_sim/tools/tnav_ins_broad_cv.cpp), called as a function: the leave-one-out
// choice on a score matrix worked out by hand, the per-point score against the tool's own run and BROAD
// scorer (`tnav ins --imu-format broad` then `tnav ins score --broad`, through the written .nav file) on the
// excerpt of trial 02, argument and input errors, and (skipped when ../shared is absent) the reduced grid on
// the nine shared trials against VQF's published group means.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "host_sim/tools/tnav_ins_broad.hpp"
#include "host_sim/tools/tnav_ins_broad_cv.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/host_sim/tools/call_subcommand.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::JsonNumbers;
using tn::test::ReadWholeFile;
using tn::test::TempPath;

const std::string kExcerpt = std::string(TETRANAV_TEST_DATA_DIR) + "/imu/broad_02_excerpt.csv";
const std::string kBroadDir = std::string(TETRANAV_SOURCE_DIR) + "/../shared/data/imu/broad";

using tn::test::Call;
using tn::test::CallResult;

// Five trials (three undisturbed, two disturbed), three grid points; the training error is the mean of the
// two group means. Worked by hand:
//   all trials: undisturbed means 1.0, 1.0333, 0.9333; disturbed 2.0, 1.8, 2.05 -> 1.5, 1.4167, 1.4917: 1.
//   without A: undisturbed (B, C) 1.0, 1.15, 0.8 -> 1.5, 1.475, 1.425: point 2, A scores 1.2 there.
//   without B: (A, C) 1.0, 1.1, 1.05 -> 1.5, 1.45, 1.55: point 1, B scores 0.9.
//   without C: (A, B) 1.0, 0.85, 0.95 -> 1.5, 1.325, 1.5: point 1, C scores 1.4.
//   without D: disturbed (E) 2.0, 2.1, 1.6 -> 1.5, 1.5667, 1.2667: point 2, D scores 2.5.
//   without E: disturbed (D) 2.0, 1.5, 2.5 -> 1.5, 1.2667, 1.7167: point 1, E scores 2.1.
TEST(TnavInsBroadCv, LeaveOneOutByHand) {
  const std::vector<std::vector<double>> score = {
      {1.0, 0.8, 1.2}, {1.0, 0.9, 0.7}, {1.0, 1.4, 0.9}, {2.0, 1.5, 2.5}, {2.0, 2.1, 1.6}};
  const std::vector<bool> disturbed = {false, false, false, true, true};
  const tn::host::BroadLoo r = tn::host::BroadLeaveOneOut(score, disturbed);
  EXPECT_EQ(r.chosen_all, 1);
  ASSERT_EQ(r.chosen.size(), 5u);
  const int chosen[5] = {2, 1, 1, 2, 1};
  const double held_out[5] = {1.2, 0.9, 1.4, 2.5, 2.1};
  for (int t = 0; t < 5; ++t) {
    EXPECT_EQ(r.chosen[static_cast<std::size_t>(t)], chosen[t]) << "trial " << t;
    EXPECT_DOUBLE_EQ(r.held_out[static_cast<std::size_t>(t)], held_out[t]) << "trial " << t;
  }
}

// The excerpt as two trials, one per group: the defaults' score of each equals the one the tool's run and
// BROAD scorer give through the .nav file (rounded to 1e-6 deg there), and with both trials equal the
// held-out figure is the chosen point's own score.
TEST(TnavInsBroadCv, ExcerptMatchesTheRunAndTheScorer) {
  const std::string dir = TempPath("cv_excerpt");
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(kExcerpt, dir + "/02_undisturbed_excerpt.csv");
  std::filesystem::copy_file(kExcerpt, dir + "/90_disturbed_copy.csv");
  std::filesystem::copy_file(kExcerpt, dir + "/notes.txt");  // not a .csv: not a trial
  const CallResult cv = Call(tn::host::RunInsBroadCv, {"broad-cv", dir, "--grid", "axes", "--json"});
  ASSERT_EQ(cv.rc, 0) << cv.err;
  const std::string nav = TempPath("cv_excerpt.nav");
  const CallResult run =
      Call(tn::host::RunInsBroad, {"ins", "--imu", kExcerpt, "--imu-format", "broad", "--out", nav});
  ASSERT_EQ(run.rc, 0) << run.err;
  const CallResult s = Call(tn::host::RunInsScoreBroad, {"score", nav, kExcerpt, "--broad", "--json"});
  ASSERT_EQ(s.rc, 0) << s.err;
  const double scorer = JsonNumbers(s.out, "total_rms_deg", 1).at(0);
  std::size_t pos = 0;
  for (int t = 0; t < 2; ++t) {
    const double d = JsonNumbers(cv.out, "default_total_deg", 1, &pos).at(0);
    const double chosen = JsonNumbers(cv.out, "chosen_total_deg", 1, &pos).at(0);
    const double held = JsonNumbers(cv.out, "held_out_total_deg", 1, &pos).at(0);
    EXPECT_NEAR(d, scorer, 1e-3) << cv.out;
    EXPECT_NEAR(held, chosen, 1e-9) << cv.out;
    EXPECT_LE(chosen, d + 1e-9) << cv.out;
  }
  EXPECT_NE(cv.out.find("\"group\": \"disturbed\""), std::string::npos) << cv.out;
  EXPECT_EQ(cv.out.find("notes"), std::string::npos) << cv.out;
}

TEST(TnavInsBroadCv, Errors) {
  const std::string one = TempPath("cv_one");
  std::filesystem::create_directories(one);
  std::filesystem::copy_file(kExcerpt, one + "/02_undisturbed_excerpt.csv");
  const std::string bad = TempPath("cv_bad");
  std::filesystem::create_directories(bad);
  std::filesystem::copy_file(kExcerpt, bad + "/02_undisturbed_excerpt.csv");
  {
    std::FILE* f = std::fopen((bad + "/03_undisturbed_broken.csv").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("t_s,gyr_x_radps\n0.0,1\n", f);
    std::fclose(f);
  }
  struct Case {
    std::vector<std::string> args;
    int rc;
    const char* msg;
  };
  const Case cases[] = {
      {{"broad-cv"}, 2, "needs DIR"},
      {{"broad-cv", one, "--grid", "huge"}, 2, "full or axes"},
      {{"broad-cv", one, "--grid"}, 2, "--grid needs"},
      {{"broad-cv", one, "--frobnicate"}, 2, "unknown option"},
      {{"broad-cv", one, one}, 2, "unexpected argument"},
      {{"broad-cv", TempPath("cv_missing")}, 1, "not a directory"},
      {{"broad-cv", one, "--grid", "axes"}, 1, "at least two"},
      {{"broad-cv", bad, "--grid", "axes"}, 1, "03_undisturbed_broken.csv line 1"},
  };
  for (const Case& c : cases) {
    const CallResult r = Call(tn::host::RunInsBroadCv, c.args);
    EXPECT_EQ(r.rc, c.rc) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.msg), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// The reduced grid (the defaults and each value varied alone) on the nine shared trials: the held-out group
// means below VQF's published ones (peer_results.json), and the defaults are the choice over all trials.
TEST(TnavInsBroadCv, SharedTrialsReducedGridHeldOutBelowVqf) {
  const std::string peers = ReadWholeFile(kBroadDir + "/peer_results.json");
  if (peers.empty()) GTEST_SKIP() << "no " << kBroadDir << "/peer_results.json (shared BROAD data absent)";
  const CallResult cv = Call(tn::host::RunInsBroadCv, {"broad-cv", kBroadDir, "--grid", "axes", "--json"});
  ASSERT_EQ(cv.rc, 0) << cv.err;
  std::size_t pu = peers.find("\"undisturbed\"");
  std::size_t pd = peers.find("\"disturbed\"");
  const double vqf_u = JsonNumbers(peers, "vqf_9d_total_deg", 1, &pu).at(0);
  const double vqf_d = JsonNumbers(peers, "vqf_9d_total_deg", 1, &pd).at(0);
  std::size_t gu = cv.out.find("\"groups\"");
  ASSERT_NE(gu, std::string::npos) << cv.out;
  std::size_t gd = cv.out.find("\"disturbed\": {", gu);
  const double held_u = JsonNumbers(cv.out, "held_out_total_deg", 1, &gu).at(0);
  const double held_d = JsonNumbers(cv.out, "held_out_total_deg", 1, &gd).at(0);
  std::printf("held out: undisturbed %.3f (VQF %.3f), disturbed %.3f (VQF %.3f)\n", held_u, vqf_u, held_d,
              vqf_d);
  EXPECT_LT(held_u, vqf_u);
  EXPECT_LT(held_d, vqf_d);
  EXPECT_NE(cv.out.find("\"chosen_is_default\": true"), std::string::npos) << cv.out;
}

}  // namespace
