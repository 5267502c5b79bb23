// End-to-end test of `tnav decode` (host_sim/tools/tnav_decode.cpp) through its CSV interface.
//
// The motions come from a forward model that shares nothing with the decoder's formula: a rigid-body
// trajectory built from Eigen's AngleAxis exponentials (attitude) and a smooth centroid path (position), the
// world position of every sensor point x_i(t) = p(t) + C(t) r_i differentiated twice numerically (8th-order
// central differences), rotated into the body frame and with gravity added. Truth omega and alpha come from
// numerical differentiation of C(t) (omega_body = vee(C^T dC/dt)) and of omega_body itself. No cross
// products, no W = [alpha]x + [omega]x^2 anywhere in this file.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host_sim/tool_run.hpp"

namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

const std::string kTnav = std::string(TETRANAV_BIN_DIR) + "/tnav";

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun Exec(const std::string& args) {
  const tn::test::ToolResult r = tn::test::RunShell(kTnav + " " + args + " 2>&1");
  return {r.exit_code, r.out};
}

fs::path TempDir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("tnav_decode_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// --- Independent trajectory --------------------------------------------------------------------------------
// Attitude C_world_from_body(t) = Rz(a0(t)) Ry(a1(t)) Rx(a2(t)) (Eigen AngleAxis), a_k(t) = A_k (1 - cos(w_k
// t)), so the body starts at rest (zero rate at t = 0) with non-zero angular acceleration. Peak rates up to
// about 720 deg/s. Centroid p(t): smooth, metres.
struct Trajectory {
  double A[3], w[3];
  double pa[3], pw[3];
  Mat3 C(double t) const {
    return (Eigen::AngleAxisd(A[0] * (1 - std::cos(w[0] * t)), Vec3::UnitZ()) *
            Eigen::AngleAxisd(A[1] * (1 - std::cos(w[1] * t)), Vec3::UnitY()) *
            Eigen::AngleAxisd(A[2] * (1 - std::cos(w[2] * t)), Vec3::UnitX()))
        .toRotationMatrix();
  }
  Vec3 p(double t) const {
    return Vec3(pa[0] * std::sin(pw[0] * t), pa[1] * (1 - std::cos(pw[1] * t)),
                pa[2] * std::sin(pw[2] * t) * t);
  }
  Vec3 X(double t, const Vec3& r_body) const { return p(t) + C(t) * r_body; }
};

// 8th-order central differences, step h (coefficients: Fornberg 1988, Table 1).
constexpr double kD1[4] = {4.0 / 5, -1.0 / 5, 4.0 / 105, -1.0 / 280};
constexpr double kD2c = -205.0 / 72;
constexpr double kD2[4] = {8.0 / 5, -1.0 / 5, 8.0 / 315, -1.0 / 560};
constexpr double kH = 2e-3;  // s

template <typename F>
auto D1(const F& f, double t) {
  auto s = ((f(t + kH) - f(t - kH)) * kD1[0]).eval();
  for (int k = 2; k <= 4; ++k) s += (f(t + k * kH) - f(t - k * kH)) * kD1[k - 1];
  return (s / kH).eval();
}
template <typename F>
auto D2(const F& f, double t) {
  auto s = (f(t) * kD2c).eval();
  for (int k = 1; k <= 4; ++k) s += (f(t + k * kH) + f(t - k * kH)) * kD2[k - 1];
  return (s / (kH * kH)).eval();
}

Vec3 OmegaBody(const Trajectory& tr, double t) {
  const Mat3 S = tr.C(t).transpose() * D1([&](double u) { return tr.C(u); }, t);  // = [omega]x
  return Vec3(0.5 * (S(2, 1) - S(1, 2)), 0.5 * (S(0, 2) - S(2, 0)), 0.5 * (S(1, 0) - S(0, 1)));
}

struct Truth {
  double t;
  Vec3 a_c, alpha, omega;
};

const Vec3 kGravityNed(0, 0, 9.80665);  // NED, down; specific force f = a - g

// Writes the input CSV for positions r (body frame, any origin) and returns the truth per sample.
std::vector<Truth> WriteInput(const Trajectory& tr, const std::vector<Vec3>& r, double rate_hz, int samples,
                              const fs::path& file) {
  std::ofstream o(file);
  o << "t_s";
  for (size_t i = 0; i < r.size(); ++i)
    o << ",a" << i + 1 << "x_mps2,a" << i + 1 << "y_mps2,a" << i + 1 << "z_mps2";
  o << "\n";
  o.precision(17);
  Vec3 c = Vec3::Zero();
  for (const Vec3& ri : r) c += ri;
  c /= static_cast<double>(r.size());
  std::vector<Truth> truth;
  for (int k = 0; k < samples; ++k) {
    const double t = k / rate_hz;
    const Mat3 Ct = tr.C(t).transpose();
    o << t;
    for (const Vec3& ri : r) {
      const Vec3 acc_world = D2([&](double u) { return tr.X(u, ri); }, t);
      const Vec3 f_body = Ct * (acc_world - kGravityNed);
      o << "," << f_body.x() << "," << f_body.y() << "," << f_body.z();
    }
    o << "\n";
    Truth tru;
    tru.t = t;
    tru.a_c = Ct * (D2([&](double u) { return tr.X(u, c); }, t) - kGravityNed);
    tru.omega = OmegaBody(tr, t);
    tru.alpha = D1([&](double u) { return OmegaBody(tr, u); }, t);
    truth.push_back(tru);
  }
  return truth;
}

void WritePositions(const std::vector<Vec3>& r, const fs::path& file) {
  std::ofstream o(file);
  o.precision(17);
  o << "x_m,y_m,z_m\n";
  for (const Vec3& p : r) o << p.x() << "," << p.y() << "," << p.z() << "\n";
}

std::vector<std::vector<double>> ReadOutput(const std::string& text, std::string* header) {
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  *header = line;
  std::vector<std::vector<double>> rows;
  while (std::getline(ss, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    rows.push_back(v);
  }
  return rows;
}

const char* kOutHeader =
    "t_s,acx_mps2,acy_mps2,acz_mps2,alphax_radps2,alphay_radps2,alphaz_radps2,omegax_radps,omegay_radps,"
    "omegaz_radps";

Trajectory RandomTrajectory(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Trajectory tr;
  // Peak rate of axis k is A_k w_k, 3..6.5 rad/s; together several hundred deg/s, up to about 720.
  for (int k = 0; k < 3; ++k) {
    tr.w[k] = 1.0 + 4.0 * u(rng);
    tr.A[k] = (3.0 + 3.5 * u(rng)) / tr.w[k] * (u(rng) < 0.5 ? -1 : 1);
    tr.pw[k] = 0.5 + 2.0 * u(rng);
    tr.pa[k] = 0.2 + 2.0 * u(rng);
  }
  return tr;
}

struct Errors {
  double a_c = 0, alpha = 0, omega_weighted = 0 /* omega_ratio */, omega_fast = 0, peak_rate = 0;
};

// e_w: the error budget of W = omega omega^T + ... (rad/s^2). omega's error is then at most about
// e_w / |omega| at rates well above sqrt(e_w), and sqrt(e_w) near zero rate (a square root of the noise):
// omega_ratio = max |d omega| max(|omega|, sqrt(e_w)) / e_w must stay below 1.
Errors Compare(const std::vector<Truth>& truth, const std::string& out, double e_w) {
  std::string header;
  const auto rows = ReadOutput(out, &header);
  EXPECT_EQ(header, kOutHeader);
  EXPECT_EQ(rows.size(), truth.size());
  Errors e;
  for (size_t k = 0; k < std::min(rows.size(), truth.size()); ++k) {
    const auto& v = rows[k];
    EXPECT_EQ(v.size(), 10u);
    if (v.size() != 10u) break;
    EXPECT_NEAR(v[0], truth[k].t, 1e-9);
    const Vec3 a(v[1], v[2], v[3]), al(v[4], v[5], v[6]), w(v[7], v[8], v[9]);
    e.a_c = std::max(e.a_c, (a - truth[k].a_c).norm());
    e.alpha = std::max(e.alpha, (al - truth[k].alpha).norm());
    const double wn = truth[k].omega.norm();
    e.omega_weighted =
        std::max(e.omega_weighted, (w - truth[k].omega).norm() * std::max(wn, std::sqrt(e_w)) / e_w);
    if (wn > 1.0) e.omega_fast = std::max(e.omega_fast, (w - truth[k].omega).norm() / wn);
    e.peak_rate = std::max(e.peak_rate, wn);
  }
  return e;
}

// Error budget (double decode): the 8th-order differences have truncation error ~ (w h)^8 |x| (w <= 5 rad/s:
// ~1e-16 relative) and rounding ~ 1e-16 |x| / h^2 * sum|coef| ~ 1e-9 m/s^2 for |x| ~ 3 m; the CSV carries 17
// digits. Through P (|P| column norm ~ 1 / 0.05 m) that is ~1e-8 rad/s^2 in W; we allow e_w = 1e-7 (alpha
// within 1e-7, omega within e_w / |omega|, or sqrt(e_w) = 3e-4 rad/s near zero rate); the truth rates (one
// and two differentiations of C) are better than 1e-9. a_c sees the rounding without P: 1e-8, allowed 1e-7
// m/s^2.
TEST(TnavDecode, RecoversIndependentRandomMotionsCube100mm) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 3; ++trial) {
    const Trajectory tr = RandomTrajectory(rng);
    const std::vector<Vec3> r = {Vec3(-0.05, -0.05, 0.05), Vec3(0.05, 0.05, 0.05), Vec3(0.05, -0.05, -0.05),
                                 Vec3(-0.05, 0.05, -0.05)};  // the 100 mm cube
    const fs::path in = TempDir() / ("cube_" + std::to_string(trial) + ".csv");
    const auto truth = WriteInput(tr, r, 200.0, 1000, in);
    const ToolRun run = Exec("decode --input " + in.string() + " --cube-side-m 0.1");
    ASSERT_EQ(run.status, 0) << run.out;
    const Errors e = Compare(truth, run.out, 1e-7);
    std::printf(
        "cube trial %d: peak %.0f deg/s; max err a_c %.2g m/s^2, alpha %.2g rad/s^2, "
        "omega ratio %.2g, omega rel (>1 rad/s) %.2g\n",
        trial, e.peak_rate * 180 / M_PI, e.a_c, e.alpha, e.omega_weighted, e.omega_fast);
    EXPECT_GT(e.peak_rate, 6.0);
    EXPECT_LT(e.a_c, 1e-7);
    EXPECT_LT(e.alpha, 1e-7);
    EXPECT_LT(e.omega_weighted, 1.0);
    EXPECT_LT(e.omega_fast, 1e-7);
  }
}

