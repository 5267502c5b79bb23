// Tests of the gyro-free accelerometer-array decoder (math/accel_array.hpp) against numbers from outside it:
// the original design's worked examples on the unit cube (hand-computed there; repeated by hand below),
// closed form motions, and an independently written forward model for random layouts and motions.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "math/accel_array.hpp"

namespace {

using tn::math::AccelArrayDecoder;
using tn::math::AccelArrayError;
using tn::math::CubeArrayPositions;
using Vec3d = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Independent forward model written out component-wise (no shared code with the decoder): rigid-body
// acceleration of a point at r from the centroid, a = a_c + alpha x r + omega x (omega x r), where
// omega x (omega x r) = omega (omega . r) - r |omega|^2.
template <int N>
std::array<Vec3d, N> Forward(const std::array<Vec3d, N>& r, const Vec3d& a_c, const Vec3d& alpha,
                             const Vec3d& w) {
  std::array<Vec3d, N> f;
  for (int i = 0; i < N; ++i) {
    const Vec3d& p = r[static_cast<size_t>(i)];
    const Vec3d axr(alpha.y() * p.z() - alpha.z() * p.y(), alpha.z() * p.x() - alpha.x() * p.z(),
                    alpha.x() * p.y() - alpha.y() * p.x());
    f[static_cast<size_t>(i)] = a_c + axr + w * w.dot(p) - p * w.squaredNorm();
  }
  return f;
}

// --- The original design's worked examples on the unit cube -----------------------------------------------
// Positions r1 = (-0.5,-0.5,0.5), r2 = (0.5,0.5,0.5), r3 = (0.5,-0.5,-0.5), r4 = (-0.5,0.5,-0.5). The
// original design's readings carry gravity as +9.81 on z (its sign convention); the decoder is indifferent
// because a common a_c cancels from A.
std::array<Vec3d, 4> UnitCube() {
  return {Vec3d(-0.5, -0.5, 0.5), Vec3d(0.5, 0.5, 0.5), Vec3d(0.5, -0.5, -0.5), Vec3d(-0.5, 0.5, -0.5)};
}

TEST(AccelArrayWorkedExample, PseudoInverseOfUnitCube) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  // R R^T = diag(4 * 0.25) = I for the unit cube, so P = R^T: row i of P is r_i.
  const Eigen::Matrix<double, 4, 3> P_expected =
      (Eigen::Matrix<double, 4, 3>() << -0.5, -0.5, 0.5, 0.5, 0.5, 0.5, 0.5, -0.5, -0.5, -0.5, 0.5, -0.5)
          .finished();
  EXPECT_LT((d->P() - P_expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((d->R() * d->P() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(d->centroid_body_m().norm(), 1e-15);
  // The same with the helper's cube of side 1.
  const auto cube = CubeArrayPositions<double>(1.0);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(cube[i], UnitCube()[i]);
}

TEST(AccelArrayWorkedExample, AtRest) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  const Vec3d g(0, 0, 9.81);
  auto m = d.value().Decode({g, g, g, g}, 0.01);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - g).norm(), 1e-12);
  EXPECT_LT(m->alpha_radps2.norm(), 1e-12);
  EXPECT_LT(m->omega_radps.norm(), 1e-6);
  EXPECT_FALSE(m->omega_resolved[0] || m->omega_resolved[1] || m->omega_resolved[2]);  // zero rate: no sign
}

TEST(AccelArrayWorkedExample, PushedAlongX) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  const Vec3d f(1.0, 0, 9.81);
  auto m = d.value().Decode({f, f, f, f}, 0.01);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - Vec3d(1.0, 0, 9.81)).norm(), 1e-12);
  EXPECT_LT(m->alpha_radps2.norm(), 1e-12);
  EXPECT_LT(m->omega_radps.norm(), 1e-6);
}

