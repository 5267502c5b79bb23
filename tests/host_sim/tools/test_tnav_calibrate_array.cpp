// End-to-end test of `tnav calibrate array`: a synthetic array session
// written here from an independent forward model (rigid-body specific force f_i = a_o + alpha x r_i +
// omega x (omega x r_i) at the TRUE sensor positions, nominal cube + up to 0.5 mm errors, seen through each
// sensor's 1 degree misalignment, scale/cross-axis errors and bias, 5 mg white noise per sample), calibrated
// by the tool from still poses and uniform rotations at known rates; the tool's JSON (per-sensor models and
// P) then decodes fresh motions with the library decoder within noise. Bad files give a clear error and a
// non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "math/accel_array.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

constexpr int kN = 4;
constexpr double kG = 9.80665;
constexpr double kMg = kG / 1000.0;
constexpr double kNoise = 5.0 * kMg;
constexpr double kPi = 3.14159265358979323846;

using RunResult = tn::test::ToolResult;
using tn::test::TempPath;

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }
RunResult RunTnav(const std::string& args) { return tn::test::RunCommand(Tnav() + " calibrate " + args); }

using tn::test::JsonNumbers;

// Truth of the assembly (independent of calib/ and math/).
struct Truth {
  std::array<Eigen::Vector3d, kN> r_nominal_m, r_true_m;
  std::array<Eigen::Matrix3d, kN> t_raw_from_body;  // scale, cross-axis coupling and misalignment
  std::array<Eigen::Vector3d, kN> bias_raw;
};

Truth MakeTruth() {
  Truth t;
  const double s = 0.05;  // 100 mm cube, alternate corners (tnav decode's --cube-side-m layout)
  t.r_nominal_m = {Eigen::Vector3d(-s, -s, s), Eigen::Vector3d(s, s, s), Eigen::Vector3d(s, -s, -s),
                   Eigen::Vector3d(-s, s, -s)};
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < kN; ++i) {
    t.r_true_m[i] = t.r_nominal_m[i] + 0.0005 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
    for (int a = 0; a < 3; ++a) {
      k(a, a) = 1.0 + 0.05 * u(rng);  // scale error up to 5%
      for (int b = 0; b < 3; ++b)
        if (a != b) k(a, b) = 0.02 * u(rng);  // cross-axis coupling up to 2%
    }
    const Eigen::Vector3d axis = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    const Eigen::Matrix3d mis = Eigen::AngleAxisd(kPi / 180.0, axis).toRotationMatrix();  // 1 degree
    t.t_raw_from_body[i] = k * mis.transpose();
    t.bias_raw[i] = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));  // up to 0.5 m/s^2 (~50 mg)
  }
  return t;
}

std::array<Eigen::Vector3d, kN> BodyForces(const Truth& t, const Eigen::Vector3d& a_o,
                                           const Eigen::Vector3d& alpha, const Eigen::Vector3d& w) {
  std::array<Eigen::Vector3d, kN> f;
  for (int i = 0; i < kN; ++i) f[i] = a_o + alpha.cross(t.r_true_m[i]) + w.cross(w.cross(t.r_true_m[i]));
  return f;
}

class TnavCalibrateArray : public testing::Test {
 protected:
  void SetUp() override {
    std::ifstream f(Tnav());
    if (!f) FAIL() << "tnav binary missing at " << Tnav() << " (build the tnav target first)";
  }
};

