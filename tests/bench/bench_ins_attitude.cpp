// Host benchmark of the attitude filter (math/ins/attitude_filter.hpp): one IMU sample (prediction; every
// fourth sample also the gravity, heading and rest updates at the default 0.02 s update period and 200 Hz),
// float and double.
#include <benchmark/benchmark.h>

#include <cmath>

#include "firmware/app/task_rates.hpp"
#include "math/ins/attitude_filter.hpp"

namespace {

template <typename T>
void BM_AttitudeFilterSample(benchmark::State& state) {
  using V3 = tn::math::Vec3<T>;
  tn::math::ins::AttitudeFilter<T> f;
  const T dt = tn::app::ImuDt_s<T>();
  const V3 acc(T(0.1), T(-0.2), T(-9.8));
  const V3 mag(T(18), T(2), T(45));
  (void)f.Update(dt, V3::Zero(), acc, mag, true);
  long k = 0;
  for (auto _ : state) {
    const T s = std::sin(T(0.01) * static_cast<T>(k++ & 1023));
    const V3 w(T(0.3) * s, T(-0.2), T(0.5) * s);
    benchmark::DoNotOptimize(f.Update(dt, w, acc, mag, true));
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(f.q_ned_from_body());
}
BENCHMARK_TEMPLATE(BM_AttitudeFilterSample, float);
BENCHMARK_TEMPLATE(BM_AttitudeFilterSample, double);

}  // namespace