TEST(AccelArrayWorkedExample, AngularAccelerationAboutZ) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  // alpha x r_i for alpha = (0,0,0.5): (-0.5 y_i, 0.5 x_i, 0), by hand.
  const std::array<Vec3d, 4> f = {Vec3d(0.25, -0.25, 9.81), Vec3d(-0.25, 0.25, 9.81), Vec3d(0.25, 0.25, 9.81),
                                  Vec3d(-0.25, -0.25, 9.81)};
  auto m = d.value().Decode(f, 0.01);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - Vec3d(0, 0, 9.81)).norm(), 1e-12);
  EXPECT_LT((m->alpha_radps2 - Vec3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT(m->omega_radps.norm(), 1e-6);
}

TEST(AccelArrayWorkedExample, SpinningAboutZWhileAccelerating) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  // The original design's readings for alpha = (0,0,0.5), omega = (0,0,2), a_c = (1,0,9.81).
  const std::array<Vec3d, 4> f = {Vec3d(3.25, 1.75, 9.81), Vec3d(-1.25, -1.75, 9.81),
                                  Vec3d(-0.75, 2.25, 9.81), Vec3d(2.75, -2.25, 9.81)};
  // Spun up from rest: the prior 0 + alpha dt is along +z, which fixes the sign.
  auto m = d.value().Decode(f, 0.01);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - Vec3d(1.0, 0, 9.81)).norm(), 1e-12);
  EXPECT_LT((m->alpha_radps2 - Vec3d(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_LT((m->omega_radps - Vec3d(0, 0, 2.0)).norm(), 1e-12);
  EXPECT_LT((m->omega_abs_radps - Vec3d(0, 0, 2.0)).norm(), 1e-12);
  EXPECT_TRUE(m->omega_resolved[2]);
  EXPECT_FALSE(m->omega_resolved[0]);  // omega_x omega_z = 0: below the floor, no sign information
  EXPECT_FALSE(m->clamped);
  // The same readings with a prior spinning the other way decode to the mirror rate (the sign ambiguity).
  d.value().Reset(Vec3d(0, 0, -2.0));
  auto m2 = d.value().Decode(f, 0.0);
  ASSERT_TRUE(m2.ok());
  EXPECT_LT((m2->omega_radps - Vec3d(0, 0, -2.0)).norm(), 1e-12);
}

// --- The real 100 mm cube ---------------------------------------------------------------------------------
TEST(AccelArrayCube100mm, PseudoInverseAndMotion) {
  const auto r = CubeArrayPositions<double>(0.1);
  auto d = AccelArrayDecoder<double, 4>::Create(r);
  ASSERT_TRUE(d.ok());
  // R R^T = 4 * 0.05^2 I = 0.01 I, so P = 100 R^T: entries +-5 1/m.
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d->P()(i, k), 100.0 * r[static_cast<size_t>(i)](k), 1e-12);
  // A closed-form case: spin at 360 deg/s about body z at constant rate, centroid at rest (reaction to
  // gravity (0,0,-9.80665) in FRD). Centripetal acceleration at corner (0.05, 0.05, z) is -w^2 (x, y, 0).
  const double w = 2.0 * kPi;
  const Vec3d g(0, 0, -9.80665);
  std::array<Vec3d, 4> f;
  for (size_t i = 0; i < 4; ++i) f[i] = g - w * w * Vec3d(r[i].x(), r[i].y(), 0.0);
  d.value().Reset(Vec3d(0, 0, 6.0));  // known to be spinning positively (e.g. from the gyros)
  auto m = d.value().Decode(f, 0.005);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - g).norm(), 1e-12);
  EXPECT_LT(m->alpha_radps2.norm(), 1e-10);
  EXPECT_LT((m->omega_radps - Vec3d(0, 0, w)).norm(), 1e-10);
}

TEST(AccelArrayCube100mm, FloatMatchesClosedForm) {
  const auto r = CubeArrayPositions<float>(0.1f);
  auto d = AccelArrayDecoder<float, 4>::Create(r);
  ASSERT_TRUE(d.ok());
  // 720 deg/s about x: corners (x, y, z) feel -w^2 (0, y, z).
  const float w = static_cast<float>(4.0 * kPi);
  std::array<Vec3f, 4> f;
  for (size_t i = 0; i < 4; ++i) f[i] = Vec3f(0, 0, -9.80665f) - w * w * Vec3f(0, r[i].y(), r[i].z());
  d.value().Reset(Vec3f(1, 0, 0));
  auto m = d.value().Decode(f, 0.005f);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->omega_radps - Vec3f(w, 0, 0)).norm(), 1e-5f * w);
  EXPECT_LT(m->alpha_radps2.norm(), 1e-5f * w * w);
}

