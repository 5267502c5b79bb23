// The unit's array-rate aiding (ARRAY AIDING, NavSystem::SetArrayAiding) and the array's health rule for two
// faulty H48Cs, on the whole App (tests/support/app_rig.hpp) with the stationary feed.
// - ARRAY AIDING ON feeds the estimator every 4th (NavParams::array_aiding_every) full decode and the filter
//   closes a window of 10 (InsParams::array_fuse_samples): one 6-dof update per 40 inertial samples, 5 per
//   second at 200 Hz; OFF (the default) none. The setting is stored and comes back at the next install.
// - Two H48Cs stuck (docs/navigation.md, "Degraded array mode"): no array solution, so the inertial samples
//   are rejected (decode_errors, array_unusable_samples) from the moment the monitor names the second one
//   (1 s of identical readings), and STATUS says so.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "tests/support/app_rig.hpp"
#include "tests/support/forwarding_feed.hpp"

namespace {

// The stationary feed with a +-1 mg dither on every H48C axis (a real sensor's noise: the health monitor's
// "stuck" needs readings that changed once), and H48Cs 1 and 3 holding their reading from freeze_us on.
class DitherFeed final : public tn::test::ForwardingFeed {
 public:
  explicit DitherFeed(std::uint64_t freeze_us) : freeze_us_(freeze_us) {}
  bool ReadInertial(std::uint64_t now_us, tn::app::nav::InertialFrame& out) override {
    if (!inner_.ReadInertial(now_us, out)) return false;
    const float d = (++n_ % 2 == 0 ? 1.0f : -1.0f) * 0.0098f;
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 3; ++k) out.array_mps2[i][k] += (i + k) % 2 == 0 ? d : -d;
    }
    if (out.t_us >= freeze_us_) {
      for (int i : {1, 3}) {
        if (!frozen_) {
          for (int k = 0; k < 3; ++k) held_[i][k] = out.array_mps2[i][k];
        }
        for (int k = 0; k < 3; ++k) out.array_mps2[i][k] = held_[i][k];
      }
      frozen_ = true;
    }
    return true;
  }

 private:
  std::uint64_t freeze_us_;
  std::uint64_t n_ = 0;
  bool frozen_ = false;
  float held_[4][3] = {};
};

constexpr std::uint64_t kNever = ~std::uint64_t{0};

// The App with a NavSystem on a DitherFeed, installed and started.
struct Unit {
  tn::test::AppRig<1024> rig;
  DitherFeed feed;
  tn::app::nav::NavSystem nav{feed};
  explicit Unit(std::uint64_t freeze_us = kNever) : feed(freeze_us) {}
  void Start() {
    ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
    rig.app.Start();
  }
};

// Runs until the estimator is aligned (at most 40 s); returns the time.
std::uint64_t RunToAlignment(tn::test::AppRig<1024>& rig, const tn::app::nav::NavSystem& nav) {
  while (!nav.state().aligned && rig.clock.now_us < 40000000) rig.RunFor(100000);
  return rig.clock.now_us;
}

std::uint32_t ArrayWindows(const tn::app::nav::NavSystem& nav) {
  const tn::math::ins::MeasStats& m = nav.state().ekf_meas[tn::math::ins::kMeasArray];
  return m.used + m.rejected;
}

TEST(NavArrayAiding, OffByDefault) {
  Unit u;
  ASSERT_NO_FATAL_FAILURE(u.Start());
  tn::test::AppRig<1024>& rig = u.rig;
  const tn::app::nav::NavSystem& nav = u.nav;
  EXPECT_FALSE(nav.array_aiding());
  ASSERT_LT(RunToAlignment(rig, nav), 40000000u);
  rig.RunFor(5000000);
  EXPECT_EQ(ArrayWindows(nav), 0u);
  EXPECT_NE(rig.Execute("ARRAY AIDING").find("ARRAY aiding OFF accepted 0 rejected 0"), std::string::npos);
}

