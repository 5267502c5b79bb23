// Target instruction counts for the accelerometer-array decoder and the gyro solve (float, N = 4, the
// tetranav cube). Figures for docs/performance.md, not tests.
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/array_spin.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/accel_array.hpp"
#include "math/imu6.hpp"

namespace {

using Vec3f = Eigen::Vector3f;

// A 360 deg/s spin about body z with some angular acceleration, on the 100 mm cube (readings precomputed).
struct DecoderFixture {
  tn::math::AccelArrayDecoder<float, 4> dec;
  tn::math::AccelArrayDecoder<float, 4> dec_rot;
  std::array<Vec3f, 4> f;
  DecoderFixture() {
    const tn::bench::ArraySpin spin;
    auto d = tn::math::AccelArrayDecoder<float, 4>::Create(spin.r_m);
    if (d.ok()) dec = *d;
    std::array<Eigen::Matrix3f, 4> rot;
    for (auto& c : rot) c.setIdentity();
    auto dr = tn::math::AccelArrayDecoder<float, 4>::Create(spin.r_m, &rot);
    if (dr.ok()) dec_rot = *dr;
    f = spin.f_mps2;
    dec.Reset(spin.omega_radps);
    dec_rot.Reset(spin.omega_radps);
  }
};

// Built during static initialisation (before main), so no measured call pays for Create() and the forward
// model.
DecoderFixture g_fixture;
DecoderFixture& Fixture() { return g_fixture; }

auto g_imu = tn::math::Imu6<float>::Create({Vec3f(1, 0.1f, 0), Vec3f(0, 1, -0.2f), Vec3f(0.1f, 0.1f, 1)});

}  // namespace

TN_TARGET_BENCH(accel_array_decode_f32_n4, 32) {
  DecoderFixture& fx = Fixture();
  auto m = fx.dec.Decode(fx.f, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&m);
}

TN_TARGET_BENCH(accel_array_decode_f32_n4_rotations, 32) {
  DecoderFixture& fx = Fixture();
  auto m = fx.dec_rot.Decode(fx.f, tn::app::kImuDt_s);
  tn::bench::DoNotOptimize(&m);
}

TN_TARGET_BENCH(imu6_gyro_rate_f32, 32) {
  static Vec3f g(0.1f, 0.2f, 0.3f);
  auto w = g_imu->Rate(g);
  tn::bench::DoNotOptimize(&w);
}
