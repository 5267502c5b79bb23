// Target instruction counts of the calibration fit (float, the firmware's precision), 256 poses (the
// maximum). calib_fit_begin_256: pass one (validation, normalisation, ellipsoid, first cost evaluation).
// calib_fit_begin_step_256: the same plus exactly one Levenberg-Marquardt iteration; the cost of one
// background-task call is the difference of the two.
#include <cmath>

#include "calib/fit.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/units.hpp"

namespace {
tn::calib::PoseSet<float> g_poses;
tn::calib::SensorFitter<float> g_fitter;
bool g_filled = false;

void Fill() {
  if (g_filled) return;
  g_filled = true;
  for (int k = 0; k < tn::calib::kMaxPoses; ++k) {
    const float zc = 1.0f - (2.0f * static_cast<float>(k) + 1.0f) / static_cast<float>(tn::calib::kMaxPoses);
    const float r = std::sqrt(1.0f - zc * zc);
    const float a = 2.399963f * static_cast<float>(k);
    tn::calib::Pose<float> p;
    p.raw = tn::calib::Vec3<float>(300.0f + 1100.0f * r * std::cos(a), -200.0f + 950.0f * r * std::sin(a),
                                   100.0f + 1020.0f * zc);
    p.ref_magnitude = tn::math::kStandardGravityF_mps2;
    (void)g_poses.Add(p);
  }
}
// Filled during static initialisation so the first measured call does not pay for the 256 sin/cos pairs.
const bool g_filled_at_init = (Fill(), true);
}  // namespace

TN_TARGET_BENCH(calib_fit_begin_256, 3) {
  Fill();
  const tn::calib::FitError e = g_fitter.Begin(g_poses, tn::calib::FitParams<float>{});
  tn::bench::DoNotOptimize(&e);
}

TN_TARGET_BENCH(calib_fit_begin_step_256, 3) {
  Fill();
  (void)g_fitter.Begin(g_poses, tn::calib::FitParams<float>{});
  const tn::calib::FitState s = g_fitter.Step();
  tn::bench::DoNotOptimize(&s);
}

// Block-wise fit (FitParams::poses_per_step = 32, as SELF_CALIBRATE slices it): Begin without the first cost
// (validation, normalisation, pass one), then single Step() calls (the solve, or one block of 32 poses).
TN_TARGET_BENCH(calib_fit_begin_blocks_256, 3) {
  Fill();
  tn::calib::FitParams<float> p;
  p.poses_per_step = 32;
  const tn::calib::FitError e = g_fitter.Begin(g_poses, p);  // (g_fitter: the other cases Begin it again)
  tn::bench::DoNotOptimize(&e);
}

namespace {
tn::calib::SensorFitter<float> g_block_fitter;
tn::calib::FitParams<float> BlockParams() {
  tn::calib::FitParams<float> p;
  p.poses_per_step = 32;
  return p;
}
// Begun during static initialisation: the repeats below are consecutive Step() calls of one fit (8
// initial-cost blocks, then per iteration the solve and 8 trial-cost blocks); max is the slice a background
// task must fit.
const bool g_block_begun =
    (Fill(), g_block_fitter.Begin(g_poses, BlockParams()) == tn::calib::FitError::kNone);
}  // namespace

TN_TARGET_BENCH(calib_fit_step_block32_256, 40) {
  const tn::calib::FitState s = g_block_begun ? g_block_fitter.Step() : tn::calib::FitState::kFailed;
  tn::bench::DoNotOptimize(&s);
}

namespace {
tn::calib::SensorFitter<float> g_done_fitter;
tn::calib::FitReport<float> g_report;
// A fit run to its end during static initialisation: the case below is MakeReport() alone, the slice
// SELF_CALIBRATE gives it after the fit's last Step() (standard errors, residuals, coverage, verdict).
const bool g_done = (Fill(), g_done_fitter.Run(g_poses, BlockParams()) != tn::calib::FitState::kRunning);
}  // namespace

TN_TARGET_BENCH(calib_fit_report_256, 3) {
  if (g_done) g_done_fitter.MakeReport(&g_report);
  tn::bench::DoNotOptimize(&g_report.residual_rms);
}
