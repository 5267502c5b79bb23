// Host benchmark of the navigation estimator (math/ins): IMU samples per second with 5 Hz GNSS position and
// velocity, in double (tnav ins) and float (the target's build). The whole tool on the NaveGo file is
// measured by `tnav ins --json` (cpu_s), see docs/performance.md.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "firmware/app/task_rates.hpp"
#include "math/ins/ins_filter.hpp"

namespace {

// Initialises the filter at t = 1 s with the given NED velocity; false (benchmark skipped) on error.
template <typename T>
bool StartFilter(benchmark::State& state, tn::math::ins::InsFilter<T>* f,
                 const tn::math::Vec3<T>& vel_ned_mps) {
  if (f->Initialize(1000000, {0.7, 0.1, 300.0}, vel_ned_mps, tn::math::Quat<T>::Identity()) !=
      tn::math::ins::InsStatus::kOk) {
    state.SkipWithError("init");
    return false;
  }
  return true;
}

template <typename T>
void BM_InsFilter200HzWithGnss(benchmark::State& state) {
  namespace mi = tn::math::ins;
  using V = tn::math::Vec3<T>;
  mi::InsFilter<T> f;
  uint64_t t_us = 1000000;
  if (!StartFilter<T>(state, &f, V(T(14), T(14), T(0)))) return;
  uint32_t k = 0;
  for (auto _ : state) {
    t_us += tn::app::kImuPeriod_us;
    mi::ImuSample<T> s;
    s.t_us = t_us;
    s.dt_s = tn::app::ImuDt_s<T>();
    s.dtheta_body_rad = V(T(1e-5), T(-2e-5), T(5e-5));
    s.dv_body_mps = V(T(0.002), T(0.001), T(-0.049));
    benchmark::DoNotOptimize(f.AddImu(s));
    if (++k % 40 == 0) {
      const mi::InsOutput<T> o = f.Output();
      mi::GnssSample<T> g;
      g.t_us = t_us;
      g.lat_rad = o.lat_rad;
      g.lon_rad = o.lon_rad;
      g.h_m = o.h_m;
      g.has_vel = true;
      g.vel_ned_mps = o.vel_ned_mps;
      benchmark::DoNotOptimize(f.AddGnss(g));
    }
    benchmark::DoNotOptimize(f.Output());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK_TEMPLATE(BM_InsFilter200HzWithGnss, double);
BENCHMARK_TEMPLATE(BM_InsFilter200HzWithGnss, float);

// The same with the accelerometer array aiding every IMU sample (AddArrayRate; one 6-dof update per 10).
template <typename T>
void BM_InsFilter200HzWithArray(benchmark::State& state) {
  namespace mi = tn::math::ins;
  using V = tn::math::Vec3<T>;
  mi::InsFilter<T> f;
  uint64_t t_us = 1000000;
  if (!StartFilter<T>(state, &f, V::Zero())) return;
  const V w(T(2), T(-1), T(3));  // rad/s
  for (auto _ : state) {
    t_us += tn::app::kImuPeriod_us;
    mi::ImuSample<T> s;
    s.t_us = t_us;
    s.dt_s = tn::app::ImuDt_s<T>();
    s.dtheta_body_rad = w * tn::app::ImuDt_s<T>();
    s.dv_body_mps = V(T(0), T(0), T(-0.049));
    benchmark::DoNotOptimize(f.AddImu(s));
    mi::ArrayRateSample<T> a;
    a.t_us = t_us;
    a.omega_outer_radps2 = w * w.transpose();
    benchmark::DoNotOptimize(f.AddArrayRate(a));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK_TEMPLATE(BM_InsFilter200HzWithArray, double);
BENCHMARK_TEMPLATE(BM_InsFilter200HzWithArray, float);

}  // namespace
