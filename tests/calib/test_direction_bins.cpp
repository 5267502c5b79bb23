// Direction binning (calib/direction_bins.hpp) and the noise estimate from the samples
// (calib/noise_estimate.hpp), checked on an independent forward model (tests/calib/synth_session.hpp): a
// magnetometer with known hard and soft iron, turned smoothly through the sphere, with white noise of known
// sigma.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "calib/direction_bins.hpp"
#include "calib/fit.hpp"
#include "calib/noise_estimate.hpp"
#include "tests/calib/synth_session.hpp"

namespace tn::calib {
namespace {

constexpr double kF_nt = 50000.0;

// Every sample its own pose, in memory (the host tool streams the same from its file).
class VectorSource final : public PoseSource<double> {
 public:
  explicit VectorSource(const std::vector<Eigen::Vector3d>& raw) {
    for (const auto& x : raw) {
      Pose<double> p;
      p.raw = x;
      p.ref_magnitude = 50000.0;
      poses_.push_back(p);
    }
  }
  int count() const override { return static_cast<int>(poses_.size()); }
  const Pose<double>& at(int k) const override { return poses_[static_cast<std::size_t>(k)]; }

 private:
  std::vector<Pose<double>> poses_;
};

std::vector<Eigen::Vector3d> Capture(const test::TruthSensor& s, int n, double noise_nt, unsigned seed,
                                     double turns = 20.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, noise_nt);
  std::vector<Eigen::Vector3d> raw;
  for (const auto& d : test::HandRotatedDirections(n, turns))
    raw.push_back(s.Raw(kF_nt * d, 25.0) + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  return raw;
}

TEST(CalibNoiseEstimate, SecondDifferencesRecoverTheNoiseOfASmoothlyTurnedSensor) {
  const auto truth = test::MakeMag();
  for (double sigma : {30.0, 300.0, 1000.0}) {
    NoiseEstimator<double> est;
    for (const auto& x : Capture(truth, 5000, sigma, 7)) est.Add(x);
    // 15,000 differences: the median's own scatter is ~1%, the histogram's resolution ~1%.
    EXPECT_NEAR(est.Sigma(), sigma, 0.05 * sigma) << sigma;
  }
}

TEST(CalibNoiseEstimate, LogHistogramMedianMatchesTheExactMedian) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> ln(2.0, 1.5);
  LogHistogram<double, 64> h(1e-9);
  std::vector<double> v;
  for (int i = 0; i < 20001; ++i) {
    v.push_back(ln(rng));
    h.Add(v.back());
  }
  std::nth_element(v.begin(), v.begin() + 10000, v.end());
  EXPECT_NEAR(h.Quantile(0.5), v[10000], 0.01 * v[10000]);
}

TEST(CalibDirectionBins, FiveThousandSamplesBinnedRecoverTheTruthWithinStandardErrors) {
  const auto truth = test::MakeMag();
  const double sigma = 250.0;  // 0.5% of the field per axis
  const auto raw = Capture(truth, 5000, sigma, 21);
  NoiseEstimator<double> est;
  for (const auto& x : raw) est.Add(x);
  auto poses = std::make_unique<PoseSet<double>>();
  DirectionBinner<double> bins;
  ASSERT_TRUE(bins.Begin(poses.get(), 256));
  EXPECT_EQ(bins.cells(), 216);
  for (const auto& x : raw) bins.Add(x);
  EXPECT_GT(bins.covered_fraction(), 0.95);
  const int n = bins.Finish(est.Sigma());
  ASSERT_GE(n, 200);
  ASSERT_LE(n, 216);
  std::uint32_t total = 0;
  for (int k = 0; k < n; ++k) {
    (*poses)[k].ref_magnitude = kF_nt;
    total += (*poses)[k].n_samples;
  }
  EXPECT_GT(total, 4700u);  // restarts lose only the samples binned around an early, wrong centre
  FitParams<double> params;
  params.noise_raw = est.Sigma();
  auto fitter = std::make_unique<SensorFitter<double>>();
  fitter->Run(*poses, params);
  auto r = std::make_unique<FitReport<double>>();
  fitter->MakeReport(r.get());
  ASSERT_TRUE(r->usable) << FitErrorText(r->error);
  EXPECT_EQ(r->warnings & kWarnFewSpareDof, 0u);
  EXPECT_LT(r->noise_ratio, 3.0);
  // Magnitude-only: the bias and the upper-triangular part of A are determined.
  const Eigen::Matrix3d u = test::TriangularPart(truth.A());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r->model.bias(i) - truth.bias(i)), 3.0 * r->bias_std(i) + 1e-9) << i;
    for (int j = i; j < 3; ++j)
      EXPECT_LT(std::abs(r->model.matrix(i, j) - u(i, j)), 3.0 * r->matrix_std(i, j) + 1e-9) << i << j;
  }
  // Calibrated magnitude of fresh samples within the noise (the radial noise is sigma per sample).
  double sq = 0;
  const auto fresh = Capture(truth, 2000, 0.0, 5, 13.0);
  for (const auto& x : fresh) sq += std::pow(Apply(r->model, x, 0.0).norm() - kF_nt, 2);
  EXPECT_LT(std::sqrt(sq / fresh.size()), 0.2 * sigma);
}

