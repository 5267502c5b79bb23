// math/ins error-state filter on generated trajectories with known truth (independent forward model with
// GeographicLib gravity: tests/math/ins/ins_test_trajectory.hpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

// GIVEN M independent runs with biases drawn from the filter's own prior and matched noise
// THEN the run-averaged NEES of position, velocity and attitude (9 dof) stays inside the chi-square 99%
// interval at most checkpoints, and its overall mean is near 9.
TEST(InsFilter, NeesWithinChiSquareBounds) {
  const int runs = 8;
  const int checkpoints = 10;  // t = 30, 40, ..., 120 s
  std::vector<double> nees_sum(checkpoints, 0.0);
  std::mt19937 draw(42);
  for (int r = 0; r < runs; ++r) {
    SimConfig c;
    c.duration_s = 120;
    c.seed = 100u + static_cast<unsigned>(r);
    mi::InsParams<double> p = NeesParams<double>(c);
    DrawBiasesFromPrior(p, &draw, &c);
    Sim<double> sim(c, p);
    int next = 0;
    sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
      if (next >= checkpoints || s.t + 1e-9 < 30.0 + 10.0 * next) return;
      const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
      Eigen::Matrix<double, 9, 1> x;
      x << e.dp, e.dv, e.phi;
      const Eigen::Matrix<double, 9, 9> pp = f.covariance().topLeftCorner<9, 9>();
      const double nees = x.dot(pp.ldlt().solve(x));
      nees_sum[static_cast<size_t>(next)] += nees;
      ++next;
    });
    ASSERT_EQ(next, checkpoints);
  }
  EXPECT_EQ(NeesInconsistency(nees_sum, runs, 9), "");
}

// GIVEN a drive with 5 Hz GNSS WHEN one fix jumps 1 km north THEN it is rejected and the solution stays put;
// WHEN after a 40 s outage the receiver reports every fix 1 km away THEN the filter re-acquires it.
TEST(InsFilter, SingleJumpRejectedReacquisitionAccepted) {
  SimConfig c;
  c.duration_s = 170;
  c.outage_start = 100;
  c.outage_end = 140;
  c.gnss_tamper = [](double t, mi::GnssSample<double>* g) {
    if (std::fabs(t - 60.0) < 1e-6 || t > 140.0) g->lat_rad += 1000.0 / 6367000.0;
  };
  Sim<double> sim(c, MatchedParams<double>(c));
  double max_after_jump = 0, err_reacq = 0;
  uint32_t rejected_after_jump = 0;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
    if (s.t > 60 && s.t < 100) max_after_jump = std::max(max_after_jump, e.horiz_m);
    if (std::fabs(s.t - 61.0) < 1e-6) rejected_after_jump = f.stats(mi::kMeasGnssPos).rejected;
    if (s.t > 160) {
      Eigen::Vector3d dp = e.dp;
      dp.x() += 1000.0;  // the receiver's new frame: truth + 1 km north (dp = truth - estimate)
      err_reacq = std::max(err_reacq, dp.head<2>().norm());
    }
  });
  EXPECT_EQ(rejected_after_jump, 1u);
  EXPECT_LT(max_after_jump, 3.0);
  EXPECT_GE(sim.filter().stats(mi::kMeasGnssPos).resets, 1u);
  EXPECT_LT(err_reacq, 15.0);
  EXPECT_TRUE(sim.filter().Output().flags & mi::kFlagGnssPosReset);
}

