// Real sessions: the imucal accelerometer session against imucal's own Ferraris calibration
// shipped beside it, and the ellipsoid_fit_python magnetometer sample against an independent general-quadric
// fit.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "calib/fit.hpp"
#include "calib/still_detector.hpp"
#include "tests/calib/imucal_session.hpp"
#include "tests/json_numbers.hpp"

namespace tn::calib {
namespace {

// imucal's Ferraris calibration uses expected_g = 9.81 m/s^2 (imucal FerrarisCalibration default); use the
// same reference so both calibrations are judged against the same magnitude.
constexpr double kImucalG = 9.81;

using Sample = test::ImucalSample;

std::vector<Sample> ReadImucal() { return test::ReadImucalSession(); }

using tn::test::JsonNumbers;

struct Ferraris {
  Eigen::Matrix3d k, r;
  Eigen::Vector3d b;
  Eigen::Vector3d Apply(const Eigen::Vector3d& raw) const { return r.inverse() * k.inverse() * (raw - b); }
};

Ferraris ReadReference() {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/imucal/reference_ferraris_calibration.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  Ferraris f;
  const auto k = JsonNumbers(t, "K_a", 9), r = JsonNumbers(t, "R_a", 9), b = JsonNumbers(t, "b_a", 3);
  EXPECT_EQ(k.size(), 9u);
  EXPECT_EQ(r.size(), 9u);
  EXPECT_EQ(b.size(), 3u);
  f.k = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  f.r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
  f.b = Eigen::Vector3d(b[0], b[1], b[2]);
  return f;
}

// Known direction of the specific force (up) in the sensor frame for each labelled static pose: x_p = +x up.
const std::map<std::string, Eigen::Vector3d>& PoseDirections() { return test::ImucalPoseDirections(); }

TEST(CalibRealSessions, ImucalSixPosesMatchOrBeatTheFerrarisReference) {
  const std::vector<Sample> data = ReadImucal();
  ASSERT_GT(data.size(), 9000u);
  const Ferraris ref = ReadReference();

  // GIVEN the six labelled static poses with their known directions, each averaged in 4 consecutive chunks,
  // plus the still intervals the detector finds in the rotation segments (magnitude only)
  auto poses = std::make_unique<PoseSet<double>>();
  for (const auto& [label, dir] : PoseDirections()) {
    std::vector<const Sample*> s;
    for (const auto& x : data)
      if (x.part == label) s.push_back(&x);
    ASSERT_GT(s.size(), 400u) << label;
    for (int c = 0; c < 4; ++c) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const std::size_t lo = s.size() * static_cast<std::size_t>(c) / 4, hi = s.size() * (c + 1u) / 4;
      for (std::size_t i = lo; i < hi; ++i) sum += s[i]->acc;
      Pose<double> p;
      p.raw = sum / static_cast<double>(hi - lo);
      p.ref_dir = dir;
      p.has_ref_dir = true;
      p.ref_magnitude = kImucalG;
      p.n_samples = static_cast<std::uint32_t>(hi - lo);
      ASSERT_TRUE(poses->Add(p));
    }
  }
  // Still samples of the rotation segments, by an outside criterion (not either calibration): the raw gyro
  // within 25 counts (~1.5 deg/s) of its mean over the static poses, and the raw accel within 25 counts of
  // its 0.25 s running mean.
  Eigen::Vector3d gyr_still = Eigen::Vector3d::Zero();
  int n_static = 0;
  for (const auto& x : data) {
    if (PoseDirections().count(x.part)) {
      gyr_still += x.gyr;
      ++n_static;
    }
  }
  gyr_still /= n_static;
  std::vector<const Sample*> rot_still;
  for (std::size_t i = 25; i + 25 < data.size(); ++i) {
    if (data[i].part.find("_rot") == std::string::npos) continue;
    bool still = true;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t k = i - 25; k <= i + 25; ++k) {
      m += data[k].acc;
      if ((data[k].gyr - gyr_still).norm() > 25.0 || data[k].part != data[i].part) still = false;
    }
    if (still && (data[i].acc - m / 51.0).norm() < 25.0) rot_still.push_back(&data[i]);
  }
  ASSERT_GT(rot_still.size(), 200u);

