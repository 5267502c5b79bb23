// math/ins consistency monitor (windowed NIS against its chi-square band, innovation-based noise adaptation:
// math/ins/ins_consistency.hpp) and plausible biases, on generated trajectories with known truth (the forward
// model of tests/math/ins/ins_test_trajectory.hpp; the sensor errors added here are the inputs, not the
// filter's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

constexpr double kMg = 9.80665e-3;  // m/s^2 per milli-g

// The rover: slow forward driving (0.3-0.5 m/s, gentle turns: the heading is the direction of travel), a
// consumer MEMS IMU at 200 Hz with plausible biases, GNSS position and velocity at 20 Hz.
SimConfig Rover(unsigned seed) {
  SimConfig c;
  c.shape.speed0_mps = 0.4;
  c.shape.speed_amp_mps = 0.1;
  c.shape.speed_period_s = 40;
  c.shape.yaw_rate_amp_radps = 0.05;
  c.shape.yaw_period_s = 60;
  c.shape.climb_amp_mps = 0;
  c.shape.roll_amp_rad = 0.01;
  c.shape.pitch_amp_rad = 0.01;
  c.duration_s = 90;
  c.imu_dt = 0.005;
  c.arw = 0.3 * kDeg / 60;                                   // 0.3 deg/sqrt(h)
  c.vrw = 0.1 / 60;                                          // 0.1 m/s/sqrt(h)
  c.gyro_bias = Eigen::Vector3d(20, -15, 10) * kDeg / 3600;  // deg/h
  c.accel_bias = Eigen::Vector3d(1, -1.5, 2) * kMg;
  c.gnss_period_s = 0.05;
  c.gnss_pos_std = 0.5;
  c.gnss_vel_std = 0.05;
  c.seed = seed;
  return c;
}

// The filter's parameters: the sensors' stated figures (gyro 50 deg/h, accelerometer 2 mg bias stability, the
// same as initial uncertainty), everything else the defaults.
mi::InsParams<double> RoverParams(const SimConfig& c) {
  mi::InsParams<double> p = MatchedParams<double>(c);
  p.gyro_bias_std_radps = 50 * kDeg / 3600;
  p.init_gyro_bias_std_radps = 50 * kDeg / 3600;
  p.accel_bias_std_mps2 = 2 * kMg;
  p.init_accel_bias_std_mps2 = 2 * kMg;
  // A wheeled vehicle: the non-holonomic constraint (tnav ins --nhc) down to its driving speed.
  p.use_nhc = true;
  p.nhc_min_speed_mps = 0.2;
  // The plausibility hold at 5 sigma (off by default: docs/estimator.md "Plausible biases").
  p.bias_hold_sigmas = 5;
  return p;
}

// GNSS velocity errors: first-order Gauss-Markov with std sigma and correlation time tau, stepped per fix of
// period `period` (x_k = a x_k-1 + sigma sqrt(1 - a^2) w, a = exp(-period / tau)), added to each fix.
std::function<void(double, mi::GnssSample<double>*)> GaussMarkovVelocity(double sigma, double tau,
                                                                         double period, unsigned seed) {
  struct State {
    std::mt19937 rng;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    bool first = true;
  };
  auto st = std::make_shared<State>();
  st->rng.seed(seed);
  return [st, sigma, tau, period](double, mi::GnssSample<double>* g) {
    std::normal_distribution<double> n01(0.0, 1.0);
    const double a = std::exp(-period / tau);
    for (int i = 0; i < 3; ++i) {
      st->x(i) =
          st->first ? sigma * n01(st->rng) : a * st->x(i) + sigma * std::sqrt(1 - a * a) * n01(st->rng);
    }
    st->first = false;
    g->vel_ned_mps += st->x;
  };
}

struct RoverResult {
  double scale_at_s = -1;                      // first time the velocity noise scale exceeded 1.5
  double first_high_s = -1;                    // first time the velocity verdict was "high"
  int vel_high_steps = 0, pos_high_steps = 0;  // IMU steps with the verdict "high"
  double max_yaw_deg_after_10s = 0;
  double max_yaw_deg_after_30s = 0;
  double max_accel_bias_dev = 0;  // max |b_a - b_a,init| over the run (m/s^2)
  double max_gyro_bias_dev = 0;
  double max_scale[mi::kNumMeasKinds] = {};
  mi::MeasStats vel, pos;
  uint32_t flags_seen = 0;
};

