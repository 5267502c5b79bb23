// The unit's array configuration takes each accelerometer's mounting (FeedConfig::array_axes, signed axes): a
// unit whose sensors 2 and 4 are mounted upside down, told so, decodes and navigates exactly as the aligned
// unit on the same (stationary) motion; told nothing, its array solution is wrong; a mirrored mounting is
// refused at installation. The turned readings are made here from the aligned feed's: C^T f for C =
// diag(1,-1,-1) (a half turn about x) and diag(-1,1,-1) (about y).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "tests/support/app_rig.hpp"
#include "tests/support/forwarding_feed.hpp"

namespace {

class TurnedFeed final : public tn::test::ForwardingFeed {
 public:
  // tell: the config carries the mountings; mirror: it carries a mirror (refused) instead.
  TurnedFeed(bool turned, bool tell, bool mirror = false) : turned_(turned), tell_(tell), mirror_(mirror) {}
  tn::app::nav::FeedConfig Config() const override {
    tn::app::nav::FeedConfig c = inner_.Config();
    if (tell_) {
      const std::int8_t x_half[3] = {1, -2, -3}, y_half[3] = {-1, 2, -3}, mirror[3] = {1, 2, -3};
      std::memcpy(c.array_axes[1], x_half, 3);
      std::memcpy(c.array_axes[3], mirror_ ? mirror : y_half, 3);
    }
    return c;
  }
  bool ReadInertial(std::uint64_t now_us, tn::app::nav::InertialFrame& out) override {
    if (!inner_.ReadInertial(now_us, out)) return false;
    if (turned_) {
      out.array_mps2[1][1] = -out.array_mps2[1][1];
      out.array_mps2[1][2] = -out.array_mps2[1][2];
      out.array_mps2[3][0] = -out.array_mps2[3][0];
      out.array_mps2[3][2] = -out.array_mps2[3][2];
    }
    return true;
  }

 private:
  bool turned_, tell_, mirror_;
};

struct Unit {
  tn::test::AppRig<1024> rig;
  TurnedFeed feed;
  tn::app::nav::NavSystem nav{feed};
  Unit(bool turned, bool tell) : feed(turned, tell) {}
  void Run(std::uint64_t t_us) {
    ASSERT_EQ(nav.Install(rig.app), tn::app::Status::kOk);
    rig.app.Start();
    rig.RunTo(t_us);
  }
};

TEST(NavArrayMounting, TurnedSensorsWithTheirMountingsNavigateAsAligned) {
  Unit aligned(false, false), turned(true, true), untold(true, false);
  aligned.Run(1500000);
  turned.Run(1500000);
  untold.Run(1500000);
  const auto& a = aligned.nav.state();
  const auto& b = turned.nav.state();
  const auto& c = untold.nav.state();
  ASSERT_GT(aligned.rig.app.data().decoded_samples, 250u);
  EXPECT_EQ(turned.rig.app.data().decoded_samples, aligned.rig.app.data().decoded_samples);
  double d_told = 0, d_untold = 0;
  for (int k = 0; k < 3; ++k) {
    d_told += std::fabs(b.alpha_array_radps2[k] - a.alpha_array_radps2[k]) +
              std::fabs(b.omega_array_radps[k] - a.omega_array_radps[k]);
    d_untold += std::fabs(c.alpha_array_radps2[k] - a.alpha_array_radps2[k]);
  }
  EXPECT_LT(d_told, 1e-4);    // float rounding of the turn (exact sign flips: in fact 0)
  EXPECT_GT(d_untold, 10.0);  // gravity read the wrong way up by two sensors: W of order g / 0.05 m
  EXPECT_NEAR(b.roll_rad, a.roll_rad, 1e-6);
  EXPECT_NEAR(b.pitch_rad, a.pitch_rad, 1e-6);
  EXPECT_EQ(b.aligned, a.aligned);
}

TEST(NavArrayMounting, MirroredMountingIsRefused) {
  tn::test::AppRig<1024> rig;
  TurnedFeed feed(true, true, true);
  tn::app::nav::NavSystem nav(feed);
  EXPECT_EQ(nav.Install(rig.app), tn::app::Status::kInvalidArgument);
}

}  // namespace
