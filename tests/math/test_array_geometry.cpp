// Any geometry, any orientation (math/array_geometry.hpp with math/accel_array.hpp):
//  - sensors mounted in other orientations decode the same as aligned ones: a generated five-sensor array
//  with two
//    sensors upside down and one turned arbitrarily, on a closed-form spin-up about a fixed axis (Rodrigues'
//    formula differentiated by hand, no W = [alpha]x + [omega]x^2 anywhere), against the same array aligned;
//  - the geometry check: noise gains worked out by hand for the 100 mm cube and the MIMU4444 board
//    (19 x 19 x 2 mm), the same gains measured on the decoder's own output at rest (Monte Carlo), a coplanar
//    array refused for exactly its out-of-plane terms;
//  - the settings form of a mounting (signed axes) and the roll/pitch/yaw form against hand-written matrices.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "math/accel_array.hpp"
#include "math/array_geometry.hpp"

namespace {

using tn::math::AccelArrayDecoder;
using tn::math::ArrayTerm;
using tn::math::ArrayTermBit;
using tn::math::CheckArrayGeometry;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;

// Spin-up from rest about a fixed unit axis u: theta(t) = a t^2 / 2, so omega = a t u and alpha = a u
// exactly. A point r of the body is at x(t) = r_par + cos(theta) r_perp + sin(theta) u x r_perp (Rodrigues),
// whose second derivative is theta'' (-sin r_perp + cos u x r_perp) - theta'^2 (cos r_perp + sin u x r_perp).
// The centroid sits at the origin (a_c is gravity only); the body frame is the rotated frame,
// C_world_from_body = Rot(u, theta).
struct SpinUp {
  Vec3d u;
  double a_radps2;
  Vec3d Omega(double t) const { return a_radps2 * t * u; }
  // Specific force at body point r (centroid-relative), body frame; world z down, gravity +kG along it.
  Vec3d SpecificForceBody(const Vec3d& r, double t) const {
    const double th = 0.5 * a_radps2 * t * t, thd = a_radps2 * t, thdd = a_radps2;
    const Vec3d r_par = u * u.dot(r), r_perp = r - r_par, ur = u.cross(r_perp);
    const Vec3d acc_world = thdd * (-std::sin(th) * r_perp + std::cos(th) * ur) -
                            thd * thd * (std::cos(th) * r_perp + std::sin(th) * ur);
    const Mat3d C = Eigen::AngleAxisd(th, u).toRotationMatrix();
    return C.transpose() * (acc_world - Vec3d(0, 0, kG));
  }
};

// A generated, irregular, non-coplanar five-sensor layout (metres).
constexpr int kN = 5;
std::array<Vec3d, kN> Layout() {
  return {Vec3d(0.04, -0.03, 0.02), Vec3d(-0.05, 0.01, 0.03), Vec3d(0.01, 0.06, -0.02),
          Vec3d(-0.02, -0.04, -0.05), Vec3d(0.03, 0.02, 0.06)};
}

// Sensors 1 and 3 upside down (half turns about x and about y), sensor 4 turned arbitrarily, the others
// aligned.
std::array<Mat3d, kN> Mountings() {
  std::array<Mat3d, kN> C;
  for (auto& c : C) c.setIdentity();
  C[1] = Eigen::AngleAxisd(kPi, Vec3d::UnitX()).toRotationMatrix();
  C[3] = Eigen::AngleAxisd(kPi, Vec3d::UnitY()).toRotationMatrix();
  C[4] = Eigen::AngleAxisd(0.7, Vec3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  return C;
}

template <typename T>
void DecodeAlignedAndRotated(double tol_same, double tol_truth) {
  using D = AccelArrayDecoder<T, kN>;
  using V = typename D::Vec3;
  const auto r = Layout();
  const auto C = Mountings();
  typename D::Positions rt;
  typename D::Rotations Ct;
  for (int i = 0; i < kN; ++i) {
    rt[static_cast<size_t>(i)] = r[static_cast<size_t>(i)].template cast<T>();
    Ct[static_cast<size_t>(i)] = C[static_cast<size_t>(i)].template cast<T>();
  }
  auto aligned = D::Create(rt);
  auto rotated = D::Create(rt, &Ct);
  ASSERT_TRUE(aligned.ok());
  ASSERT_TRUE(rotated.ok());
  Vec3d c = Vec3d::Zero();
  for (const auto& p : r) c += p / kN;
  const SpinUp motion{Vec3d(0.2, -0.6, 0.77).normalized(), 8.0};  // reaches 16 rad/s (917 deg/s) at 2 s
  const double dt = 0.005;
  int compared = 0;
  for (int k = 0; k <= 400; ++k) {
    const double t = k * dt;
    std::array<V, kN> f_body, f_sensor;
    for (int i = 0; i < kN; ++i) {
      const Vec3d fb = motion.SpecificForceBody(r[static_cast<size_t>(i)] - c, t);
      f_body[static_cast<size_t>(i)] = fb.cast<T>();
      // The sensor reads the body-frame vector in its own axes: v_sensor = C_array_from_sensor^T v_array.
      f_sensor[static_cast<size_t>(i)] = (C[static_cast<size_t>(i)].transpose() * fb).cast<T>();
    }
    auto ma = aligned.value().Decode(f_body, static_cast<T>(k == 0 ? 0.0 : dt));
    auto mr = rotated.value().Decode(f_sensor, static_cast<T>(k == 0 ? 0.0 : dt));
    ASSERT_TRUE(ma.ok());
    ASSERT_TRUE(mr.ok());
    const double scale_w = 1.0 + motion.Omega(t).norm();
    // M = omega omega^T is linear in the readings: equal at every sample. omega itself is a square root of M,
    // so near rest it is the root of rounding noise; compared from 0.1 s on (0.8 rad/s), below.
    EXPECT_LT((ma->omega_outer_radps2 - mr->omega_outer_radps2).template cast<double>().norm(),
              tol_same * scale_w * scale_w)
        << t;
    EXPECT_LT((ma->alpha_radps2 - mr->alpha_radps2).template cast<double>().norm(),
              tol_same * (1.0 + scale_w * scale_w))
        << t;
    EXPECT_LT((ma->a_c_mps2 - mr->a_c_mps2).template cast<double>().norm(), tol_same * kG) << t;
    EXPECT_EQ(ma->sign, mr->sign) << t;
    EXPECT_EQ(ma->omega_resolved, mr->omega_resolved) << t;
    // Both against the closed form: alpha = a u throughout, omega = a t u once above the default floor.
    EXPECT_LT((mr->alpha_radps2.template cast<double>() - motion.a_radps2 * motion.u).norm(),
              tol_truth * (1.0 + scale_w * scale_w))
        << t;
    if (t >= 0.1) {
      EXPECT_LT((ma->omega_radps - mr->omega_radps).template cast<double>().norm(), tol_same * scale_w) << t;
      EXPECT_LT((mr->omega_radps.template cast<double>() - motion.Omega(t)).norm(), tol_truth * scale_w) << t;
      EXPECT_EQ(mr->sign, tn::math::AccelArraySign::kResolved) << t;
      ++compared;
    }
  }
  EXPECT_GT(compared, 350);
}

// GIVEN a generated array with sensors 1 and 3 upside down and sensor 4 turned arbitrarily WHEN the readings
// in each sensor's own axes are decoded with the mountings THEN every output equals the aligned array's
// (double rounding) and the closed-form motion.
TEST(ArrayGeometryRotations, UpsideDownAndTurnedSensorsDecodeAsAlignedDouble) {
  DecodeAlignedAndRotated<double>(1e-11, 1e-8);
}

// The same in single precision, as on the unit: equal to the aligned float decoder within float rounding.
TEST(ArrayGeometryRotations, UpsideDownAndTurnedSensorsDecodeAsAlignedFloat) {
  DecodeAlignedAndRotated<float>(2e-4, 2e-3);
}

// Without the mountings the same readings decode to something else: the rotations are what makes them agree.
TEST(ArrayGeometryRotations, IgnoringTheMountingsGivesWrongRates) {
  using D = AccelArrayDecoder<double, kN>;
  const auto r = Layout();
  const auto C = Mountings();
  auto plain = D::Create(r);
  ASSERT_TRUE(plain.ok());
  Vec3d c = Vec3d::Zero();
  for (const auto& p : r) c += p / kN;
  const SpinUp motion{Vec3d(0.2, -0.6, 0.77).normalized(), 8.0};
  std::array<Vec3d, kN> f_sensor;
  for (int i = 0; i < kN; ++i)
    f_sensor[static_cast<size_t>(i)] =
        C[static_cast<size_t>(i)].transpose() * motion.SpecificForceBody(r[static_cast<size_t>(i)] - c, 1.0);
  auto m = plain.value().Decode(f_sensor, 0.0);
  ASSERT_TRUE(m.ok());
  EXPECT_GT((m->alpha_radps2 - motion.a_radps2 * motion.u).norm(), 1.0);
}

// --- Geometry check
// ------------------------------------------------------------------------------------------ By hand, the 100
// mm cube: r = (+-0.05, +-0.05, +-0.05) on alternate corners, R R^T = 4 x 0.05^2 I = 0.01 I, so (R R^T)^-1 =
// 100 I and sigma(t)^2 / sigma^2 = 100 |C|_F^2: alpha and the products have |C|_F^2 = 2 x 0.25, gain sqrt(50)
// = 7.071 1/m; omega_k^2 has three entries +-0.5, gain sqrt(75) = 8.660 1/m.
TEST(ArrayGeometryCheck, CubeGainsByHand) {
  const auto rep = CheckArrayGeometry<double, 4>(tn::math::CubeArrayPositions<double>(0.1));
  EXPECT_TRUE(rep.ok());
  EXPECT_EQ(rep.unobservable, 0);
  EXPECT_EQ(rep.weak, 0);
  EXPECT_NEAR(rep.condition, 1.0, 1e-12);
  for (int t : {0, 1, 2, 6, 7, 8})
    EXPECT_NEAR(rep.noise_gain_per_m[static_cast<size_t>(t)], std::sqrt(50.0), 1e-9);
  for (int t : {3, 4, 5}) EXPECT_NEAR(rep.noise_gain_per_m[static_cast<size_t>(t)], std::sqrt(75.0), 1e-9);
}

// The MIMU4444 board (README of the shared data: x, y = +-9.45 mm, z = +-1 mm, eight positions):
// R R^T = diag(8 x 9.45^2, 8 x 9.45^2, 8 x 1^2) mm^2 = diag(7.1442e-4, 7.1442e-4, 8e-6) m^2. In-plane terms
// (alpha_z, omega_x omega_y) use x and y only: gain 0.5 sqrt(2 / 7.1442e-4) = 26.46 1/m; alpha_x, alpha_y and
// the products with z need the 2 mm spacing: 0.5 sqrt(1 / 7.1442e-4 + 1 / 8e-6) = 177.8 1/m; omega_k^2: 0.5
// sqrt(2 / 7.1442e-4 + 1 / 8e-6) = 178.7 1/m. Weak (over 3x the best): every term but the two in-plane ones.
std::array<Vec3d, 8> MimuPositions() {
  std::array<Vec3d, 8> r;
  for (int i = 0; i < 8; ++i) {
    r[static_cast<size_t>(i)] =
        Vec3d(i < 4 ? -0.00945 : 0.00945, (i / 2) % 2 == 0 ? 0.00945 : -0.00945, i % 2 == 0 ? 0.001 : -0.001);
  }
  return r;
}

TEST(ArrayGeometryCheck, MimuBoardOutOfPlaneTermsAreWeak) {
  const auto rep = CheckArrayGeometry<double, 8>(MimuPositions());
  EXPECT_TRUE(rep.ok());
  EXPECT_NEAR(rep.spread_m2(0), 8e-6, 1e-12);
  EXPECT_NEAR(rep.spread_m2(2), 7.1442e-4, 1e-9);
  const double in_plane = 0.5 * std::sqrt(2.0 / 7.1442e-4);
  const double lever = 0.5 * std::sqrt(1.0 / 7.1442e-4 + 1.0 / 8e-6);
  const double diag = 0.5 * std::sqrt(2.0 / 7.1442e-4 + 1.0 / 8e-6);
  EXPECT_NEAR(in_plane, 26.46, 0.01);
  EXPECT_NEAR(rep.noise_gain_per_m[2], in_plane, 1e-6 * in_plane);
  EXPECT_NEAR(rep.noise_gain_per_m[6], in_plane, 1e-6 * in_plane);
  for (int t : {0, 1, 7, 8}) EXPECT_NEAR(rep.noise_gain_per_m[static_cast<size_t>(t)], lever, 1e-6 * lever);
  for (int t : {3, 4, 5}) EXPECT_NEAR(rep.noise_gain_per_m[static_cast<size_t>(t)], diag, 1e-6 * diag);
  const tn::math::ArrayTerms in_plane_terms =
      ArrayTermBit(ArrayTerm::kAlphaZ) | ArrayTermBit(ArrayTerm::kOmegaXY);
  EXPECT_EQ(rep.weak, tn::math::kAllArrayTerms & ~in_plane_terms);
}

// The gains are what the decoder really does: white noise at rest, the standard deviations of the decoded
// alpha and of M = omega omega^T (omega_outer_radps2, linear in the readings) against gain x sigma, on the
// MIMU layout.
TEST(ArrayGeometryCheck, GainsMatchTheDecodersNoiseMonteCarlo) {
  const auto r = MimuPositions();
  const auto rep = CheckArrayGeometry<double, 8>(r);
  auto dec = AccelArrayDecoder<double, 8>::Create(r);
  ASSERT_TRUE(dec.ok());
  std::mt19937_64 rng(7);
  const double sigma = 0.01;  // m/s^2
  std::normal_distribution<double> n(0.0, sigma);
  const int samples = 20000;
  std::array<double, 9> sq{};
  for (int k = 0; k < samples; ++k) {
    std::array<Vec3d, 8> f;
    for (auto& v : f) v = Vec3d(n(rng), n(rng), n(rng) - kG);
    auto m = dec.value().Decode(f, 0.0);
    ASSERT_TRUE(m.ok());
    const auto& M = m->omega_outer_radps2;
    const double terms[9] = {m->alpha_radps2.x(),
                             m->alpha_radps2.y(),
                             m->alpha_radps2.z(),
                             M(0, 0),
                             M(1, 1),
                             M(2, 2),
                             M(0, 1),
                             M(0, 2),
                             M(1, 2)};
    for (int t = 0; t < 9; ++t) sq[static_cast<size_t>(t)] += terms[t] * terms[t];
  }
  for (int t = 0; t < 9; ++t) {
    const double measured = std::sqrt(sq[static_cast<size_t>(t)] / samples);
    // 20000 samples: the standard deviation is known to 0.5 %; 3 % covers it with room.
    EXPECT_NEAR(measured, rep.noise_gain_per_m[static_cast<size_t>(t)] * sigma,
                0.03 * rep.noise_gain_per_m[static_cast<size_t>(t)] * sigma)
        << tn::math::ArrayTermName(t);
  }
}

// GIVEN four sensors in the plane z = 0.02 m WHEN every term is asked THEN the check refuses exactly the
// terms that need a lever arm along z (alpha_x, alpha_y, the products with z and the three squares, which
// need trace(W)), and keeps alpha_z and omega_x omega_y; asked for only those two, the same layout passes.
TEST(ArrayGeometryCheck, PlanarArrayRefusedForOutOfPlaneTerms) {
  const std::array<Vec3d, 4> plane = {Vec3d(0, 0, 0.02), Vec3d(0.1, 0, 0.02), Vec3d(0, 0.1, 0.02),
                                      Vec3d(0.1, 0.1, 0.02)};
  const auto rep = CheckArrayGeometry<double, 4>(plane);
  EXPECT_FALSE(rep.ok());
  const tn::math::ArrayTerms in_plane = ArrayTermBit(ArrayTerm::kAlphaZ) | ArrayTermBit(ArrayTerm::kOmegaXY);
  EXPECT_EQ(rep.unobservable, tn::math::kAllArrayTerms & ~in_plane);
  EXPECT_TRUE(std::isinf(rep.condition));
  EXPECT_TRUE(std::isinf(rep.noise_gain_per_m[0]));
  EXPECT_NEAR(std::fabs(rep.spread_axes.col(0).z()), 1.0, 1e-12);  // the missing spread is along z
  // R R^T of the square of side 0.1 about its centre: diag(0.01, 0.01, 0) -> in-plane gains sqrt(50) as the
  // cube.
  EXPECT_NEAR(rep.noise_gain_per_m[2], std::sqrt(50.0), 1e-9);
  EXPECT_NEAR(rep.noise_gain_per_m[6], std::sqrt(50.0), 1e-9);
  EXPECT_STREQ(tn::math::ArrayTermName(0), "alpha_x");
  EXPECT_STREQ(tn::math::ArrayTermName(7), "omega_x*omega_z");
  const auto only = CheckArrayGeometry<double, 4>(plane, in_plane);
  EXPECT_TRUE(only.ok());
  EXPECT_EQ(only.weak, 0);
  // The decoder itself refuses the layout (it needs every term).
  using D4 = AccelArrayDecoder<double, 4>;
  EXPECT_EQ(D4::Create(plane).error(), tn::math::AccelArrayError::kCoplanarLayout);
}

// A tilted plane is found whatever its orientation (the missing spread is along its normal). A line along x
// sees only W's x column (W_xx, W_yx, W_zx), and every one of the nine terms needs a y or z column entry too.
TEST(ArrayGeometryCheck, TiltedPlaneAndLine) {
  const Mat3d tilt = Eigen::AngleAxisd(0.6, Vec3d(1, 2, 3).normalized()).toRotationMatrix();
  std::array<Vec3d, 5> plane = {Vec3d(0, 0, 0), Vec3d(0.1, 0, 0), Vec3d(0, 0.1, 0), Vec3d(0.1, 0.1, 0),
                                Vec3d(0.05, 0.02, 0)};
  for (auto& p : plane) p = tilt * p;
  const auto rep = CheckArrayGeometry<double, 5>(plane);
  EXPECT_FALSE(rep.ok());
  EXPECT_NEAR(std::fabs(rep.spread_axes.col(0).dot(tilt.col(2))), 1.0, 1e-9);
  const std::array<Vec3d, 4> line = {Vec3d(0, 0, 0), Vec3d(0.1, 0, 0), Vec3d(0.2, 0, 0), Vec3d(0.3, 0, 0)};
  const auto l = CheckArrayGeometry<double, 4>(line);
  EXPECT_EQ(l.unobservable, tn::math::kAllArrayTerms);
}

// --- Mountings
// ----------------------------------------------------------------------------------------------- The
// MIMU4444 README: a bottom chip reads R v for a board-frame v, R = [[0,-1,0],[-1,0,0],[0,0,-1]], so
// C_board_from_chip = R^T; its signed axes: chip x along -board y (-2), chip y along -board x (-1), z along
// -z.
TEST(ArrayGeometryMountings, SignedAxesGiveTheReadmeRotation) {
  Mat3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  const std::int8_t bottom[3] = {-2, -1, -3};
  Mat3d C = Mat3d::Zero();
  ASSERT_TRUE(tn::math::RotationFromSignedAxes(bottom, &C));
  EXPECT_EQ(C, R.transpose());
  const std::int8_t aligned[3] = {1, 2, 3};
  ASSERT_TRUE(tn::math::RotationFromSignedAxes(aligned, &C));
  EXPECT_EQ(C, Mat3d::Identity());
  const std::int8_t upside_down[3] = {1, -2, -3};  // half turn about x
  ASSERT_TRUE(tn::math::RotationFromSignedAxes(upside_down, &C));
  EXPECT_LT((C - Eigen::AngleAxisd(kPi, Vec3d::UnitX()).toRotationMatrix()).norm(), 1e-15);
  Eigen::Matrix3f Cf;
  ASSERT_TRUE(tn::math::RotationFromSignedAxes(bottom, &Cf));
  EXPECT_EQ(Cf, R.transpose().cast<float>());
  // Refused, C unchanged: a mirror, a repeated axis, an axis out of range.
  const std::int8_t mirror[3] = {1, 2, -3}, repeated[3] = {1, 1, 3}, out_of_range[3] = {1, 2, 4},
                    zero[3] = {0, 2, 3};
  C.setConstant(7.0);
  EXPECT_FALSE(tn::math::RotationFromSignedAxes(mirror, &C));
  EXPECT_FALSE(tn::math::RotationFromSignedAxes(repeated, &C));
  EXPECT_FALSE(tn::math::RotationFromSignedAxes(out_of_range, &C));
  EXPECT_FALSE(tn::math::RotationFromSignedAxes(zero, &C));
  EXPECT_EQ(C, Mat3d::Constant(7.0));
}

TEST(ArrayGeometryMountings, RollPitchYawAndProperRotationTest) {
  // Roll 180 deg: upside down about x.
  EXPECT_LT(
      (tn::math::RotationFromRollPitchYaw(kPi, 0.0, 0.0) - Mat3d(Eigen::Vector3d(1, -1, -1).asDiagonal()))
          .norm(),
      1e-15);
  // Yaw 90 deg: sensor x along array y.
  const Mat3d yaw = tn::math::RotationFromRollPitchYaw(0.0, 0.0, kPi / 2);
  EXPECT_LT((yaw * Vec3d::UnitX() - Vec3d::UnitY()).norm(), 1e-15);
  // 3-2-1: yaw then pitch then roll, as Eigen's AngleAxis product.
  const Mat3d e = (Eigen::AngleAxisd(0.3, Vec3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3d::UnitY()) *
                   Eigen::AngleAxisd(1.1, Vec3d::UnitX()))
                      .toRotationMatrix();
  EXPECT_LT((tn::math::RotationFromRollPitchYaw(1.1, -0.2, 0.3) - e).norm(), 1e-14);
  EXPECT_TRUE(tn::math::IsProperRotation(e));
  EXPECT_FALSE(tn::math::IsProperRotation(Mat3d(Eigen::Vector3d(1, 1, -1).asDiagonal())));
  EXPECT_FALSE(tn::math::IsProperRotation(Mat3d(1.01 * Mat3d::Identity())));
  Mat3d nan = Mat3d::Identity();
  nan(1, 2) = std::nan("");
  EXPECT_FALSE(tn::math::IsProperRotation(nan));
  const auto d = tn::math::ArrayDescription<double, 4>::Aligned(tn::math::CubeArrayPositions<double>(0.1));
  for (const auto& c : d.C_array_from_sensor) EXPECT_EQ(c, Mat3d::Identity());
  for (bool g : d.has_gyro) EXPECT_FALSE(g);
}

}  // namespace
