// Target instruction counts of the navigation estimator (math/ins, float): one 200 Hz IMU step (strapdown
// mechanization + covariance prediction), and each measurement update on its own.
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/target_bench.hpp"
#include "math/ins/ins_filter.hpp"

namespace {

namespace mi = tn::math::ins;
using V = tn::math::Vec3<float>;

// A filter moving north-east at 20 m/s, aligned, with a populated covariance (a few seconds of GNSS).
struct BenchFilter {
  mi::InsFilter<float, 1>
      f;  // no fusion delay (the buffers are then unused; the bench image is short of RAM)
  uint64_t t_us = 1000000;
  BenchFilter() {
    (void)f.Initialize(t_us, {0.7, 0.1, 300.0}, V(14.0f, 14.0f, 0.0f), tn::math::Quat<float>::Identity());
    for (int k = 0; k < 1000; ++k) Step();
  }
  void Step() {
    t_us += tn::app::kImuPeriod_us;
    auto s = Due<mi::ImuSample<float>>();
    s.dt_s = tn::app::kImuDt_s;
    s.dtheta_body_rad = V(1e-4f, -2e-4f, 5e-4f);
    s.dv_body_mps = V(0.002f, 0.001f, -0.049f);
    (void)f.AddImu(s);
    if (k_++ % 40 == 0) (void)f.AddGnss(Fix());
  }
  /// A measurement of type `Sample` at the filter's time.
  template <typename Sample>
  Sample Due() const {
    Sample s;
    s.t_us = t_us;
    return s;
  }
  mi::GnssSample<float> Fix() const {
    auto g = Due<mi::GnssSample<float>>();
    const mi::InsOutput<float> o = f.Output();
    g.lat_rad = o.lat_rad + 1e-7;
    g.lon_rad = o.lon_rad;
    g.h_m = o.h_m;
    g.pos_std_ned_m = V(2.0f, 2.0f, 4.0f);
    g.has_vel = true;
    g.vel_ned_mps = o.vel_ned_mps + V(0.05f, -0.02f, 0.01f);
    g.vel_std_ned_mps = V(0.1f, 0.1f, 0.2f);
    return g;
  }
  int k_ = 1;
};

BenchFilter& Bf() {
  static BenchFilter bf;
  return bf;
}
// Built before the first measured call (1000 warm-up steps are not part of any figure).
BenchFilter& g_warm = Bf();

}  // namespace

// One IMU step without a measurement (the steady 200 Hz cost).
TN_TARGET_BENCH(ins_imu_step_float, 20) {
  BenchFilter& b = Bf();
  b.t_us += tn::app::kImuPeriod_us;
  auto s = b.Due<mi::ImuSample<float>>();
  s.dt_s = tn::app::kImuDt_s;
  s.dtheta_body_rad = V(1e-4f, -2e-4f, 5e-4f);
  s.dv_body_mps = V(0.002f, 0.001f, -0.049f);
  const mi::InsStatus st = b.f.AddImu(s);
  tn::bench::DoNotOptimize(&st);
}

// GNSS position + velocity (6 gated scalar Joseph updates) at the current filter time.
TN_TARGET_BENCH(ins_gnss_update_float, 5) {
  BenchFilter& b = Bf();
  const mi::InsStatus st = b.f.AddGnss(b.Fix());
  tn::bench::DoNotOptimize(&st);
}

TN_TARGET_BENCH(ins_mag_update_float, 5) {
  BenchFilter& b = Bf();
  auto m = b.Due<mi::MagSample<float>>();
  const tn::math::Mat3<float> c = b.f.Output().q_ned_from_body.toRotationMatrix();
  m.mag_body_nt = c.transpose() * V(22000.0f, 500.0f, 42000.0f);
  const mi::InsStatus st = b.f.AddMag(m);
  tn::bench::DoNotOptimize(&st);
}

TN_TARGET_BENCH(ins_baro_update_float, 5) {
  BenchFilter& b = Bf();
  auto s = b.Due<mi::BaroSample<float>>();
  s.height_m = b.f.Output().h_m + 0.3f;
  const mi::InsStatus st = b.f.AddBaro(s);
  tn::bench::DoNotOptimize(&st);
}

// One accelerometer-array sample (AddArrayRate, 200 Hz): every 10th (params.array_fuse_samples) closes the
// window and runs the gated 6-dof bias update, so min = accumulate, max = update, mean = the 200 Hz average.
TN_TARGET_BENCH(ins_array_sample_float, 20) {
  BenchFilter& b = Bf();
  auto a = b.Due<mi::ArrayRateSample<float>>();
  const V w(0.02f, -0.04f, 0.1f);  // the bench IMU's rate
  a.omega_outer_radps2 = w * w.transpose();
  const mi::InsStatus st = b.f.AddArrayRate(a);
  tn::bench::DoNotOptimize(&st);
}

TN_TARGET_BENCH(ins_output_float, 5) {
  static mi::InsOutput<float> o;
  o = Bf().f.Output();
  tn::bench::DoNotOptimize(&o);
}
