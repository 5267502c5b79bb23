// tnav calibrate array --self: self-calibration of an accelerometer + gyro array without a turntable. On a
// generated session (tests/calib/array_selfcal_session.hpp: the MIMU4444 layout with generated errors,
// streamed to a CSV as a user records it) the tool's JSON returns every accelerometer bias, gyro bias and
// position within 3 of its own standard errors of the truth; on an excerpt of the real MIMU4444 experiment 1
// (tests/data/array, MIT) the positions come out within 0.6 mm of the board's published layout and the gyro
// biases within 3 standard errors of the rest biases found over the experiment's whole still phase; bad input
// is refused with one error line, exit 1 or 2 and nothing on stdout.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tests/calib/array_selfcal_session.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using namespace tn::calib::test;  // NOLINT: the generated session
using tn::test::JsonNumbers;
using tn::test::TempPath;

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }
tn::test::ToolResult RunSelf(const std::string& args) {
  return tn::test::RunCommand(Tnav() + " calibrate array --self " + args);
}
std::string Data(const std::string& f) { return std::string(TETRANAV_TEST_DATA_DIR) + "/array/" + f; }

// The array description of the generated chips (nominal positions and mountings, a gyro at each).
std::string WriteDescription(const std::vector<Chip>& chip) {
  const std::string path = TempPath("self_array.csv");
  std::ofstream o(path);
  o << "x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33,has_gyro\n";
  for (const Chip& c : chip) {
    o << c.r0_m.x() << "," << c.r0_m.y() << "," << c.r0_m.z();
    for (int k = 0; k < 9; ++k) o << "," << c.c_array_from_chip(k / 3, k % 3);
    o << ",1\n";
  }
  return path;
}

// 20 still poses of 40 samples, then 1,500 samples of the closed-form motion.
std::string WriteSession(const std::vector<Chip>& chip, std::mt19937& rng, int n_poses, bool motion) {
  const std::string path = TempPath("self_session.csv");
  std::ofstream o(path);
  o.precision(10);
  o << "t_s,pose";
  for (const char* k : {"a", "g"})
    for (int i = 1; i <= kN; ++i)
      for (const char* ax : {"x", "y", "z"}) o << "," << k << i << ax << (k[0] == 'a' ? "_mps2" : "_radps");
  o << "\n";
  std::normal_distribution<double> na(0, kAccNoise), ng(0, kGyroNoise), u(0, 1);
  auto row = [&](double t, const std::string& label, const Eigen::Vector3d& ac, const Eigen::Vector3d& w,
                 const Eigen::Matrix3d& W) {
    o << t << "," << label;
    for (const Chip& c : chip) {
      const Eigen::Vector3d a = c.ta * (ac + W * c.r_m) + c.ba;
      o << "," << a.x() + na(rng) << "," << a.y() + na(rng) << "," << a.z() + na(rng);
    }
    for (const Chip& c : chip) {
      const Eigen::Vector3d g = c.tg * w + c.bg;
      o << "," << g.x() + ng(rng) << "," << g.y() + ng(rng) << "," << g.z() + ng(rng);
    }
    o << "\n";
  };
  double t = 0;
  for (int k = 0; k < n_poses; ++k) {
    const Eigen::Vector3d f = kG * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    for (int j = 0; j < 40; ++j, t += kDt_s)
      row(t, "p" + std::to_string(k), f, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero());
  }
  for (int j = 0; motion && j < 1500; ++j, t += kDt_s) {
    const double tm = j * kDt_s;
    row(t, "", Ac(tm), Omega(tm), Skew(Alpha(tm)) + Skew(Omega(tm)) * Skew(Omega(tm)));
  }
  return path;
}