// GIVEN a unit standing still with a magnetometer WHEN a magnet adds (15, -10, 5) uT for 30 s THEN the
// heading stays within 1 deg; the same run without the field-strength/dip check turns the heading.
TEST(InsFilter, MagnetDisturbanceKeptOutOfAttitude) {
  auto run = [](bool check) {
    SimConfig c;
    c.shape.still = true;
    c.gnss = false;
    c.mag = true;
    c.still_hints = true;
    c.duration_s = 90;
    c.mag_disturbance_body = [](double t) {
      return (t > 30 && t < 60) ? Eigen::Vector3d(15, -10, 5) : Eigen::Vector3d::Zero();
    };
    mi::InsParams<double> p = MatchedParams<double>(c);
    p.init_yaw_std_rad = 0.5 * kDeg;
    if (!check) {
      p.mag_strength_tol = 100;
      p.mag_dip_tol_rad = 10;
      p.gate_chi2_1 = 1e9;
      p.adapt_noise = false;  // nor the noise adaptation of an inconsistent source
    }
    Sim<double> sim(c, p);
    double max_yaw = 0;
    sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
      max_yaw = std::max(max_yaw, ErrorsOf(s, f.Output(), sim.trajectory()).yaw_deg);
    });
    return std::make_pair(max_yaw, sim.filter().stats(mi::kMeasMag).rejected);
  };
  const auto with = run(true);
  const auto without = run(false);
  EXPECT_LT(with.first, 1.0);
  EXPECT_GE(with.second, 250u);  // 30 s at 10 Hz, every disturbed sample refused
  EXPECT_GT(without.first, 3.0);
}

// GIVEN a still unit with gyro and accelerometer biases and no GNSS WHEN still hints arrive at 10 Hz THEN the
// velocity stays at zero, the position drifts by centimetres and the gyro biases are learned (zero-rate).
TEST(InsFilter, ZeroVelocityAndRateUpdates) {
  auto run = [](bool hints, Eigen::Vector3d* bias_est, double* vmax) {
    SimConfig c;
    c.shape.still = true;
    c.gnss = false;
    c.still_hints = hints;
    c.duration_s = 120;
    c.gyro_bias = Eigen::Vector3d(0.1, -0.05, 0.08) * kDeg;
    c.accel_bias = Eigen::Vector3d(0.02, -0.01, 0.015);
    Sim<double> sim(c, MatchedParams<double>(c));
    double drift = 0;
    *vmax = 0;
    sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
      const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
      drift = e.dp.norm();
      if (s.t > 10) *vmax = std::max(*vmax, e.dv.norm());
    });
    *bias_est = sim.filter().Output().gyro_bias_radps;
    return drift;
  };
  Eigen::Vector3d bg;
  double vmax;
  const double with = run(true, &bg, &vmax);
  EXPECT_LT(with, 0.3);
  EXPECT_LT(vmax, 0.05);
  EXPECT_NEAR(bg.x() / kDeg, 0.1, 0.01);
  EXPECT_NEAR(bg.y() / kDeg, -0.05, 0.01);
  EXPECT_NEAR(bg.z() / kDeg, 0.08, 0.01);
  // Free inertial drift with the same biases: at least 1/2 b t^2 of the accelerometer bias (~100 m).
  const double without = run(false, &bg, &vmax);
  EXPECT_GT(without, 50.0);
}

// GIVEN a still unit whose gyro reads 0.004 rad/s more in z in the four 10 ms intervals after each still hint
// (the hint covers its own interval only: e.g. the unit starts to move, or a glitch) WHEN the still hint's
// two updates are spread over later work slots (spread_still_update, as the unit does) THEN they still
// measure the hint's own interval: the z-gyro bias converges to the forward model's bias (not to it plus the
// later intervals' 0.004 rad/s = 0.23 deg/s), as it does unspread.
TEST(InsFilter, SpreadStillHintMeasuresTheHintsInterval) {
  auto run = [](bool spread) {
    SimConfig c;
    c.shape.still = true;
    c.gnss = false;
    c.still_hints = true;  // every 0.1 s, at every 10th 10 ms IMU sample
    c.duration_s = 120;
    c.gyro_bias = Eigen::Vector3d(0.1, -0.05, 0.08) * kDeg;
    mi::InsParams<double> p = MatchedParams<double>(c);
    p.fusion_delay_s = 0.05;
    p.cov_predict_every = 2;  // work slots: every 2nd step
    p.spread_gnss_update = spread;
    p.spread_still_update = spread;
    Sim<double> sim(c, p);
    sim.Run([](const TruthState&, const mi::InsFilter<double>&) {},
            [](double t, mi::ImuSample<double>* s) {
              const long k = std::lround(t / 0.01) % 10;  // 0: the hint's own interval
              if (k >= 1 && k <= 4) s->dtheta_body_rad.z() += 0.004 * s->dt_s;
            });
    EXPECT_GT(sim.filter().stats(mi::kMeasStill).used, 2000u);  // 1,200 hints x 2 updates, nearly all used
    return sim.filter().Output().gyro_bias_radps;
  };
  const Eigen::Vector3d spread = run(true), unspread = run(false);
  EXPECT_NEAR(spread.z() / kDeg, 0.08, 0.01);
  EXPECT_NEAR(unspread.z() / kDeg, 0.08, 0.01);
  EXPECT_NEAR(spread.x() / kDeg, 0.1, 0.01);
  EXPECT_NEAR(spread.y() / kDeg, -0.05, 0.01);
}