TEST(TnavDecode, RecoversIndependentRandomMotionsArbitraryLayouts) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  for (int n : {4, 6}) {
    const Trajectory tr = RandomTrajectory(rng);
    std::vector<Vec3> r;
    const Vec3 offset(0.3, -0.2, 0.1);  // positions given with an arbitrary origin, not the centroid
    for (int i = 0; i < n; ++i) r.push_back(offset + Vec3(u(rng), u(rng), u(rng)));
    // keep the layout well conditioned (the tool would reject coplanar ones)
    const fs::path in = TempDir() / ("layout_" + std::to_string(n) + ".csv");
    const fs::path pos = TempDir() / ("layout_" + std::to_string(n) + "_pos.csv");
    WritePositions(r, pos);
    const auto truth = WriteInput(tr, r, 250.0, 1000, in);
    const ToolRun run = Exec("decode --input " + in.string() + " --positions " + pos.string());
    ASSERT_EQ(run.status, 0) << run.out;
    const Errors e = Compare(truth, run.out, 1e-6);  // random layouts: |P| up to a few times the cube's
    std::printf("N=%d: peak %.0f deg/s; max err a_c %.2g, alpha %.2g, omega ratio %.2g, omega rel %.2g\n", n,
                e.peak_rate * 180 / M_PI, e.a_c, e.alpha, e.omega_weighted, e.omega_fast);
    EXPECT_LT(e.a_c, 1e-7);
    EXPECT_LT(e.alpha, 1e-6);
    EXPECT_LT(e.omega_weighted, 1.0);
    EXPECT_LT(e.omega_fast, 1e-6);
  }
}

