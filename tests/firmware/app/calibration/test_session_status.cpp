// What a SELF_CALIBRATE session returns outside its states (firmware/app/status.hpp): POSE and DONE need a
// session collecting (a failed precondition), a second start while one runs is busy.
#include <gtest/gtest.h>

#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/services.hpp"
#include "tests/support/host_app_rig.hpp"

namespace {

using tn::app::Status;
namespace cal = tn::app::calibration;

TEST(SessionStatus, PoseAndDoneWithoutASessionAreAFailedPrecondition) {
  tn::test::HostAppRig rig;
  cal::Session& s = rig.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kIdle);
  const float up[3] = {0.0f, 0.0f, -1.0f};
  EXPECT_EQ(s.LabelPose(up, "+Z", rig.app.out()), Status::kFailedPrecondition);
  EXPECT_EQ(s.Done(rig.app, rig.app.out()), Status::kFailedPrecondition);
  EXPECT_EQ(s.state(), cal::SessionState::kIdle);
  // The console's words for them stay the command's own.
  EXPECT_NE(rig.Execute("SELF_CALIBRATE DONE").find("ERROR SELF_CALIBRATE DONE: not collecting"),
            std::string::npos);
}

TEST(SessionStatus, SecondStartWhileCollectingIsBusy) {
  tn::test::HostAppRig rig;
  rig.app.Start();
  ASSERT_EQ(rig.Execute("SELF_CALIBRATE ACCEL").find("ERROR"), std::string::npos);
  cal::Session& s = rig.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  const std::string again = rig.Execute("SELF_CALIBRATE ACCEL");
  EXPECT_NE(again.find("ERROR SELF_CALIBRATE: busy"), std::string::npos) << again;
}

}  // namespace
