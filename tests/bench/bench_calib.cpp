// Host benchmarks of the General Sensor Model fit: a whole 96-pose fit (double, what tnav calibrate runs) and
// one resumable iteration over a full 256-pose set (float, what the firmware's background task runs per
// call).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "calib/fit.hpp"

namespace {
using tn::calib::FitParams;
using tn::calib::PoseSet;
using tn::calib::SensorFitter;

template <typename S>
void FillSession(PoseSet<S>* set, int n) {
  // Poses on a spiral over the sphere, seen by a sensor with bias and unequal scales.
  for (int k = 0; k < n; ++k) {
    const double zc = 1.0 - (2.0 * k + 1.0) / n;
    const double r = std::sqrt(1.0 - zc * zc), a = 2.399963 * k;
    tn::calib::Pose<S> p;
    p.raw = tn::calib::Vec3<S>(static_cast<S>(300 + 1100 * r * std::cos(a)),
                               static_cast<S>(-200 + 950 * r * std::sin(a)), static_cast<S>(100 + 1020 * zc));
    p.ref_magnitude = S(9.80665);
    (void)set->Add(p);
  }
}

void BM_CalibFitFull96Double(benchmark::State& state) {
  auto set = std::make_unique<PoseSet<double>>();
  FillSession(set.get(), 96);
  auto f = std::make_unique<SensorFitter<double>>();
  for (auto _ : state) {
    benchmark::DoNotOptimize(f->Run(*set, FitParams<double>{}));
  }
}
BENCHMARK(BM_CalibFitFull96Double);

void BM_CalibFitBegin256Float(benchmark::State& state) {
  auto set = std::make_unique<PoseSet<float>>();
  FillSession(set.get(), 256);
  auto f = std::make_unique<SensorFitter<float>>();
  for (auto _ : state) benchmark::DoNotOptimize(f->Begin(*set, FitParams<float>{}));
}
BENCHMARK(BM_CalibFitBegin256Float);

// Begin + one Step; the per-iteration cost is this minus BM_CalibFitBegin256Float.
void BM_CalibFitBeginPlusOneStep256Float(benchmark::State& state) {
  auto set = std::make_unique<PoseSet<float>>();
  FillSession(set.get(), 256);
  auto f = std::make_unique<SensorFitter<float>>();
  for (auto _ : state) {
    (void)f->Begin(*set, FitParams<float>{});
    benchmark::DoNotOptimize(f->Step());
  }
}
BENCHMARK(BM_CalibFitBeginPlusOneStep256Float);
}  // namespace