// Single precision as on the target: input rounding of ~1 ulp(|f| ~ 20 m/s^2) = 2e-6 m/s^2 through P
// (|P| ~ 10 1/m) gives ~4e-5 rad/s^2 in W: budget e_w = 1e-4 (alpha within it, omega within e_w / |omega|, or
// 1e-2 rad/s near zero rate); above 1 rad/s that is 1e-4 relative at most (typically 1e-5 and better).
TEST(TnavDecode, FloatModeWithinFloatRounding) {
  std::mt19937 rng(5);
  const Trajectory tr = RandomTrajectory(rng);
  const std::vector<Vec3> r = {Vec3(-0.05, -0.05, 0.05), Vec3(0.05, 0.05, 0.05), Vec3(0.05, -0.05, -0.05),
                               Vec3(-0.05, 0.05, -0.05)};
  const fs::path in = TempDir() / "float.csv";
  const auto truth = WriteInput(tr, r, 200.0, 1000, in);
  const ToolRun run = Exec("decode --float --input " + in.string());
  ASSERT_EQ(run.status, 0) << run.out;
  const Errors e = Compare(truth, run.out, 1e-4);
  std::printf("float: alpha %.2g omega ratio %.2g omega rel (>1 rad/s) %.2g\n", e.alpha, e.omega_weighted,
              e.omega_fast);
  EXPECT_LT(e.alpha, 1e-4);
  EXPECT_LT(e.omega_weighted, 1.0);
  EXPECT_LT(e.omega_fast, 1e-4);
}