TEST(TnavCalibrateArraySelf, GeneratedSessionRecoversBiasesAndPositionsWithinThreeStandardErrors) {
  std::mt19937 rng(11);
  const std::vector<Chip> chip = MakeChips(rng);
  const std::string desc = WriteDescription(chip);
  const std::string session = WriteSession(chip, rng, 20, true);
  const auto r = RunSelf("--input " + session + " --positions " + desc + " --g-mps2 9.8183 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::size_t at = r.out.find("\"sensors\"");
  int checked = 0, outside = 0;
  for (int s = 0; s < kN; ++s) {  // accelerometers
    const auto b = JsonNumbers(r.out, "bias", 3, &at);
    const auto sb = JsonNumbers(r.out, "bias", 3, &at);  // inside std_errors
    ASSERT_EQ(sb.size(), 3u);
    for (int i = 0; i < 3; ++i, ++checked) outside += std::abs(b[i] - chip[s].ba(i)) > 3 * sb[i] ? 1 : 0;
  }
  at = r.out.find("\"gyros\"");
  for (int s = 0; s < kN; ++s) {
    const auto b = JsonNumbers(r.out, "bias", 3, &at);
    const auto sb = JsonNumbers(r.out, "bias", 3, &at);
    ASSERT_EQ(sb.size(), 3u);
    for (int i = 0; i < 3; ++i, ++checked) outside += std::abs(b[i] - chip[s].bg(i)) > 3 * sb[i] ? 1 : 0;
  }
  at = r.out.find("\"positions\"");
  for (int s = 0; s < kN; ++s) {
    const auto p = JsonNumbers(r.out, "position_m", 3, &at);
    const auto sp = JsonNumbers(r.out, "std_m", 3, &at);
    ASSERT_EQ(sp.size(), 3u);
    for (int i = 0; i < 3; ++i, ++checked) {
      outside += std::abs(p[i] - chip[s].r_m(i)) > 3 * sp[i] ? 1 : 0;
      EXPECT_LT(sp[i], 2e-5);
    }
  }
  EXPECT_EQ(checked, 72);
  EXPECT_LE(outside, 1) << r.out;  // 0.2 of 72 expected beyond 3 sigma
  EXPECT_NE(r.out.find("\"text\": \"good\""), std::string::npos) << r.out;
  const auto t = RunSelf("--input " + session + " --positions " + desc + " --g-mps2 9.8183");
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("verdict            good"), std::string::npos) << t.out;
}

// --accel-motion: the accelerometers fitted to the still poses and the motion together; the biases within 3
// of the joint fit's standard errors, the motion residual at the generated noise, the positions refitted.
TEST(TnavCalibrateArraySelf, AccelMotionJointFitRecoversTheBiasesAndLeavesTheNoise) {
  std::mt19937 rng(12);
  const std::vector<Chip> chip = MakeChips(rng);
  const std::string desc = WriteDescription(chip);
  const std::string session = WriteSession(chip, rng, 20, true);
  const auto r =
      RunSelf("--input " + session + " --positions " + desc + " --g-mps2 9.8183 --accel-motion --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("\"accel_motion\": true"), std::string::npos) << r.out;
  std::size_t at = r.out.find("\"accel_motion_passes\"");
  ASSERT_NE(at, std::string::npos);
  const int passes = std::atoi(r.out.c_str() + at + 22);
  EXPECT_GE(passes, 3);
  EXPECT_LT(passes, 20);
  at = r.out.find("\"sensors\"");
  int outside = 0;
  for (int s = 0; s < kN; ++s) {
    const auto b = JsonNumbers(r.out, "bias", 3, &at);
    const auto m = JsonNumbers(r.out, "motion_residual_rms", 3, &at);
    const auto sb = JsonNumbers(r.out, "bias", 3, &at);  // inside std_errors
    ASSERT_EQ(sb.size(), 3u);
    ASSERT_EQ(m.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      outside += std::abs(b[i] - chip[s].ba(i)) > 3 * sb[i] ? 1 : 0;
      EXPECT_LT(m[i], 1.15 * kAccNoise) << s;
      EXPECT_GT(m[i], 0.85 * kAccNoise) << s;
    }
  }
  EXPECT_LE(outside, 1) << r.out;  // 0.06 of 24 expected beyond 3 sigma
  EXPECT_NE(r.out.find("\"text\": \"good\""), std::string::npos) << r.out;
  const auto bad = tn::test::RunCommand(Tnav() + " calibrate array --input " + session + " --accel-motion");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--accel-motion goes with --self"), std::string::npos) << bad.err;
}

