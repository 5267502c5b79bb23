// math/ins after the split by job: the hand-derived error dynamics (ins_prediction_impl.hpp) against finite
// differences of two strapdown runs, the barometer and non-holonomic updates against closed-form Kalman
// updates, and the delay ring (time_ring.hpp). Expected numbers come from the test's own WGS84 radii,
// Somigliana gravity, Eigen rotations and 2x2 Kalman algebra, not from the filter.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "math/ins/ins_filter.hpp"
#include "math/ins/ins_smoother.hpp"
#include "math/ins/time_ring.hpp"
#include "math/rotation.hpp"
#include "math/strapdown.hpp"

namespace {

namespace mi = tn::math::ins;
using tn::math::Geodetic;
using tn::math::Quat;
using tn::math::Strapdown;
using tn::math::Vec3;
using Mat16 = Eigen::Matrix<double, mi::kNumStates, mi::kNumStates>;

// WGS84 (NIMA TR8350.2 table 3.1) and Somigliana's normal gravity (table 4.1), written out here so the
// expected numbers do not come from the code under test.
constexpr double kA = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;
double MeridianRadius(double lat) {
  const double s = std::sin(lat);
  return kA * (1 - kE2) / std::pow(1 - kE2 * s * s, 1.5);
}
double PrimeVerticalRadius(double lat) {
  const double s = std::sin(lat);
  return kA / std::sqrt(1 - kE2 * s * s);
}
double SomiglianaGravity(double lat, double h) {
  const double s2 = std::sin(lat) * std::sin(lat);
  return 9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - kE2 * s2) - 3.086e-6 * h;
}

// The error state x = truth - estimate (docs/estimator.md) of strapdown b against strapdown a: NED position
// metres, velocity, the small rotation phi with C_b = (I + [phi x]) C_a.
Eigen::Matrix<double, 9, 1> ErrorOf(const Strapdown<double>& a, const Strapdown<double>& b) {
  Eigen::Matrix<double, 9, 1> e;
  const double lat = a.lat_rad_precise();
  e(0) = (b.lat_rad_precise() - lat) * (MeridianRadius(lat) + a.alt_m());
  e(1) = (b.lon_rad_precise() - a.lon_rad_precise()) * (PrimeVerticalRadius(lat) + a.alt_m()) * std::cos(lat);
  e(2) = -(b.alt_m() - a.alt_m());
  e.segment<3>(3) = b.vel_ned_mps() - a.vel_ned_mps();
  const Eigen::AngleAxisd aa(b.q_ned_from_body() * a.q_ned_from_body().conjugate());
  e.segment<3>(6) = aa.angle() * aa.axis();
  return e;
}

struct TapCapture {
  Mat16 phi = Mat16::Identity();
  uint64_t t_us = 0;
  int nodes = 0;
};
void Capture(void* ctx, const mi::SmootherNode<double, mi::kNumStates>& node) {
  auto* c = static_cast<TapCapture*>(ctx);
  c->phi = node.phi;
  c->t_us = node.t_us;
  ++c->nodes;
}