// --- Bad input ---------------------------------------------------------------------------------------------
void WriteText(const fs::path& f, const std::string& s) { std::ofstream(f) << s; }

const std::string kHeader4 =
    "t_s,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,a4y_mps2,"
    "a4z_mps2\n";

TEST(TnavDecode, HelpAndBadArguments) {
  ToolRun r = Exec("decode --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("usage: tnav decode"), std::string::npos);
  r = Exec("decode");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("tnav decode: error:"), std::string::npos);
  r = Exec("decode --input x.csv --bogus");
  EXPECT_EQ(r.status, 2);
  r = Exec("decode --input x.csv --cube-side-m -1");
  EXPECT_EQ(r.status, 2);
  r = Exec("decode --input x.csv --cube-side-m 0.1 --positions p.csv");
  EXPECT_EQ(r.status, 2);
}

TEST(TnavDecode, BadDataGivesClearErrors) {
  const fs::path d = TempDir();
  struct Case {
    const char* name;
    std::string content;
    const char* expect;
  };
  const std::string row = "0,0,0,9.81,0,0,9.81,0,0,9.81,0,0,9.81\n";
  const std::vector<Case> cases = {
      {"missing_column",
       "t_s,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,"
       "a4y_mps2\n0,0,0,9.81,0,0,9.81,0,0,9.81,0,0\n",
       "3 columns per sensor"},
      {"wrong_name",
       "t_s,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,"
       "a4y_mps2,a4w_mps2\n" +
           row,
       "expected 'a4z_mps2'"},
      {"nan", kHeader4 + row + "0.005,0,0,9.81,0,nan,9.81,0,0,9.81,0,0,9.81\n", "not a finite number"},
      {"text", kHeader4 + "0,0,0,9.81,0,0,9.81,x,0,9.81,0,0,9.81\n", "not a finite number"},
      {"short_row", kHeader4 + "0,0,0,9.81,0,0,9.81,0,0,9.81,0,0\n", "columns, expected"},
      {"time_back", kHeader4 + row + row, "strictly increasing"},
      {"no_rows", kHeader4, "no samples"},
      {"empty", "", "empty"},
  };
  for (const Case& c : cases) {
    const fs::path f = d / (std::string(c.name) + ".csv");
    WriteText(f, c.content);
    const ToolRun r = Exec("decode --input " + f.string());
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find("tnav decode: error:"), std::string::npos) << c.name;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.name << ": " << r.out;
  }
  const ToolRun missing = Exec("decode --input " + (d / "does_not_exist.csv").string());
  EXPECT_EQ(missing.status, 1);
}

