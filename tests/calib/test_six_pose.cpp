// Six-pose (Ferraris) calibration, calib/six_pose.hpp: on the real imucal session against imucal's own
// Ferraris result shipped beside it (tests/data/calib/imucal), and on the independent forward model of
// synth_session.hpp with levelling errors and noise.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "calib/fit.hpp"
#include "calib/six_pose.hpp"
#include "tests/calib/imucal_session.hpp"
#include "tests/calib/synth_session.hpp"

namespace tn::calib {
namespace {

constexpr double kImucalG = 9.81;  // imucal FerrarisCalibration's expected_g
constexpr double kDegPerRad = 57.29577951308232;

using test::ImucalPoseDirections;

// The six labelled static poses of the imucal session: each label's samples averaged into one pose (mean, RMS
// over axes of the per-axis sample standard deviation, count), in the file's order of appearance.
std::vector<std::pair<std::string, Pose<double>>> ImucalSixPoses() {
  std::map<std::string, std::vector<Eigen::Vector3d>> samples;
  std::vector<std::string> order;
  for (const auto& x : test::ReadImucalSession()) {
    if (!ImucalPoseDirections().count(x.part)) continue;
    if (!samples.count(x.part)) order.push_back(x.part);
    samples[x.part].push_back(x.acc);
  }
  std::vector<std::pair<std::string, Pose<double>>> out;
  for (const auto& label : order) {
    const auto& s = samples[label];
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
    for (const auto& v : s) mean += v;
    mean /= static_cast<double>(s.size());
    for (const auto& v : s) sq += (v - mean).cwiseAbs2();
    Pose<double> p;
    p.raw = mean;
    p.raw_std = std::sqrt((sq / static_cast<double>(s.size() - 1)).mean());
    p.n_samples = static_cast<std::uint32_t>(s.size());
    p.ref_dir = ImucalPoseDirections().at(label);
    p.has_ref_dir = true;
    p.ref_magnitude = kImucalG;
    out.emplace_back(label, p);
  }
  return out;
}

struct PoseErrors {
  double max_magnitude_mg = 0;   // max over the poses of | |a| - g |, a the calibrated pose mean
  double max_direction_deg = 0;  // max over the poses of the angle between a and the pose's direction
};

PoseErrors ErrorsOnPoses(const std::vector<std::pair<std::string, Pose<double>>>& poses,
                         const Eigen::Matrix3d& m, const Eigen::Vector3d& b) {
  PoseErrors e;
  for (const auto& [label, p] : poses) {
    const Eigen::Vector3d a = m * (p.raw - b);
    e.max_magnitude_mg = std::max(e.max_magnitude_mg, std::abs(a.norm() - kImucalG) / kImucalG * 1e3);
    e.max_direction_deg =
        std::max(e.max_direction_deg, std::acos(std::min(1.0, a.normalized().dot(p.ref_dir))) * kDegPerRad);
  }
  return e;
}

TEST(CalibSixPose, ImucalSixPosesReachTheFerrarisReferenceOnThePoses) {
  // GIVEN the six labelled static poses of the real imucal session, one pose each
  const auto labelled = ImucalSixPoses();
  ASSERT_EQ(labelled.size(), 6u);
  auto poses = std::make_unique<PoseSet<double>>();
  for (const auto& lp : labelled) ASSERT_TRUE(poses->Add(lp.second));
  const test::ImucalFerraris ref = test::ReadImucalFerraris();
  ASSERT_TRUE(ref.ok);
  const PoseErrors ref_err = ErrorsOnPoses(labelled, ref.matrix, ref.bias);
  std::printf("imucal Ferraris (reference file) on its poses: %.3f mg, %.3f deg\n", ref_err.max_magnitude_mg,
              ref_err.max_direction_deg);
  // imucal's published figures for this session (0.15 mg, 0.72 deg), recomputed from its result file.
  EXPECT_NEAR(ref_err.max_magnitude_mg, 0.15, 0.01);
  EXPECT_NEAR(ref_err.max_direction_deg, 0.72, 0.01);

  // WHEN the six-pose method fits them
  SixPoses six;
  ASSERT_TRUE(FindSixPoses(*poses, &six));
  auto report = std::make_unique<FitReport<double>>();
  FitParams<double> params;
  FitSixPoses(*poses, six, params, report.get());

  // THEN the poses are at the reference's level (<= 0.5 mg, <= 1 deg) and the model is imucal's, to rounding
  ASSERT_EQ(report->error, FitError::kNone) << FitErrorText(report->error);
  EXPECT_TRUE(report->usable);
  const PoseErrors err = ErrorsOnPoses(labelled, report->model.matrix, report->model.bias);
  std::printf(
      "six-pose method on the poses: %.3f mg, %.3f deg; bias %.3f %.3f %.3f +- %.3f %.3f %.3f counts\n",
      err.max_magnitude_mg, err.max_direction_deg, report->model.bias.x(), report->model.bias.y(),
      report->model.bias.z(), report->bias_std.x(), report->bias_std.y(), report->bias_std.z());
  EXPECT_LE(err.max_magnitude_mg, 0.5);
  EXPECT_LE(err.max_direction_deg, 1.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(report->model.bias(i), ref.bias(i), 1e-6) << i;
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(report->model.matrix(i, j), ref.matrix(i, j), 1e-11) << i << j;
  }
  EXPECT_EQ(report->parameters_determined, 12);
  EXPECT_EQ(report->n_residuals, 18);
  EXPECT_EQ(report->n_outliers, 0);
  EXPECT_TRUE(report->warnings & kWarnFewSpareDof);
  EXPECT_EQ(report->coverage.axes_covered, 6);
  EXPECT_FALSE(report->coverage.poor);

  // The least-squares fit of the same six poses, for the record: it puts the z pair's 0.7 deg levelling error
  // into the bias (y: 7.6 counts) and misses the magnitude (3.9 mg on the y poses).
  auto fitter = std::make_unique<SensorFitter<double>>();
  auto lsq = std::make_unique<FitReport<double>>();
  fitter->Run(*poses, params);
  fitter->MakeReport(lsq.get());
  const PoseErrors lsq_err = ErrorsOnPoses(labelled, lsq->model.matrix, lsq->model.bias);
  std::printf("least squares on the poses: %.3f mg, %.3f deg\n", lsq_err.max_magnitude_mg,
              lsq_err.max_direction_deg);
  EXPECT_GT(lsq_err.max_magnitude_mg, 3.0);

  // AND the float instantiation (the unit's) gives the same figures.
  auto fposes = std::make_unique<PoseSet<float>>();
  for (const auto& lp : labelled) {
    Pose<float> p;
    p.raw = lp.second.raw.cast<float>();
    p.raw_std = static_cast<float>(lp.second.raw_std);
    p.n_samples = lp.second.n_samples;
    p.ref_dir = lp.second.ref_dir.cast<float>();
    p.has_ref_dir = true;
    p.ref_magnitude = static_cast<float>(kImucalG);
    ASSERT_TRUE(fposes->Add(p));
  }
  SixPoses fsix;
  ASSERT_TRUE(FindSixPoses(*fposes, &fsix));
  auto freport = std::make_unique<FitReport<float>>();
  FitSixPoses(*fposes, fsix, FitParams<float>{}, freport.get());
  ASSERT_TRUE(freport->usable);
  const PoseErrors ferr =
      ErrorsOnPoses(labelled, freport->model.matrix.cast<double>(), freport->model.bias.cast<double>());
  EXPECT_LE(ferr.max_magnitude_mg, 0.5);
  EXPECT_LE(ferr.max_direction_deg, 1.0);
  EXPECT_NEAR(ferr.max_magnitude_mg, err.max_magnitude_mg, 0.01);
}

// Forward model: a sensor with bias, scale, coupling and misalignment (MakeAccel), six poses each tilted by
// up to 0.4 deg about each axis from its nominal direction (levelling errors, unknown to the fit), 500 noisy
// samples per pose. The six-pose method recovers the bias within 3 of its standard errors plus the tilts'
// second-order share, keeps the magnitude below 0.5 mg and the directions within the tilts.
TEST(CalibSixPose, LevellingErrorsGoToTheDirectionsNotTheMagnitude) {
  const test::TruthSensor truth = test::MakeAccel();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tilt(-0.4 / kDegPerRad, 0.4 / kDegPerRad);
  const double noise = 3 * test::kMg;  // per sample per axis
  auto poses = std::make_unique<PoseSet<double>>();
  std::vector<Eigen::Vector3d> true_dirs;
  for (int i = 0; i < 3; ++i) {
    for (double sign : {1.0, -1.0}) {
      Eigen::Vector3d nominal = Eigen::Vector3d::Zero();
      nominal(i) = sign;
      const Eigen::Vector3d dir = (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitZ()) * nominal);
      Pose<double> p = test::MakePose<double>(truth, dir, test::kG, noise, 500, 25.0, rng, true, false);
      p.ref_dir = nominal;  // the fit knows the nominal direction only
      // Per-axis raw noise (MakePose leaves raw_std 0): the sensor's rows applied to isotropic noise.
      p.raw_std = noise * std::sqrt(truth.t_raw_from_body.squaredNorm() / 3.0);
      ASSERT_TRUE(poses->Add(p));
      true_dirs.push_back(dir);
    }
  }
  SixPoses six;
  ASSERT_TRUE(FindSixPoses(*poses, &six));
  auto r = std::make_unique<FitReport<double>>();
  FitSixPoses(*poses, six, FitParams<double>{}, r.get());
  ASSERT_TRUE(r->usable) << FitErrorText(r->error);
  const double counts_per_mps2 = truth.t_raw_from_body.diagonal().mean();
  for (int i = 0; i < 3; ++i) {
    // Tilt share of the bias: g (1 - cos 0.7 deg) / 2 (two tilt angles of 0.4 deg).
    const double tilt_share = 0.5 * test::kG * (1.0 - std::cos(0.7 / kDegPerRad)) * counts_per_mps2;
    EXPECT_LT(std::abs(r->model.bias(i) - truth.bias(i)), 3 * r->bias_std(i) + tilt_share) << i;
  }
  double worst_mag = 0, worst_dir_excess = 0;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d raw =
        truth.Raw(test::kG * true_dirs[static_cast<std::size_t>(k)], 25.0);  // noise-free
    const Eigen::Vector3d a = r->model.matrix * (raw - r->model.bias);
    worst_mag = std::max(worst_mag, std::abs(a.norm() - test::kG) / test::kMg);
    // Angle to the true direction (the one the fit never saw): at most the tilt of the pair's worse pose
    worst_dir_excess = std::max(
        worst_dir_excess,
        std::acos(std::min(1.0, a.normalized().dot(true_dirs[static_cast<std::size_t>(k)]))) * kDegPerRad);
  }
  std::printf("forward model: worst magnitude %.3f mg, worst angle to the true direction %.3f deg\n",
              worst_mag, worst_dir_excess);
  EXPECT_LT(worst_mag, 0.5);
  EXPECT_LT(worst_dir_excess, 1.2);
}