// GIVEN a turning, accelerating vehicle at 46 deg latitude, 12 m/s, 200 Hz IMU for 1 s
// WHEN the filter's transition matrix over that second (the product of (I + F dt), as the smoother tap
//      accumulates it from the same F the covariance prediction uses) is compared with the Jacobian of the
//      strapdown flow by central differences (each error state perturbed in a second strapdown run)
// THEN every column agrees to 1 % of its largest entry (the discretisation and the neglected second-order
//      terms of the error model: position-dependence of Earth rate and gravity are below that).
TEST(InsSplit, TransitionMatrixMatchesFiniteDifferencesOfStrapdown) {
  const uint64_t t0 = 1000000;
  const double dt = 0.005;
  const int steps = 200;
  const Geodetic<double> pos{0.8, 0.2, 150.0};
  const Vec3<double> vel(9.0, -7.5, 0.4);
  const Quat<double> q = tn::math::QuatFromEuler<double>({0.1, -0.05, 0.7});
  const Vec3<double> rate_body(0.02, -0.01, 0.05);
  const double g = SomiglianaGravity(pos.lat_rad, pos.h_m);
  const Vec3<double> f_body = q.conjugate() * Vec3<double>(0.6, -0.4, -g);

  mi::InsParams<double> p;
  p.gyro_bias_tau_s = 0;   // random-walk biases: their error stays constant over the run, as in the
  p.accel_bias_tau_s = 0;  // strapdown runs below (a Gauss-Markov tau would add its -1/tau)
  mi::InsFilter<double> f(p);
  TapCapture cap;
  mi::SmootherTap<double, mi::kNumStates> tap;
  tap.sink = &Capture;
  tap.ctx = &cap;
  f.SetSmootherTap(&tap);
  ASSERT_EQ(f.Initialize(t0, pos, vel, q), mi::InsStatus::kOk);
  auto imu = [&](int k) {
    mi::ImuSample<double> s;
    s.t_us = t0 + static_cast<uint64_t>(k) * 5000u;
    s.dt_s = dt;
    s.dtheta_body_rad = rate_body * dt;
    s.dv_body_mps = f_body * dt;
    return s;
  };
  for (int k = 1; k <= steps; ++k) ASSERT_EQ(f.AddImu(imu(k)), mi::InsStatus::kOk);
  // A barometer sample fused on arrival opens a node; the next step emits it with phi over the 200 steps.
  const uint64_t t_end = t0 + static_cast<uint64_t>(steps) * 5000u;
  const double h_end = f.Output().h_m;
  ASSERT_EQ(f.AddBaro({t_end, h_end}), mi::InsStatus::kOk);  // the first sample references the bias
  ASSERT_EQ(f.AddBaro({t_end, h_end}), mi::InsStatus::kOk);
  ASSERT_EQ(f.AddImu(imu(steps + 1)), mi::InsStatus::kOk);
  ASSERT_EQ(cap.t_us, t_end);
  ASSERT_GE(cap.nodes, 2);

  const Geodetic<double> g0 = pos;
  auto run = [&](int state, double eps) {
    Strapdown<double> nav;
    EXPECT_EQ(nav.Init(g0, vel, q), tn::math::StrapdownStatus::kOk);
    Vec3<double> dp = Vec3<double>::Zero(), dv = Vec3<double>::Zero(), dphi = Vec3<double>::Zero();
    Vec3<double> dbg = Vec3<double>::Zero(), dba = Vec3<double>::Zero();
    if (state >= 0 && state < 3) dp(state) = eps;
    if (state >= 3 && state < 6) dv(state - 3) = eps;
    if (state >= 6 && state < 9) dphi(state - 6) = eps;
    if (state >= 9 && state < 12) dbg(state - 9) = eps;
    if (state >= 12 && state < 15) dba(state - 12) = eps;
    if (state >= 0 && state < 9) {
      EXPECT_EQ(nav.ApplyCorrection(dp, dv, dphi), tn::math::StrapdownStatus::kOk);
    }
    // b_true = b_est + db: the truth's corrected increments are the estimate's minus db dt.
    for (int k = 1; k <= steps; ++k) {
      EXPECT_EQ(nav.UpdateIncrements((rate_body - dbg) * dt, (f_body - dba) * dt, dt),
                tn::math::StrapdownStatus::kOk);
    }
    return nav;
  };
  const double eps[15] = {1.0,  1.0,  1.0,  0.01, 0.01, 0.01, 1e-5, 1e-5,
                          1e-5, 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4};
  for (int j = 0; j < 15; ++j) {
    const Strapdown<double> plus = run(j, eps[j]);
    const Strapdown<double> minus = run(j, -eps[j]);
    const Strapdown<double> nominal = run(-1, 0);
    Eigen::Matrix<double, 15, 1> col = Eigen::Matrix<double, 15, 1>::Zero();
    col.head<9>() = (ErrorOf(nominal, plus) - ErrorOf(nominal, minus)) / (2 * eps[j]);
    if (j >= 9) col(j) = 1.0;  // the bias errors stay constant (random walk, no noise here): d(db)/d(db0) = 1
    const Eigen::Matrix<double, 15, 1> filt = cap.phi.block<15, 1>(0, j);
    const double scale = col.cwiseAbs().maxCoeff();
    for (int i = 0; i < 15; ++i) {
      EXPECT_NEAR(filt(i), col(i), 0.01 * scale) << "row " << i << " column " << j;
    }
  }
  // The couplings that matter are far from zero (a sign error in F would not pass the 1 % above):
  // attitude into velocity (f x phi: ~g t), accelerometer bias into position (-C t^2 / 2), gyro bias into
  // attitude (-C t).
  EXPECT_GT(std::fabs(cap.phi(mi::kVel + 0, mi::kAtt + 1)), 5.0);
  EXPECT_GT(std::fabs(cap.phi(mi::kPos + 2, mi::kAccelBias + 2)), 0.3);
  EXPECT_GT(std::fabs(cap.phi(mi::kAtt + 2, mi::kGyroBias + 2)), 0.5);
}

