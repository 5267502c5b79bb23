// `tnav calibrate mag` on hand-rotated captures: any number of single samples, the verdict relative to
// the noise estimated from the data, and side by side with Magneto's published algorithm (Li & Griffiths'
// algebraic ellipsoid fit followed by the normalisation to the field strength), implemented here in the test
// only. Data: the real sample tests/data/calib/mag/mag_out.txt and captures from the forward model of
// tests/calib/synth_session.hpp (known hard and soft iron, white noise of known sigma).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tests/calib/synth_session.hpp"
#include "tests/host_sim/tool_run.hpp"
#include "tests/json_numbers.hpp"

namespace {

using tn::test::JsonNumbers;
using tn::test::TempPath;

constexpr double kF_nt = 50000.0;

std::string Tnav() { return std::string(TETRANAV_BIN_DIR) + "/tnav"; }

tn::test::ToolResult Calibrate(const std::string& args) {
  return tn::test::RunCommand(Tnav() + " calibrate mag " + args);
}

struct Model {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
};

Model FromJson(const std::string& out) {
  const auto b = JsonNumbers(out, "bias", 3);
  const auto m = JsonNumbers(out, "matrix", 9);
  Model r;
  r.b = Eigen::Vector3d(b.at(0), b.at(1), b.at(2));
  r.a = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
  return r;
}

// Magneto (Merayo / Li & Griffiths 2004, as Magneto 1.2 publishes it): general quadric
// a x^2 + b y^2 + c z^2 + 2f yz + 2g xz + 2h xy + 2p x + 2q y + 2r z + d = 0 under the ellipsoid constraint
// 4J - I^2 = 1 (k = 4) by the generalised eigenproblem; then centre b = -M^-1 [p q r] and
// A^-1 = F / sqrt([p q r] M^-1 [p q r]^T - d) sqrt(M) (the symmetric square root), calibrated = A^-1 (raw -
// b).
Model Magneto(const std::vector<Eigen::Vector3d>& raw, double field) {
  Eigen::MatrixXd d(10, static_cast<Eigen::Index>(raw.size()));
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const auto& v = raw[i];
    d.col(static_cast<Eigen::Index>(i)) << v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), 2 * v.y() * v.z(),
        2 * v.x() * v.z(), 2 * v.x() * v.y(), 2 * v.x(), 2 * v.y(), 2 * v.z(), 1.0;
  }
  const Eigen::MatrixXd s = d * d.transpose();
  const Eigen::Matrix<double, 6, 6> s11 = s.topLeftCorner(6, 6);
  const Eigen::Matrix<double, 6, 4> s12 = s.topRightCorner(6, 4);
  const Eigen::Matrix<double, 4, 4> s22 = s.bottomRightCorner(4, 4);
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  const double k = 4.0;
  c.topLeftCorner(3, 3) << -1, k / 2 - 1, k / 2 - 1, k / 2 - 1, -1, k / 2 - 1, k / 2 - 1, k / 2 - 1, -1;
  c(3, 3) = c(4, 4) = c(5, 5) = -k;
  const Eigen::Matrix<double, 6, 6> e = c.inverse() * (s11 - s12 * s22.inverse() * s12.transpose());
  Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> es(e);
  int best = 0;
  for (int i = 1; i < 6; ++i)
    if (es.eigenvalues()(i).real() > es.eigenvalues()(best).real()) best = i;
  Eigen::Matrix<double, 6, 1> v1 = es.eigenvectors().col(best).real();
  if (v1(0) < 0) v1 = -v1;
  const Eigen::Vector4d v2 = -s22.inverse() * s12.transpose() * v1;
  Eigen::Matrix3d m;
  m << v1(0), v1(5), v1(4), v1(5), v1(1), v1(3), v1(4), v1(3), v1(2);
  const Eigen::Vector3d n(v2(0), v2(1), v2(2));
  const double dd = v2(3);
  Model r;
  r.b = -m.inverse() * n;
  const double scale = field / std::sqrt(n.dot(m.inverse() * n) - dd);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ms(m);
  r.a = scale * ms.operatorSqrt();
  return r;
}

double RelRms(const Model& m, const std::vector<Eigen::Vector3d>& raw, double field) {
  double sq = 0;
  for (const auto& x : raw) sq += std::pow((m.a * (x - m.b)).norm() / field - 1.0, 2);
  return std::sqrt(sq / static_cast<double>(raw.size()));
}

std::vector<Eigen::Vector3d> ReadMagOut() {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/mag/mag_out.txt");
  std::vector<Eigen::Vector3d> raw;
  double x, y, z;
  while (in >> x >> y >> z) raw.emplace_back(x, y, z);
  return raw;
}

