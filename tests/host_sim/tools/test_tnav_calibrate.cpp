// End-to-end tests of `tnav calibrate`: CSV files the tool has never seen, written here from an independent
// forward model (tests/calib/synth_session.hpp) or from the real imucal session, checked against the truth or
// against imucal's own Ferraris calibration; bad files must fail with a clear error and a non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/calib/imucal_session.hpp"
#include "tests/calib/synth_session.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {
using tn::calib::test::kG;
using tn::calib::test::kMg;

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout, then stderr
};

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }

RunResult RunTnav(const std::string& args) {
  const tn::test::ToolResult r = tn::test::RunCommand(Tnav() + " calibrate " + args);
  return {r.exit_code, r.out + r.err};
}

using tn::test::TempPath;

using tn::test::JsonNumbers;

class TnavCalibrate : public testing::Test {
 protected:
  void SetUp() override {
    std::ifstream f(Tnav());
    if (!f) FAIL() << "tnav binary missing at " << Tnav() << " (build the tnav target first)";
  }
};

TEST_F(TnavCalibrate, SyntheticAccelSessionRecoversTruthWithin3StdErrors) {
  const tn::calib::test::TruthSensor truth = tn::calib::test::MakeAccel();
  const std::string path = TempPath("accel.csv");
  {
    std::ofstream o(path);
    o << "pose,x,y,z,ref_x,ref_y,ref_z\n";
    std::mt19937 rng(17);
    std::normal_distribution<double> nd(0.0, 5.0 * kMg);
    int k = 0;
    for (const auto& d : tn::calib::test::ProcedureDirections96()) {
      const bool vise = d.cwiseAbs().maxCoeff() > 0.999;
      for (int s = 0; s < 100; ++s) {
        const Eigen::Vector3d raw = truth.Raw(kG * d + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)), 25.0);
        char line[256];
        std::snprintf(line, sizeof line, "p%d,%.4f,%.4f,%.4f,%g,%g,%g\n", k, raw.x(), raw.y(), raw.z(),
                      vise ? d.x() : 0.0, vise ? d.y() : 0.0, vise ? d.z() : 0.0);
        o << line;
      }
      ++k;
    }
  }
  const RunResult r = RunTnav("accel --input " + path + " --g-mps2 9.80665 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"parameters_determined\": 12"), std::string::npos);
  EXPECT_NE(r.out.find("\"text\": \"good\""), std::string::npos) << r.out.substr(r.out.find("verdict"));
  const auto bias = JsonNumbers(r.out, "bias", 3);
  const auto matrix = JsonNumbers(r.out, "matrix", 9);
  const std::size_t se_pos = r.out.find("\"std_errors\"");
  ASSERT_NE(se_pos, std::string::npos);
  const std::string se_text = r.out.substr(se_pos);
  const auto bias_se = JsonNumbers(se_text, "bias", 3);
  const auto matrix_se = JsonNumbers(se_text, "matrix", 9);
  ASSERT_EQ(bias.size(), 3u);
  ASSERT_EQ(matrix.size(), 9u);
  ASSERT_EQ(bias_se.size(), 3u);
  ASSERT_EQ(matrix_se.size(), 9u);
  const Eigen::Matrix3d a = truth.A();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(bias[i] - truth.bias(i)), 3 * bias_se[i]) << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_LT(std::abs(matrix[3 * i + j] - a(i, j)), 3 * matrix_se[3 * i + j]) << i << j;
  }
}