  // Stream poses from the rotation segments via the detector (what `tnav calibrate` does with a t_s stream).
  StillParams<double> sp;
  sp.window_samples = 51;  // 0.25 s at 204.8 Hz
  sp.max_std_raw = 15.0;   // ~2x the static-pose sample std (6-8 counts)
  sp.min_windows = 3;
  sp.trim_windows = 0;
  int n_rot_poses = 0;
  for (const char* seg : {"x_rot", "y_rot", "z_rot"}) {
    auto det = std::make_unique<StillDetector<double>>(sp);
    for (const auto& x : data) {
      if (x.part == seg) {
        ASSERT_TRUE(det->Add(x.acc, 0.0, false));
      }
    }
    ASSERT_TRUE(det->Finish());
    for (int k = 0; k < det->poses().size(); ++k) {
      Pose<double> p = det->poses()[k];
      p.ref_magnitude = kImucalG;
      ASSERT_TRUE(poses->Add(p));
      ++n_rot_poses;
    }
  }

  // A hand-levelled pose's direction is known to about a degree (17 mg tangential), the magnitude to the
  // noise
  // (~3 mg): weight the tangential residual accordingly. Print the plain vector fit too, for the docs.
  FitParams<double> params;
  params.tangential_weight = 0.1;
  for (double w : {1.0, 0.3, 0.1, 0.03}) {
    FitParams<double> pw;
    pw.tangential_weight = w;
    SensorFitter<double> f;
    f.Run(*poses, pw);
    FitReport<double> rw;
    f.MakeReport(&rw);
    double v = 0, mg = 0;
    int nn = 0;
    for (const auto& x : data) {
      auto it = PoseDirections().find(x.part);
      if (it == PoseDirections().end()) continue;
      const Eigen::Vector3d a = Apply(rw.model, x.acc, 0.0);
      v += (a - kImucalG * it->second).squaredNorm();
      mg += std::pow(a.norm() - kImucalG, 2);
      ++nn;
    }
    std::printf("tangential_weight %.2f: static vector RMS %.5f, magnitude RMS %.5f\n", w, std::sqrt(v / nn),
                std::sqrt(mg / nn));
  }
  SensorFitter<double> fitter;
  ASSERT_EQ(fitter.Run(*poses, params), FitState::kConverged);
  FitReport<double> r;
  fitter.MakeReport(&r);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);
  EXPECT_EQ(r.parameters_determined, 12);

  // THEN on every static-pose sample: vector error against g*dir and magnitude error, ours vs the reference
  double ours_vec = 0, ref_vec = 0, ours_mag = 0, ref_mag = 0;
  int n = 0;
  for (const auto& x : data) {
    auto it = PoseDirections().find(x.part);
    if (it == PoseDirections().end()) continue;
    const Eigen::Vector3d a = Apply(r.model, x.acc, 0.0), b = ref.Apply(x.acc);
    ours_vec += (a - kImucalG * it->second).squaredNorm();
    ref_vec += (b - kImucalG * it->second).squaredNorm();
    ours_mag += std::pow(a.norm() - kImucalG, 2);
    ref_mag += std::pow(b.norm() - kImucalG, 2);
    ++n;
  }
  ours_vec = std::sqrt(ours_vec / n);
  ref_vec = std::sqrt(ref_vec / n);
  ours_mag = std::sqrt(ours_mag / n);
  ref_mag = std::sqrt(ref_mag / n);
  double ours_rot = 0, ref_rot = 0;
  for (const Sample* x : rot_still) {
    ours_rot += std::pow(Apply(r.model, x->acc, 0.0).norm() - kImucalG, 2);
    ref_rot += std::pow(ref.Apply(x->acc).norm() - kImucalG, 2);
  }
  ours_rot = std::sqrt(ours_rot / static_cast<double>(rot_still.size()));
  ref_rot = std::sqrt(ref_rot / static_cast<double>(rot_still.size()));
  std::printf("imucal: %d static samples, %zu rotation-still samples, %d rotation poses\n", n,
              rot_still.size(), n_rot_poses);
  std::printf("static vector RMS    ours %.5f  ferraris %.5f m/s^2\n", ours_vec, ref_vec);
  std::printf("static magnitude RMS ours %.5f  ferraris %.5f m/s^2\n", ours_mag, ref_mag);
  std::printf("rot-still magn. RMS  ours %.5f  ferraris %.5f m/s^2\n", ours_rot, ref_rot);
  std::printf("bias %.3f %.3f %.3f  residual_rms %.5f\n", r.model.bias.x(), r.model.bias.y(),
              r.model.bias.z(), r.residual_rms);
  EXPECT_LE(ours_vec, ref_vec);
  // On the magnitude both sit at the sensor's noise floor (0.0325 m/s^2 per sample); "at least as well" is
  // checked to 1e-4 relative (0.3 micro-g), the two agree to 1e-6 m/s^2.
  EXPECT_LE(ours_mag, ref_mag * (1.0 + 1e-4));
  EXPECT_LE(ours_rot, ref_rot);
  // And the two calibrations agree to a few mg on the bias (imucal's b_a is in raw counts).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.model.bias(i), ref.b(i), 10.0);
}