// GIVEN no initial state and no magnetometer, the run starting in motion WHEN GNSS velocity exceeds the
// threshold THEN the filter aligns its yaw from the track and fine-aligns to < 1 deg.
TEST(InsFilter, InMotionAlignment) {
  SimConfig c;
  c.init_from_truth = false;
  c.duration_s = 120;
  c.shape.yaw0_rad = 2.0;  // far from any default
  Sim<double> sim(c, MatchedParams<double>(c));
  double t_aligned = -1, max_yaw = 0, max_h = 0;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    if (t_aligned < 0) t_aligned = s.t;
    const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
    if (s.t > 60) {
      max_yaw = std::max(max_yaw, e.yaw_deg);
      max_h = std::max(max_h, e.horiz_m);
    }
  });
  EXPECT_GT(t_aligned, 0.0);
  EXPECT_LT(t_aligned, 5.0);
  EXPECT_LT(max_yaw, 1.0);
  EXPECT_LT(max_h, 3.0);
}

// GIVEN GNSS and an undisturbed compass WHEN the z-gyro bias ramps to 2 deg/s over 100 s THEN the bias is
// learned and the heading error stays bounded.
TEST(InsFilter, GyroBiasRampLearned) {
  SimConfig c;
  c.duration_s = 160;
  c.mag = true;
  c.gyro_ramp_z_radps2 = 2.0 * kDeg / 100.0;
  c.gyro_ramp_end_s = 100;
  Sim<double> sim(c, MatchedParams<double>(c));
  double max_yaw = 0;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    max_yaw = std::max(max_yaw, ErrorsOf(s, f.Output(), sim.trajectory()).yaw_deg);
  });
  EXPECT_LT(max_yaw, 3.0);
  EXPECT_NEAR(static_cast<double>(sim.filter().Output().gyro_bias_radps.z()) / kDeg, 2.0, 0.05);
}

// GIVEN a drive in a turn WHEN 1 s of IMU samples is lost THEN the gap is bridged and flagged, and 20 s later
// the attitude is back within 0.5 deg tilt and 1.5 deg heading.
TEST(InsFilter, ImuDropoutSurvived) {
  SimConfig c;
  c.duration_s = 120;
  c.mag = true;
  c.gap_start = 60;
  c.gap_len = 1.0;
  Sim<double> sim(c, MatchedParams<double>(c));
  double max_tilt = 0, max_yaw = 0;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
    if (s.t > 81) {
      max_tilt = std::max(max_tilt, e.tilt_deg);
      max_yaw = std::max(max_yaw, e.yaw_deg);
    }
  });
  EXPECT_EQ(sim.filter().imu_gaps(), 1u);
  EXPECT_TRUE(sim.filter().flags() & mi::kFlagImuGap);
  EXPECT_LT(max_tilt, 0.5);
  EXPECT_LT(max_yaw, 1.5);
}