TEST(TnavDecode, CoplanarAndMismatchedPositionsRejected) {
  const fs::path d = TempDir();
  const fs::path in = d / "rest.csv";
  WriteText(in, kHeader4 + "0,0,0,9.81,0,0,9.81,0,0,9.81,0,0,9.81\n");
  const fs::path plane = d / "plane.csv";
  WriteText(plane, "x_m,y_m,z_m\n0,0,0\n0.1,0,0\n0,0.1,0\n0.1,0.1,0\n");
  ToolRun r = Exec("decode --input " + in.string() + " --positions " + plane.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("coplanar"), std::string::npos) << r.out;
  const fs::path three = d / "three.csv";
  WriteText(three, "x_m,y_m,z_m\n0,0,0\n0.1,0,0\n0,0.1,0\n");
  r = Exec("decode --input " + in.string() + " --positions " + three.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("positions file has 3 sensors"), std::string::npos) << r.out;
  const fs::path nanpos = d / "nanpos.csv";
  WriteText(nanpos, "x_m,y_m,z_m\n0,0,0\n0.1,0,0\n0,0.1,0\nnan,0,0.1\n");
  r = Exec("decode --input " + in.string() + " --positions " + nanpos.string());
  EXPECT_EQ(r.status, 1);
}

// --- Sign state and resets -------------------------------------------------------------------------------
// A rotation about body z only, attitude Rz(theta(t)) with theta given in closed form; the readings come, as
// above, from differentiating the sensors' world positions twice (no decoder formula), optional white noise.
struct ZSpin {
  std::function<double(double)> theta;  // rad
  std::function<double(double)> rate;   // d theta / dt, rad/s (the truth omega_z)
};

void WriteZSpin(const ZSpin& z, int samples, double rate_hz, double sigma_mps2, uint64_t seed,
                const std::string& file) {
  const auto r = std::vector<Vec3>{Vec3(-0.05, -0.05, 0.05), Vec3(0.05, 0.05, 0.05), Vec3(0.05, -0.05, -0.05),
                                   Vec3(-0.05, 0.05, -0.05)};  // the 100 mm cube
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_mps2);
  std::ofstream o(file);
  o << kHeader4;
  o.precision(17);
  for (int k = 0; k < samples; ++k) {
    const double t = k / rate_hz;
    const auto C = [&](double u) { return Eigen::AngleAxisd(z.theta(u), Vec3::UnitZ()).toRotationMatrix(); };
    o << t;
    for (const Vec3& ri : r) {
      const Vec3 acc_world = D2([&](double u) { return (C(u) * ri).eval(); }, t);
      const Vec3 f = C(t).transpose() * (acc_world - kGravityNed) + Vec3(noise(rng), noise(rng), noise(rng));
      o << "," << f.x() << "," << f.y() << "," << f.z();
    }
    o << "\n";
  }
}