// Writes the session: 26 still poses (faces, edges and corners of a cube: the direction of the specific
// force, "up", in body axes; ref_x..z given for the 6 face poses as from a vise), 60 samples each, then
// turntable rotations (axis vertical, so gravity lies along the axis) about +-x, +-y, +-z and four diagonals
// at 3 and 6 rad/s, 100 samples each. With `mount` (C_array_from_sensor per sensor) each sensor is physically
// turned: it reads C^T of what the aligned sensor would, noise and errors included (the same random stream,
// so the two sessions differ by the turn only).
void WriteSession(const Truth& t, const std::string& path, std::mt19937* rng,
                  const std::array<Eigen::Matrix3d, kN>* mount = nullptr) {
  std::normal_distribution<double> nd(0.0, kNoise);
  std::ofstream o(path);
  o << "t_s,pose,rate_radps,axis_x,axis_y,axis_z,ref_x,ref_y,ref_z";
  for (int i = 1; i <= kN; ++i) o << ",a" << i << "x_mps2,a" << i << "y_mps2,a" << i << "z_mps2";
  o << "\n";
  o.precision(10);
  double time_s = 0.0;
  auto emit = [&](const std::string& label, double rate, const Eigen::Vector3d& axis,
                  const Eigen::Vector3d* ref, const std::array<Eigen::Vector3d, kN>& f, int samples) {
    for (int s = 0; s < samples; ++s) {
      o << time_s << "," << label << "," << rate << "," << axis.x() << "," << axis.y() << "," << axis.z();
      if (ref != nullptr) {
        o << "," << ref->x() << "," << ref->y() << "," << ref->z();
      } else {
        o << ",,,";
      }
      for (int i = 0; i < kN; ++i) {
        const Eigen::Vector3d noisy = f[i] + Eigen::Vector3d(nd(*rng), nd(*rng), nd(*rng));
        Eigen::Vector3d raw = t.t_raw_from_body[i] * noisy + t.bias_raw[i];
        if (mount != nullptr) raw = (*mount)[i].transpose() * raw;
        o << "," << raw.x() << "," << raw.y() << "," << raw.z();
      }
      o << "\n";
      time_s += 0.005;
    }
  };
  int k = 0;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const Eigen::Vector3d up = Eigen::Vector3d(x, y, z).normalized();
        const bool face = std::abs(x) + std::abs(y) + std::abs(z) == 1;
        const std::array<Eigen::Vector3d, kN> f =
            BodyForces(t, kG * up, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
        emit("still" + std::to_string(k++), 0.0, Eigen::Vector3d::UnitZ(), face ? &up : nullptr, f, 60);
      }
    }
  }
  const std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(),
                                             -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(),
                                             -Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(),
                                             -Eigen::Vector3d::UnitZ(),
                                             Eigen::Vector3d(1, 1, 1).normalized(),
                                             Eigen::Vector3d(1, -1, 1).normalized(),
                                             Eigen::Vector3d(-1, 1, 1).normalized(),
                                             Eigen::Vector3d(1, 1, -1).normalized()};
  k = 0;
  for (const auto& ax : axes) {
    for (double rate : {3.0, -6.0}) {
      const std::array<Eigen::Vector3d, kN> f = BodyForces(t, kG * ax, Eigen::Vector3d::Zero(), rate * ax);
      emit("rot" + std::to_string(k++), rate, ax, nullptr, f, 100);
    }
  }
}

