// What NavSystem's hooks return when they refuse a sample (firmware/app/status.hpp): a sample the filter
// cannot take is the caller's invalid argument, a time step that does not advance is out of range; each is
// counted and changes nothing else.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

using tn::app::Status;

tn::app::ImuSample Still(std::uint64_t t_us) {
  tn::app::ImuSample s;
  s.t_us = t_us;
  s.specific_force_body_mps2[2] = -9.80665f;  // level and at rest (docs/conventions.md, specific force)
  s.valid = true;
  return s;
}

TEST(NavStatus, NonFiniteSampleIsAnInvalidArgument) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), Status::kOk);
  tn::app::Mechanizer* mech = rig.app.hooks().mechanizer;
  ASSERT_NE(mech, nullptr);
  tn::app::ImuSample s = Still(5000);
  s.omega_body_radps[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(mech->Update(s), Status::kInvalidArgument);
  s = Still(10000);
  s.specific_force_body_mps2[0] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(mech->Update(s), Status::kInvalidArgument);
  EXPECT_EQ(nav.state().mech_errors, 2u);
  EXPECT_EQ(mech->Update(Still(15000)), Status::kOk);  // a good sample after them is taken
  EXPECT_EQ(nav.state().mech_errors, 2u);
}

TEST(NavStatus, RepeatedTimeAfterAlignmentIsOutOfRange) {
  tn::test::HostAppRig rig;
  tn::app::nav::StationaryFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(rig.app), Status::kOk);
  rig.app.Start();
  rig.RunTo(60000000);  // the stationary feed aligns within its first minute
  ASSERT_TRUE(nav.state().aligned);
  const std::uint32_t before = nav.state().mech_errors;
  const std::uint64_t t_us = nav.state().t_us;
  EXPECT_EQ(rig.app.hooks().mechanizer->Update(Still(t_us)), Status::kOutOfRange);
  EXPECT_EQ(nav.state().mech_errors, before + 1);
  EXPECT_EQ(nav.state().t_us, t_us);  // refused: nothing changed
}

}  // namespace