// Rows of `tnav decode --flags`: t_s and 9 values, then resolvedx,resolvedy,resolvedz,sign_state.
std::vector<std::vector<double>> DecodeFlags(const std::string& args) {
  const ToolRun run = Exec("decode --flags " + args);
  EXPECT_EQ(run.status, 0) << run.out;
  std::string header;
  const auto rows = ReadOutput(run.out, &header);
  EXPECT_EQ(header, std::string(kOutHeader) + ",resolvedx,resolvedy,resolvedz,sign_state");
  for (const auto& row : rows) EXPECT_EQ(row.size(), 14u);
  return rows;
}

// GIVEN the array already turning at -3 rad/s about z when the decoder starts (it assumes rest, so the sign
// is a guess: sign_state 0, nothing flagged), the rate then passing through zero at t = 1 s and 3 s (omega_z
// = -3 cos(pi t / 2)) WHEN --reset-at 1 says it is at rest at 1 s THEN from there the sign is resolved
// (sign_state 1, z flagged) and right; without the reset it stays a guess (no rest lasts rest_time_s).
TEST(TnavDecode, ResetAtForgetsAGuessedSign) {
  const double kW = -3.0, kW_radps2 = 3.14159265358979 / 2.0;
  const ZSpin z{[=](double t) { return kW / kW_radps2 * std::sin(kW_radps2 * t); },
                [=](double t) { return kW * std::cos(kW_radps2 * t); }};
  const std::string in = tn::test::TempPath("zspin.csv");
  WriteZSpin(z, 800, 200.0, 0.0, 1, in);  // 4 s
  const auto plain = DecodeFlags("--input " + in);
  ASSERT_EQ(plain.size(), 800u);
  for (const auto& row : plain) {
    EXPECT_EQ(row[13], 0.0) << "t " << row[0];
    EXPECT_EQ(row[10] + row[11] + row[12], 0.0) << "t " << row[0];
  }
  EXPECT_GT(plain[10][9], 0.0);  // the guess at the start is the wrong sign (the truth is -3 rad/s)
  const auto reset = DecodeFlags("--input " + in + " --reset-at 1");
  ASSERT_EQ(reset.size(), 800u);
  int checked = 0;
  for (const auto& row : reset) {
    const double t = row[0], w = z.rate(t);
    if (t < 1.0 - 1e-9) {
      EXPECT_EQ(row[13], 0.0) << "t " << t;
      continue;
    }
    if (std::fabs(w) < 0.1) continue;  // around the second pass through zero (held or resolved)
    EXPECT_EQ(row[13], 1.0) << "t " << t;
    EXPECT_EQ(row[12], 1.0) << "t " << t;
    EXPECT_NEAR(row[9], w, 1e-5) << "t " << t;  // e_w / |omega| with e_w = 1e-7 (above): 1e-6 at 0.1 rad/s
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

// The case through the tool: 5 mg noise (seeded) on the 100 mm cube, 2 s at rest, then a spin-up to
// 720 deg/s about z (omega_z = W (1 - cos(pi (t - 2) / 1 s)) / 2, then W); --omega-sq-floor 1.04 (3 sigma of
// an entry of omega omega^T, docs/accel_array.md). THEN the fast rows (|omega| > 1.02 rad/s, the floor's
// rate) are flagged resolved with the right sign in >= 95 % of rows, and the rest rows are sign_state 1 (at
// rest) or 2.
TEST(TnavDecode, NoisyRestThenSpinIsResolved) {
  const double kW = 4.0 * 3.14159265358979, kT = 1.0, kPi_ = 3.14159265358979;
  const auto rate = [=](double t) {
    if (t < 2.0) return 0.0;
    if (t < 2.0 + kT) return kW * (1.0 - std::cos(kPi_ * (t - 2.0) / kT)) / 2.0;
    return kW;
  };
  const auto theta = [=](double t) {
    if (t < 2.0) return 0.0;
    if (t < 2.0 + kT) return kW / 2.0 * ((t - 2.0) - kT / kPi_ * std::sin(kPi_ * (t - 2.0) / kT));
    return kW / 2.0 * kT + kW * (t - 2.0 - kT);
  };
  const std::string in = tn::test::TempPath("noisy_spin.csv");
  WriteZSpin(ZSpin{theta, rate}, 800, 200.0, 5e-3 * 9.80665, 23, in);  // 4 s
  const auto rows = DecodeFlags("--input " + in + " --omega-sq-floor 1.04");
  ASSERT_EQ(rows.size(), 800u);
  int fast = 0, good = 0, rest_unknown = 0;
  for (const auto& row : rows) {
    const double w = rate(row[0]);
    if (row[0] < 2.0 && row[13] == 0.0) ++rest_unknown;
    if (std::fabs(w) <= 1.02) continue;
    ++fast;
    if (row[12] == 1.0 && row[13] == 1.0 && row[9] * w > 0) ++good;
  }
  EXPECT_EQ(rest_unknown, 0);
  EXPECT_GT(fast, 300);
  EXPECT_GE(good, 0.95 * fast) << good << " of " << fast;
}

TEST(TnavDecode, ResetAtAndRestTimeArguments) {
  const std::string in = tn::test::TempPath("rest_args.csv");
  WriteText(in, kHeader4 + "0,0,0,9.81,0,0,9.81,0,0,9.81,0,0,9.81\n");
  for (const char* bad : {"--reset-at x", "--reset-at 1,,2", "--reset-at 1,nan", "--reset-at ,",
                          "--rest-time -1", "--rest-time abc"}) {
    const ToolRun r = Exec("decode --input " + in + " " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("tnav decode: error:"), std::string::npos) << bad;
  }
  ToolRun r = Exec("decode --noise-study --reset-at 1");
  EXPECT_EQ(r.status, 2) << r.out;
  r = Exec("decode --input " + in + " --reset-at 0.5,0 --rest-time 0 --flags");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find(",sign_state\n"), std::string::npos) << r.out;
}

}  // namespace