TEST_F(TnavCalibrate, ImucalSixPosesAtLeastAsGoodAsTheShippedFerrarisCalibration) {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/imucal/annotated_session.csv");
  ASSERT_TRUE(in);
  const std::map<std::string, Eigen::Vector3d> dirs = {
      {"x_p", Eigen::Vector3d::UnitX()}, {"x_a", -Eigen::Vector3d::UnitX()},
      {"y_p", Eigen::Vector3d::UnitY()}, {"y_a", -Eigen::Vector3d::UnitY()},
      {"z_p", Eigen::Vector3d::UnitZ()}, {"z_a", -Eigen::Vector3d::UnitZ()}};
  std::vector<std::pair<std::string, Eigen::Vector3d>> samples;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string part, f;
    std::getline(ss, part, ',');
    std::getline(ss, f, ',');
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      std::getline(ss, f, ',');
      v(i) = std::stod(f);
    }
    if (dirs.count(part)) samples.emplace_back(part, v);
  }
  // Each static pose in 4 chunks of consecutive samples (24 labelled poses with known directions).
  const std::string path = TempPath("imucal.csv");
  {
    std::ofstream o(path);
    o << "pose,x,y,z,ref_x,ref_y,ref_z\n";
    std::map<std::string, int> count, seen;
    for (const auto& s : samples) ++count[s.first];
    for (const auto& s : samples) {
      const int chunk = 4 * seen[s.first]++ / count[s.first];
      const Eigen::Vector3d& d = dirs.at(s.first);
      o << s.first << "#" << chunk << "," << s.second.x() << "," << s.second.y() << "," << s.second.z() << ","
        << d.x() << "," << d.y() << "," << d.z() << "\n";
    }
  }
  const RunResult r = RunTnav("accel --input " + path + " --g-mps2 9.81 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto b = JsonNumbers(r.out, "bias", 3);
  const auto m = JsonNumbers(r.out, "matrix", 9);
  ASSERT_EQ(m.size(), 9u);
  const Eigen::Matrix3d a = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
  // imucal's Ferraris result, from the JSON shipped beside the session.
  std::ifstream rf(TETRANAV_TEST_DATA_DIR "/calib/imucal/reference_ferraris_calibration.json");
  std::stringstream rs;
  rs << rf.rdbuf();
  const auto k = JsonNumbers(rs.str(), "K_a", 9), rr = JsonNumbers(rs.str(), "R_a", 9),
             bb = JsonNumbers(rs.str(), "b_a", 3);
  ASSERT_EQ(k.size(), 9u);
  const Eigen::Matrix3d km = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  const Eigen::Matrix3d rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rr.data());
  const Eigen::Matrix3d ref_a = rm.inverse() * km.inverse();
  double ours = 0, ref = 0;
  for (const auto& s : samples) {
    const Eigen::Vector3d g = 9.81 * dirs.at(s.first);
    ours += (a * (s.second - Eigen::Vector3d(b[0], b[1], b[2])) - g).squaredNorm();
    ref += (ref_a * (s.second - Eigen::Vector3d(bb[0], bb[1], bb[2])) - g).squaredNorm();
  }
  ours = std::sqrt(ours / samples.size());
  ref = std::sqrt(ref / samples.size());
  std::printf("tnav on imucal static poses: vector RMS ours %.5f, ferraris %.5f m/s^2\n", ours, ref);
  EXPECT_LE(ours, ref);
}

// The classic six poses of the imucal session as `tnav calibrate accel` input: every static sample one row,
// labelled with its pose and that pose's known direction (pose,x,y,z,ref_x,ref_y,ref_z).
void WriteImucalSixPoses(const std::string& path) {
  const auto& dirs = tn::calib::test::ImucalPoseDirections();
  std::ofstream o(path);
  o.precision(17);
  o << "pose,x,y,z,ref_x,ref_y,ref_z\n";
  for (const auto& x : tn::calib::test::ReadImucalSession()) {
    if (!dirs.count(x.part)) continue;
    const Eigen::Vector3d& d = dirs.at(x.part);
    o << x.part << "," << x.acc.x() << "," << x.acc.y() << "," << x.acc.z() << "," << d.x() << "," << d.y()
      << "," << d.z() << "\n";
  }
}