// GIVEN GNSS with 150 ms latency WHEN the filter runs 200 ms behind with its buffers THEN fixes are fused at
// their time of validity (error as without latency); fused on arrival instead, they bias the track by v *
// 0.15 s.
TEST(InsFilter, DelayedGnssFusedAtTimeOfValidity) {
  auto run = [](double delay) {
    SimConfig c;
    c.duration_s = 90;
    c.gnss_pos_std = 0.3;
    c.gnss_vel_std = 0.05;
    c.gnss_latency_s = 0.15;
    mi::InsParams<double> p = MatchedParams<double>(c);
    p.fusion_delay_s = delay;
    Sim<double> sim(c, p);
    double sum = 0;
    long n = 0;
    uint64_t lag_us = 0;
    sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
      const mi::InsOutput<double> o = f.Output();
      lag_us = 1000000 + static_cast<uint64_t>(std::llround(s.t * 1e6)) - o.t_us;
      if (s.t > 30) {
        sum += ErrorsOf(s, o, sim.trajectory()).dp.head<2>().squaredNorm();
        ++n;
      }
    });
    EXPECT_EQ(lag_us, 0u);  // the output is at "now" in both modes
    return std::sqrt(sum / static_cast<double>(n));
  };
  const double buffered = run(0.2);
  const double on_arrival = run(0.0);
  EXPECT_LT(buffered, 0.35);
  EXPECT_GT(on_arrival, 2.0 * buffered);
}

// GIVEN the float build on a one-hour drive with 1 Hz GNSS and a compass THEN the covariance stays symmetric
// positive definite without a single reset, nothing is NaN, and the solution stays on the truth.
TEST(InsFilter, FloatNumericalHealthOneHour) {
  SimConfig c;
  c.duration_s = 3600;
  c.imu_dt = 0.02;
  c.gnss_period_s = 1.0;
  c.mag = true;
  c.mag_period_s = 0.5;
  c.gyro_bias = Eigen::Vector3d(0.05, -0.03, 0.04) * kDeg;
  c.accel_bias = Eigen::Vector3d(0.03, -0.02, 0.05);
  Sim<float> sim(c, MatchedParams<float>(c));
  double max_h = 0, min_eig_rel = 1;
  bool finite = true;
  long k = 0;
  sim.Run([&](const TruthState& s, const mi::InsFilter<float>& f) {
    const mi::InsOutput<float> o = f.Output();
    finite = finite && std::isfinite(o.lat_rad) && std::isfinite(o.h_m) && o.vel_ned_mps.allFinite() &&
             o.q_ned_from_body.coeffs().allFinite();
    if (s.t > 60) max_h = std::max(max_h, ErrorsOf(s, o, sim.trajectory()).horiz_m);
    if (++k % 5000 == 0) {
      // Correlation form: eigenvalues of D^-1/2 P D^-1/2 (P itself spans 1e-12 .. 1e2).
      const Eigen::Matrix<double, 16, 16> p = f.covariance().cast<double>();
      const Eigen::Matrix<double, 16, 1> d = p.diagonal().cwiseSqrt().cwiseInverse();
      const Eigen::Matrix<double, 16, 16> corr = d.asDiagonal() * p * d.asDiagonal();
      EXPECT_LT((p - p.transpose()).cwiseAbs().maxCoeff(), 1e-12);
      min_eig_rel = std::min(
          min_eig_rel, Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 16, 16>>(corr).eigenvalues()(0));
    }
  });
  EXPECT_TRUE(finite);
  EXPECT_EQ(sim.filter().covariance_resets(), 0u);
  EXPECT_GT(min_eig_rel, 0.0);
  EXPECT_LT(max_h, 5.0);
}