// --- The array filter (--filter)
// ----------------------------------------------------------------------------- Same independent trajectories
// (noise-free readings from the differentiated world positions), decoded by the filter: it starts at rest
// like the trajectories, and its omega follows the truth with the sign of the motion. Its error is the lag of
// the process model (alpha a random walk) with a small --accel-noise: bounded here at 2 % of the rate plus
// 0.02 rad/s.
TEST(TnavDecode, FilterTracksIndependentMotions) {
  std::mt19937 rng(42);
  const std::vector<Vec3> cube = {Vec3(-0.05, -0.05, 0.05), Vec3(0.05, 0.05, 0.05), Vec3(0.05, -0.05, -0.05),
                                  Vec3(-0.05, 0.05, -0.05)};
  for (int trial = 0; trial < 3; ++trial) {
    const Trajectory tr = RandomTrajectory(rng);
    const fs::path in = TempDir() / ("filter_" + std::to_string(trial) + ".csv");
    const auto truth = WriteInput(tr, cube, 200.0, 400, in);
    // One sensor at a time on the first trials, the iterated update on the last.
    const std::string form = trial < 2 ? "" : " --iterations 3";
    const ToolRun run =
        Exec("decode --filter --accel-noise 0.001 --alpha-walk 300" + form + " --input " + in.string());
    ASSERT_EQ(run.status, 0) << run.out;
    std::string header;
    const auto rows = ReadOutput(run.out, &header);
    EXPECT_EQ(header, kOutHeader);
    ASSERT_EQ(rows.size(), truth.size());
    double worst = 0;
    for (size_t k = 0; k < rows.size(); ++k) {
      const Vec3 w(rows[k][7], rows[k][8], rows[k][9]);
      const double err = (w - truth[k].omega).norm() / (0.02 + 0.02 * truth[k].omega.norm());
      worst = std::max(worst, err);
    }
    EXPECT_LT(worst, 1.0) << "trial " << trial;
  }
}