// The classic six-position calibration straight from imucal's six poses (one label each, with
// the known direction; the six-pose method): 18 residuals for 12 unknowns is accepted, but with 6 spare
// degrees of freedom it is not GOOD (the rule: GOOD needs at least 2 residuals per unknown).
TEST_F(TnavCalibrate, ImucalClassicSixPosesAreAcceptedButNotGood) {
  const std::string path = TempPath("imucal6.csv");
  WriteImucalSixPoses(path);
  const RunResult r = RunTnav("accel --input " + path + " --g-mps2 9.81 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"poses\": 6}"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"parameters_determined\": 12"), std::string::npos);
  EXPECT_NE(r.out.find("\"residuals\": 18, \"unknowns\": 12, \"good_needs_residuals\": 24"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\"text\": \"usable with warnings\""), std::string::npos);
  EXPECT_NE(r.out.find("few spare degrees of freedom: 18 residuals for 12 unknowns (GOOD needs at least 24)"),
            std::string::npos);
  // Against imucal's Ferraris result (same six poses): bias within 10 counts, scale within 0.5%.
  std::ifstream rf(TETRANAV_TEST_DATA_DIR "/calib/imucal/reference_ferraris_calibration.json");
  std::stringstream rs;
  rs << rf.rdbuf();
  const auto k = JsonNumbers(rs.str(), "K_a", 9), bb = JsonNumbers(rs.str(), "b_a", 3);
  const auto b = JsonNumbers(r.out, "bias", 3), m = JsonNumbers(r.out, "matrix", 9);
  ASSERT_EQ(k.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    std::printf("imucal six poses: bias %d %.3f (Ferraris %.3f), scale %.7f (Ferraris %.7f)\n", i, b[i],
                bb[i], m[4 * i], 1.0 / k[4 * i]);
    EXPECT_NEAR(b[i], bb[i], 10.0) << i;
    EXPECT_NEAR(m[4 * i], 1.0 / k[4 * i], 0.005 / k[4 * i]) << i;
  }
  // Five poses (15 residuals, 12 unknowns) are still determined; four (12 residuals) are not.
  std::ifstream src(path);
  std::string all((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
  std::string four, line;
  std::stringstream ss(all);
  while (std::getline(ss, line))
    if (line.rfind("y_a", 0) != 0 && line.rfind("z_a", 0) != 0) four += line + "\n";
  const std::string p4 = TempPath("imucal4.csv");
  std::ofstream(p4) << four;
  const RunResult r4 = RunTnav("accel --input " + p4 + " --g-mps2 9.81");
  EXPECT_EQ(r4.exit_code, 1) << r4.out;
  EXPECT_NE(r4.out.find("only 4 poses"), std::string::npos) << r4.out;
}

// The classic six poses by the six-pose (Ferraris) method, which `tnav calibrate` chooses for them: on the
// poses themselves (each pose's mean, read here from annotated_session.csv) the calibrated magnitude within
// 0.5 mg of g and the direction within 1 degree of the pose's, the level of imucal's own Ferraris result (its
// file gives 0.15 mg and 0.72 deg); least squares on the same six poses misses the magnitude by 3.9 mg.
TEST_F(TnavCalibrate, ImucalSixPosesBySixPoseMethodReachTheReferenceOnThePoses) {
  const std::string path = TempPath("imucal6.csv");
  WriteImucalSixPoses(path);
  // Pose means, from the session file.
  std::map<std::string, std::pair<Eigen::Vector3d, int>> sums;
  for (const auto& x : tn::calib::test::ReadImucalSession()) {
    if (x.part.find("_rot") != std::string::npos) continue;
    auto& e = sums.emplace(x.part, std::make_pair(Eigen::Vector3d::Zero().eval(), 0)).first->second;
    e.first += x.acc;
    ++e.second;
  }
  ASSERT_EQ(sums.size(), 6u);
  const auto& dirs = tn::calib::test::ImucalPoseDirections();
  // Worst magnitude error (mg) and direction error (deg) over the six pose means.
  auto errors = [&](const Eigen::Matrix3d& m, const Eigen::Vector3d& b) {
    std::pair<double, double> e{0.0, 0.0};
    for (const auto& [label, sum] : sums) {
      const Eigen::Vector3d a = m * (sum.first / sum.second - b);
      e.first = std::max(e.first, std::abs(a.norm() - 9.81) / 9.81 * 1e3);
      e.second =
          std::max(e.second, std::acos(std::min(1.0, a.normalized().dot(dirs.at(label)))) * 180.0 / M_PI);
    }
    return e;
  };
  auto model_of = [](const std::string& json, Eigen::Matrix3d* m, Eigen::Vector3d* b) {
    const auto bv = JsonNumbers(json, "bias", 3), mv = JsonNumbers(json, "matrix", 9);
    ASSERT_EQ(bv.size(), 3u);
    ASSERT_EQ(mv.size(), 9u);
    *m = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mv.data());
    *b = Eigen::Vector3d(bv[0], bv[1], bv[2]);
  };
  // imucal's result file: its figures on these poses.
  const tn::calib::test::ImucalFerraris ref = tn::calib::test::ReadImucalFerraris();
  ASSERT_TRUE(ref.ok);
  const Eigen::Matrix3d& ref_m = ref.matrix;
  const Eigen::Vector3d& ref_b = ref.bias;
  const auto ref_e = errors(ref_m, ref_b);

  const RunResult r = RunTnav("accel --input " + path + " --g-mps2 9.81 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"method\": \"six-pose (Ferraris"), std::string::npos) << r.out;
  Eigen::Matrix3d m;
  Eigen::Vector3d b;
  model_of(r.out, &m, &b);
  const auto e = errors(m, b);
  std::printf(
      "imucal six poses, worst on the poses: six-pose %.3f mg %.3f deg, imucal Ferraris %.3f mg %.3f deg\n",
      e.first, e.second, ref_e.first, ref_e.second);
  EXPECT_LE(e.first, 0.5);
  EXPECT_LE(e.second, 1.0);
  EXPECT_LE(e.first, ref_e.first + 0.01);
  EXPECT_LE(e.second, ref_e.second + 0.01);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b(i), ref_b(i), 1e-6) << i;  // imucal's b_a, to the report's digits
  EXPECT_LT((m - ref_m).norm(), 1e-9 * ref_m.norm());
  // The text report says which method it used.
  const RunResult t = RunTnav("accel --input " + path + " --g-mps2 9.81");
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("method            six-pose (Ferraris"), std::string::npos) << t.out;

  // Least squares on the same six poses (the fit before the six-pose method): the magnitude misses.
  const RunResult l = RunTnav("accel --input " + path + " --g-mps2 9.81 --json --method least-squares");
  ASSERT_EQ(l.exit_code, 0) << l.out;
  EXPECT_NE(l.out.find("\"method\": \"least squares\""), std::string::npos);
  model_of(l.out, &m, &b);
  const auto le = errors(m, b);
  std::printf("least squares on the poses: %.3f mg %.3f deg\n", le.first, le.second);
  EXPECT_GT(le.first, 3.0);

  // --method six-pose on a set that is not the six poses: refused (exit 1); an unknown method: exit 2.
  std::ifstream src(path);
  std::string five, line;
  while (std::getline(src, line))
    if (line.rfind("z_a", 0) != 0) five += line + "\n";
  const std::string p5 = TempPath("imucal5.csv");
  std::ofstream(p5) << five;
  const RunResult r5 = RunTnav("accel --input " + p5 + " --g-mps2 9.81 --method six-pose");
  EXPECT_EQ(r5.exit_code, 1);
  EXPECT_NE(r5.out.find("--method six-pose needs exactly six poses"), std::string::npos) << r5.out;
  const RunResult a5 = RunTnav("accel --input " + p5 + " --g-mps2 9.81");  // auto: least squares
  EXPECT_EQ(a5.exit_code, 0) << a5.out;
  EXPECT_NE(a5.out.find("method            least squares"), std::string::npos) << a5.out;
  EXPECT_EQ(RunTnav("accel --input " + path + " --method ferraris").exit_code, 2);
}