TEST(CalibSixPose, FindSixPosesNeedsExactlyOnePoseOnEachAxisDirection) {
  auto poses = std::make_unique<PoseSet<double>>();
  for (int i = 0; i < 6; ++i) {
    Pose<double> p;
    p.ref_dir = Eigen::Vector3d::Zero();
    p.ref_dir(i / 2) = i % 2 ? -1.0 : 1.0;
    p.has_ref_dir = true;
    p.ref_magnitude = 9.8;
    ASSERT_TRUE(poses->Add(p));
  }
  SixPoses six;
  ASSERT_TRUE(FindSixPoses(*poses, &six));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(six.pose[static_cast<std::size_t>(i)], i);
  bool exclude[kMaxPoses] = {};
  exclude[5] = true;  // five poses
  EXPECT_FALSE(FindSixPoses(*poses, &six, exclude));
  (*poses)[5].ref_dir = Eigen::Vector3d(0.3, 0, -1).normalized();  // 17 deg from -z
  EXPECT_FALSE(FindSixPoses(*poses, &six));
  (*poses)[5].ref_dir = -Eigen::Vector3d::UnitY();  // -y twice, no -z
  EXPECT_FALSE(FindSixPoses(*poses, &six));
  (*poses)[5].ref_dir = -Eigen::Vector3d::UnitZ();
  Pose<double> extra = (*poses)[0];
  ASSERT_TRUE(poses->Add(extra));  // seven poses
  EXPECT_FALSE(FindSixPoses(*poses, &six));
  exclude[5] = false;
  exclude[6] = true;
  EXPECT_TRUE(FindSixPoses(*poses, &six, exclude));
  (*poses)[2].has_ref_dir = false;
  EXPECT_FALSE(FindSixPoses(*poses, &six, exclude));
}

}  // namespace
}  // namespace tn::calib
