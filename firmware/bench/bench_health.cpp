// Target instruction counts of the issue-13 additions that run at 200 Hz: the degraded array decode (one H48C
// left out, math/array_degraded.hpp) and one sensor-health sample (drivers/common/sensor_health.hpp). Figures
// for docs/performance.md, not tests.
#include "drivers/common/sensor_health.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/accel_array.hpp"
#include "math/array_degraded.hpp"

namespace {

using Vec3f = Eigen::Vector3f;

struct DegradedFixture {
  Eigen::Matrix<float, 3, 4> r;
  std::array<Vec3f, 4> f;
  DegradedFixture() {
    const auto pos = tn::math::CubeArrayPositions<float>(0.1f);
    auto d = tn::math::AccelArrayDecoder<float, 4>::Create(pos);
    if (d.ok()) r = d->R();
    std::array<Vec3f, 4> rc;
    for (int i = 0; i < 4; ++i) rc[static_cast<std::size_t>(i)] = r.col(i);
    f = tn::math::AccelArrayForward<float, 4>(rc, Vec3f(0.1f, -0.2f, -9.8f), Vec3f(0.5f, -1.0f, 2.0f),
                                              Vec3f(0.3f, -0.4f, 6.28f));
  }
};
DegradedFixture g_degraded;
// The unit's H48C limits (nav_health.cpp): 1 s of identical samples is stuck, 10 missed periods is silent.
tn::drivers::SignalMonitor g_monitor(tn::drivers::SignalLimits{29.1f, tn::app::kImuRate_hz,
                                                               10u * tn::app::kImuPeriod_us});

}  // namespace

TN_TARGET_BENCH(array_decode_without_one_f32, 32) {
  auto m = tn::math::DecodeArrayWithout<float, 4>(g_degraded.r, g_degraded.f, 2, Vec3f(0.3f, -0.4f, 6.28f));
  tn::bench::DoNotOptimize(&m);
}

TN_TARGET_BENCH(sensor_health_sample_3axis, 32) {
  static std::uint64_t t = 0;
  static float v[3] = {0.1f, -0.2f, -9.8f};
  v[0] += 1e-4f;
  t += tn::app::kImuPeriod_us;
  g_monitor.Sample(v, 3, t);
  tn::bench::DoNotOptimize(&g_monitor);
}
