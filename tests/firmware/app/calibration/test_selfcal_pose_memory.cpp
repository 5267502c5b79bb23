// SELF_CALIBRATE's compact pose memory (firmware/app/calibration/session.*): the session keeps
// its still poses as 36-byte StoredPose records instead of calib::Pose<float> in a PoseSet per sensor. The
// reference here is the calib library used directly, as the session did before: calib::StillDetector<float>
// with its own 256-pose PoseSet on the same 200 Hz samples (a second observer on the acquisition tap), and
// calib::SensorFitter<float> run on that PoseSet. Poses and fits must be the same bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "calib/fit.hpp"
#include "calib/still_detector.hpp"
#include "firmware/app/calibration/apply.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/hooks.hpp"
#include "firmware/app/services.hpp"
#include "tests/firmware/selfcal_rig.hpp"

namespace {

using namespace tn::selfcal_test;
namespace cal = tn::app::calibration;

// The library path: one StillDetector<float> (256 poses) per accelerometer, fed what the session is fed.
class ReferenceDetectors final : public tn::app::SensorObserver {
 public:
  ReferenceDetectors()
      : det_{Det(cal::DefaultConfig(cal::SensorKind::kAccel).still),
             Det(cal::DefaultConfig(cal::SensorKind::kAccel).still),
             Det(cal::DefaultConfig(cal::SensorKind::kAccel).still),
             Det(cal::DefaultConfig(cal::SensorKind::kAccel).still)} {}
  void OnImu(tn::app::UnitContext& unit, const tn::app::ImuRaw& raw) override {
    if (!cal::SessionActive(unit) || unit.session.state() != cal::SessionState::kCollecting) return;
    const bool has_temp = tn::app::ImuTempUsable(raw.imu_temp_c);
    for (int c = 0; c < 4; ++c) {
      const float* v = raw.accel_sensor_mps2[c];
      EXPECT_TRUE(
          det_[c].Add(tn::calib::Vec3<float>(v[0], v[1], v[2]), has_temp ? raw.imu_temp_c : 0.0f, has_temp));
    }
  }
  tn::calib::PoseSet<float>& Finish(int c, float ref_magnitude) {
    EXPECT_TRUE(det_[c].Finish());
    tn::calib::PoseSet<float>& ps = det_[c].poses();
    for (int k = 0; k < ps.size(); ++k) ps[k].ref_magnitude = ref_magnitude;
    return ps;
  }