// --- Rejections -------------------------------------------------------------------------------------------
TEST(AccelArrayRejects, CoplanarCollinearCoincidentAndNaN) {
  using D = AccelArrayDecoder<double, 4>;
  const std::array<Vec3d, 4> plane = {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 1, 0)};
  EXPECT_EQ(D::Create(plane).error(), AccelArrayError::kCoplanarLayout);
  const std::array<Vec3d, 4> tilted = {Vec3d(0, 0, 0), Vec3d(1, 0, 1), Vec3d(0, 1, 1),
                                       Vec3d(1, 1, 2)};  // z=x+y
  EXPECT_EQ(D::Create(tilted).error(), AccelArrayError::kCoplanarLayout);
  const std::array<Vec3d, 4> line = {Vec3d(0, 0, 0), Vec3d(1, 1, 1), Vec3d(2, 2, 2), Vec3d(3, 3, 3)};
  EXPECT_EQ(D::Create(line).error(), AccelArrayError::kCoplanarLayout);
  const std::array<Vec3d, 4> same = {Vec3d(1, 2, 3), Vec3d(1, 2, 3), Vec3d(1, 2, 3), Vec3d(1, 2, 3)};
  EXPECT_EQ(D::Create(same).error(), AccelArrayError::kCoplanarLayout);
  auto nan = UnitCube();
  nan[2].y() = std::nan("");
  EXPECT_EQ(D::Create(nan).error(), AccelArrayError::kNonFinitePosition);
  // Nearly coplanar: 1 micrometre out of plane on a 1 m layout.
  auto almost = plane;
  almost[3].z() = 1e-6;
  EXPECT_EQ(D::Create(almost).error(), AccelArrayError::kCoplanarLayout);
  EXPECT_NE(AccelArrayErrorText(AccelArrayError::kCoplanarLayout), nullptr);
}

TEST(AccelArrayRejects, BadRotationsAndPseudoInverse) {
  using D = AccelArrayDecoder<double, 4>;
  std::array<Eigen::Matrix3d, 4> rot;
  for (auto& c : rot) c.setIdentity();
  rot[1](0, 0) = -1.0;  // reflection
  EXPECT_EQ(D::Create(UnitCube(), &rot).error(), AccelArrayError::kBadRotation);
  rot[1] = 1.1 * Eigen::Matrix3d::Identity();  // not orthonormal
  EXPECT_EQ(D::Create(UnitCube(), &rot).error(), AccelArrayError::kBadRotation);

  Eigen::Matrix<double, 4, 3> P = D::Create(UnitCube())->P();
  EXPECT_TRUE(D::FromPseudoInverse(UnitCube(), P).ok());
  EXPECT_EQ(D::FromPseudoInverse(UnitCube(), 2.0 * P).error(), AccelArrayError::kBadPseudoInverse);
  Eigen::Matrix<double, 4, 3> Pn = P;
  Pn(0, 0) = std::nan("");
  EXPECT_EQ(D::FromPseudoInverse(UnitCube(), Pn).error(), AccelArrayError::kBadPseudoInverse);
  EXPECT_EQ(D::FromPseudoInverse(UnitCube(), Eigen::Matrix<double, 4, 3>::Zero()).error(),
            AccelArrayError::kBadPseudoInverse);
}