RoverResult RunRover(const SimConfig& c, const mi::InsParams<double>& p) {
  Sim<double> sim(c, p);
  RoverResult r;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    const mi::InsOutput<double> o = f.Output();
    const Errors e = ErrorsOf(s, o, sim.trajectory());
    if (s.t > 10) r.max_yaw_deg_after_10s = std::max(r.max_yaw_deg_after_10s, e.yaw_deg);
    if (s.t > 30) r.max_yaw_deg_after_30s = std::max(r.max_yaw_deg_after_30s, e.yaw_deg);
    r.max_accel_bias_dev =
        std::max(r.max_accel_bias_dev, (o.accel_bias_mps2 - p.init_accel_bias_mps2).cwiseAbs().maxCoeff());
    r.max_gyro_bias_dev =
        std::max(r.max_gyro_bias_dev, (o.gyro_bias_radps - p.init_gyro_bias_radps).cwiseAbs().maxCoeff());
    const mi::MeasStats& v = f.stats(mi::kMeasGnssVel);
    if (r.first_high_s < 0 && v.verdict == mi::kVerdictHigh) r.first_high_s = s.t;
    if (v.verdict == mi::kVerdictHigh) ++r.vel_high_steps;
    if (f.stats(mi::kMeasGnssPos).verdict == mi::kVerdictHigh) ++r.pos_high_steps;
    if (r.scale_at_s < 0 && v.noise_scale > 1.5f) r.scale_at_s = s.t;
    for (int k = 0; k < mi::kNumMeasKinds; ++k) {
      r.max_scale[k] =
          std::max(r.max_scale[k], static_cast<double>(f.stats(static_cast<mi::MeasKind>(k)).noise_scale));
    }
    r.flags_seen |= o.flags;
  });
  r.vel = sim.filter().stats(mi::kMeasGnssVel);
  r.pos = sim.filter().stats(mi::kMeasGnssPos);
  return r;
}

double BiasBound(double init_std, double std, double k) {
  return k * std::sqrt(init_std * init_std + std * std);
}

// GIVEN the rover with GNSS velocity whose errors are twice the stated sigma and correlated over 1 s
// WHEN the filter runs THEN the monitor reports the velocity source as inconsistent (verdict high, flag
// kFlagInconsistent) and adapts its noise (scale > 1.5 within 30 s, flag kFlagNoiseAdapted), the bias
// estimates stay inside their plausible range (5 sigma of the stated figures) and the yaw within 5 deg of
// the track after 30 s.
TEST(InsConsistency, RoverVelocityTwiceItsSigmaIsAdapted) {
  SimConfig c = Rover(7);
  const double stated = c.gnss_vel_std;
  c.gnss_vel_std = 1e-4;  // the simulator's white noise: negligible; the error is the Gauss-Markov one
  c.gnss_tamper = [stated, inner = GaussMarkovVelocity(2 * stated, 1.0, c.gnss_period_s, 99)](
                      double t, mi::GnssSample<double>* g) {
    inner(t, g);
    g->vel_std_ned_mps = Eigen::Vector3d::Constant(stated);  // the stated sigma
  };
  const mi::InsParams<double> p = RoverParams(c);
  const RoverResult r = RunRover(c, p);
  EXPECT_GE(r.first_high_s, 0.0) << "velocity never reported inconsistent";
  EXPECT_GT(r.vel_high_steps, 0);
  ASSERT_GE(r.scale_at_s, 0.0) << "velocity noise never adapted";
  EXPECT_LT(r.scale_at_s, 30.0);
  EXPECT_GT(r.vel.noise_scale, 1.5f);
  EXPECT_LE(r.vel.noise_scale, p.noise_scale_max);
  EXPECT_NE(r.flags_seen & mi::kFlagInconsistent, 0u);
  EXPECT_NE(r.flags_seen & mi::kFlagNoiseAdapted, 0u);
  EXPECT_LT(r.max_accel_bias_dev, BiasBound(p.init_accel_bias_std_mps2, p.accel_bias_std_mps2, 5));
  EXPECT_LT(r.max_gyro_bias_dev, BiasBound(p.init_gyro_bias_std_radps, p.gyro_bias_std_radps, 5));
  // The yaw: within 5 deg of the track after 30 s. At 0.4 m/s a 0.1 m/s velocity error is 14 deg of track:
  // the NHC holds the heading to the velocity estimate, which follows the receiver's correlated error unless
  // its noise is scaled for the correlation (ins_consistency.hpp).
  EXPECT_LT(r.max_yaw_deg_after_30s, 5.0);
  mi::InsParams<double> off = p;
  off.adapt_noise = false;
  off.bias_hold_sigmas = 0;
  const RoverResult o = RunRover(c, off);
  std::printf(
      "rover GM x2, no adaptation: yaw max %.2f / %.2f deg (after 10 / 30 s), accel bias dev %.2f mg, gyro "
      "bias dev %.1f deg/h; adapted: yaw max after 30 s %.2f\n",
      o.max_yaw_deg_after_10s, o.max_yaw_deg_after_30s, o.max_accel_bias_dev / kMg,
      o.max_gyro_bias_dev / kDeg * 3600, r.max_yaw_deg_after_30s);
  std::printf(
      "rover GM x2: high at %.1f s, scale > 1.5 at %.1f s, final scale %.2f nis %.2f, high for %d steps, "
      "yaw max %.2f deg, accel bias dev %.2f mg, gyro bias dev %.1f deg/h, vel rejected %u of %u\n",
      r.first_high_s, r.scale_at_s, r.vel.noise_scale, r.vel.nis_mean, r.vel_high_steps,
      r.max_yaw_deg_after_10s, r.max_accel_bias_dev / kMg, r.max_gyro_bias_dev / kDeg * 3600, r.vel.rejected,
      r.vel.rejected + r.vel.used);
}