// Bad input changes nothing.
// GIVEN an attitude-only start (Initialize with a placeholder position, position_known false) and 20 s still
// with still hints (the gyro biases become known) WHEN the first fix arrives 50 km from the placeholder
// THEN it is taken at once (no gate, no recovery run of rejections) as the position and velocity, the
// position becomes valid, and the attitude, the biases and their covariance are what they were before it.
TEST(InsFilter, AttitudeOnlyStartTakesTheFirstFix) {
  mi::InsFilter<double> f;
  const double lat0 = 0.7, lon0 = 0.1;
  ASSERT_EQ(f.Initialize(1000000, {lat0, lon0, 0.0}, tn::math::Vec3<double>::Zero(),
                         tn::math::Quat<double>::Identity(), false),
            mi::InsStatus::kOk);
  EXPECT_FALSE(f.position_known());
  EXPECT_FALSE(f.Output().flags & mi::kFlagPositionValid);
  // Still and level at lat0: the gyros read the Earth rate (plus a bias), the accelerometers -g (WGS84 normal
  // gravity at lat0, Somigliana's closed form).
  const double we = 7.292115e-5, sl = std::sin(lat0), cl = std::cos(lat0);
  const double g =
      9.7803253359 * (1 + 0.00193185265241 * sl * sl) / std::sqrt(1 - 0.00669437999013 * sl * sl);
  const tn::math::Vec3<double> bias(0.002, -0.001, 0.0015);
  uint64_t t = 1000000;
  auto still_sample = [&](uint64_t t_us) {
    mi::ImuSample<double> s;
    s.t_us = t_us;
    s.dt_s = 0.01;
    s.dtheta_body_rad = (tn::math::Vec3<double>(we * cl, 0, -we * sl) + bias) * 0.01;
    s.dv_body_mps = tn::math::Vec3<double>(0, 0, -g * 0.01);
    return s;
  };
  for (int k = 0; k < 2000; ++k) {
    t += 10000;
    ASSERT_EQ(f.AddImu(still_sample(t)), mi::InsStatus::kOk);
    if (k % 10 == 0) {
      ASSERT_EQ(f.AddStill(t), mi::InsStatus::kOk);
    }
  }
  const mi::InsOutput<double> before = f.Output();
  const Eigen::Matrix<double, 6, 6> p_bias = f.covariance().block<6, 6>(mi::kGyroBias, mi::kGyroBias);
  EXPECT_LT((before.gyro_bias_radps - bias).norm(), 2e-4);  // learned while attitude-only
  mi::GnssSample<double> fix;
  fix.t_us = t;
  fix.lat_rad = lat0 + 50000.0 / 6367000.0;
  fix.lon_rad = lon0;
  fix.h_m = 250;
  fix.pos_std_ned_m = tn::math::Vec3<double>(3, 3, 6);
  fix.has_vel = true;
  fix.vel_ned_mps = tn::math::Vec3<double>(0.05, -0.02, 0);
  fix.vel_std_ned_mps = tn::math::Vec3<double>::Constant(0.2);
  ASSERT_EQ(f.AddGnss(fix), mi::InsStatus::kOk);
  t += 10000;
  ASSERT_EQ(f.AddImu(still_sample(t)), mi::InsStatus::kOk);
  const mi::InsOutput<double> after = f.Output();
  EXPECT_TRUE(f.position_known());
  EXPECT_TRUE(after.flags & mi::kFlagPositionValid);
  EXPECT_NEAR(after.lat_rad, fix.lat_rad, 0.05 / 6367000.0);
  EXPECT_NEAR(after.h_m, 250.0, 0.05);
  EXPECT_NEAR(after.vel_ned_mps.x(), 0.05, 1e-3);
  EXPECT_NEAR(after.pos_std_ned_m.x(), 3.0, 0.01);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).rejected, 0u);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).resets, 0u);
  EXPECT_LT((after.gyro_bias_radps - before.gyro_bias_radps).norm(), 1e-7);
  EXPECT_LT(
      tn::math::RotationVectorFromQuat<double>(after.q_ned_from_body * before.q_ned_from_body.conjugate())
          .norm(),
      1e-6);
  EXPECT_LT((f.covariance().block<6, 6>(mi::kGyroBias, mi::kGyroBias) - p_bias).cwiseAbs().maxCoeff(),
            1e-3 * p_bias.diagonal().maxCoeff());
  // A second fix 20 m away is an ordinary, gated measurement again.
  fix.t_us = t;
  fix.lat_rad += 20.0 / 6367000.0;
  ASSERT_EQ(f.AddGnss(fix), mi::InsStatus::kOk);
  t += 10000;
  ASSERT_EQ(f.AddImu(still_sample(t)), mi::InsStatus::kOk);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).used + f.stats(mi::kMeasGnssPos).rejected, 2u);
}