// GIVEN an initialised filter (prior: position sigma init_pos_std_m, barometer-bias sigma
// init_baro_bias_std_m,
//       uncorrelated) and a barometer whose datum is 37.5 m off (the first sample references the bias)
// WHEN the datum then moves by 2 m and four samples say so (fused on arrival: no prediction between them)
// THEN the estimates and the bias variance are those of the batch Kalman update of the 2-state marginal
//      (down error, bias error) with y = db - dD = 2, R = baro_std^2, n = 4.
TEST(InsSplit, FuseBaroLearnsOffsetWithThePredictedVariance) {
  mi::InsParams<double> p;
  p.init_pos_std_m = 5;
  p.init_baro_bias_std_m = 20;
  p.baro_std_m = 1;
  mi::InsFilter<double> f(p);
  const uint64_t t0 = 2000000;
  const double h0 = 321.0;
  ASSERT_EQ(f.Initialize(t0, {0.6, -1.2, h0}, Vec3<double>::Zero(), Quat<double>::Identity()),
            mi::InsStatus::kOk);
  ASSERT_EQ(f.AddBaro({t0, h0 + 37.5}), mi::InsStatus::kOk);
  EXPECT_DOUBLE_EQ(f.Output().baro_bias_m, 37.5);
  EXPECT_EQ(f.stats(mi::kMeasBaro).used, 0u);  // referencing is not an update
  const int n = 4;
  for (int i = 0; i < n; ++i) ASSERT_EQ(f.AddBaro({t0, h0 + 39.5}), mi::InsStatus::kOk);

  Eigen::Matrix2d prior = Eigen::Matrix2d::Zero();  // (dD, db)
  prior(0, 0) = 25.0;
  prior(1, 1) = 400.0;
  const Eigen::RowVector2d h(-1.0, 1.0);
  const double r = 1.0;
  const Eigen::Matrix2d post = (prior.inverse() + n * h.transpose() * h / r).inverse();
  const Eigen::Vector2d mean = post * h.transpose() * (n * 2.0 / r);
  const mi::InsOutput<double> o = f.Output();
  EXPECT_NEAR(o.baro_bias_m, 37.5 + mean(1), 1e-9);
  EXPECT_NEAR(o.h_m, h0 - mean(0), 1e-6);
  EXPECT_NEAR(o.baro_bias_std_m * o.baro_bias_std_m, post(1, 1), 1e-9);
  EXPECT_NEAR(f.covariance()(mi::kPos + 2, mi::kBaroBias), post(0, 1), 1e-9);
  EXPECT_NEAR(o.pos_std_ned_m.z() * o.pos_std_ned_m.z(), post(0, 0), 1e-9);
  EXPECT_EQ(f.stats(mi::kMeasBaro).used, static_cast<uint32_t>(n));
  EXPECT_EQ(f.stats(mi::kMeasBaro).rejected, 0u);
  // The innovations are consistent: most of the 2 m goes into the bias (its prior is 16x the height's).
  EXPECT_GT(mean(1), 1.5);
}

// GIVEN a level vehicle heading north at 10 m/s whose estimate believes it also slides 1 m/s east and sinks
//       0.5 m/s (velocity sigma 0.5 m/s, attitude known to 1e-6 rad)
// WHEN one IMU step crosses a 100 ms boundary with the non-holonomic constraint on (nhc_std_mps 0.3)
// THEN the lateral and vertical body velocity shrink by the Kalman factor R / (P + R) = 0.09 / 0.34 and the
//      forward velocity is untouched; without the constraint they stay.
TEST(InsSplit, FuseNhcRemovesLateralAndVerticalBodyVelocity) {
  for (const bool use_nhc : {true, false}) {
    mi::InsParams<double> p;
    p.use_nhc = use_nhc;
    p.nhc_std_mps = 0.3;
    p.init_vel_std_mps = 0.5;
    p.init_tilt_std_rad = 1e-6;
    p.init_yaw_std_rad = 1e-6;
    mi::InsFilter<double> f(p);
    const Geodetic<double> pos{0.5, 0.1, 50.0};
    ASSERT_EQ(f.Initialize(995000, pos, Vec3<double>(10.0, 1.0, 0.5), Quat<double>::Identity()),
              mi::InsStatus::kOk);
    mi::ImuSample<double> s;
    s.t_us = 1000000;  // crosses 1.0 s: the NHC update's 10 Hz schedule
    s.dt_s = 0.005;
    s.dv_body_mps = Vec3<double>(0, 0, -SomiglianaGravity(pos.lat_rad, pos.h_m) * s.dt_s);
    ASSERT_EQ(f.AddImu(s), mi::InsStatus::kOk);
    const Vec3<double> v = f.Output().vel_ned_mps;
    const double keep = use_nhc ? 0.09 / (0.25 + 0.09) : 1.0;
    EXPECT_NEAR(v.x(), 10.0, 2e-4);
    EXPECT_NEAR(v.y(), 1.0 * keep, 2e-4);
    EXPECT_NEAR(v.z(), 0.5 * keep, 2e-4);
    EXPECT_EQ(f.stats(mi::kMeasNhc).used, use_nhc ? 1u : 0u);
  }
}