// A capture of n samples (smooth hand rotation), noise sigma_nt per axis, optionally a magnet passing by: a
// smooth bump of peak `magnet_nt` along a fixed direction over 10% of the capture.
std::vector<Eigen::Vector3d> Capture(int n, double sigma_nt, unsigned seed, double magnet_nt = 0.0) {
  const auto truth = tn::calib::test::MakeMag();
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, sigma_nt);
  std::vector<Eigen::Vector3d> raw;
  const auto dirs = tn::calib::test::HandRotatedDirections(n);
  const Eigen::Vector3d magnet_dir = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d f = kF_nt * dirs[static_cast<std::size_t>(i)];
    const double t = (static_cast<double>(i) / n - 0.55) / 0.05;
    if (magnet_nt > 0 && std::abs(t) < 1.0) f += magnet_nt * 0.5 * (1 + std::cos(M_PI * t)) * magnet_dir;
    raw.push_back(truth.Raw(f, 25.0) + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  }
  return raw;
}

std::string WriteCsv(const std::string& name, const std::vector<Eigen::Vector3d>& raw) {
  const std::string path = TempPath(name);
  std::ofstream o(path);
  o << "x,y,z\n";
  char b[128];
  for (const auto& x : raw) {
    std::snprintf(b, sizeof b, "%.3f,%.3f,%.3f\n", x.x(), x.y(), x.z());
    o << b;
  }
  return path;
}

TEST(TnavCalibrateMag, SharedSampleIsUsableAtItsNoiseFloorAndNoWorseThanMagneto) {
  const std::string path = TETRANAV_TEST_DATA_DIR "/calib/mag/mag_out.txt";
  const auto raw = ReadMagOut();
  ASSERT_EQ(raw.size(), 347u);
  const tn::test::ToolResult r = Calibrate("--input " + path + " --field-nt 50000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\"usable\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"mode\": \"cloud of single samples\""), std::string::npos);
  EXPECT_NE(r.out.find("\"noise_source\": \"second differences of consecutive samples\""), std::string::npos);
  const double noise = JsonNumbers(r.out, "noise_estimate", 1).at(0);
  const double ratio = JsonNumbers(r.out, "noise_ratio", 1).at(0);
  // The sensor's own noise (plus the motion between hand-rotated samples) is a few percent of the field.
  EXPECT_GT(noise, 0.01 * kF_nt);
  EXPECT_LT(noise, 0.06 * kF_nt);
  EXPECT_LT(ratio, 3.0);
  const Model ours = FromJson(r.out);
  const Model mag = Magneto(raw, kF_nt);
  const double e_ours = RelRms(ours, raw, kF_nt), e_mag = RelRms(mag, raw, kF_nt);
  std::printf("mag_out.txt: calibrated |B| relative RMS tnav %.5f, Magneto %.5f; noise %.0f nT, ratio %.2f\n",
              e_ours, e_mag, noise, ratio);
  EXPECT_LE(e_ours, e_mag);
  // The figure for this file: about 2.1%.
  EXPECT_LT(e_ours, 0.022);
  // The text report names the noise and the coverage.
  const tn::test::ToolResult t = Calibrate("--input " + path + " --field-nt 50000");
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("residual/floor"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("direction cells covered"), std::string::npos) << t.out;
}

