// Target instruction counts for the array filter (math/array_filter.hpp; float, N = 4, the tetranav cube):
// one 200 Hz update, one sensor at a time and with 4 iterations; and the unit's form (ArrayRateFilter on the
// decoded W, what ARRAY DECODER FILTER runs). Figures for docs/performance.md, not tests.
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/array_spin.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/accel_array.hpp"
#include "math/array_filter.hpp"

namespace {

using Vec3f = Eigen::Vector3f;

struct FilterFixture {
  tn::math::ArrayFilter<float, 4> one;
  tn::math::ArrayFilter<float, 4> iterated;
  std::array<Vec3f, 4> f;
  FilterFixture() {
    const tn::bench::ArraySpin spin;
    tn::math::ArrayFilterParams<float> p;
    auto a = tn::math::ArrayFilter<float, 4>::Create(spin.r_m, nullptr, p);
    if (a.ok()) one = *a;
    p.update_iterations = 4;
    auto b = tn::math::ArrayFilter<float, 4>::Create(spin.r_m, nullptr, p);
    if (b.ok()) iterated = *b;
    f = spin.f_mps2;
    one.Reset(spin.omega_radps);
    iterated.Reset(spin.omega_radps);
  }
};

// Built during static initialisation (before main), so no measured call pays for Create() and the forward
// model.
FilterFixture g_filter_fixture;

}  // namespace

TN_TARGET_BENCH(array_filter_update_f32_n4, 32) {
  auto o = g_filter_fixture.one.Update(g_filter_fixture.f, nullptr, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&o);
}

TN_TARGET_BENCH(array_filter_update_f32_n4_iter4, 16) {
  auto o = g_filter_fixture.iterated.Update(g_filter_fixture.f, nullptr, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&o);
}

namespace {

// The unit's form (ArrayRateFilter on the decoded W) on the same spin: the W of the fixture's readings.
struct RateFixture {
  tn::math::ArrayRateFilter<float> filter;
  Eigen::Matrix3f W = Eigen::Matrix3f::Zero();
  RateFixture() {
    const auto r = tn::math::CubeArrayPositions<float>(0.1f);
    auto dec = tn::math::AccelArrayDecoder<float, 4>::Create(r);
    if (!dec.ok()) return;
    auto f = tn::math::ArrayRateFilter<float>::Create<4>(dec->P(), tn::math::ArrayFilterParams<float>{});
    if (f.ok()) filter = *f;
    Eigen::Matrix<float, 3, 4> F;
    for (int i = 0; i < 4; ++i) F.col(i) = g_filter_fixture.f[static_cast<std::size_t>(i)];
    W = F * dec->P();
    filter.Reset(Vec3f(0.3f, -0.4f, 6.28f));
  }
};

RateFixture g_rate_fixture;

}  // namespace

TN_TARGET_BENCH(array_rate_filter_update_f32, 64) {
  auto o = g_rate_fixture.filter.Update(g_rate_fixture.W, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&o);
}

// The unit's step: one part of W per sample, cycling as firmware/app/nav/array_filter_decode.cpp does.
TN_TARGET_BENCH(array_rate_filter_part_f32, 63) {
  using Part = tn::math::ArrayRateFilter<float>::Part;
  static constexpr Part kCycle[3] = {Part::kAlpha, Part::kDiagonal, Part::kOffDiagonal};
  static unsigned n = 0;
  auto o = g_rate_fixture.filter.Update(g_rate_fixture.W, tn::app::kImuDt_s, kCycle[n++ % 3]);
  tn::bench::DoNotOptimize(&o);
}
