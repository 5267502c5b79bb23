// `tnav decode` with an array description (host_sim/tools/array_description.hpp, docs/formats.md "Array
// description"): sensors in any orientation, the geometry check (--check and the refusal of layouts that
// cannot observe what the decoder needs), bad description files, the MIMU4444 board's description in
// tests/data/array and, when ../shared is present, the board's real experiment decoded with it against the
// hand-rotated readings.
//
// The readings come from a closed-form motion (a spin-up about a fixed axis, Rodrigues' formula
// differentiated by hand) and are turned into each sensor's axes here; the hand-rotated decode is the
// reference.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using tn::test::TempPath;

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;
const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";
const std::string kMimuDescription =
    std::string(TETRANAV_SOURCE_DIR) + "/tests/data/array/mimu4444_array.csv";
const std::string kMimuShared = std::string(TETRANAV_SOURCE_DIR) + "/../shared/data/array/mimu4444/";

tn::test::ToolResult Tnav(const std::string& args) { return tn::test::RunCommand(kTnav + " " + args); }

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::vector<std::vector<double>> ParseCsvNumbers(const std::string& text, std::string* header) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Spin-up about a fixed axis u from rest: theta = a t^2 / 2 (see tests/math/test_array_geometry.cpp).
Vec3 SpecificForceBody(const Vec3& u, double a, const Vec3& r, double t) {
  const double th = 0.5 * a * t * t, thd = a * t;
  const Vec3 r_par = u * u.dot(r), r_perp = r - r_par, ur = u.cross(r_perp);
  const Vec3 acc = a * (-std::sin(th) * r_perp + std::cos(th) * ur) -
                   thd * thd * (std::cos(th) * r_perp + std::sin(th) * ur);
  return Eigen::AngleAxisd(th, u).toRotationMatrix().transpose() * (acc - Vec3(0, 0, kG));
}

const std::vector<Vec3> kLayout = {Vec3(0.04, -0.03, 0.02), Vec3(-0.05, 0.01, 0.03), Vec3(0.01, 0.06, -0.02),
                                   Vec3(-0.02, -0.04, -0.05), Vec3(0.03, 0.02, 0.06)};

// Sensors 1 and 3 upside down, sensor 4 turned by roll 30, pitch -20, yaw 110 deg, the others aligned.
std::vector<Mat3> Mountings() {
  std::vector<Mat3> C(kLayout.size(), Mat3::Identity());
  C[1] = Eigen::AngleAxisd(kPi, Vec3::UnitX()).toRotationMatrix();
  C[3] = Eigen::AngleAxisd(kPi, Vec3::UnitY()).toRotationMatrix();
  C[4] =
      (Eigen::AngleAxisd(110 * kPi / 180, Vec3::UnitZ()) * Eigen::AngleAxisd(-20 * kPi / 180, Vec3::UnitY()) *
       Eigen::AngleAxisd(30 * kPi / 180, Vec3::UnitX()))
          .toRotationMatrix();
  return C;
}

// The decode input: body-frame readings, or (with C) each sensor's reading in its own axes, C^T f_body.
void WriteSpin(const std::string& path, const std::vector<Mat3>* C) {
  Vec3 c = Vec3::Zero();
  for (const auto& r : kLayout) c += r / static_cast<double>(kLayout.size());
  std::ofstream o(path);
  o << "t_s";
  for (size_t i = 1; i <= kLayout.size(); ++i)
    o << ",a" << i << "x_mps2,a" << i << "y_mps2,a" << i << "z_mps2";
  o << "\n";
  o.precision(17);
  const Vec3 u = Vec3(0.2, -0.6, 0.77).normalized();
  for (int k = 0; k <= 300; ++k) {
    const double t = k * 0.005;
    o << t;
    for (size_t i = 0; i < kLayout.size(); ++i) {
      Vec3 f = SpecificForceBody(u, 8.0, kLayout[i] - c, t);
      if (C != nullptr) f = (*C)[i].transpose() * f;
      o << "," << f.x() << "," << f.y() << "," << f.z();
    }
    o << "\n";
  }
}

std::string Row(const Vec3& r) {
  std::ostringstream o;
  o.precision(17);
  o << r.x() << "," << r.y() << "," << r.z();
  return o.str();
}