TEST(AccelArrayRejects, NonFiniteSampleLeavesStateUnchanged) {
  auto d = AccelArrayDecoder<double, 4>::Create(UnitCube());
  ASSERT_TRUE(d.ok());
  d.value().Reset(Vec3d(0.1, 0.2, 0.3));
  std::array<Vec3d, 4> f = {Vec3d(0, 0, 9.81), Vec3d(0, 0, 9.81), Vec3d(0, 0, 9.81), Vec3d(0, 0, 9.81)};
  f[3].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(d.value().Decode(f, 0.01).error(), AccelArrayError::kNonFiniteInput);
  f[3].x() = std::nan("");
  EXPECT_EQ(d.value().Decode(f, 0.01).error(), AccelArrayError::kNonFiniteInput);
  f[3].x() = 0.0;
  EXPECT_EQ(d.value().Decode(f, -0.01).error(), AccelArrayError::kBadTimeStep);
  EXPECT_EQ(d.value().Decode(f, std::nan("")).error(), AccelArrayError::kBadTimeStep);
  EXPECT_EQ(d->omega_ref_radps(), Vec3d(0.1, 0.2, 0.3));
}

TEST(AccelArrayNoise, NegativeRadicandsClampWithoutNaN) {
  auto d = AccelArrayDecoder<float, 4>::Create(CubeArrayPositions<float>(0.1f));
  ASSERT_TRUE(d.ok());
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 0.049f);  // 5 mg
  int clamped = 0;
  for (int k = 0; k < 2000; ++k) {
    std::array<Vec3f, 4> f;
    for (auto& v : f) v = Vec3f(n(rng), n(rng), -9.80665f + n(rng));
    auto m = d.value().Decode(f, 0.005f);
    ASSERT_TRUE(m.ok());
    ASSERT_TRUE(m->omega_radps.allFinite() && m->alpha_radps2.allFinite() && m->omega_abs_radps.allFinite());
    clamped += m->clamped ? 1 : 0;
  }
  EXPECT_GT(clamped, 100);  // at rest with noise, negative radicands are common: they must be handled
}

// --- Mounting rotations -----------------------------------------------------------------------------------
TEST(AccelArrayRotations, SensorFramesAreRotatedIntoBody) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::array<Eigen::Matrix3d, 4> C_body_from_sensor;
  for (auto& c : C_body_from_sensor)
    c = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  const auto r = CubeArrayPositions<double>(0.1);
  const Vec3d a_c(0.3, -0.2, -9.7), alpha(1.0, -2.0, 3.0), w(2.0, 1.0, -3.0);
  const auto f_body = Forward<4>(r, a_c, alpha, w);
  std::array<Vec3d, 4> f_sensor;
  for (size_t i = 0; i < 4; ++i) f_sensor[i] = C_body_from_sensor[i].transpose() * f_body[i];
  auto d = AccelArrayDecoder<double, 4>::Create(r, &C_body_from_sensor);
  ASSERT_TRUE(d.ok());
  d.value().Reset(w);
  auto m = d.value().Decode(f_sensor, 0.0);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->a_c_mps2 - a_c).norm(), 1e-12);
  EXPECT_LT((m->alpha_radps2 - alpha).norm(), 1e-10);
  EXPECT_LT((m->omega_radps - w).norm(), 1e-10);
}