TEST_F(TnavCalibrate, GyroTurntableCsv) {
  tn::calib::test::TruthSensor truth;
  truth.t_raw_from_body = 235.0 * Eigen::Matrix3d::Identity();
  truth.t_raw_from_body(0, 1) = 3.0;
  truth.bias = Eigen::Vector3d(2050, 2030, 2070);
  const std::string path = TempPath("gyro.csv");
  {
    std::ofstream o(path);
    o << "pose,x,y,z,rate_radps,axis_x,axis_y,axis_z\n";
    int k = 0;
    for (double rate : {0.0, 0.1, 1.0, 5.0, 12.0, -0.1, -1.0, -5.0, -12.0}) {
      for (int ax = 0; ax < 3; ++ax) {
        Eigen::Vector3d u = Eigen::Vector3d::Zero();
        u(ax) = 1;
        const Eigen::Vector3d raw = truth.Raw(rate * u, 25);
        o << "g" << k << "," << raw.x() + 0.01 * (k % 3) << "," << raw.y() - 0.01 * (k % 2) << "," << raw.z()
          << "," << rate << "," << u.x() << "," << u.y() << "," << u.z() << "\n";
        ++k;
      }
    }
  }
  const RunResult r = RunTnav("gyro --input " + path + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto b = JsonNumbers(r.out, "bias", 3);
  ASSERT_EQ(b.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], truth.bias(i), 0.05);
  EXPECT_NE(r.out.find("\"unit\": \"rad/s\""), std::string::npos);
}

