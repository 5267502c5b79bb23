// Host benchmarks: one strapdown mechanization step (Google Benchmark).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "firmware/app/task_rates.hpp"
#include "math/strapdown.hpp"

namespace {

template <typename T>
void BM_StrapdownIncrements(benchmark::State& state) {
  using V = tn::math::Vec3<T>;
  tn::math::Strapdown<T> nav;
  if (nav.Init({T(0.8), T(0.2), T(350)}, V(T(30), T(-5), T(0.5)), tn::math::Quat<T>::Identity()) !=
      tn::math::StrapdownStatus::kOk) {
    state.SkipWithError("init");
    return;
  }
  const V dtheta(T(1e-3), T(-2e-3), T(5e-4));
  const V dv(T(0.01), T(0.002), T(-0.049));
  uint32_t n = 0, bad = 0;
  for (auto _ : state) {
    bad += nav.UpdateIncrements(dtheta, dv, tn::app::ImuDt_s<T>()) != tn::math::StrapdownStatus::kOk;
    if (++n % 4096 == 0) {  // keep the state in the normal flight envelope (re-init untimed)
      state.PauseTiming();
      (void)nav.Init({T(0.8), T(0.2), T(350)}, V(T(30), T(-5), T(0.5)), tn::math::Quat<T>::Identity());
      state.ResumeTiming();
    }
  }
  if (bad != 0) state.SkipWithError("update refused");
}
BENCHMARK_TEMPLATE(BM_StrapdownIncrements, double);
BENCHMARK_TEMPLATE(BM_StrapdownIncrements, float);

template <typename T>
void BM_StrapdownOmegaAlpha(benchmark::State& state) {
  using V = tn::math::Vec3<T>;
  tn::math::Strapdown<T> nav;
  if (nav.Init({T(0.8), T(0.2), T(350)}, V(T(30), T(-5), T(0.5)), tn::math::Quat<T>::Identity()) !=
      tn::math::StrapdownStatus::kOk) {
    state.SkipWithError("init");
    return;
  }
  const V w(T(0.2), T(-0.4), T(0.1)), a(T(0.5), T(0.1), T(-0.2)), f(T(2.0), T(0.4), T(-9.8));
  uint32_t n = 0, bad = 0;
  for (auto _ : state) {
    bad += nav.UpdateOmegaAlpha(w, a, f, tn::app::ImuDt_s<T>()) != tn::math::StrapdownStatus::kOk;
    if (++n % 4096 == 0) {
      state.PauseTiming();
      (void)nav.Init({T(0.8), T(0.2), T(350)}, V(T(30), T(-5), T(0.5)), tn::math::Quat<T>::Identity());
      state.ResumeTiming();
    }
  }
  if (bad != 0) state.SkipWithError("update refused");
}
BENCHMARK_TEMPLATE(BM_StrapdownOmegaAlpha, double);
BENCHMARK_TEMPLATE(BM_StrapdownOmegaAlpha, float);

template <typename T>
void BM_StrapdownOutput(benchmark::State& state) {
  using V = tn::math::Vec3<T>;
  tn::math::Strapdown<T> nav;
  (void)nav.Init({T(0.8), T(0.2), T(350)}, V::Zero(), tn::math::Quat<T>::Identity());
  for (auto _ : state) {
    auto out = nav.Output();
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK_TEMPLATE(BM_StrapdownOutput, float);

}  // namespace