TEST(InsFilter, BadInputRejected) {
  mi::InsFilter<float> f;
  ASSERT_EQ(f.Initialize(1000000, {0.7, 0.1, 100.0}, tn::math::Vec3<float>::Zero(),
                         tn::math::Quat<float>::Identity()),
            mi::InsStatus::kOk);
  mi::ImuSample<float> s;
  s.t_us = 1010000;
  s.dt_s = 0.01f;
  s.dv_body_mps = tn::math::Vec3<float>(0, 0, -0.098f);
  ASSERT_EQ(f.AddImu(s), mi::InsStatus::kOk);
  const mi::InsOutput<float> before = f.Output();
  mi::ImuSample<float> bad = s;
  bad.t_us = 1020000;
  bad.dtheta_body_rad.x() = std::nanf("");
  EXPECT_EQ(f.AddImu(bad), mi::InsStatus::kNonFinite);
  bad = s;  // repeated time
  EXPECT_EQ(f.AddImu(bad), mi::InsStatus::kBadTime);
  mi::GnssSample<float> g;
  g.t_us = 1010000;
  g.lat_rad = 0.7;
  g.lon_rad = 0.1;
  g.h_m = 100;
  g.pos_std_ned_m.x() = -1;
  EXPECT_EQ(f.AddGnss(g), mi::InsStatus::kOutOfRange);
  g.pos_std_ned_m.x() = 1;
  g.h_m = std::nanf("");
  EXPECT_EQ(f.AddGnss(g), mi::InsStatus::kNonFinite);
  const mi::InsOutput<float> after = f.Output();
  EXPECT_EQ(before.lat_rad, after.lat_rad);
  EXPECT_EQ(before.h_m, after.h_m);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).used + f.stats(mi::kMeasGnssPos).rejected, 0u);
}

// An increment far beyond any sensor (1e308 rad in one 5 ms interval, finite in double) is refused and
// counted, like a non-finite one, and changes nothing; before it passed the checks and was silently lost in
// the mechanization (kFlagMechanizationFault, no count). At the bounds (200 rad/s, 1e4 m/s^2) a sample is
// accepted.
TEST(InsFilter, ImplausibleIncrementRejectedAndCounted) {
  mi::InsFilter<double> f;
  ASSERT_EQ(f.Initialize(1000000, {0.7, 0.1, 100.0}, tn::math::Vec3<double>::Zero(),
                         tn::math::Quat<double>::Identity()),
            mi::InsStatus::kOk);
  mi::ImuSample<double> s;
  s.t_us = 1005000;
  s.dt_s = 0.005;
  s.dv_body_mps = tn::math::Vec3<double>(0, 0, -9.80665 * 0.005);
  ASSERT_EQ(f.AddImu(s), mi::InsStatus::kOk);
  EXPECT_EQ(f.imu_rejected(), 0u);
  const mi::InsOutput<double> before = f.Output();
  mi::ImuSample<double> bad = s;
  bad.t_us = 1010000;
  bad.dtheta_body_rad.y() = 1e308;
  EXPECT_EQ(f.AddImu(bad), mi::InsStatus::kOutOfRange);
  EXPECT_EQ(f.imu_rejected(), 1u);
  bad.dtheta_body_rad.y() = 0.0;
  bad.dv_body_mps.x() = -1e5 * 0.005;  // 10,000 g
  EXPECT_EQ(f.AddImu(bad), mi::InsStatus::kOutOfRange);
  bad.dv_body_mps.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.AddImu(bad), mi::InsStatus::kNonFinite);
  EXPECT_EQ(f.imu_rejected(), 3u);
  const mi::InsOutput<double> after = f.Output();
  EXPECT_EQ(before.lat_rad, after.lat_rad);
  EXPECT_EQ(before.h_m, after.h_m);
  EXPECT_EQ(f.flags() & mi::kFlagMechanizationFault, 0u);
  mi::ImuSample<double> edge = s;
  edge.t_us = 1010000;
  edge.dtheta_body_rad = tn::math::Vec3<double>(200.0 * 0.005, 0, 0);
  EXPECT_EQ(f.AddImu(edge), mi::InsStatus::kOk);
  EXPECT_EQ(f.imu_rejected(), 3u);
}

}  // namespace