// The same capture, every sample its own pose (5,000 poses through a PoseSource, more than the N = 256 the
// report's per-pose arrays hold): the fitter streams them and recovers the truth within its standard errors.
TEST(CalibDirectionBins, FiveThousandSinglePosesStreamedRecoverTheTruth) {
  const auto truth = test::MakeMag();
  const auto raw = Capture(truth, 5000, 250.0, 21);
  NoiseEstimator<double> est;
  for (const auto& x : raw) est.Add(x);
  VectorSource all(raw);
  FitParams<double> params;
  params.noise_raw = est.Sigma();
  auto fitter = std::make_unique<SensorFitter<double>>();
  fitter->Run(all, params);
  auto r = std::make_unique<FitReport<double>>();
  fitter->MakeReport(r.get());
  ASSERT_TRUE(r->usable) << FitErrorText(r->error);
  EXPECT_EQ(r->n_poses_used, 5000);
  EXPECT_EQ(r->n_residuals, 5000);
  EXPECT_NEAR(r->noise_ratio, 1.0, 0.1);  // single samples: the residual is the radial noise itself
  const Eigen::Matrix3d u = test::TriangularPart(truth.A());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r->model.bias(i) - truth.bias(i)), 3.0 * r->bias_std(i)) << i;
    for (int j = i; j < 3; ++j)
      EXPECT_LT(std::abs(r->model.matrix(i, j) - u(i, j)), 3.0 * r->matrix_std(i, j)) << i << j;
  }
}

TEST(CalibDirectionBins, OneHemisphereShowsWhereTheGapsAre) {
  const auto truth = test::MakeMag();
  std::mt19937 rng(2);
  std::normal_distribution<double> nd(0.0, 100.0);
  auto poses = std::make_unique<PoseSet<double>>();
  DirectionBinner<double> bins;
  ASSERT_TRUE(bins.Begin(poses.get(), 96));
  EXPECT_EQ(bins.cells(), 96);
  bins.SetCentre(truth.bias);
  for (const auto& d : test::HandRotatedDirections(4000)) {
    if (d.z() < 0.1) continue;  // the field never points along -Z: the unit was never turned upside down
    bins.Add(truth.Raw(kF_nt * d, 25.0) + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  }
  EXPECT_LT(bins.covered_fraction(), 0.6);
  EXPECT_EQ(bins.face_covered(5), 0);   // -Z
  EXPECT_EQ(bins.face_covered(4), 16);  // +Z: all 4 x 4 cells
  EXPECT_GT(bins.face_covered(0), 4);
  EXPECT_LT(bins.face_covered(0), 16);
}

TEST(CalibDirectionBins, BadArgumentsAndNonFiniteSamples) {
  auto poses = std::make_unique<PoseSet<double>>();
  DirectionBinner<double> bins;
  EXPECT_FALSE(bins.Begin(poses.get(), 23));
  EXPECT_FALSE(bins.Begin(poses.get(), 257));
  EXPECT_FALSE(bins.Begin(nullptr, 100));
  ASSERT_TRUE(bins.Begin(poses.get(), 24));
  bins.Add(Eigen::Vector3d(NAN, 0, 0));
  EXPECT_EQ(bins.rejected(), 1u);
  EXPECT_EQ(bins.Finish(0.0), 0);
  EXPECT_EQ(poses->size(), 0);
}

}  // namespace
}  // namespace tn::calib
