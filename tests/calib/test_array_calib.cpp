// Array calibration: a synthetic 4-sensor array with +-0.5 mm position errors and 1 degree
// sensor misalignments (plus bias and scale errors), calibrated from still poses and uniform rotations at
// known rates, then decoding fresh motions within noise. The forward model (rigid-body specific force f_i =
// a_c + alpha x r_i + omega x (omega x r_i) at the TRUE positions, seen through each sensor's true
// misalignment, scale and bias) is written here, independently of calib/ and math/accel_array.hpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>

#include "calib/array_calib.hpp"
#include "calib/fit.hpp"
#include "math/accel_array.hpp"
#include "synth_session.hpp"

namespace tn::calib {
namespace {
using test::kG;
using test::kMg;
constexpr int kN = 4;
constexpr double kNoise = 5.0 * kMg;  // per sample, per axis

struct ArrayTruth {
  std::array<Eigen::Vector3d, kN> r_nominal_m;
  std::array<Eigen::Vector3d, kN> r_true_m;
  std::array<test::TruthSensor, kN>
      sensor;  // raw = T (body-frame specific force) + b; T includes misalignment
};

ArrayTruth MakeArray() {
  ArrayTruth a;
  // Regular tetrahedron on a 100 mm cube (alternate corners), body origin at its centroid.
  const double h = 0.05;
  a.r_nominal_m = {Eigen::Vector3d(h, h, h), Eigen::Vector3d(h, -h, -h), Eigen::Vector3d(-h, h, -h),
                   Eigen::Vector3d(-h, -h, h)};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < kN; ++i) {
    a.r_true_m[i] = a.r_nominal_m[i] + 0.0005 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    test::TruthSensor s = test::MakeAccel(250.0, 3.0);  // H48C-like: ~250 counts/g... with the errors
    const Eigen::Vector3d axis = Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized();
    const Eigen::Matrix3d mis = Eigen::AngleAxisd(M_PI / 180.0, axis).toRotationMatrix();  // 1 degree
    s.t_raw_from_body = s.t_raw_from_body * mis.transpose();
    s.bias += Eigen::Vector3d(10.0 * i, -5.0 * i, 3.0 * i);
    a.sensor[i] = s;
  }
  return a;
}

std::array<Eigen::Vector3d, kN> SpecificForces(const ArrayTruth& a, const Eigen::Vector3d& a_o,
                                               const Eigen::Vector3d& alpha, const Eigen::Vector3d& w) {
  std::array<Eigen::Vector3d, kN> f;
  for (int i = 0; i < kN; ++i) f[i] = a_o + alpha.cross(a.r_true_m[i]) + w.cross(w.cross(a.r_true_m[i]));
  return f;
}

TEST(CalibArray, CalibratedArrayDecodesFreshMotionsWithinNoise) {
  const ArrayTruth truth = MakeArray();
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, kNoise);
  auto noisy = [&](const Eigen::Vector3d& v) {
    return Eigen::Vector3d(v + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  };

  // Stage 1: each sensor from the 96 still procedure poses (vise directions known), 100 samples per pose.
  std::array<SensorModel<double>, kN> models;
  for (int i = 0; i < kN; ++i) {
    auto poses = std::make_unique<PoseSet<double>>();
    for (const auto& d : test::ProcedureDirections96()) {
      Pose<double> p;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int s = 0; s < 100; ++s) sum += truth.sensor[i].Raw(noisy(kG * d), 25.0);
      p.raw = sum / 100.0;
      p.ref_magnitude = kG;
      p.ref_dir = d;
      p.has_ref_dir = d.cwiseAbs().maxCoeff() > 0.999;
      ASSERT_TRUE(poses->Add(p));
    }
    SensorFitter<double> fitter;
    fitter.Run(*poses, FitParams<double>{});
    FitReport<double> r;
    fitter.MakeReport(&r);
    ASSERT_TRUE(r.usable) << i << ": " << FitErrorText(r.error);
    ASSERT_EQ(r.parameters_determined, 12);
    models[i] = r.model;
  }