TEST(TnavCalibrateArraySelf, BadInputIsRefusedAndNothingIsWritten) {
  std::mt19937 rng(12);
  const std::vector<Chip> chip = MakeChips(rng);
  const std::string desc = WriteDescription(chip);
  struct Case {
    std::string args;
    int exit;
    const char* says;
  };
  const std::string few = TempPath("self_few.csv");
  std::rename(WriteSession(chip, rng, 6, true).c_str(), few.c_str());
  const std::string still = TempPath("self_still.csv");
  std::rename(WriteSession(chip, rng, 20, false).c_str(), still.c_str());
  const std::string nan = TempPath("self_nan.csv");
  {
    std::ifstream in(WriteSession(chip, rng, 20, true));
    std::ofstream o(nan);
    std::string line;
    for (int k = 0; std::getline(in, line); ++k) {
      if (k == 300) line.replace(line.find(',', line.find(',') + 1) + 1, 3, "nan");
      o << line << "\n";
    }
  }
  const std::vector<Case> cases = {
      {"--input " + few + " --positions " + desc, 1, "only 6 still poses"},
      {"--input " + still + " --positions " + desc, 1, "needs the motion"},
      {"--input " + nan + " --positions " + desc, 1, "not a finite number"},
      {"--input " + few + " --positions " + desc + " --saturation-radps -1", 2, "--saturation-radps"},
      {"--positions " + desc, 2, "--input"},
      {"--input " + few + " --positions " + Data("mimu4444_positions_m.csv") + " --cube-side-m 0.1", 2,
       "not both"},
  };
  for (const Case& c : cases) {
    const auto r = RunSelf(c.args);
    EXPECT_EQ(r.exit_code, c.exit) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << "\n" << r.out;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

// Real data: every still pose's first six samples and 4.8 s of the hand rotation of the MIMU4444's
// experiment 1 (tests/data/array/README.md).
TEST(TnavCalibrateArraySelf, Mimu4444ExcerptGivesThePublishedLayoutAndTheRestBiases) {
  const auto r = RunSelf("--input " + Data("mimu4444_exp1_selfcal_excerpt.csv") + " --positions " +
                         Data("mimu4444_array.csv") +
                         " --g-mps2 9.8183 --saturation-mps2 156 --saturation-radps 34.8 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  // The board (README of the data): +-9.45 mm in x and y, +1 mm top (IMUs 0, 2, 4, 6), -1 mm bottom.
  std::size_t at = r.out.find("\"positions\"");
  for (int s = 0; s < 8; ++s) {
    const auto p = JsonNumbers(r.out, "position_m", 3, &at);
    ASSERT_EQ(p.size(), 3u);
    const Eigen::Vector3d board(s < 4 ? -0.00945 : 0.00945, (s / 2) % 2 ? -0.00945 : 0.00945,
                                s % 2 ? -0.001 : 0.001);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], board(i), 0.0006) << "IMU " << s << " axis " << i;
  }
  // Rest biases over the whole still phase of experiment 1 (segments.json gyro_bias_board_radps, board
  // frame; a bottom chip reads R b), rad/s.
  const double board_bias[8][3] = {{-0.02554, -0.00532, -0.00319}, {0.00319, 0.00213, 0.00213},
                                   {-0.03406, -0.02235, 0.01383},  {0.01383, -0.03193, -0.02873},
                                   {-0.01383, -0.00426, -0.00213}, {-0.01383, -0.03086, 0.0},
                                   {-0.01703, -0.03299, -0.00745}, {0.00958, -0.00106, -0.01809}};
  at = r.out.find("\"gyros\"");
  for (int s = 0; s < 8; ++s) {
    const auto b = JsonNumbers(r.out, "bias", 3, &at);
    const auto sb = JsonNumbers(r.out, "bias", 3, &at);
    ASSERT_EQ(sb.size(), 3u);
    Eigen::Vector3d chip(board_bias[s][0], board_bias[s][1], board_bias[s][2]);
    if (s % 2) chip = Bottom() * chip;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], chip(i), 3 * sb[i]) << "IMU " << s << " axis " << i;
  }
}

}  // namespace
