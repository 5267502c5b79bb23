// Steady-pose detection on a synthetic stream: still segments separated by motion.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "calib/still_detector.hpp"

namespace tn::calib {
namespace {

TEST(CalibStillDetector, FindsEachStillSegmentAndAveragesIt) {
  // GIVEN 8 still segments of 2 s at 200 Hz (noise 5 counts) joined by 1 s slews between their means,
  // segment 5 at 27.5 degC, the rest at 25 degC
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 5.0);
  StillParams<double> p;
  p.window_samples = 50;
  p.max_std_raw = 15.0;
  auto det = std::make_unique<StillDetector<double>>(p);
  std::vector<Eigen::Vector3d> means;
  for (int s = 0; s < 8; ++s)
    means.emplace_back(1000 * std::cos(s), 1000 * std::sin(s), 300.0 * (s % 3) - 300);
  for (int s = 0; s < 8; ++s) {
    const double temp = s == 5 ? 27.5 : 25.0;
    for (int i = 0; i < 400; ++i)
      ASSERT_TRUE(det->Add(means[s] + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)), temp, true));
    if (s + 1 < 8) {
      for (int i = 0; i < 200; ++i) {
        const double f = i / 200.0;
        ASSERT_TRUE(det->Add((1 - f) * means[s] + f * means[s + 1], 25.0, true));
      }
    }
  }
  ASSERT_TRUE(det->Finish());
  // THEN 8 poses, each mean within 4 sigma of the truth (sigma 5/sqrt(n)), the warm one flagged
  ASSERT_EQ(det->poses().size(), 8);
  for (int s = 0; s < 8; ++s) {
    const Pose<double>& pose = det->poses()[s];
    const double tol = 4.0 * 5.0 / std::sqrt(static_cast<double>(pose.n_samples));
    EXPECT_LT((pose.raw - means[s]).cwiseAbs().maxCoeff(), tol) << s;
    EXPECT_NEAR(pose.raw_std, 5.0, 0.5);
    EXPECT_GE(pose.n_samples, 200u);
  }
  EXPECT_EQ(det->temperature_warnings(), 1);
  EXPECT_NEAR(det->poses()[5].temp_c, 27.5, 1e-9);
}

TEST(CalibStillDetector, NonFiniteSamplesAreRejectedAndEndTheInterval) {
  StillParams<double> p;
  p.window_samples = 10;
  p.min_windows = 2;
  p.trim_windows = 0;
  StillDetector<double> det(p);
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(det.Add(Eigen::Vector3d(1, 2, 3), 0, false));
  ASSERT_TRUE(det.Add(Eigen::Vector3d(NAN, 2, 3), 0, false));
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(det.Add(Eigen::Vector3d(4, 5, 6), 0, false));
  ASSERT_TRUE(det.Finish());
  EXPECT_EQ(det.rejected(), 1u);
  ASSERT_EQ(det.poses().size(), 2);
  EXPECT_EQ(det.poses()[0].raw, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(det.poses()[1].raw, Eigen::Vector3d(4, 5, 6));
}

}  // namespace
}  // namespace tn::calib

namespace tn::calib {
namespace {

template <typename S>
StillParams<S> Params(int window, S max_std, int min_windows, int trim) {
  StillParams<S> p;
  p.window_samples = window;
  p.max_std_raw = max_std;
  p.min_windows = min_windows;
  p.trim_windows = trim;
  return p;
}

// A step from one pose to another that falls exactly on a window boundary leaves both windows
// still; the detector must still see two poses (before the fix it merged them into one averaged pose).
TEST(CalibStillDetector, StepOnAWindowBoundaryGivesTwoPoses) {
  auto det = std::make_unique<StillDetector<double>>(Params(50, 15.0, 4, 1));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 5.0);
  const Eigen::Vector3d a(1000.0, 0.0, 0.0), b(0.0, 1000.0, 0.0);
  for (int i = 0; i < 10 * 50; ++i)
    ASSERT_TRUE(det->Add(a + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)), 0, false));
  for (int i = 0; i < 10 * 50; ++i)
    ASSERT_TRUE(det->Add(b + Eigen::Vector3d(nd(rng), nd(rng), nd(rng)), 0, false));
  ASSERT_TRUE(det->Finish());
  ASSERT_EQ(det->poses().size(), 2);
  EXPECT_LT((det->poses()[0].raw - a).norm(), 5.0);
  EXPECT_LT((det->poses()[1].raw - b).norm(), 5.0);
  // Trimmed: windows 1..8 of each segment (the first and last window of each interval are dropped).
  EXPECT_EQ(det->poses()[0].n_samples, 8u * 50u);
  EXPECT_EQ(det->poses()[0].first_sample, 50u);
  EXPECT_EQ(det->poses()[0].last_sample, 9u * 50u - 1u);
  EXPECT_EQ(det->poses()[1].first_sample, 11u * 50u);
}

// A pose held for a long time is one pose (the bounded detector has no window limit per interval).
TEST(CalibStillDetector, LongStillIntervalIsOnePose) {
  StillDetector<float> det(Params(10, 1.0f, 2, 2));
  for (int i = 0; i < 100000; ++i) ASSERT_TRUE(det.Add(Vec3<float>(9.8f, 0.1f, -0.2f), 0, false));
  ASSERT_TRUE(det.Finish());
  ASSERT_EQ(det.poses().size(), 1);
  EXPECT_EQ(det.poses()[0].n_samples, 100000u - 40u);
  EXPECT_NEAR(det.poses()[0].raw.x(), 9.8f, 1e-5f);
}

}  // namespace
}  // namespace tn::calib
