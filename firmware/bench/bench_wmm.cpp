// Target benchmarks: one WMM2025 evaluation in float (the 1 Hz / on-move update) and one compass solution,
// instructions per call on the emulated Cortex-M4 (see firmware/bench/target_bench.hpp).
#include "firmware/bench/target_bench.hpp"
#include "math/compass.hpp"
#include "math/magnetic_model.hpp"

namespace {
volatile float g_lat_rad = 0.6984f;  // Boulder, CO
volatile float g_lon_rad = -1.8373f;
volatile float g_height_m = 1655.0f;
volatile float g_year = 2026.5f;
}  // namespace

TN_TARGET_BENCH(wmm_evaluate_float, 10) {
  const auto r = tn::math::EvaluateWmm2025<float>(g_lat_rad, g_lon_rad, g_height_m, g_year);
  tn::bench::DoNotOptimize(&r);
}

TN_TARGET_BENCH(compass_float, 10) {
  tn::math::CompassInput<float> in;
  in.specific_force_body_mps2 = Eigen::Vector3f(1.2f, -0.8f, -9.7f);
  in.mag_body_nt = Eigen::Vector3f(18000.f, -6000.f, 44000.f);
  const tn::math::CompassReference<float> ref{0.14f, 1.15f, 49000.f, 20000.f};
  const auto r = tn::math::ComputeCompass(in, ref);
  tn::bench::DoNotOptimize(&r);
}