TEST(NavArrayAiding, OnFeedsOneWindowPerFortySamplesAndIsStored) {
  Unit u;
  ASSERT_NO_FATAL_FAILURE(u.Start());
  tn::test::AppRig<1024>& rig = u.rig;
  const tn::app::nav::NavSystem& nav = u.nav;
  EXPECT_NE(rig.Execute("ARRAY AIDING ON").find("ARRAY aiding ON stored"), std::string::npos);
  EXPECT_TRUE(nav.array_aiding());
  ASSERT_LT(RunToAlignment(rig, nav), 40000000u);
  rig.RunFor(1000000);  // past the first windows (fused 0.31 s late: the unit's fusion delay)
  const std::uint32_t w0 = ArrayWindows(nav);
  EXPECT_GT(w0, 0u);
  // WHEN 10 s more at 200 Hz: 2,000 samples, 500 fed (every 4th), 50 windows of 10.
  rig.RunFor(10000000);
  const std::uint32_t windows = ArrayWindows(nav) - w0;
  EXPECT_GE(windows, 49u);
  EXPECT_LE(windows, 51u);
  // At rest the products (Earth rate only) agree with the gyros: every window passes its gate.
  EXPECT_EQ(nav.state().ekf_meas[tn::math::ins::kMeasArray].rejected, 0u);
  EXPECT_NE(rig.Execute("ARRAY AIDING bad"), "");  // refused (usage), nothing changed
  EXPECT_TRUE(nav.array_aiding());

  // THEN a unit installed again on the same storage starts with the stored setting; OFF is stored too.
  DitherFeed feed2(kNever);
  tn::app::nav::NavSystem again(feed2);
  ASSERT_EQ(again.Install(rig.app), tn::app::Status::kOk);
  EXPECT_TRUE(again.array_aiding());
  EXPECT_NE(rig.Execute("ARRAY AIDING OFF").find("ARRAY aiding OFF stored"), std::string::npos);
  EXPECT_FALSE(tn::app::nav::LoadArrayAiding(rig.app));
}

TEST(NavArrayAiding, StoredBlockRoundTripsAndRefusesOthers) {
  std::uint8_t b[8] = {};
  ASSERT_TRUE(tn::app::nav::EncodeArrayAiding(true, b, sizeof b));
  EXPECT_EQ(b[0], 'T');
  EXPECT_EQ(b[3], 'R');
  bool on = false;
  ASSERT_TRUE(tn::app::nav::DecodeArrayAiding(b, sizeof b, on));
  EXPECT_TRUE(on);
  b[5] = 2;  // an unknown flag
  EXPECT_FALSE(tn::app::nav::DecodeArrayAiding(b, sizeof b, on));
  EXPECT_FALSE(tn::app::nav::DecodeArrayAiding(b, 7, on));
}

// The 1-sigma of one entry of W = A P: the 100 mm cube's P has P^T P = 100 I (ArrayRateSample's contract):
// 5 mg -> 0.049 x 10 = 0.49 rad/s^2.
TEST(NavArrayAiding, RateNoiseOfTheCube) {
  const auto dec = tn::math::AccelArrayDecoder<float, 4>::Create(tn::math::CubeArrayPositions<float>(0.1f));
  ASSERT_TRUE(dec.ok());
  EXPECT_NEAR(tn::app::nav::ArrayRateStd_radps2(dec->P(), 0.049f), 0.49f, 1e-4f);
}

TEST(NavArrayHealth, TwoStuckH48csAreRejectedAndCounted) {
  // GIVEN H48Cs 1 and 3 frozen from 20 s (after alignment), the monitor names both at 21 s.
  Unit u(20000000);
  ASSERT_NO_FATAL_FAILURE(u.Start());
  tn::test::AppRig<1024>& rig = u.rig;
  const tn::app::nav::NavSystem& nav = u.nav;
  rig.RunTo(20000000);
  ASSERT_TRUE(nav.state().aligned);
  EXPECT_EQ(nav.state().decode_errors, 0u);
  rig.RunTo(23000000);
  // THEN the samples from 21 s on (2 s at 200 Hz: 400) are rejected and counted, none decoded degraded.
  const tn::app::nav::NavState& s = nav.state();
  EXPECT_GE(s.array_unusable_samples, 398u);
  EXPECT_LE(s.array_unusable_samples, 402u);
  EXPECT_EQ(s.decode_errors, s.array_unusable_samples);
  EXPECT_EQ(s.degraded_samples, 0u);
  EXPECT_EQ(tn::app::nav::NavHealth::ArrayExclusion(s.health), tn::app::nav::kArrayUnusable);
  // The estimator saw no inertial sample since: its time stopped at the last good one.
  EXPECT_LT(s.t_us, 21000000u);
  const std::string status = rig.Execute("STATUS");
  EXPECT_NE(status.find("h48c1 stuck since 20.000 s"), std::string::npos) << status;
  EXPECT_NE(status.find("array unusable (more than one H48C faulty: no array solution, inertial samples "
                        "rejected)"),
            std::string::npos)
      << status;
}

}  // namespace
