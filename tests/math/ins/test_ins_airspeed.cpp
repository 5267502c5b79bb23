// math/ins's optional air-data states (InsFilter<double, N, kNumStatesAir>: wind north/east, airspeed scale,
// true airspeed and synthetic sideslip) on generated flights: the closed-form trajectory of
// ins_test_trajectory.hpp flown at 20-25 m/s in a constant known wind, the pitot reading k |v_true - w_true|
// computed here from the forward model's truth (not by the filter's code).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
using tn::math::Vec3;

using AirFilter = mi::InsFilter<double, mi::kImuBufferSize, mi::kNumStatesAir>;

// Wind 6 m/s from 240 deg (the meteorological "from"): the air moves towards 60 deg.
constexpr double kWindSpeed = 6.0, kWindFromDeg = 240.0;
const Eigen::Vector3d kWindNed(kWindSpeed* std::cos((kWindFromDeg - 180.0) * kDeg),
                               kWindSpeed* std::sin((kWindFromDeg - 180.0) * kDeg), 0.0);
constexpr double kTrueScale = 1.07;  // the pitot reads 7 % high
constexpr double kTasNoise = 0.3;    // m/s, 1-sigma

// A circuit at 20-25 m/s ground speed turning through more than 300 deg every minute, level within +-0.5 m/s.
SimConfig Circuit() {
  SimConfig c;
  c.shape.speed0_mps = 22.0;
  c.shape.speed_amp_mps = 2.0;
  c.shape.speed_period_s = 37.0;
  c.shape.yaw_rate_amp_radps = 0.3;
  c.shape.yaw_period_s = 60.0;
  c.shape.roll_amp_rad = 0.1;
  c.duration_s = 300.0;
  c.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.015) * kDeg;
  c.accel_bias = Eigen::Vector3d(0.02, -0.03, 0.04);
  c.seed = 7;
  return c;
}

mi::InsParams<double> Params(const SimConfig& c) { return MatchedParams<double>(c); }

// Feeds a pitot reading at 10 Hz from the truth at the IMU sample's time.
struct Pitot {
  std::mt19937 rng{99};
  std::normal_distribution<double> n01{0.0, 1.0};
  double next_s = 0.0;
  template <typename F>
  void Feed(double t, const TruthState& truth, F* f) {
    if (t + 1e-9 < next_s) return;
    next_s += 0.1;
    mi::AirspeedSample<double> a;
    a.t_us = 1000000u + static_cast<uint64_t>(std::llround(t * 1e6));
    a.tas_mps = kTrueScale * (truth.v_ned - kWindNed).norm() + kTasNoise * n01(rng);
    a.tas_std_mps = kTasNoise;
    (void)f->AddAirspeed(a);
  }
};

TEST(InsAirspeed, WindAndScaleRecoveredOnCircuit) {
  const SimConfig c = Circuit();
  mi::InsAirParams<double> ap;
  ap.use_scale = true;
  Sim<double, AirFilter> sim(c, Params(c), ap);
  Pitot pitot;
  sim.Run([](const TruthState&, const AirFilter&) {},
          [&](double t, mi::ImuSample<double>*) {
            pitot.Feed(t, sim.trajectory().Truth(), &sim.mutable_filter());
          });
  const AirFilter& f = sim.filter();
  const mi::InsAirOutput<double> o = f.AirOutput();
  std::printf("wind N %.3f E %.3f m/s (truth %.3f %.3f), scale %.4f (truth %.2f)\n", o.wind_n_mps,
              o.wind_e_mps, kWindNed.x(), kWindNed.y(), o.airspeed_scale, kTrueScale);
  EXPECT_NEAR(o.wind_n_mps, kWindNed.x(), 0.5);  // 3.00 m/s
  EXPECT_NEAR(o.wind_e_mps, kWindNed.y(), 0.5);  // 5.20 m/s
  EXPECT_NEAR(o.airspeed_scale, kTrueScale, 0.01 * kTrueScale);
  EXPECT_LT(o.wind_n_std_mps, 0.5);
  EXPECT_GT(f.stats(mi::kMeasAirspeed).used, 2800u);  // 10 Hz for 300 s
  EXPECT_LT(f.stats(mi::kMeasAirspeed).rejected, 30u);
  EXPECT_EQ(f.stats(mi::kMeasSideslip).used, 0u);  // off by default
  EXPECT_FALSE(o.wind_held);
  // The kind table's loop (as the console, the CSV and tnav ins --json write it) shows the airspeed kind.
  std::string line;
  for (const mi::MeasKindInfo& k : mi::kMeasKindTable) {
    line += std::string(k.name) + "_used=" + std::to_string(f.stats(k.kind).used) + " ";
  }
  EXPECT_NE(line.find("airspeed_used=" + std::to_string(f.stats(mi::kMeasAirspeed).used)), std::string::npos)
      << line;
  EXPECT_NE(line.find("sideslip_used=0"), std::string::npos) << line;
}