// Still poses alone (rate_radps 0, no axis columns): the bias, the per-axis mean of the poses, within 3 of
// its standard errors of the generated truth; the matrix is reported as not estimated. With rotation segments
// as well the full fit runs (GyroTurntableCsv).
TEST_F(TnavCalibrate, GyroStillPosesGiveTheBiasAlone) {
  const Eigen::Vector3d bias(0.021, -0.0134, 0.0068);  // rad/s
  const double sigma = 0.004;                          // rad/s per sample per axis
  std::mt19937 rng(23);
  std::normal_distribution<double> nd(0.0, sigma);
  const std::string path = TempPath("gyro_still.csv");
  {
    std::ofstream o(path);
    o.precision(12);
    o << "pose,x,y,z,rate_radps\n";
    for (int k = 0; k < 10; ++k)
      for (int s = 0; s < 150; ++s)
        o << "p" << k << "," << bias.x() + nd(rng) << "," << bias.y() + nd(rng) << "," << bias.z() + nd(rng)
          << ",0\n";
  }
  const RunResult r = RunTnav("gyro --input " + path + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto b = JsonNumbers(r.out, "bias", 3);
  std::size_t at = r.out.find("\"std_errors\"");
  const auto se = JsonNumbers(r.out, "bias", 3, &at);
  const auto m = JsonNumbers(r.out, "matrix", 9);
  ASSERT_EQ(b.size(), 3u);
  ASSERT_EQ(se.size(), 3u);
  ASSERT_EQ(m.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(se[i], 0.0);
    EXPECT_NEAR(b[i], bias(i), 3.0 * se[i]) << "axis " << i;
  }
  for (int i = 0; i < 9; ++i) EXPECT_EQ(m[i], i % 4 == 0 ? 1.0 : 0.0);
  EXPECT_NE(r.out.find("\"estimated\": \"bias only\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"text\": \"good\""), std::string::npos) << r.out;
  const RunResult t = RunTnav("gyro --input " + path);
  EXPECT_EQ(t.exit_code, 0) << t.out;
  EXPECT_NE(t.out.find("not estimated"), std::string::npos) << t.out;
  // A rate without an axis is still refused, naming the columns.
  const std::string bad = TempPath("gyro_rate_no_axis.csv");
  std::ofstream(bad) << "pose,x,y,z,rate_radps\np0,0,0,0,0\np1,1,0,0,1\n";
  const RunResult e = RunTnav("gyro --input " + bad);
  EXPECT_EQ(e.exit_code, 1) << e.out;
  EXPECT_NE(e.out.find("axis_x,axis_y,axis_z"), std::string::npos) << e.out;
}

// Real still poses: the gyro readings of the six static poses of the shared imucal session (tests/data/calib/
// imucal, MIT) give the bias imucal's own Ferraris calibration found on them
// (reference_ferraris_calibration.json b_g, the mean of every static sample), within 3 standard errors and
// 0.02 counts (the poses are weighted equally here, by sample count there).
TEST_F(TnavCalibrate, GyroBiasFromTheImucalStillPosesMatchesImucal) {
  const std::string path = TempPath("imucal_gyro_still.csv");
  {
    std::ofstream o(path);
    o.precision(10);
    o << "pose,x,y,z,rate_radps\n";
    for (const auto& s : tn::calib::test::ReadImucalSession()) {
      if (s.part.find("_rot") != std::string::npos) continue;
      o << s.part << "," << s.gyr.x() << "," << s.gyr.y() << "," << s.gyr.z() << ",0\n";
    }
  }
  const std::vector<double> ref = JsonNumbers(
      tn::test::ReadWholeFile(TETRANAV_TEST_DATA_DIR "/calib/imucal/reference_ferraris_calibration.json"),
      "b_g", 3);
  ASSERT_EQ(ref.size(), 3u);
  const RunResult r = RunTnav("gyro --input " + path + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto b = JsonNumbers(r.out, "bias", 3);
  std::size_t at = r.out.find("\"std_errors\"");
  const auto se = JsonNumbers(r.out, "bias", 3, &at);
  ASSERT_EQ(se.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b[i], ref[i], 3 * se[i]) << "axis " << i;
    EXPECT_NEAR(b[i], ref[i], 0.02) << "axis " << i;
  }
  EXPECT_NE(r.out.find("\"estimated\": \"bias only\""), std::string::npos) << r.out;
}

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string SphereRows(int n, bool coplanar) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    const double zc = coplanar ? 0.0 : 1.0 - (2.0 * i + 1.0) / n;
    const double rr = std::sqrt(1 - zc * zc), a = 2.399963 * i;
    char b[128];
    std::snprintf(b, sizeof b, "%.3f,%.3f,%.3f\n", 100 + 1000 * rr * std::cos(a), 1000 * rr * std::sin(a),
                  1000 * zc);
    s += b;
  }
  return s;
}