// --- Randomized round trips -------------------------------------------------------------------------------
Vec3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3d v;
  do v = Vec3d(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

// Random non-coplanar layout: positions in a +-0.15 m box, condition of R R^T at most 20 (a well-built
// array).
template <int N>
std::array<Vec3d, N> RandomLayout(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (;;) {
    std::array<Vec3d, N> r;
    Vec3d c = Vec3d::Zero();
    for (auto& p : r) {
      p = Vec3d(u(rng), u(rng), u(rng));
      c += p;
    }
    c /= N;
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (auto& p : r) {
      p -= c;
      S += p * p.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
    if (es.eigenvalues()(0) > es.eigenvalues()(2) / 20.0) return r;
  }
}

// Float round trips: readings from the double forward model rounded to float (what a float pipeline sees).
// Tolerance 1e-5 relative: omega error relative to |omega|; alpha error relative to |alpha| + |omega|^2 (the
// size of W, which is what P recovers: the float rounding of the readings bounds alpha's absolute error by
// the scale of W, not of alpha). Rates 90..720 deg/s; below ~90 deg/s the float rounding of the gravity term
// (1 ulp of 9.8 m/s^2 is 1e-6 m/s^2) alone gives |omega| errors above 1e-5 relative (see LowRateFloatBound).
template <int N>
void RoundTripFloat(uint32_t seed, int trials) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  double worst_w = 0, worst_a = 0;
  for (int t = 0; t < trials; ++t) {
    const auto r = RandomLayout<N>(rng);
    const Vec3d w = RandomUnit(rng) * (90.0 + 630.0 * u01(rng)) * kDeg;
    const Vec3d alpha = RandomUnit(rng) * 50.0 * u01(rng);
    const Vec3d a_c = Vec3d(0, 0, -9.80665) + RandomUnit(rng) * 10.0 * u01(rng);
    const auto f = Forward<N>(r, a_c, alpha, w);
    std::array<Vec3f, N> ff, rf;
    for (size_t i = 0; i < N; ++i) {
      ff[i] = f[i].template cast<float>();
      rf[i] = r[i].template cast<float>();
    }
    auto d = AccelArrayDecoder<float, N>::Create(rf);
    ASSERT_TRUE(d.ok());
    // Prior: the truth turned by up to 60 degrees and scaled (a previous sample's estimate).
    const Vec3d prior = Eigen::AngleAxisd(60.0 * kDeg * u01(rng), RandomUnit(rng)) * w * (0.5 + u01(rng));
    d.value().Reset(prior.cast<float>());
    auto m = d.value().Decode(ff, 0.0f);
    ASSERT_TRUE(m.ok());
    const double ew = (m->omega_radps.template cast<double>() - w).norm() / w.norm();
    const double ea =
        (m->alpha_radps2.template cast<double>() - alpha).norm() / (alpha.norm() + w.squaredNorm());
    worst_w = std::max(worst_w, ew);
    worst_a = std::max(worst_a, ea);
    ASSERT_LT(ew, 1e-5) << "trial " << t << " omega " << w.transpose() << " got "
                        << m->omega_radps.transpose();
    ASSERT_LT(ea, 1e-5) << "trial " << t;
    ASSERT_TRUE(m->omega_resolved[0] || m->omega_resolved[1] || m->omega_resolved[2]);
  }
  std::printf("N=%d worst relative error: omega %.3g alpha %.3g\n", N, worst_w, worst_a);
}

TEST(AccelArrayRoundTrip, RandomLayoutsAndMotionsFloatN4) { RoundTripFloat<4>(1234, 20000); }
TEST(AccelArrayRoundTrip, RandomLayoutsAndMotionsFloatN6) { RoundTripFloat<6>(99, 5000); }
TEST(AccelArrayRoundTrip, RandomLayoutsAndMotionsFloatN8) { RoundTripFloat<8>(5, 5000); }

TEST(AccelArrayRoundTrip, DoubleIsExactToRounding) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int t = 0; t < 20000; ++t) {
    const auto r = RandomLayout<4>(rng);
    const Vec3d w = RandomUnit(rng) * 720.0 * kDeg * u01(rng);
    const Vec3d alpha = RandomUnit(rng) * 50.0 * u01(rng);
    const Vec3d a_c = Vec3d(0, 0, -9.80665) + RandomUnit(rng) * 10.0 * u01(rng);
    auto d = AccelArrayDecoder<double, 4>::Create(r);
    ASSERT_TRUE(d.ok());
    d.value().Reset(w);
    auto m = d.value().Decode(Forward<4>(r, a_c, alpha, w), 0.0);
    ASSERT_TRUE(m.ok());
    // Double rounding of the readings (~2e-15 * 30 m/s^2) through P (~1/0.05 m): W error ~1e-12, omega error
    // ~1e-12 / |omega| for large rates and sqrt(1e-12) = 1e-6 at rates near zero.
    ASSERT_LT((m->alpha_radps2 - alpha).norm(), 1e-10);
    ASSERT_LT((m->omega_radps - w).norm(), 1e-10 / std::max(w.norm(), 1e-4) + 1e-5);
    ASSERT_LT((m->a_c_mps2 - a_c).norm(), 1e-12);
  }
}