// GIVEN the same rover with GNSS noise exactly as stated (white) WHEN the filter runs THEN no false alarm: no
// kind is ever judged high, every noise scale stays at 1 (within 1.2), and the NIS means are near 1.
TEST(InsConsistency, ConsistentSourceKeepsScaleOne) {
  const SimConfig c = Rover(11);
  const mi::InsParams<double> p = RoverParams(c);
  const RoverResult r = RunRover(c, p);
  EXPECT_EQ(r.vel_high_steps, 0);
  EXPECT_EQ(r.pos_high_steps, 0);
  EXPECT_EQ(r.flags_seen & mi::kFlagInconsistent, 0u);
  for (int k = 0; k < mi::kNumMeasKinds; ++k) EXPECT_LE(r.max_scale[k], 1.2) << mi::kMeasKindTable[k].name;
  EXPECT_NEAR(r.vel.nis_mean, 1.0, 0.5);
  EXPECT_NEAR(r.pos.nis_mean, 1.0, 0.5);
  EXPECT_LT(r.max_yaw_deg_after_10s, 5.0);
  std::printf("rover consistent: vel nis %.2f scale %.2f, pos nis %.2f scale %.2f, yaw max %.2f deg\n",
              r.vel.nis_mean, r.vel.noise_scale, r.pos.nis_mean, r.pos.noise_scale, r.max_yaw_deg_after_10s);
}

// GIVEN a source whose updates are mostly rejected (GNSS velocity 10x its stated sigma, white) WHEN the
// filter runs THEN the rejections do not hide it: the verdict is high and the noise scale rises to its bound
// region, after which the updates pass the gate again.
TEST(InsConsistency, RejectedUpdatesCountAsInconsistent) {
  SimConfig c = Rover(5);
  c.duration_s = 40;
  const double stated = c.gnss_vel_std;
  c.gnss_vel_std = 10 * stated;
  c.gnss_tamper = [stated](double, mi::GnssSample<double>* g) {
    g->vel_std_ned_mps = Eigen::Vector3d::Constant(stated);
  };
  mi::InsParams<double> p = RoverParams(c);
  const RoverResult r = RunRover(c, p);
  EXPECT_GE(r.first_high_s, 0.0);
  // True variance 100x the stated (white): the scale rises to its bound (30).
  EXPECT_GT(r.vel.noise_scale, 20.0f);
  EXPECT_LE(r.vel.noise_scale, p.noise_scale_max);
  // Without adaptation the same source is still reported (monitor only) and the scale stays 1.
  p.adapt_noise = false;
  const RoverResult m = RunRover(c, p);
  EXPECT_EQ(m.vel.noise_scale, 1.0f);
  EXPECT_EQ(m.vel.verdict, mi::kVerdictHigh);
  EXPECT_GT(m.vel.rejected, m.vel.used / 10);
  std::printf(
      "10x sigma: adapted scale %.2f (rejected %u of %u); monitor only: nis %.2f, rejected %u of %u\n",
      r.vel.noise_scale, r.vel.rejected, r.vel.rejected + r.vel.used, m.vel.nis_mean, m.vel.rejected,
      m.vel.rejected + m.vel.used);
}