TEST_F(TnavCalibrate, BadFilesGiveClearErrorsAndNonZeroExit) {
  struct Case {
    const char* name;
    std::string text;
    std::string args;
    int code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"nocol.csv", "x,y\n1,2\n", "accel", 1, "missing column 'z'"},
      {"nan.csv", "x,y,z\n" + SphereRows(20, false) + "1,nan,3\n", "accel", 1, "not a finite number"},
      {"few.csv", "x,y,z\n" + SphereRows(8, false), "accel", 1,
       "only 8 poses: too few poses (the residuals must outnumber the unknowns)"},
      // A duplicate header column is named as such (before: "one plane", the two x columns
      // read the same cells); a lone ref_x is an error (before: silently ignored).
      {"dup.csv", "x,y,x\n" + SphereRows(20, false), "accel", 1,
       "duplicate column 'x' in the header (columns 1 and 3)"},
      {"lone_ref.csv", "x,y,z,ref_x\n1,2,3,1\n", "accel", 1, "columns ref_x,ref_y,ref_z go together"},
      {"empty_name.csv", "x,y,z,\n1,2,3,4\n", "accel", 1, "header column 4 has no name"},
      {"plane.csv", "x,y,z\n" + SphereRows(40, true), "accel", 1, "one plane"},
      {"ok_mag.csv", "x,y,z\n" + SphereRows(40, false), "mag", 2, "--field-nt"},
      {"ok_acc.csv", "x,y,z\n" + SphereRows(40, false), "accel --g-mps2 -3", 2, "--g-mps2"},
  };
  for (const Case& c : cases) {
    const std::string path = TempPath(c.name);
    WriteFile(path, c.text);
    const RunResult r = RunTnav(c.args + " --input " + path);
    EXPECT_EQ(r.exit_code, c.code) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find("tnav calibrate: error: "), std::string::npos) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.name << ": " << r.out;
  }
  EXPECT_EQ(RunTnav("accel").exit_code, 2);
  EXPECT_EQ(RunTnav("--help").exit_code, 0);
  // A clean sphere works and reports a good verdict.
  const std::string ok = TempPath("ok_acc.csv");
  const RunResult r = RunTnav("accel --input " + ok + " --lat-deg 45 --alt-m 100 --json");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("WGS84 normal gravity"), std::string::npos);
}

// A full stdout (text or JSON) is an error with a message, not exit 0.
TEST_F(TnavCalibrate, FullStdoutIsAnErrorWithAMessage) {
  const std::string ok = TempPath("full.csv");
  WriteFile(ok, "x,y,z\n" + SphereRows(40, false));
  for (const char* extra : {"", " --json"}) {
    const tn::test::ToolResult r =
        tn::test::RunCommand(Tnav() + " calibrate accel --input " + ok + extra + " > /dev/full");
    EXPECT_NE(r.exit_code, 0) << extra;
    EXPECT_NE(r.err.find("cannot write the report to stdout"), std::string::npos) << extra << ": " << r.err;
  }
  EXPECT_NE(tn::test::RunCommand(Tnav() + " calibrate --help > /dev/full").exit_code, 0);
}

}  // namespace