struct Item {
  uint64_t t_us = 0;
  int id = 0;
};

// GIVEN a ring of capacity 4 WHEN items are pushed past its capacity, too late, and drained by time THEN it
// keeps arrival order, drops the oldest when full, refuses an item before the horizon, and drains exactly the
// due items in order while keeping the others' order, across the wrap-around.
TEST(InsSplit, TimeRingOrderCapacityTooLateFull) {
  mi::TimeRing<Item, 4> r;
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.kCapacity, 4);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(r.Push({100u + 10u * static_cast<uint64_t>(i), i}, 0), mi::TimeRingPush::kQueued);
  EXPECT_TRUE(r.full());
  EXPECT_EQ(r.front().id, 0);
  EXPECT_EQ(r.back().id, 3);
  // Full: the oldest goes.
  EXPECT_EQ(r.Push({140, 4}, 0), mi::TimeRingPush::kQueuedDroppedOldest);
  EXPECT_EQ(r.size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r[i].id, i + 1);
  // Too late: before the horizon, nothing changes (also when full).
  EXPECT_EQ(r.Push({99, 99}, 100), mi::TimeRingPush::kTooLate);
  EXPECT_EQ(r.size(), 4);
  EXPECT_EQ(r.front().id, 1);
  EXPECT_EQ(r.back().id, 4);
  EXPECT_EQ(r.Push({100, 5}, 100), mi::TimeRingPush::kQueuedDroppedOldest);  // at the horizon: accepted
  // Drain: items 2 (120 us) and 3 (130 us) due by 130; 4 (140) and 5 (100, arrived late but in range) ...
  int order[4] = {};
  int n = 0;
  r.DrainDue(130, [&](const Item& it) { order[n++] = it.id; });
  ASSERT_EQ(n, 3);
  EXPECT_EQ(order[0], 2);
  EXPECT_EQ(order[1], 3);
  EXPECT_EQ(order[2], 5);
  ASSERT_EQ(r.size(), 1);
  EXPECT_EQ(r.front().id, 4);
  // Wrap-around: many pushes and pops keep FIFO order.
  for (int i = 10; i < 30; ++i) {
    (void)r.PushDropOldest({static_cast<uint64_t>(1000 + i), i});
    if (i % 3 == 0) r.PopFront();
  }
  for (int i = 1; i < r.size(); ++i) EXPECT_EQ(r[i].id, r[i - 1].id + 1);
  EXPECT_EQ(r.back().id, 29);
  r.clear();
  EXPECT_TRUE(r.empty());
}

