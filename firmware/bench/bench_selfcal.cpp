// Target instruction counts of SELF_CALIBRATE (float, the firmware's precision):
//  selfcal_collect_sample: what the session adds to one 200 Hz acquisition cycle (four steady-pose
//  detectors). selfcal_apply_imu: the acquisition path's calibration of the four accelerometers and the gyro
//  triad. selfcal_fit_begin_96 / selfcal_fit_begin_step_96: one sensor's fit on the original procedure's 96
//  poses; a background slice is either pass one (begin) or one LM iteration (the difference of the two).
#include <cmath>

#include "calib/fit.hpp"
#include "calib/still_detector.hpp"
#include "firmware/app/calibration/apply.hpp"
#include "firmware/bench/target_bench.hpp"

namespace {

tn::calib::PoseSet<float> g_poses96;
tn::calib::SensorFitter<float> g_fitter96;
bool g_filled = false;

void Fill96() {
  if (g_filled) return;
  g_filled = true;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 32; ++i) {
      const float t = 6.2831853f * static_cast<float>(i) / 32.0f;
      float u[3] = {0.0f, 0.0f, 0.0f};
      u[(axis + 1) % 3] = std::cos(t);
      u[(axis + 2) % 3] = std::sin(t);
      tn::calib::Pose<float> p;
      p.raw = tn::calib::Vec3<float>(0.3f + 9.0f * u[0], -0.2f + 10.5f * u[1], 0.1f + 9.7f * u[2]);
      p.ref_magnitude = 9.80620f;
      (void)g_poses96.Add(p);
    }
  }
}

// One detector fed the four sensors' samples in turn: the same four Add calls per 200 Hz sample as the unit's
// four detectors, in a quarter of the RAM (a detector holds its pose store: four no longer fit the bench
// image beside the other cases).
tn::calib::StillDetector<float> g_det(tn::calib::StillParams<float>{});
float g_phase = 0.0f;

}  // namespace

TN_TARGET_BENCH(selfcal_collect_sample, 200) {
  g_phase += 0.001f;
  for (int s = 0; s < 4; ++s) {
    const bool ok =
        g_det.Add(tn::calib::Vec3<float>(0.01f * g_phase, -9.8f + g_phase * 0.001f, 0.2f), 0.0f, false);
    tn::bench::DoNotOptimize(&ok);
  }
}

TN_TARGET_BENCH(selfcal_apply_imu, 20) {
  static tn::app::calibration::CalibrationSet set;
  set.valid_mask = 0x1F;
  tn::app::ImuRaw raw;
  for (int s = 0; s < 4; ++s) raw.accel_sensor_mps2[s][2] = -9.8f + g_phase;
  tn::app::calibration::ApplyImu(set, raw);
  tn::bench::DoNotOptimize(&raw);
}

TN_TARGET_BENCH(selfcal_fit_begin_96, 3) {
  Fill96();
  const tn::calib::FitError e = g_fitter96.Begin(g_poses96, tn::calib::FitParams<float>{});
  tn::bench::DoNotOptimize(&e);
}

TN_TARGET_BENCH(selfcal_fit_begin_step_96, 3) {
  Fill96();
  (void)g_fitter96.Begin(g_poses96, tn::calib::FitParams<float>{});
  const tn::calib::FitState s = g_fitter96.Step();
  tn::bench::DoNotOptimize(&s);
}