// GIVEN a car whose accelerometer has a 30 mg x bias while the stated figures (2 mg stability and initial
// sigma) make 5 sigma of them 14.1 mg the plausible bound WHEN the filter runs THEN the estimate never leaves
// the bound: it is held there (flag kFlagBiasHeld, counted in bias_holds()).
TEST(InsConsistency, ImplausibleAccelBiasIsHeld) {
  SimConfig c;
  c.duration_s = 120;
  c.accel_bias = Eigen::Vector3d(30 * kMg, 0, 0);
  mi::InsParams<double> p = RoverParams(c);
  p.init_accel_bias_std_mps2 = 2 * kMg;
  const double bound = BiasBound(p.init_accel_bias_std_mps2, p.accel_bias_std_mps2, p.bias_hold_sigmas);
  auto run = [&](const mi::InsParams<double>& q, double* max_dev, uint32_t* flags, uint32_t* holds) {
    Sim<double> sim(c, q);
    *max_dev = 0;
    *flags = 0;
    sim.Run([&](const TruthState&, const mi::InsFilter<double>& f) {
      const mi::InsOutput<double> o = f.Output();
      *max_dev = std::max(*max_dev, o.accel_bias_mps2.cwiseAbs().maxCoeff());
      *flags |= o.flags;
    });
    *holds = sim.filter().bias_holds();
  };
  double dev, dev_free;
  uint32_t flags, flags_free, holds, holds_free;
  run(p, &dev, &flags, &holds);
  mi::InsParams<double> free = p;
  free.bias_hold_sigmas = 0;  // no bound
  run(free, &dev_free, &flags_free, &holds_free);
  EXPECT_GT(dev_free, bound) << "the unbounded filter follows the implausible bias beyond " << bound / kMg
                             << " mg";
  EXPECT_LE(dev, bound * (1 + 1e-9));
  EXPECT_NE(flags & mi::kFlagBiasHeld, 0u);
  EXPECT_GE(holds, 1u);
  EXPECT_EQ(holds_free, 0u);
  std::printf("accel bias: bound %.2f mg, held max %.2f mg (%u holds), unbounded max %.2f mg\n", bound / kMg,
              dev / kMg, holds, dev_free / kMg);
}

// The band of the windowed NIS (ins_consistency.hpp) against the chi-square quantiles by Wilson-Hilferty of
// the test simulator (Chi2Quantile, z = 3.09): per dimension m and window n, [q(-z), q(z)] / (n m).
TEST(InsConsistency, BandIsTheChiSquareInterval) {
  for (int m : {1, 2, 3, 6}) {
    for (int n : {20, 100}) {
      float lo, hi;
      mi::detail::NisBand(m, n, &lo, &hi);
      const double k = static_cast<double>(m * n);
      EXPECT_NEAR(hi, Chi2Quantile(k, 3.09) / k, 1e-4) << m << " " << n;
      EXPECT_NEAR(lo, Chi2Quantile(k, -3.09) / k, 1e-4) << m << " " << n;
    }
  }
}

// The white-equivalent factor of time-correlated innovations (ins_consistency.hpp, UpdateCorrelation) on
// generated AR(1) sequences of known lag-one correlation rho: (1 + rho) / (1 - rho) (the variance of the
// sample mean of an AR(1) process), within the window's sampling error; white innovations give 1.
TEST(InsConsistency, CorrelationFactorOfAnAr1Sequence) {
  struct Case {
    double rho;
    double tol;  // relative
  };
  for (const Case& k : {Case{0.0, 0.15}, Case{0.5, 0.15}, Case{0.8, 0.2}, Case{0.95, 0.35}}) {
    std::mt19937 rng(3);
    std::normal_distribution<double> n01(0.0, 1.0);
    mi::InnovCorrelation c;
    double x[3] = {0, 0, 0};
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 20000; ++i) {
      float z[3];
      for (int a = 0; a < 3; ++a) {
        x[a] = k.rho * x[a] + std::sqrt(1 - k.rho * k.rho) * n01(rng);
        z[a] = static_cast<float>(x[a]);
      }
      const float f = mi::detail::UpdateCorrelation(&c, 3, z, 100, 0.95f);
      if (i >= 2000) {
        sum += f;
        ++n;
      }
    }
    const double expect = (1 + k.rho) / (1 - k.rho);
    EXPECT_NEAR(sum / n, expect, k.tol * expect) << "rho " << k.rho;
  }
  // Not tracked (no innovations given) or turned off: 1.
  mi::InnovCorrelation c;
  const float z[3] = {1, 1, 1};
  EXPECT_EQ(mi::detail::UpdateCorrelation(&c, 3, nullptr, 100, 0.95f), 1.0f);
  EXPECT_EQ(mi::detail::UpdateCorrelation(&c, 3, z, 100, 0.0f), 1.0f);
}

}  // namespace