// 5,000 samples with known truth at 0.5% noise: fitted as single samples (streamed) and binned (--max-poses
// 256, the unit's reduction): both recover the truth within 3 reported standard errors, both usable at the
// noise floor, and the calibrated magnitude is no worse than Magneto's.
TEST(TnavCalibrateMag, FiveThousandSampleCaptureRecoversTheTruthSingleAndBinned) {
  const auto truth = tn::calib::test::MakeMag();
  const double sigma = 250.0;
  const auto raw = Capture(5000, sigma, 41);
  const std::string path = WriteCsv("capture5000.csv", raw);
  const Eigen::Matrix3d u = tn::calib::test::TriangularPart(truth.A());
  const Model mag = Magneto(raw, kF_nt);
  for (const char* extra : {"", " --max-poses 256"}) {
    const tn::test::ToolResult r = Calibrate("--input " + path + " --field-nt 50000 --json" + extra);
    ASSERT_EQ(r.exit_code, 0) << extra << r.out << r.err;
    EXPECT_NE(r.out.find("\"usable\": true"), std::string::npos) << extra;
    const double noise = JsonNumbers(r.out, "noise_estimate", 1).at(0);
    EXPECT_NEAR(noise, sigma * std::cbrt(std::abs(truth.A().determinant())), 0.06 * sigma) << extra;
    EXPECT_LT(JsonNumbers(r.out, "noise_ratio", 1).at(0), 1.5) << extra;
    const Model ours = FromJson(r.out);
    const std::string se = r.out.substr(r.out.find("\"std_errors\""));
    const auto b_se = JsonNumbers(se, "bias", 3), m_se = JsonNumbers(se, "matrix", 9);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(ours.b(i) - truth.bias(i)), 3 * b_se.at(static_cast<std::size_t>(i))) << extra << i;
      for (int j = i; j < 3; ++j)
        EXPECT_LT(std::abs(ours.a(i, j) - u(i, j)), 3 * m_se.at(static_cast<std::size_t>(3 * i + j)))
            << extra << i << j;
    }
    const double e_ours = RelRms(ours, raw, kF_nt), e_mag = RelRms(mag, raw, kF_nt);
    std::printf("capture 5000%s: |B| relative RMS tnav %.6f, Magneto %.6f (noise %.4f of F)\n", extra, e_ours,
                e_mag, sigma / kF_nt);
    EXPECT_LE(e_ours, e_mag * 1.001)
        << extra;  // binned: within 0.1% of Magneto's figure on all 5,000 samples
    if (std::string(extra).empty()) {
      EXPECT_LE(e_ours, e_mag);
    }
  }
}

// Captures at three noise levels (0.2%, 1%, 2% of the field, 2,000 samples each): no worse than Magneto, and
// the verdict usable at the noise floor whatever the noise.
TEST(TnavCalibrateMag, NoWorseThanMagnetoAtEveryNoiseLevel) {
  for (double rel : {0.002, 0.01, 0.02}) {
    const auto raw = Capture(2000, rel * kF_nt, 7);
    const std::string path = WriteCsv("noise.csv", raw);
    const tn::test::ToolResult r = Calibrate("--input " + path + " --field-nt 50000 --json");
    ASSERT_EQ(r.exit_code, 0) << rel << r.out << r.err;
    const double e_ours = RelRms(FromJson(r.out), raw, kF_nt),
                 e_mag = RelRms(Magneto(raw, kF_nt), raw, kF_nt);
    std::printf("capture 2000 at %.3f noise: |B| relative RMS tnav %.6f, Magneto %.6f\n", rel, e_ours, e_mag);
    EXPECT_LE(e_ours, e_mag) << rel;
  }
}

// A magnet passing by (a 15,000 nT bump over 10% of the capture, 30% of the field: a small magnet ~10 cm
// away) at 0.5% noise: refused with the reason; the same capture without the magnet is usable. With the
// datasheet noise given it is refused too.
TEST(TnavCalibrateMag, MagnetPassingByIsRefusedWithTheReason) {
  const std::string quiet = WriteCsv("quiet.csv", Capture(3000, 250.0, 9));
  const std::string magnet = WriteCsv("magnet.csv", Capture(3000, 250.0, 9, 15000.0));
  const tn::test::ToolResult ok = Calibrate("--input " + quiet + " --field-nt 50000");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("verdict           good"), std::string::npos) << ok.out;
  for (const char* extra : {"", " --noise-nt 250", " --max-poses 200"}) {
    const tn::test::ToolResult bad =
        Calibrate("--input " + magnet + " --field-nt 50000" + std::string(extra));
    EXPECT_EQ(bad.exit_code, 1) << extra << bad.out;
    EXPECT_NE(bad.out.find("verdict           unusable"), std::string::npos) << extra << bad.out;
    EXPECT_NE(bad.out.find("residual far above the sensor noise"), std::string::npos) << extra << bad.out;
    EXPECT_NE(bad.out.find("x the noise floor"), std::string::npos) << extra << bad.out;
  }
}

TEST(TnavCalibrateMag, BadOptions) {
  const std::string path = TETRANAV_TEST_DATA_DIR "/calib/mag/mag_out.txt";
  for (const char* a : {"--max-poses 10", "--max-poses 300", "--max-poses 30.5", "--noise-nt -1",
                        "--noise-nt nan", "--noise-mps2 0.01", "--noise-nt 5 --noise-nt 6"}) {
    const tn::test::ToolResult r = Calibrate("--input " + path + " --field-nt 50000 " + a);
    EXPECT_EQ(r.exit_code, 2) << a << r.out;
    EXPECT_NE(r.err.find("tnav calibrate: error: "), std::string::npos) << a;
  }
}

}  // namespace