TEST(CalibRealSessions, MagnetometerSampleAgreesWithGeneralQuadricFit) {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/mag/mag_out.txt");
  std::vector<Eigen::Vector3d> raw;
  double x, y, z;
  while (in >> x >> y >> z) raw.emplace_back(x, y, z);
  ASSERT_GT(raw.size(), 300u);
  // The readings have no reference: fit to unit field strength (any F only scales the matrix).
  auto poses = std::make_unique<PoseSet<double>>();
  for (std::size_t i = 0; i < raw.size() && poses->size() < kMaxPoses; i += raw.size() / 200 + 1) {
    Pose<double> p;
    p.raw = raw[i];
    p.ref_magnitude = 1.0;
    ASSERT_TRUE(poses->Add(p));
  }
  // A hand-rotated sensor in a room: accept residuals up to 10% of the field (the default 2% suits an
  // accelerometer on a bench).
  FitParams<double> params;
  params.max_residual_rel = 0.1;
  SensorFitter<double> fitter;
  fitter.Run(*poses, params);
  FitReport<double> r;
  fitter.MakeReport(&r);
  std::printf("mag sample: residual rms %.4f of the field, %d outliers\n", r.residual_rms, r.n_outliers);
  ASSERT_TRUE(r.usable) << FitErrorText(r.error);

  // Independent oracle: the general quadric a x^2 + b y^2 + c z^2 + 2d xy + 2e xz + 2f yz + 2g x + 2h y + 2i
  // z = 1 by linear least squares (the method of ellipsoid_fit_python, where the sample comes from); centre
  // -M^-1 [g h i]. Both fits see the same data, so the hard-iron centres agree to a small fraction of the
  // radius.
  Eigen::MatrixXd d(static_cast<Eigen::Index>(raw.size()), 9);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const auto& v = raw[i];
    d.row(static_cast<Eigen::Index>(i)) << v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), 2 * v.x() * v.y(),
        2 * v.x() * v.z(), 2 * v.y() * v.z(), 2 * v.x(), 2 * v.y(), 2 * v.z();
  }
  const Eigen::VectorXd q = d.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(d.rows()));
  Eigen::Matrix3d m;
  m << q(0), q(3), q(4), q(3), q(1), q(5), q(4), q(5), q(2);
  const Eigen::Vector3d centre = -m.inverse() * Eigen::Vector3d(q(6), q(7), q(8));
  double radius = 0;
  for (const auto& v : raw) radius += (v - centre).norm();
  radius /= static_cast<double>(raw.size());
  // The algebraic quadric fit is biased by noise, the geometric fit is not: agree to 5% of the radius.
  EXPECT_LT((r.model.bias - centre).norm(), 0.05 * radius)
      << centre.transpose() << " vs " << r.model.bias.transpose();
  // Calibration shrinks the spread of the field strength over all 347 readings (raw: tens of percent).
  double raw_spread = 0, cal_spread = 0;
  for (const auto& v : raw) {
    raw_spread += std::pow((v - centre).norm() / radius - 1.0, 2);
    cal_spread += std::pow(Apply(r.model, v, 0.0).norm() - 1.0, 2);
  }
  raw_spread = std::sqrt(raw_spread / static_cast<double>(raw.size()));
  cal_spread = std::sqrt(cal_spread / static_cast<double>(raw.size()));
  std::printf("mag sample: centre ours %s, quadric %s; |B| spread raw %.4f calibrated %.4f\n",
              ([&] {
                std::ostringstream o;
                o << r.model.bias.transpose();
                return o.str();
              })()
                  .c_str(),
              ([&] {
                std::ostringstream o;
                o << centre.transpose();
                return o.str();
              })()
                  .c_str(),
              raw_spread, cal_spread);
  EXPECT_LT(cal_spread, 0.5 * raw_spread);
  EXPECT_LT(cal_spread, 0.05);
}

}  // namespace
}  // namespace tn::calib
