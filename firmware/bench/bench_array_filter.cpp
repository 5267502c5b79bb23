// Target instruction counts for the array filter (math/array_filter.hpp; float, N = 4, the tetranav cube):
// one 200 Hz update, one sensor at a time (the unit's form) and with 4 iterations. Figures for
// docs/performance.md, not tests.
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
