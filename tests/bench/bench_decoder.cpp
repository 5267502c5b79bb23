// Host Google Benchmark for the accelerometer-array decoder and the gyro solve (not tests).
#include <benchmark/benchmark.h>

#include "firmware/app/task_rates.hpp"
#include "math/accel_array.hpp"
#include "math/imu6.hpp"

namespace {

template <typename T, int N>
void BM_AccelArrayDecode(benchmark::State& state) {
  using V = Eigen::Matrix<T, 3, 1>;
  std::array<V, N> r;
  for (int i = 0; i < N; ++i) {
    const T a = T(2.399963) * T(i);  // golden-angle spiral on a sphere of radius 0.08 m: non-coplanar
    const T z = T(1) - T(2) * (T(i) + T(0.5)) / T(N);
    const T s = std::sqrt(T(1) - z * z);
    r[static_cast<size_t>(i)] = V(s * std::cos(a), s * std::sin(a), z) * T(0.08);
  }
  auto d = tn::math::AccelArrayDecoder<T, N>::Create(r);
  if (!d.ok()) {
    state.SkipWithError("layout rejected");
    return;
  }
  const V w(T(0.3), T(-0.4), T(6.28));
  auto f = tn::math::AccelArrayForward<T, N>(r, V(T(0.1), T(-0.2), T(-9.8)), V(T(0.5), T(-1), T(2)), w);
  d.value().Reset(w);
  for (auto _ : state) {
    auto m = d.value().Decode(f, tn::app::ImuDt_s<T>());
    benchmark::DoNotOptimize(m);
    f[0].x() += T(1e-7);  // vary the input a little
  }
}
BENCHMARK_TEMPLATE(BM_AccelArrayDecode, float, 4);
BENCHMARK_TEMPLATE(BM_AccelArrayDecode, double, 4);
BENCHMARK_TEMPLATE(BM_AccelArrayDecode, float, 8);

template <typename T>
void BM_Imu6Rate(benchmark::State& state) {
  using V = Eigen::Matrix<T, 3, 1>;
  auto imu = tn::math::Imu6<T>::Create({V(1, T(0.1), 0), V(0, 1, T(-0.2)), V(T(0.1), T(0.1), 1)});
  V g(T(0.1), T(0.2), T(0.3));
  for (auto _ : state) {
    auto w = imu->Rate(g);
    benchmark::DoNotOptimize(w);
    g.x() += T(1e-7);
  }
}
BENCHMARK_TEMPLATE(BM_Imu6Rate, float);

}  // namespace