// Float at low rates: the error is bounded by the rounding of the readings, e / |omega| on omega with
// e = 4 ulp(max |f|) * sum|P| (not by the decoder).
TEST(AccelArrayRoundTrip, LowRateFloatBound) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0, 1);
  const auto r = CubeArrayPositions<double>(0.1);
  std::array<Vec3f, 4> rf;
  for (size_t i = 0; i < 4; ++i) rf[i] = r[i].cast<float>();
  auto d = AccelArrayDecoder<float, 4>::Create(rf);
  ASSERT_TRUE(d.ok());
  const double e_w = 4.0 * 9.80665 * 1.2e-7 * 20.0;  // W error bound, rad/s^2 (|P| column sum 20 1/m)
  for (int t = 0; t < 5000; ++t) {
    const Vec3d w = RandomUnit(rng) * (0.5 + 89.5 * u01(rng)) * kDeg;
    const Vec3d a_c(0, 0, -9.80665);
    const auto f = Forward<4>(r, a_c, Vec3d::Zero(), w);
    std::array<Vec3f, 4> ff;
    for (size_t i = 0; i < 4; ++i) ff[i] = f[i].cast<float>();
    d.value().Reset(w.cast<float>());
    auto m = d.value().Decode(ff, 0.0f);
    ASSERT_TRUE(m.ok());
    ASSERT_LT((m->omega_radps.cast<double>() - w).norm(), 2.0 * e_w / w.norm()) << w.transpose();
  }
}

// --- Sign resolution along trajectories -------------------------------------------------------------------
// Spin up from rest with constant alpha to 720 deg/s, then reverse through zero to -720 deg/s: omega(t) is
// known in closed form; the decoder sees only the readings and dt (prior: at rest at t = 0).
TEST(AccelArraySigns, SpinUpAndReverseThroughZero) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 50; ++trial) {
    const auto r = RandomLayout<4>(rng);
    std::array<Vec3f, 4> rf;
    for (size_t i = 0; i < 4; ++i) rf[i] = r[i].cast<float>();
    auto d = AccelArrayDecoder<float, 4>::Create(rf);
    ASSERT_TRUE(d.ok());
    const Vec3d axis = RandomUnit(rng);
    const Vec3d axis2 = RandomUnit(rng);  // a second, slower rotation so the axis wanders
    const double dt = 0.005, w_max = 720.0 * kDeg, t_up = 1.0;
    const double a1 = w_max / t_up;
    int unresolved_fast = 0;
    for (int k = 1; k <= 600; ++k) {
      const double t = k * dt;
      // omega(t) = a1 t axis for t < 1, then a1 (2 - t) axis (through zero at t = 2) + 0.5 sin(t) axis2.
      const double s = t < t_up ? a1 * t : a1 * (2.0 * t_up - t);
      const double sd = t < t_up ? a1 : -a1;
      const Vec3d w = s * axis + 0.5 * std::sin(t) * axis2;
      const Vec3d alpha = sd * axis + 0.5 * std::cos(t) * axis2;
      const auto f = Forward<4>(r, Vec3d(0, 0, -9.80665), alpha, w);
      std::array<Vec3f, 4> ff;
      for (size_t i = 0; i < 4; ++i) ff[i] = f[i].cast<float>();
      auto m = d.value().Decode(ff, static_cast<float>(dt));
      ASSERT_TRUE(m.ok());
      const double err = (m->omega_radps.cast<double>() - w).norm();
      // Everywhere: the right sign (error far below |omega|, or |omega| itself tiny).
      ASSERT_LT(err, 1e-3 + 1e-4 * w.norm()) << "trial " << trial << " t " << t << " w " << w.transpose();
      if (w.norm() > 1.0 && !(m->omega_resolved[0] || m->omega_resolved[1] || m->omega_resolved[2]))
        ++unresolved_fast;
    }
    EXPECT_EQ(unresolved_fast, 0);
  }
}

}  // namespace
