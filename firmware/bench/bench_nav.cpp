// Target instruction-count benchmarks for the navigation math (float, Cortex-M4F): one strapdown step from
// increments and from omega+alpha, the output computation, geodesy conversions and normal gravity.
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/geodesy.hpp"
#include "math/gravity.hpp"
#include "math/gyro_drift.hpp"
#include "math/strapdown.hpp"

namespace {

using V = tn::math::Vec3<float>;

tn::math::Strapdown<float>& Nav() {
  static tn::math::Strapdown<float> nav;
  if (!nav.initialized()) {
    (void)nav.Init({0.8f, 0.2f, 350.0f}, V(30.0f, -5.0f, 0.5f), tn::math::Quat<float>::Identity());
  }
  return nav;
}

}  // namespace

TN_TARGET_BENCH(strapdown_step_increments_float, 20) {
  static const V dtheta(1e-3f, -2e-3f, 5e-4f);
  static const V dv(0.01f, 0.002f, -0.049f);
  const tn::math::StrapdownStatus s = Nav().UpdateIncrements(dtheta, dv, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&s);
}

TN_TARGET_BENCH(strapdown_step_omega_alpha_float, 20) {
  static const V w(0.2f, -0.4f, 0.1f), a(0.5f, 0.1f, -0.2f), f(2.0f, 0.4f, -9.8f);
  const tn::math::StrapdownStatus s = Nav().UpdateOmegaAlpha(w, a, f, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&s);
}

TN_TARGET_BENCH(strapdown_output_float, 10) {
  static tn::math::NavOutput<float> out;
  out = Nav().Output();
  tn::bench::DoNotOptimize(&out);
}

TN_TARGET_BENCH(geodetic_from_ecef_float, 10) {
  static const V r(4449028.0f, 784483.7f, 4487419.0f);
  static tn::math::Geodetic<float> g;
  const auto res = tn::math::GeodeticFromEcef<float>(r);
  if (res.ok()) g = *res;
  tn::bench::DoNotOptimize(&g);
}

TN_TARGET_BENCH(ecef_from_geodetic_float, 10) {
  // Inputs through volatiles: with literal arguments GCC folds the whole conversion to three stores.
  static volatile float lat_rad = 0.8f, lon_rad = 0.2f, h_m = 350.0f;
  static V r;
  r = tn::math::EcefFromGeodeticUnchecked<float>({lat_rad, lon_rad, h_m});
  tn::bench::DoNotOptimize(&r);
}

TN_TARGET_BENCH(normal_gravity_ned_float, 10) {
  static volatile float sin_lat = 0.70710677f, cos_lat = 0.70710677f, h_m = 350.0f;
  static V g;
  g = tn::math::NormalGravityNed_mps2<float>(sin_lat, cos_lat, h_m);
  tn::bench::DoNotOptimize(&g);
}

// In-mission gyro drift estimator, one 200 Hz sample: min = an ordinary sample, max = the sample that closes
// a 1 s window and refits the temperature line over the bins (400 runs cover two windows).
TN_TARGET_BENCH(gyro_drift_add_float, 400) {
  static tn::math::GyroDriftEstimator<float> est;
  static std::uint32_t i = 0;
  ++i;
  const float wobble = 1e-4f * static_cast<float>(i % 7);
  const V w(0.0105f + wobble, -0.0087f, 0.0052f - wobble), f(0.01f, -0.02f, -9.806f);
  est.Add(w, tn::math::RateReference::kStill, V::Zero(), f, 25.0f + 0.01f * static_cast<float>(i / 200u));
  tn::bench::DoNotOptimize(&est);
}