 private:
  using Det = tn::calib::StillDetector<float>;
  Det det_[4];
};

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename M>
bool SameBits(const M& a, const M& b) {
  for (int i = 0; i < a.size(); ++i) {
    if (!SameBits(a(i), b(i))) return false;
  }
  return true;
}

// A warming unit (temperature terms fitted: temp_c, n_samples and raw_std all matter) on the 96 vise poses.
TEST(SelfCalPoseMemory, StoredPosesAndFitsAreTheLibraryDetectorsBitForBit) {
  Rig r;
  const double g = 9.80620;  // WGS84 normal gravity at 45 deg, 0 m (the session's reference below)
  ScriptedImu imu(MakeArray(), ViseDirections96(), g, 2.0, 0.5, &r.clock, 100);
  imu.temp0_c = 15.0;
  imu.temp_rate_cps = 0.05;  // 12 C over the 240 s session
  r.app.hooks().imu_source = &imu;
  ReferenceDetectors ref;  // fed the samples the session collects
  ASSERT_TRUE(r.app.services().front_end.Attach(&ref, tn::app::kStreamImu));
  const std::string started = r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  ASSERT_NE(started.find("collecting"), std::string::npos) << started;
  r.RunFor(static_cast<std::uint64_t>(imu.SessionSeconds() * 1e6));
  cal::Session& s = r.app.services().session;
  r.app.console().Execute("SELF_CALIBRATE DONE");
  r.app.services().front_end.Detach(&ref);
  ASSERT_EQ(s.state(), cal::SessionState::kFitting) << r.uart.tx;
  const std::uint64_t end = r.clock.now_us + 120000000;
  while (s.state() != cal::SessionState::kIdle && r.clock.now_us < end) r.RunFor(5000);
  ASSERT_EQ(s.state(), cal::SessionState::kIdle);

  tn::calib::FitParams<float> params;
  params.poses_per_step = cal::Session::kPosesPerSlice;  // as the session fits
  for (int c = 0; c < 4; ++c) {
    const cal::SessionPoses& got = s.pose_set(static_cast<std::size_t>(c));
    const tn::calib::PoseSet<float>& want = ref.Finish(c, got[0].ref_magnitude);
    ASSERT_EQ(got.size(), 96) << c;
    ASSERT_EQ(want.size(), got.size()) << c;
    for (int k = 0; k < want.size(); ++k) {
      const tn::calib::Pose<float> p = got[k];
      const tn::calib::Pose<float>& q = want[k];
      EXPECT_TRUE(SameBits(p.raw, q.raw)) << c << " pose " << k;
      EXPECT_TRUE(SameBits(p.temp_c, q.temp_c)) << c << " pose " << k;
      EXPECT_TRUE(SameBits(p.raw_std, q.raw_std)) << c << " pose " << k;
      EXPECT_EQ(p.n_samples, q.n_samples);
      EXPECT_EQ(p.first_sample, q.first_sample);
      EXPECT_EQ(p.last_sample, q.last_sample);
      EXPECT_EQ(p.has_temp, q.has_temp);
      EXPECT_TRUE(q.has_temp);
      EXPECT_FALSE(p.has_ref_dir);
      EXPECT_EQ(p.spread2, 0.0f);
    }
    EXPECT_NEAR(got[0].ref_magnitude, 9.80620f, 1e-4f);  // the session's WGS84 reference at 45 deg

    tn::calib::SensorFitter<float> lib;
    lib.Run(want, params);
    cal::Session::Report lib_rep;
    lib.MakeReport(&lib_rep);
    const cal::Session::Report& rep = s.report(static_cast<std::size_t>(c));
    ASSERT_TRUE(rep.usable) << c;
    EXPECT_TRUE(rep.temperature_fitted) << c;
    EXPECT_EQ(rep.iterations, lib_rep.iterations) << c;
    EXPECT_TRUE(SameBits(rep.model.matrix, lib_rep.model.matrix)) << c;
    EXPECT_TRUE(SameBits(rep.model.bias, lib_rep.model.bias)) << c;
    EXPECT_TRUE(SameBits(rep.model.bias_drift_per_c, lib_rep.model.bias_drift_per_c)) << c;
    EXPECT_TRUE(SameBits(rep.model.scale_drift_per_c, lib_rep.model.scale_drift_per_c)) << c;
    EXPECT_TRUE(SameBits(rep.residual_rms, lib_rep.residual_rms)) << c;
    EXPECT_TRUE(SameBits(rep.matrix_std, lib_rep.matrix_std)) << c;
    EXPECT_TRUE(SameBits(rep.noise_ratio, lib_rep.noise_ratio)) << c;
    for (int k = 0; k < want.size(); ++k)
      EXPECT_TRUE(SameBits(rep.pose_residual[k], lib_rep.pose_residual[k]));
  }
}

// Label directions are kept once per distinct direction (the POSE command names six); the 17th distinct one
// is refused and changes nothing, a repeated one is always accepted.
TEST(SelfCalPoseMemory, SeventeenthDistinctLabelDirectionIsRefusedAndChangesNothing) {
  Rig r;
  ScriptedImu imu(MakeArray(), ViseDirections96(), 9.80620, 2.0, 0.5, &r.clock, 100);
  r.app.hooks().imu_source = &imu;
  r.Type("SELF_CALIBRATE ACCEL 45 0\r");
  cal::Session& s = r.app.services().session;
  ASSERT_EQ(s.state(), cal::SessionState::kCollecting);
  tn::app::TextOut& out = r.app.out();
  for (int d = 0; d < cal::Session::kMaxLabelDirs; ++d) {
    const float a = 0.1f * static_cast<float>(d);
    const float up[3] = {std::cos(a), std::sin(a), 0.0f};
    ASSERT_EQ(s.LabelPose(up, "D", out), tn::app::Status::kOk) << d;
  }
  r.uart.tx.clear();
  const float again[3] = {1.0f, 0.0f, 0.0f};  // direction 0 again
  EXPECT_EQ(s.LabelPose(again, "+X", out), tn::app::Status::kOk);
  const std::string before = r.uart.tx;
  const float new_dir[3] = {0.0f, 0.0f, 1.0f};
  EXPECT_EQ(s.LabelPose(new_dir, "+Z", out), tn::app::Status::kInvalidArgument);
  EXPECT_EQ(r.uart.tx, before);  // nothing printed
  EXPECT_EQ(s.state(), cal::SessionState::kCollecting);
  EXPECT_TRUE(s.Abort(r.app, out));
}

// Static memory: StoredPose is 36 bytes (calib::Pose<float> 56), so the 1,024 pose records are 20,480 bytes
// smaller than four PoseSet<float>s, and the Session object without them is what remains (fitter, reports,
// detectors). The board image's limits are checked by toolchain/check_board_size.py.
TEST(SelfCalPoseMemory, PoseRecordsAreSmallerThanLibraryPoses) {
  EXPECT_EQ(sizeof(cal::StoredPose), 36u);
  EXPECT_EQ(sizeof(tn::calib::Pose<float>), 56u);
  EXPECT_LE(sizeof(cal::Session) + cal::Session::kPoseMemoryBytes, 72304u - 20u * 1024u);
}

}  // namespace