TEST_F(TnavCalibrateArray, CalibratedArrayDecodesFreshMotionsWithinNoise) {
  const Truth t = MakeTruth();
  std::mt19937 rng(99);
  const std::string path = TempPath("session.csv");
  WriteSession(t, path, &rng);
  const RunResult r = RunTnav("array --input " + path + " --cube-side-m 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\"usable\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"n_still_poses\": 26"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"n_rotation_poses\": 20"), std::string::npos) << r.out;

  // Per-sensor models: calibrated = matrix (raw - bias) must undo the truth: matrix ~ T^-1, bias ~ b.
  std::array<Eigen::Matrix3d, kN> m;
  std::array<Eigen::Vector3d, kN> b;
  std::size_t pos = r.out.find("\"sensors\":");
  ASSERT_NE(pos, std::string::npos);
  for (int i = 0; i < kN; ++i) {
    const auto bv = JsonNumbers(r.out, "bias", 3, &pos);
    const auto mv = JsonNumbers(r.out, "matrix", 9, &pos);
    ASSERT_EQ(bv.size(), 3u);
    ASSERT_EQ(mv.size(), 9u);
    b[i] = Eigen::Vector3d(bv[0], bv[1], bv[2]);
    for (int k = 0; k < 9; ++k) m[i](k / 3, k % 3) = mv[k];
    const auto pd = JsonNumbers(r.out, "parameters_determined", 1, &pos);
    ASSERT_EQ(pd.size(), 1u);
    EXPECT_EQ(pd[0], 12.0) << "sensor " << i + 1;
    // 5 mg noise averaged over 26 x 60 samples: a few 0.1 mg; 1 mg (0.0098 m/s^2) and 1e-3 are generous
    // bounds.
    EXPECT_LT((b[i] - t.bias_raw[i]).norm(), 0.01) << "sensor " << i + 1;
    EXPECT_LT((m[i] * t.t_raw_from_body[i] - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-3)
        << "sensor " << i + 1;
  }
  std::size_t ppos = r.out.find("\"P\":");
  ASSERT_NE(ppos, std::string::npos);
  const auto pv = JsonNumbers(r.out, "P", 3 * kN, &ppos);
  ASSERT_EQ(pv.size(), static_cast<std::size_t>(3 * kN));
  Eigen::Matrix<double, kN, 3> p_cal;
  for (int k = 0; k < 3 * kN; ++k) p_cal(k / 3, k % 3) = pv[k];

  auto calibrated = tn::math::AccelArrayDecoder<double, kN>::FromPseudoInverse(t.r_nominal_m, p_cal);
  ASSERT_TRUE(calibrated.ok());
  auto nominal = tn::math::AccelArrayDecoder<double, kN>::Create(t.r_nominal_m);
  auto ideal = tn::math::AccelArrayDecoder<double, kN>::Create(t.r_true_m);  // noise-only reference
  ASSERT_TRUE(nominal.ok() && ideal.ok());
  Eigen::Vector3d c_true = Eigen::Vector3d::Zero();
  for (const auto& rt : t.r_true_m) c_true += rt / kN;

  // Fresh motions: rates up to 6 rad/s, angular accelerations up to 20 rad/s^2, specific force up to 2 g.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> nd(0.0, kNoise);
  double e_cal_alpha = 0, e_ideal_alpha = 0, e_nom_alpha = 0, e_cal_w = 0, e_ideal_w = 0, e_cal_a = 0,
         e_ideal_a = 0;
  const int n_fresh = 400;
  for (int k = 0; k < n_fresh; ++k) {
    const Eigen::Vector3d w = 6.0 / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d alpha = 20.0 / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d a_o = 2.0 * kG / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const auto f = BodyForces(t, a_o, alpha, w);
    std::array<Eigen::Vector3d, kN> body_cal, body_ideal;
    for (int i = 0; i < kN; ++i) {
      const Eigen::Vector3d fn = f[i] + Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
      body_ideal[i] = fn;
      const Eigen::Vector3d raw = t.t_raw_from_body[i] * fn + t.bias_raw[i];
      body_cal[i] = m[i] * (raw - b[i]);
    }
    const Eigen::Vector3d a_c_true = a_o + alpha.cross(c_true) + w.cross(w.cross(c_true));
    calibrated.value().Reset(w);
    ideal.value().Reset(w);
    nominal.value().Reset(w);
    const auto mc = calibrated.value().Decode(body_cal, 0.0);
    const auto mi = ideal.value().Decode(body_ideal, 0.0);
    const auto mn = nominal.value().Decode(body_cal, 0.0);
    ASSERT_TRUE(mc.ok() && mi.ok() && mn.ok());
    e_cal_alpha += (mc->alpha_radps2 - alpha).squaredNorm();
    e_ideal_alpha += (mi->alpha_radps2 - alpha).squaredNorm();
    e_nom_alpha += (mn->alpha_radps2 - alpha).squaredNorm();
    e_cal_w += (mc->omega_abs_radps - w.cwiseAbs()).squaredNorm();
    e_ideal_w += (mi->omega_abs_radps - w.cwiseAbs()).squaredNorm();
    e_cal_a += (mc->a_c_mps2 - a_c_true).squaredNorm();
    e_ideal_a += (mi->a_c_mps2 - a_c_true).squaredNorm();
  }
  auto rms = [&](double s) { return std::sqrt(s / n_fresh); };
  std::printf(
      "tool-calibrated array: alpha RMS %.4f (noise-only %.4f, nominal P %.4f) rad/s^2, |omega| RMS %.4f "
      "(noise-only %.4f) rad/s, a_c RMS %.5f (noise-only %.5f) m/s^2\n",
      rms(e_cal_alpha), rms(e_ideal_alpha), rms(e_nom_alpha), rms(e_cal_w), rms(e_ideal_w), rms(e_cal_a),
      rms(e_ideal_a));
  EXPECT_LT(rms(e_cal_alpha), 1.2 * rms(e_ideal_alpha));
  EXPECT_LT(rms(e_cal_w), 1.2 * rms(e_ideal_w));
  EXPECT_LT(rms(e_cal_a), 1.2 * rms(e_ideal_a) + 0.5 * kMg);
  EXPECT_LT(rms(e_cal_alpha), rms(e_nom_alpha));
}