// Largest horizontal error inside the outage window [start, end].
template <typename F>
double OutageDrift(Sim<double, F>* sim, const SimConfig& c, Pitot* pitot) {
  double worst = 0.0;
  sim->Run(
      [&](const TruthState& s, const F& f) {
        if (s.t < c.outage_start || s.t > c.outage_end) return;
        const mi::InsOutput<double> o = f.Output();
        const Eigen::Vector3d e = sim->trajectory().NedError(o.lat_rad, o.lon_rad, o.h_m);
        worst = std::max(worst, std::hypot(e.x(), e.y()));
      },
      [&](double t, mi::ImuSample<double>*) {
        if constexpr (F::kWithAir) {
          if (pitot != nullptr) pitot->Feed(t, sim->trajectory().Truth(), &sim->mutable_filter());
        }
      });
  return worst;
}

TEST(InsAirspeed, DeadReckoningThroughGnssOutage) {
  SimConfig c = Circuit();
  c.duration_s = 270.0;
  c.outage_start = 200.0;
  c.outage_end = 260.0;
  mi::InsAirParams<double> ap;
  ap.use_scale = true;
  Sim<double, mi::InsFilter<double>> plain(c, Params(c));
  const double drift_ins = OutageDrift(&plain, c, static_cast<Pitot*>(nullptr));
  Sim<double, AirFilter> air(c, Params(c), ap);
  Pitot pitot;
  const double drift_air = OutageDrift(&air, c, &pitot);
  std::printf("60 s outage: horizontal drift %.1f m without airspeed, %.1f m with\n", drift_ins, drift_air);
  EXPECT_GT(drift_ins, 20.0);  // the outage matters: the inertial solution alone drifts
  EXPECT_LE(drift_air, 0.5 * drift_ins);
  EXPECT_GT(air.filter().stats(mi::kMeasAirspeed).used, 2500u);
}

TEST(InsAirspeed, NanOrNegativeAirspeedRejectedAndCounted) {
  AirFilter f(mi::InsParams<double>{}, mi::InsAirParams<double>{});
  ASSERT_EQ(f.Initialize(1000000u, {0.7, 0.1, 100.0}, Vec3<double>(20, 0, 0), Eigen::Quaterniond::Identity()),
            mi::InsStatus::kOk);
  const Eigen::Matrix<double, mi::kNumStatesAir, mi::kNumStatesAir> p0 = f.covariance();
  const mi::InsAirOutput<double> o0 = f.AirOutput();
  mi::AirspeedSample<double> a;
  a.t_us = 1000000u;
  a.tas_mps = std::nan("");
  EXPECT_EQ(f.AddAirspeed(a), mi::InsStatus::kNonFinite);
  a.tas_mps = -3.0;
  EXPECT_EQ(f.AddAirspeed(a), mi::InsStatus::kOutOfRange);
  a.tas_mps = 20.0;
  a.tas_std_mps = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.AddAirspeed(a), mi::InsStatus::kNonFinite);
  const mi::InsAirOutput<double> o1 = f.AirOutput();
  EXPECT_EQ(o1.airspeed_invalid, 3u);
  EXPECT_EQ(o1.wind_n_mps, o0.wind_n_mps);
  EXPECT_EQ(o1.wind_e_mps, o0.wind_e_mps);
  EXPECT_EQ(o1.airspeed_scale, o0.airspeed_scale);
  EXPECT_EQ(f.covariance(), p0);
  EXPECT_EQ(f.stats(mi::kMeasAirspeed).used + f.stats(mi::kMeasAirspeed).rejected, 0u);
  // A valid sample at the filter's time is fused at once: TAS 20 against |v - w| = 20 with w = 0.
  a.tas_std_mps = 0.0;
  EXPECT_EQ(f.AddAirspeed(a), mi::InsStatus::kOk);
  EXPECT_EQ(f.stats(mi::kMeasAirspeed).used, 1u);
}

// Synthetic sideslip (fixed wing, off by default): in still air the circuit's nose points along its track, so
// the lateral body airspeed is zero up to the roll times the climb rate (0.05 m/s), and the rows are
// accepted.
TEST(InsAirspeed, SideslipInStillAirAccepted) {
  SimConfig c = Circuit();
  c.duration_s = 60.0;
  mi::InsAirParams<double> ap;
  ap.use_sideslip = true;
  ap.init_wind_std_mps = 0.5;
  Sim<double, AirFilter> sim(c, Params(c), ap);
  std::mt19937 rng(3);
  double next = 0.0;
  sim.Run([](const TruthState&, const AirFilter&) {},
          [&](double t, mi::ImuSample<double>*) {
            if (t + 1e-9 < next) return;
            next += 0.1;
            mi::AirspeedSample<double> a;
            a.t_us = 1000000u + static_cast<uint64_t>(std::llround(t * 1e6));
            a.tas_mps = sim.trajectory().Truth().v_ned.norm();
            (void)sim.mutable_filter().AddAirspeed(a);
          });
  const AirFilter& f = sim.filter();
  EXPECT_GT(f.stats(mi::kMeasSideslip).used, 550u);
  EXPECT_EQ(f.stats(mi::kMeasSideslip).rejected, 0u);
  EXPECT_NEAR(f.AirOutput().wind_n_mps, 0.0, 0.3);
  EXPECT_NEAR(f.AirOutput().wind_e_mps, 0.0, 0.3);
}

}  // namespace