// Every column of every row the same within tol (relative to 1 + |value|), except omega (columns 7..9) while
// the rate is below 0.5 rad/s: there omega is the square root of rounding noise (its square, M, is what is
// linear).
void ExpectSameOutput(const std::string& a, const std::string& b, double tol) {
  std::string ha, hb;
  const auto ra = ParseCsvNumbers(a, &ha), rb = ParseCsvNumbers(b, &hb);
  EXPECT_EQ(ha, hb);
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_FALSE(ra.empty());
  double worst = 0;
  for (size_t k = 0; k < ra.size(); ++k) {
    ASSERT_EQ(ra[k].size(), rb[k].size());
    const bool slow = std::hypot(rb[k][7], rb[k][8], rb[k][9]) < 0.5;
    for (size_t c = 0; c < ra[k].size(); ++c)
      if (!(slow && c >= 7 && c <= 9))
        worst = std::fmax(worst, std::fabs(ra[k][c] - rb[k][c]) / (1.0 + std::fabs(rb[k][c])));
  }
  EXPECT_LT(worst, tol);
}

// GIVEN a five-sensor array with two sensors upside down and one turned, its description with r11..r33 and,
// separately, with roll_deg,pitch_deg,yaw_deg WHEN tnav decode reads the sensors' own readings with it THEN
// the output equals decoding the hand-rotated (body-frame) readings with a positions-only file.
TEST(TnavDecodeGeometry, RotatedDescriptionDecodesAsHandRotatedReadings) {
  const auto C = Mountings();
  WriteSpin(TempPath("body.csv"), nullptr);
  WriteSpin(TempPath("sensor.csv"), &C);
  std::string plain = "x_m,y_m,z_m\n", matrix = "x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33,has_gyro\n",
              euler = "x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n";
  const double euler_deg[5][3] = {{0, 0, 0}, {180, 0, 0}, {0, 0, 0}, {0, 180, 0}, {30, -20, 110}};
  for (size_t i = 0; i < kLayout.size(); ++i) {
    plain += Row(kLayout[i]) + "\n";
    std::ostringstream m;
    m.precision(17);
    m << Row(kLayout[i]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m << "," << C[i](a, b);
    m << ",0\n";
    matrix += m.str();
    std::ostringstream e;
    e << Row(kLayout[i]) << "," << euler_deg[i][0] << "," << euler_deg[i][1] << "," << euler_deg[i][2]
      << "\n";
    euler += e.str();
  }
  WriteFile(TempPath("plain.csv"), plain);
  WriteFile(TempPath("matrix.csv"), matrix);
  WriteFile(TempPath("euler.csv"), euler);
  const auto ref =
      Tnav("decode --flags --input " + TempPath("body.csv") + " --positions " + TempPath("plain.csv"));
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const auto mat =
      Tnav("decode --flags --input " + TempPath("sensor.csv") + " --positions " + TempPath("matrix.csv"));
  ASSERT_EQ(mat.exit_code, 0) << mat.err;
  const auto eul =
      Tnav("decode --flags --input " + TempPath("sensor.csv") + " --positions " + TempPath("euler.csv"));
  ASSERT_EQ(eul.exit_code, 0) << eul.err;
  ExpectSameOutput(mat.out, ref.out, 1e-9);
  ExpectSameOutput(eul.out, ref.out, 1e-9);
  // Single precision, as on the unit: the same within float rounding.
  const auto ref_f =
      Tnav("decode --float --input " + TempPath("body.csv") + " --positions " + TempPath("plain.csv"));
  const auto mat_f =
      Tnav("decode --float --input " + TempPath("sensor.csv") + " --positions " + TempPath("matrix.csv"));
  ASSERT_EQ(mat_f.exit_code, 0) << mat_f.err;
  ExpectSameOutput(mat_f.out, ref_f.out, 2e-4);
  // And the turned readings without their mountings do not decode to the same motion.
  const auto wrong =
      Tnav("decode --input " + TempPath("sensor.csv") + " --positions " + TempPath("plain.csv"));
  ASSERT_EQ(wrong.exit_code, 0) << wrong.err;
  std::string h;
  const auto rw = ParseCsvNumbers(wrong.out, &h), rr = ParseCsvNumbers(ref.out, &h);
  EXPECT_GT(std::fabs(rw.back()[4] - rr.back()[4]) + std::fabs(rw.back()[5] - rr.back()[5]), 0.5);
}

// GIVEN description files with a bad row (a mirror, a non-orthonormal matrix, Euler angles that are fine but
// a has_gyro of 2, a non-number) WHEN decoding or calibrating THEN exit 1 with one error line naming the
// line.
TEST(TnavDecodeGeometry, BadRotationRowsGiveExit1WithTheLineNumber) {
  WriteSpin(TempPath("sensor.csv"), nullptr);
  const std::string head = "x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33\n";
  std::string good_rows[5];
  for (size_t i = 0; i < 5; ++i) good_rows[i] = Row(kLayout[i]) + ",1,0,0,0,1,0,0,0,1\n";
  struct Case {
    std::string name, header, bad_row, expect;
  };
  const std::vector<Case> cases = {
      {"mirror", head, Row(kLayout[2]) + ",1,0,0,0,1,0,0,0,-1\n",
       "positions line 4: r11..r33 is not a proper rotation"},
      {"scaled", head, Row(kLayout[2]) + ",1.01,0,0,0,1,0,0,0,1\n",
       "positions line 4: r11..r33 is not a proper rotation"},
      {"sheared", head, Row(kLayout[2]) + ",1,0.1,0,0,1,0,0,0,1\n",
       "positions line 4: r11..r33 is not a proper rotation"},
      {"text", head, Row(kLayout[2]) + ",1,0,0,0,one,0,0,0,1\n",
       "positions line 4: column 'r22' is not a finite number"},
      {"short", head, Row(kLayout[2]) + ",1,0,0,0,1,0,0,0\n",
       "positions line 4: expected 12 columns, got 11"},
  };
  for (const Case& c : cases) {
    std::string file = c.header;
    for (size_t i = 0; i < 5; ++i) file += i == 2 ? c.bad_row : good_rows[i];
    const std::string path = TempPath("bad_" + c.name + ".csv");
    WriteFile(path, file);
    const auto r = Tnav("decode --input " + TempPath("sensor.csv") + " --positions " + path);
    EXPECT_EQ(r.exit_code, 1) << c.name;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name;
    const auto chk = Tnav("decode --check --positions " + path);
    EXPECT_EQ(chk.exit_code, 1) << c.name;
  }
  // Header errors: part of a matrix, both forms, an unknown column, has_gyro not 0/1.
  const std::vector<std::pair<std::string, std::string>> headers = {
      {"x_m,y_m,z_m,r11,r12\n", "some of r11..r33 but not all nine"},
      {"x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33,roll_deg,pitch_deg,yaw_deg\n", "gives both"},
      {"x_m,y_m,z_m,yaw\n", "unknown column 'yaw'"},
  };
  for (const auto& [h, expect] : headers) {
    WriteFile(TempPath("bad_head.csv"), h);
    const auto r = Tnav("decode --check --positions " + TempPath("bad_head.csv"));
    EXPECT_EQ(r.exit_code, 1) << h;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  }
  std::string gyro = "x_m,y_m,z_m,has_gyro\n";
  for (size_t i = 0; i < 5; ++i) gyro += Row(kLayout[i]) + (i == 3 ? ",2\n" : ",1\n");
  WriteFile(TempPath("bad_gyro.csv"), gyro);
  const auto r =
      Tnav("decode --input " + TempPath("sensor.csv") + " --positions " + TempPath("bad_gyro.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("positions line 5: has_gyro must be 0 or 1"), std::string::npos) << r.err;
  // tnav calibrate array reads the same file the same way.
  std::string file = head;
  for (size_t i = 0; i < 4; ++i) file += i == 1 ? Row(kLayout[i]) + ",0,1,0,1,0,0,0,0,1\n" : good_rows[i];
  WriteFile(TempPath("bad_cal.csv"), file);
  WriteFile(TempPath("session.csv"),
            "t_s,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,"
            "a3z_mps2,a4x_mps2,a4y_mps2,a4z_mps2\n0,0,0,9.8,0,0,9.8,0,0,9.8,0,0,9.8\n");
  const auto cal =
      Tnav("calibrate array --input " + TempPath("session.csv") + " --positions " + TempPath("bad_cal.csv"));
  EXPECT_EQ(cal.exit_code, 1);
  EXPECT_NE(cal.err.find("positions line 3: r11..r33 is not a proper rotation"), std::string::npos)
      << cal.err;
}

// The geometry check from the command line: the cube is observable with equal gains, the MIMU board
// observable with its out-of-plane terms weak, a coplanar layout refused naming the seven terms it cannot
// observe, both by
// --check and when decoding.
TEST(TnavDecodeGeometry, CheckReportsWeakTermsAndRefusesPlanarLayouts) {
  auto r = Tnav("decode --check --cube-side-m 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("alpha_x,7.071,ok"), std::string::npos) << r.out;   // sqrt(50), tests/math by hand
  EXPECT_NE(r.out.find("omega_x^2,8.66,ok"), std::string::npos) << r.out;  // sqrt(75)
  EXPECT_NE(r.out.find("verdict: observable\n"), std::string::npos) << r.out;
  r = Tnav("decode --check --positions " + kMimuDescription);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("alpha_z,26.46,ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alpha_x,177.8,weak"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find("weak (noise gain > 3x the best term): alpha_x, alpha_y, omega_x^2, omega_y^2, omega_z^2, "
                 "omega_x*omega_z, omega_y*omega_z"),
      std::string::npos)
      << r.out;
  WriteFile(TempPath("plane.csv"), "x_m,y_m,z_m\n0,0,0\n0.1,0,0\n0,0.1,0\n0.1,0.1,0\n0.05,0.02,0\n");
  const std::string names =
      "cannot observe alpha_x, alpha_y, omega_x^2, omega_y^2, omega_z^2, omega_x*omega_z, "
      "omega_y*omega_z: the positions are coplanar";
  r = Tnav("decode --check --positions " + TempPath("plane.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("omega_x*omega_y,"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("omega_x*omega_y,inf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alpha_x,inf,unobservable"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  WriteSpin(TempPath("sensor.csv"), nullptr);
  r = Tnav("decode --input " + TempPath("sensor.csv") + " --positions " + TempPath("plane.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = Tnav("decode --check --input " + TempPath("sensor.csv"));
  EXPECT_EQ(r.exit_code, 2);
}

// The MIMU4444 description in tests/data/array, read here by the test's own parser: eight rows, the README's
// positions (x, y = +-9.45 mm, odd rows z = +1 mm top, even rows -1 mm bottom, IMUs 0..7 in order), every
// rotation orthonormal with det +1, the top chips (IMUs 0, 2, 4, 6) aligned (the board frame is theirs) and
// the bottom chips (IMUs 1, 3, 5, 7) C_board_from_chip = R^T for the README's R =
// [[0,-1,0],[-1,0,0],[0,0,-1]] (a bottom chip reads R v for a board-frame v); a gyro at every position; the
// licence beside it.
TEST(TnavDecodeGeometry, MimuDescriptionMatchesTheReadme) {
  std::ifstream in(kMimuDescription);
  ASSERT_TRUE(in) << kMimuDescription;
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "x_m,y_m,z_m,r11,r12,r13,r21,r22,r23,r31,r32,r33,has_gyro");
  Mat3 R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  std::string line;
  int imu = 0;
  std::vector<Vec3> pos;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 13u) << line;
    Mat3 C;
    for (int k = 0; k < 9; ++k) C(k / 3, k % 3) = v[3 + static_cast<size_t>(k)];
    EXPECT_LT((C.transpose() * C - Mat3::Identity()).norm(), 1e-15) << imu;
    EXPECT_NEAR(C.determinant(), 1.0, 1e-15) << imu;
    const bool bottom = imu % 2 == 1;
    EXPECT_EQ(C, bottom ? Mat3(R.transpose()) : Mat3::Identity()) << imu;
    EXPECT_NEAR(std::fabs(v[0]), 0.00945, 1e-12);
    EXPECT_NEAR(std::fabs(v[1]), 0.00945, 1e-12);
    EXPECT_NEAR(v[2], bottom ? -0.001 : 0.001, 1e-12);
    EXPECT_EQ(v[12], 1.0);
    pos.emplace_back(v[0], v[1], v[2]);
    ++imu;
  }
  EXPECT_EQ(imu, 8);
  EXPECT_TRUE(
      std::ifstream(std::string(TETRANAV_SOURCE_DIR) + "/tests/data/array/LICENSE-Carlsson-BCD-MIT").good());
  // Same positions as the shared data's positions_m.csv when it is there.
  std::ifstream shared(kMimuShared + "positions_m.csv");
  if (!shared)
    GTEST_SKIP() << "../shared/data/array/mimu4444 absent: positions checked against the README only";
  std::getline(shared, line);
  for (const Vec3& p : pos) {
    ASSERT_TRUE(static_cast<bool>(std::getline(shared, line)));
    std::istringstream ls(line);
    std::string cell;
    for (int k = 0; k < 3; ++k) {
      std::getline(ls, cell, ',');
      EXPECT_EQ(std::stod(cell), p(k));
    }
  }
}

// The shared MIMU4444 experiment (skips without ../shared): 1,500 samples of the hand-rotated motion, the
// chips' own readings decoded with the description, against the readings rotated by hand (bottom chips: board
// = R^T chip, i.e. x = -chip y, y = -chip x, z = -chip z, done by awk) decoded with the plain positions file.
TEST(TnavDecodeGeometry, MimuExperimentDecodesWithoutHandRotation) {
  const std::string gz = kMimuShared + "exp_1/decoded.csv.gz";
  if (!std::ifstream(gz).good()) GTEST_SKIP() << gz << " absent";
  // decoded.csv columns: t_s, then per IMU i = 0..7: a{i}x,a{i}y,a{i}z (m/s^2), g{i}x,g{i}y,g{i}z: 6 per IMU.
  std::string head = "t_s";
  for (int i = 1; i <= 8; ++i)
    head +=
        ",a" + std::to_string(i) + "x_mps2,a" + std::to_string(i) + "y_mps2,a" + std::to_string(i) + "z_mps2";
  const std::string awk_chip =
      "awk -F, -v OFS=, '{printf \"%s\", $1; for(i=0;i<8;i++){b=2+6*i; printf \",%s,%s,%s\", $b, $(b+1), "
      "$(b+2)} print \"\"}'";
  const std::string awk_board =
      "awk -F, -v OFS=, '{printf \"%s\", $1; for(i=0;i<8;i++){b=2+6*i; if(i%2==1) printf "
      "\",%.17g,%.17g,%.17g\", "
      "-$(b+1), -$b, -$(b+2); else printf \",%s,%s,%s\", $b, $(b+1), $(b+2)} print \"\"}'";
  // The last 1,500 packets (24 s) lie in the hand-rotated phase (about 100 s at the end of each experiment).
  const std::string chip = TempPath("mimu_chip.csv"), board = TempPath("mimu_board.csv");
  WriteFile(chip, head + "\n");
  WriteFile(board, head + "\n");
  ASSERT_EQ(tn::test::RunShell("gzip -dc '" + gz + "' | tail -n 1500 | " + awk_chip + " >> '" + chip + "'")
                .exit_code,
            0);
  ASSERT_EQ(tn::test::RunShell("gzip -dc '" + gz + "' | tail -n 1500 | " + awk_board + " >> '" + board + "'")
                .exit_code,
            0);
  const auto a = Tnav("decode --flags --input " + chip + " --positions " + kMimuDescription);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = Tnav("decode --flags --input " + board + " --positions " + kMimuShared + "positions_m.csv");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  ExpectSameOutput(a.out, b.out, 1e-9);
  std::string h;
  const auto rows = ParseCsvNumbers(a.out, &h);
  EXPECT_EQ(rows.size(), 1500u);
  // It is the fast motion: the decoded rate is well above 500 deg/s on most samples.
  int fast = 0;
  for (const auto& row : rows) fast += std::hypot(row[7], row[8], row[9]) > 500 * kPi / 180 ? 1 : 0;
  EXPECT_GT(fast, 750);
}

}  // namespace