// Writes a minimal header + rows file.
void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream o(path);
  o << text;
}

// Still poses only, with an all-zero rate_radps column and no axis columns: each sensor's model from the
// still poses (its bias within 3 standard errors of the generated truth) and the nominal P, said to be not
// estimated.
TEST_F(TnavCalibrateArray, StillOnlySessionCalibratesTheSensorsAndKeepsTheNominalP) {
  const Truth t = MakeTruth();
  std::mt19937 rng(7);
  const std::string full = TempPath("session_full.csv");
  WriteSession(t, full, &rng);
  // Keep the still rows (pose "still*") and drop the axis columns (3..5 after t_s,pose,rate_radps).
  const std::string path = TempPath("session_still.csv");
  {
    std::ifstream in(full);
    std::ofstream o(path);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::size_t start = 0;
      for (std::size_t c; (c = line.find(',', start)) != std::string::npos; start = c + 1)
        cells.push_back(line.substr(start, c - start));
      cells.push_back(line.substr(start));
      if (!header && cells[1].rfind("still", 0) != 0) continue;
      header = false;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (c >= 3 && c <= 5) continue;
        o << (c ? "," : "") << cells[c];
      }
      o << "\n";
    }
  }
  const RunResult r = RunTnav("array --input " + path + " --cube-side-m 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\"usable\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"n_rotation_poses\": 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"P_estimated\": false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("P not estimated"), std::string::npos) << r.out;
  std::size_t pos = r.out.find("\"sensors\":");
  ASSERT_NE(pos, std::string::npos);
  for (int i = 0; i < kN; ++i) {
    const auto bv = JsonNumbers(r.out, "bias", 3, &pos);
    const auto se = JsonNumbers(r.out, "bias", 3, &pos);  // std_errors.bias follows the matrix
    ASSERT_EQ(bv.size(), 3u);
    ASSERT_EQ(se.size(), 3u);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(se[a], 0.0);
      EXPECT_NEAR(bv[a], t.bias_raw[i](a), 3.0 * se[a]) << "sensor " << i + 1 << " axis " << a;
    }
  }
  // P is the nominal layout's.
  std::size_t ppos = r.out.find("\"P\":");
  std::size_t npos = r.out.find("\"P_nominal\":");
  const auto p = JsonNumbers(r.out, "P", 3 * kN, &ppos);
  const auto pn = JsonNumbers(r.out, "P_nominal", 3 * kN, &npos);
  ASSERT_EQ(p.size(), pn.size());
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(p[k], pn[k]);
  // Text report says the same.
  const RunResult txt = RunTnav("array --input " + path + " --cube-side-m 0.1");
  EXPECT_EQ(txt.exit_code, 0) << txt.out << txt.err;
  EXPECT_NE(txt.out.find("not estimated"), std::string::npos) << txt.out;
}