  // Stage 2: uniform rotations on a turntable (axis vertical, so gravity lies along the axis), at 3 and 6
  // rad/s about +-x, +-y, +-z and four diagonals, 200 samples each.
  std::vector<ArrayRotationPose<double, kN>> rot;
  std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(),
                                       Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ(),
                                       Eigen::Vector3d(1, 1, 1).normalized(),
                                       Eigen::Vector3d(1, -1, 1).normalized(),
                                       Eigen::Vector3d(-1, 1, 1).normalized(),
                                       Eigen::Vector3d(1, 1, -1).normalized()};
  for (const auto& ax : axes) {
    for (double sign : {1.0, -1.0}) {
      for (double rate : {3.0, 6.0}) {
        const Eigen::Vector3d w = sign * rate * ax;
        const auto f = SpecificForces(truth, kG * sign * ax, Eigen::Vector3d::Zero(), w);
        ArrayRotationPose<double, kN> pose;
        for (int i = 0; i < kN; ++i) {
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (int s = 0; s < 200; ++s) sum += truth.sensor[i].Raw(noisy(f[i]), 25.0);
          pose.raw[i] = sum / 200.0;
        }
        pose.omega_body_radps = w;
        rot.push_back(pose);
      }
    }
  }
  auto nominal = math::AccelArrayDecoder<double, kN>::Create(truth.r_nominal_m);
  ASSERT_TRUE(nominal.ok());
  const ArrayPFit<double, kN> fit =
      FitArrayPseudoInverse<double, kN>(models, rot.data(), static_cast<int>(rot.size()), nominal->P());
  ASSERT_EQ(fit.error, ArrayCalibError::kNone);
  EXPECT_LT(fit.residual_rms_radps2, fit.nominal_rms_radps2);
  auto calibrated = math::AccelArrayDecoder<double, kN>::FromPseudoInverse(truth.r_nominal_m, fit.P);
  ASSERT_TRUE(calibrated.ok());
  // The noise-only reference: a perfect decoder (true positions) fed perfect sensors with the same noise.
  auto ideal = math::AccelArrayDecoder<double, kN>::Create(truth.r_true_m);
  ASSERT_TRUE(ideal.ok());
  Eigen::Vector3d c_true = Eigen::Vector3d::Zero();
  for (const auto& r : truth.r_true_m) c_true += r / kN;

  // Fresh motions: random rates up to 6 rad/s, angular accelerations up to 20 rad/s^2, specific force +-2 g.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double e_cal_alpha = 0, e_ideal_alpha = 0, e_nom_alpha = 0, e_cal_w = 0, e_ideal_w = 0, e_nom_w = 0;
  double e_cal_a = 0, e_ideal_a = 0;
  const int n_fresh = 400;
  for (int k = 0; k < n_fresh; ++k) {
    const Eigen::Vector3d w = 6.0 / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d alpha = 20.0 / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d a_o = 2.0 * kG / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const auto f = SpecificForces(truth, a_o, alpha, w);
    std::array<Eigen::Vector3d, kN> body_cal, body_ideal;
    for (int i = 0; i < kN; ++i) {
      const Eigen::Vector3d fn = noisy(f[i]);
      body_ideal[i] = fn;
      body_cal[i] = Apply(models[i], Eigen::Vector3d(truth.sensor[i].Raw(fn, 25.0)), 25.0);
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
    e_nom_w += (mn->omega_abs_radps - w.cwiseAbs()).squaredNorm();
    e_cal_a += (mc->a_c_mps2 - a_c_true).squaredNorm();
    e_ideal_a += (mi->a_c_mps2 - a_c_true).squaredNorm();
  }
  auto rms = [&](double s) { return std::sqrt(s / n_fresh); };
  std::printf("array alpha RMS: calibrated %.4f, noise-only %.4f, nominal P %.4f rad/s^2\n", rms(e_cal_alpha),
              rms(e_ideal_alpha), rms(e_nom_alpha));
  std::printf("array |omega| RMS: calibrated %.4f, noise-only %.4f, nominal P %.4f rad/s\n", rms(e_cal_w),
              rms(e_ideal_w), rms(e_nom_w));
  std::printf("array a_c RMS: calibrated %.5f, noise-only %.5f m/s^2\n", rms(e_cal_a), rms(e_ideal_a));
  // Within noise: no more than 20% above what the noise alone gives (plus the residual per-sensor calibration
  // error, a fraction of a mg), and clearly better than the nominal P on the angular terms.
  EXPECT_LT(rms(e_cal_alpha), 1.2 * rms(e_ideal_alpha));
  EXPECT_LT(rms(e_cal_w), 1.2 * rms(e_ideal_w));
  EXPECT_LT(rms(e_cal_a), 1.2 * rms(e_ideal_a) + 0.5 * kMg);
  EXPECT_LT(rms(e_cal_alpha), rms(e_nom_alpha));
}

TEST(CalibArray, DegenerateRotationsAreRejected) {
  std::array<SensorModel<double>, kN> models{};
  std::vector<ArrayRotationPose<double, kN>> rot(2);
  Eigen::Matrix<double, kN, 3> p = Eigen::Matrix<double, kN, 3>::Zero();
  EXPECT_EQ((FitArrayPseudoInverse<double, kN>(models, rot.data(), 2, p).error),
            ArrayCalibError::kTooFewRotations);
  rot.resize(5);  // all readings zero: nothing determined
  EXPECT_EQ((FitArrayPseudoInverse<double, kN>(models, rot.data(), 5, p).error), ArrayCalibError::kSingular);
  rot[0].raw[1].x() = NAN;
  EXPECT_EQ((FitArrayPseudoInverse<double, kN>(models, rot.data(), 5, p).error), ArrayCalibError::kNonFinite);
}

}  // namespace
}  // namespace tn::calib