// GIVEN an aligned filter at t = 5.5 s (its delayed state at the newest IMU sample)
// WHEN samples arrive more than 0.2 s before the filter time, or more of them wait than the delay ring holds
// THEN each refusal (kTooLate) and each drop (kBufferFull) is counted under its own kind, and nothing else.
TEST(InsSplit, TooLateAndBufferFullCountedPerKind) {
  mi::InsFilter<double> f;
  const uint64_t t0 = 5000000;
  ASSERT_EQ(f.Initialize(t0, {0.7, 0.1, 100.0}, Vec3<double>::Zero(), Quat<double>::Identity()),
            mi::InsStatus::kOk);
  mi::ImuSample<double> s;
  s.dt_s = 0.01;
  s.dv_body_mps = Vec3<double>(0, 0, -SomiglianaGravity(0.7, 100.0) * s.dt_s);
  for (int k = 1; k <= 50; ++k) {
    s.t_us = t0 + static_cast<uint64_t>(k) * 10000u;
    ASSERT_EQ(f.AddImu(s), mi::InsStatus::kOk);
  }
  const uint64_t now = f.filter_time_us();
  ASSERT_EQ(now, t0 + 500000u);
  for (const mi::MeasKindInfo& k : mi::kMeasKindTable) {
    EXPECT_EQ(f.stats(k.kind).too_late, 0) << k.name;
    EXPECT_EQ(f.stats(k.kind).buffer_full, 0) << k.name;
  }
  // Too late: 0.3 s before the filter time (the horizon is 0.2 s); at the horizon it is still taken.
  mi::GnssSample<double> g;
  g.t_us = now - 300000u;
  g.lat_rad = 0.7;
  g.lon_rad = 0.1;
  g.h_m = 100;
  EXPECT_EQ(f.AddGnss(g), mi::InsStatus::kTooLate);
  EXPECT_EQ(f.AddMag({now - 300000u, Vec3<double>(20, 0, 40)}), mi::InsStatus::kTooLate);
  EXPECT_EQ(f.AddMag({now - 250000u, Vec3<double>(20, 0, 40)}), mi::InsStatus::kTooLate);
  EXPECT_EQ(f.AddBaro({now - 200001u, 100.0}), mi::InsStatus::kTooLate);
  EXPECT_EQ(f.AddStill(now - 400000u), mi::InsStatus::kTooLate);
  mi::ArrayRateSample<double> a;
  a.t_us = now - 20000u;  // two IMU intervals back: no longer covered by the last filtered interval
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kTooLate);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).too_late, 1);
  EXPECT_EQ(f.stats(mi::kMeasMag).too_late, 2);
  EXPECT_EQ(f.stats(mi::kMeasBaro).too_late, 1);
  EXPECT_EQ(f.stats(mi::kMeasStill).too_late, 1);
  EXPECT_EQ(f.stats(mi::kMeasArray).too_late, 1);
  EXPECT_EQ(f.stats(mi::kMeasGnssVel).too_late, 0);  // a fix counts once, under gnss_pos
  EXPECT_EQ(f.stats(mi::kMeasNhc).too_late, 0);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).used + f.stats(mi::kMeasGnssPos).rejected, 0u);  // refused: not fused
  // Full: samples for 1 s ahead wait; the fifth of each kind drops the oldest.
  for (int i = 0; i < mi::kMeasBufferSize; ++i) {
    const uint64_t t = now + 1000000u + static_cast<uint64_t>(i) * 1000u;
    ASSERT_EQ(f.AddBaro({t, 100.0}), mi::InsStatus::kOk);
    ASSERT_EQ(f.AddStill(t), mi::InsStatus::kOk);
  }
  EXPECT_EQ(f.AddBaro({now + 1100000u, 100.0}), mi::InsStatus::kBufferFull);
  EXPECT_EQ(f.AddBaro({now + 1200000u, 100.0}), mi::InsStatus::kBufferFull);
  EXPECT_EQ(f.AddStill(now + 1100000u), mi::InsStatus::kBufferFull);
  EXPECT_EQ(f.stats(mi::kMeasBaro).buffer_full, 2);
  EXPECT_EQ(f.stats(mi::kMeasStill).buffer_full, 1);
  EXPECT_EQ(f.stats(mi::kMeasGnssPos).buffer_full, 0);
  EXPECT_EQ(f.stats(mi::kMeasMag).buffer_full, 0);
  EXPECT_EQ(f.stats(mi::kMeasBaro).too_late, 1);  // unchanged by the drops
}

// The table has one row per kind, in order, with the dimensions of the updates the filter makes.
TEST(InsSplit, MeasKindTableDescribesEveryKind) {
  const int dims[mi::kNumMeasKinds] = {3, 3, 1, 1, 3, 2, 6, 1, 1};
  const char* names[mi::kNumMeasKinds] = {"gnss_pos", "gnss_vel", "mag",      "baro",    "still",
                                          "nhc",      "array",    "airspeed", "sideslip"};
  for (int k = 0; k < mi::kNumMeasKinds; ++k) {
    EXPECT_EQ(mi::kMeasKindTable[k].kind, static_cast<mi::MeasKind>(k));
    EXPECT_STREQ(mi::kMeasKindTable[k].name, names[k]);
    EXPECT_EQ(mi::kMeasKindTable[k].dim, dims[k]);
    EXPECT_NE(mi::kMeasKindTable[k].reject_flag, 0u);
  }
}

}  // namespace