TEST_F(TnavCalibrateArray, BadInputGivesClearErrorAndNonZeroExit) {
  const Truth t = MakeTruth();
  std::mt19937 rng(5);
  const std::string good = TempPath("good.csv");
  WriteSession(t, good, &rng);

  // Only 3 sensors in the header.
  WriteFile(TempPath("three.csv"),
            "t_s,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,"
            "a3z_mps2\n0,1,2,3,4,5,6,7,8,9\n");
  RunResult r = RunTnav("array --input " + TempPath("three.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("tnav calibrate: error: header needs"), std::string::npos) << r.err;

  // A NaN reading: copy the good file and poison one cell.
  {
    std::ifstream in(good);
    std::ofstream o(TempPath("nan.csv"));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      if (n++ == 5) line = line.substr(0, line.rfind(',')) + ",nan";
      o << line << "\n";
    }
  }
  r = RunTnav("array --input " + TempPath("nan.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;

  // Two rotations are too few for P (none is fine: StillOnlySessionCalibratesTheSensorsAndKeepsTheNominalP).
  {
    std::ifstream in(good);
    std::ofstream o(TempPath("two_rotations.csv"));
    std::string line;
    while (std::getline(in, line))
      if (line.find(",rot") == std::string::npos || line.find(",rot0,") != std::string::npos ||
          line.find(",rot1,") != std::string::npos)
        o << line << "\n";
  }
  r = RunTnav("array --input " + TempPath("two_rotations.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("only 2 rotation poses"), std::string::npos) << r.err;

  // Rotations about one axis only: P not determined.
  {
    std::ifstream in(good);
    std::ofstream o(TempPath("one_axis.csv"));
    std::string line;
    while (std::getline(in, line)) {
      const bool rot = line.find(",rot") != std::string::npos;
      const bool keep = !rot || line.find(",rot0,") != std::string::npos ||
                        line.find(",rot1,") != std::string::npos ||
                        line.find(",rot2,") != std::string::npos || line.find(",rot3,") != std::string::npos;
      // rot0..rot3 are about +-x only.
      if (keep) o << line << "\n";
    }
  }
  r = RunTnav("array --input " + TempPath("one_axis.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("do not determine P"), std::string::npos) << r.err;

  // Fewer than 9 still poses.
  {
    std::ifstream in(good);
    std::ofstream o(TempPath("few.csv"));
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t at = line.find(",still");
      if (at != std::string::npos && std::atoi(line.c_str() + at + 6) >= 5) continue;
      o << line << "\n";
    }
  }
  r = RunTnav("array --input " + TempPath("few.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("still poses"), std::string::npos) << r.err;

  // A pose label whose rate changes.
  {
    std::ifstream in(good);
    std::ofstream o(TempPath("mixed.csv"));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      if (n++ == 3) {  // third data row of still0: give it a rate
        const std::size_t a = line.find(",still0,");
        line = line.substr(0, a) + ",still0,1.5" + line.substr(line.find(',', a + 8));
      }
      o << line << "\n";
    }
  }
  r = RunTnav("array --input " + TempPath("mixed.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("changes its rate"), std::string::npos) << r.err;

  // Arguments.
  r = RunTnav("array --input " + good + " --cube-side-m 0.1 --positions " + good);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("either --cube-side-m or --positions"), std::string::npos) << r.err;
  r = RunTnav("array --input " + good + " --bogus");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTnav("array");
  EXPECT_EQ(r.exit_code, 2);
  r = RunTnav("array --input " + TempPath("does_not_exist.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST_F(TnavCalibrateArray, PositionsFileGivesTheSameCalibrationAsTheCube) {
  const Truth t = MakeTruth();
  std::mt19937 rng(11);
  const std::string path = TempPath("session_pos.csv");
  WriteSession(t, path, &rng);
  WriteFile(TempPath("pos.csv"),
            "x_m,y_m,z_m\n-0.05,-0.05,0.05\n0.05,0.05,0.05\n0.05,-0.05,-0.05\n-0.05,0.05,-0.05\n");
  const RunResult a = RunTnav("array --input " + path + " --json");
  const RunResult b = RunTnav("array --input " + path + " --positions " + TempPath("pos.csv") + " --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  std::size_t pa = a.out.find("\"P\":"), pb = b.out.find("\"P\":");
  const auto va = JsonNumbers(a.out, "P", 12, &pa), vb = JsonNumbers(b.out, "P", 12, &pb);
  ASSERT_EQ(va.size(), 12u);
  ASSERT_EQ(vb.size(), 12u);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(va[k], vb[k], 1e-9);
  // The layout's nominal P is pinv(R): for the cube, P = R^T / (4 s^2) with s = 0.05 (R R^T = 4 s^2 I).
  std::size_t pn = a.out.find("\"P_nominal\":");
  const auto vn = JsonNumbers(a.out, "P_nominal", 12, &pn);
  ASSERT_EQ(vn.size(), 12u);
  for (int i = 0; i < kN; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(vn[3 * i + c], t.r_nominal_m[i](c) / (4 * 0.05 * 0.05), 1e-9);
}

// GIVEN the same assembly with sensors 2 and 4 mounted upside down (half turns about x and about y) WHEN its
// session is calibrated with a description carrying those rotations THEN P and the rotation residuals equal
// the aligned session's, and each reported model maps the turned sensor's raw axes: matrix = M_aligned C,
// bias = C^T b_aligned (so Apply gives the same body-frame reading).
TEST_F(TnavCalibrateArray, RotatedSensorsWithTheirDescriptionCalibrateAsAligned) {
  const Truth t = MakeTruth();
  std::array<Eigen::Matrix3d, kN> mount;
  for (auto& c : mount) c.setIdentity();
  mount[1] = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  mount[3] = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::mt19937 rng_a(5), rng_b(5);
  WriteSession(t, TempPath("aligned.csv"), &rng_a);
  WriteSession(t, TempPath("turned.csv"), &rng_b, &mount);
  WriteFile(TempPath("turned_pos.csv"),
            "x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n-0.05,-0.05,0.05,0,0,0\n0.05,0.05,0.05,180,0,0\n"
            "0.05,-0.05,-0.05,0,0,0\n-0.05,0.05,-0.05,0,180,0\n");
  const RunResult a = RunTnav("array --input " + TempPath("aligned.csv") + " --json");
  const RunResult b = RunTnav("array --input " + TempPath("turned.csv") + " --positions " +
                              TempPath("turned_pos.csv") + " --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* key : {"P", "rotation_residual_rms_radps2"}) {
    std::size_t pa = 0, pb = 0;
    const int n = std::string(key) == "P" ? 12 : 1;
    const auto va = JsonNumbers(a.out, key, n, &pa), vb = JsonNumbers(b.out, key, n, &pb);
    ASSERT_EQ(va.size(), static_cast<size_t>(n)) << key;
    ASSERT_EQ(vb.size(), static_cast<size_t>(n)) << key;
    for (int k = 0; k < n; ++k) EXPECT_NEAR(va[k], vb[k], 1e-7 * (1.0 + std::fabs(va[k]))) << key << k;
  }
  for (int i = 0; i < kN; ++i) {
    // Each sensor's own object (its "bias" and "matrix" come before the std_errors' keys of the same names).
    std::size_t pa = a.out.find("\"index\": " + std::to_string(i + 1) + ",");
    std::size_t pb = b.out.find("\"index\": " + std::to_string(i + 1) + ",");
    ASSERT_NE(pa, std::string::npos);
    ASSERT_NE(pb, std::string::npos);
    const auto ba = JsonNumbers(a.out, "bias", 3, &pa), ma = JsonNumbers(a.out, "matrix", 9, &pa);
    const auto bb = JsonNumbers(b.out, "bias", 3, &pb), mb = JsonNumbers(b.out, "matrix", 9, &pb);
    ASSERT_EQ(ba.size(), 3u);
    ASSERT_EQ(mb.size(), 9u);
    Eigen::Vector3d bias_a(ba[0], ba[1], ba[2]), bias_b(bb[0], bb[1], bb[2]);
    Eigen::Matrix3d mat_a, mat_b;
    for (int k = 0; k < 9; ++k) mat_a(k / 3, k % 3) = ma[k], mat_b(k / 3, k % 3) = mb[k];
    EXPECT_LT((bias_b - mount[i].transpose() * bias_a).norm(), 1e-7) << i;
    EXPECT_LT((mat_b - mat_a * mount[i]).norm(), 1e-7) << i;
    // And against the truth: the aligned model inverts t_raw_from_body to within the noise (1%).
    EXPECT_LT((mat_b * mount[i].transpose() * t.t_raw_from_body[i] - Eigen::Matrix3d::Identity()).norm(),
              0.01)
        << i;
  }
}

}  // namespace