// --gyros: a planar eight-sensor layout (the MIMU4444 board's, +-9.45 mm, +-1 mm) with a gyro at each
// position reading the truth rate; the filter's omega then follows the gyros to 1e-3 rad/s.
TEST(TnavDecode, FilterFusesGyroColumns) {
  std::mt19937 rng(7);
  const Trajectory tr = RandomTrajectory(rng);
  std::vector<Vec3> board;
  for (int i = 0; i < 8; ++i)
    board.emplace_back((i & 4) ? 0.00945 : -0.00945, (i & 2) ? -0.00945 : 0.00945, (i & 1) ? -0.001 : 0.001);
  const fs::path acc = TempDir() / "filter_gyros_acc.csv";
  const auto truth = WriteInput(tr, board, 62.5, 150, acc);
  // Append the gyro columns (the truth rate at every position) to each row.
  std::ifstream src(acc);
  const fs::path in = TempDir() / "filter_gyros.csv";
  std::ofstream dst(in);
  dst.precision(17);
  std::string line;
  std::getline(src, line);
  dst << line;
  for (int i = 1; i <= 8; ++i) dst << ",g" << i << "x_radps,g" << i << "y_radps,g" << i << "z_radps";
  dst << "\n";
  for (const Truth& t : truth) {
    std::getline(src, line);
    dst << line;
    for (int i = 0; i < 8; ++i) dst << "," << t.omega.x() << "," << t.omega.y() << "," << t.omega.z();
    dst << "\n";
  }
  dst.close();
  WritePositions(board, TempDir() / "filter_board.csv");
  const std::string pos = (TempDir() / "filter_board.csv").string();
  ToolRun run =
      Exec("decode --filter --gyros --gyro-noise 0.001 --input " + in.string() + " --positions " + pos);
  ASSERT_EQ(run.status, 0) << run.out;
  std::string header;
  const auto rows = ReadOutput(run.out, &header);
  ASSERT_EQ(rows.size(), truth.size());
  double worst = 0;
  for (size_t k = 0; k < rows.size(); ++k)
    worst = std::max(worst, (Vec3(rows[k][7], rows[k][8], rows[k][9]) - truth[k].omega).norm());
  EXPECT_LT(worst, 1e-3);
  // --gyros without --filter is an argument error; gyro columns without --gyros, or --gyros on a file without
  // them, are column errors.
  run = Exec("decode --gyros --input " + in.string() + " --positions " + pos);
  EXPECT_EQ(run.status, 2) << run.out;
  run = Exec("decode --filter --input " + in.string() + " --positions " + pos);
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("tnav decode: error:"), std::string::npos);
  run = Exec("decode --filter --gyros --input " + acc.string() + " --positions " + pos);
  EXPECT_EQ(run.status, 1) << run.out;
  EXPECT_NE(run.out.find("expected 'g1x_radps'"), std::string::npos) << run.out;
}

TEST(TnavDecode, FilterArguments) {
  const fs::path in = TempDir() / "filter_args.csv";
  WriteText(in, kHeader4 + "0,0,0,9.81,0,0,9.81,0,0,9.81,0,0,9.81\n");
  for (const char* bad :
       {"--filter --flags", "--filter --omega-sq-floor 1", "--filter --rest-time 1",
        "--filter --accel-noise 0", "--filter --alpha-walk -1", "--accel-noise 0.1", "--filter --noise-study",
        "--filter --iterations 9", "--filter --iterations 0", "--iterations 2"}) {
    const ToolRun r = Exec(std::string("decode ") + bad + " --input " + in.string());
    EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("tnav decode: error:"), std::string::npos) << bad;
  }
  const ToolRun ok = Exec("decode --filter --input " + in.string());
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(Exec("decode --help").out.find("--filter"), std::string::npos);
}
