// Vertical-speed filter, zero-offset calibration and temperature compensation.
// The atmosphere for the climb tests is written out independently here (US-1976 troposphere and lower
// stratosphere, NOAA-S/T 76-1562 eq. 33a/33b with Table 4 base values), not taken from math/atmosphere.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "math/air_data_sensor.hpp"
#include "math/vertical_speed.hpp"

namespace air = tn::math::air;

namespace {

// Static pressure at geopotential height h (m), 0..20 km.
double StdPressure(double h) {
  const double g_over_r = 9.80665 / 287.05307;
  if (h <= 11000.0) return 101325.0 * std::pow(1.0 - 0.0065 * h / 288.15, g_over_r / 0.0065);
  return 22632.06 * std::exp(-g_over_r * (h - 11000.0) / 216.65);
}

}  // namespace

TEST(VerticalSpeed, ConstantRateClimbThroughTropopause) {
  // GIVEN a constant 12 m/s climb from 5 km to 15 km (through the tropopause at 11 km), 50 Hz, lag 1 s
  air::VerticalSpeedFilter<double> f(air::VerticalSpeedParams<double>{1.0});
  const double dt = 0.02, rate = 12.0;
  double max_err_after_settle = 0.0;
  for (int k = 0; k <= 50 * 830; ++k) {
    const double t = k * dt;
    const auto out = f.Update(StdPressure(5000.0 + rate * t), dt);
    ASSERT_TRUE(out.ok());
    if (t > 5.0) {  // settled after 5 lags
      max_err_after_settle = std::max(max_err_after_settle, std::fabs(out->vertical_speed_mps - rate));
      EXPECT_NEAR(out->alt_m, 5000.0 + rate * t, 0.05);
    }
  }
  // THEN the rate is reproduced (no steady-state error for a constant rate)
  EXPECT_LT(max_err_after_settle, 0.01);
}

TEST(VerticalSpeed, LagMatchesStatedValue) {
  // GIVEN a constant vertical acceleration, the indicated rate trails the true rate by a * lag (lag 2 s
  // here).
  for (double lag : {0.5, 2.0}) {
    air::VerticalSpeedFilter<double> f(air::VerticalSpeedParams<double>{lag});
    const double dt = 0.01, acc = 0.5;
    double vs = 0.0, t = 0.0;
    for (int k = 0; k <= 3000; ++k) {
      t = k * dt;
      const auto out = f.Update(StdPressure(1000.0 + 0.5 * acc * t * t), dt);
      ASSERT_TRUE(out.ok());
      vs = out->vertical_speed_mps;
    }
    const double measured_lag_s = (acc * t - vs) / acc;
    EXPECT_NEAR(measured_lag_s, lag, dt) << "stated " << lag;  // discrete filter: lag - dt/2
  }
}

TEST(VerticalSpeed, StepInRateSettlesAndFloatAgrees) {
  // Level flight, then a 5 m/s climb: 90 % of the step after about 2 lags (critically damped 2nd order:
  // 1 - (1 + wt) e^-wt = 0.9 at wt = 3.89, w = 2/lag -> t = 1.94 lag).
  air::VerticalSpeedFilter<double> d;
  air::VerticalSpeedFilter<float> f;
  const double dt = 0.02;
  double t90 = -1.0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * dt;
    const double h = 2000.0 + (t > 5.0 ? 5.0 * (t - 5.0) : 0.0);
    const auto od = d.Update(StdPressure(h), dt);
    const auto of = f.Update(static_cast<float>(StdPressure(h)), static_cast<float>(dt));
    ASSERT_TRUE(od.ok() && of.ok());
    if (t90 < 0.0 && od->vertical_speed_mps >= 4.5) t90 = t - 5.0;
    // Stated float tolerance: 0.15 m/s (float pressure near 80 kPa resolves ~0.008 Pa = 0.7 mm).
    EXPECT_NEAR(of->vertical_speed_mps, od->vertical_speed_mps, 0.15) << t;
  }
  EXPECT_NEAR(t90, 1.94, 0.05);
}

TEST(VerticalSpeed, RejectsBadInputAndKeepsState) {
  air::VerticalSpeedFilter<double> f;
  ASSERT_TRUE(f.Update(90000.0, 0.02).ok());
  ASSERT_TRUE(f.Update(89990.0, 0.02).ok());
  const auto before = f.Update(89980.0, 0.02);
  ASSERT_TRUE(before.ok());
  EXPECT_EQ(f.Update(std::numeric_limits<double>::quiet_NaN(), 0.02).error(),
            air::VerticalSpeedError::kNotFinite);
  EXPECT_EQ(f.Update(-1.0, 0.02).error(), air::VerticalSpeedError::kPressureOutOfRange);
  EXPECT_EQ(f.Update(89970.0, 0.0).error(), air::VerticalSpeedError::kBadDt);
  EXPECT_EQ(f.Update(89970.0, 0.5).error(), air::VerticalSpeedError::kBadDt);  // > lag/10
  // The next good sample continues as if the bad ones never came.
  air::VerticalSpeedFilter<double> g;
  ASSERT_TRUE(g.Update(90000.0, 0.02).ok());
  ASSERT_TRUE(g.Update(89990.0, 0.02).ok());
  ASSERT_TRUE(g.Update(89980.0, 0.02).ok());
  const auto a = f.Update(89970.0, 0.02);
  const auto b = g.Update(89970.0, 0.02);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->vertical_speed_mps, b->vertical_speed_mps);
  air::VerticalSpeedFilter<double> bad(air::VerticalSpeedParams<double>{0.0});
  EXPECT_EQ(bad.Update(90000.0, 0.02).error(), air::VerticalSpeedError::kBadParams);
}

TEST(ZeroOffset, StillAirGivesOffset) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0,
                                         1.0);  // MPXV7002DP-class noise about 1 Pa rms after averaging ADC
  air::ZeroOffsetCalibrator<float> cal;
  for (int i = 0; i < 500; ++i)
    EXPECT_EQ(cal.AddSample(static_cast<float>(37.0 + noise(rng))), air::ZeroCalError{});
  const auto r = cal.Finish();
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->offset_Pa, 37.0f, 0.15f);  // 4.5 sigma of the mean of 500 samples
  EXPECT_NEAR(r->std_Pa, 1.0f, 0.1f);
  EXPECT_EQ(r->samples, 500u);
}

TEST(ZeroOffset, WarnsWhenNotSteadyDriftingOrImplausible) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gusty(0.0, 8.0);  // wind over the pitot: several Pa of fluctuation
  air::ZeroOffsetCalibrator<double> cal;
  for (int i = 0; i < 500; ++i) (void)cal.AddSample(20.0 + gusty(rng));
  ASSERT_FALSE(cal.Finish().ok());
  EXPECT_EQ(cal.Finish().error(), air::ZeroCalError::kNotSteady);
  EXPECT_NE(std::string(air::ZeroCalErrorMessage(air::ZeroCalError::kNotSteady)).find("not steady"),
            std::string::npos);

  cal.Reset();
  for (int i = 0; i < 500; ++i) (void)cal.AddSample(20.0 + 0.012 * i);  // 6 Pa ramp: warm-up drift, std 1.7
  EXPECT_EQ(cal.Finish().error(), air::ZeroCalError::kDrifting);

  cal.Reset();
  for (int i = 0; i < 500; ++i) (void)cal.AddSample(400.0);  // someone blowing into the pitot / blocked line
  EXPECT_EQ(cal.Finish().error(), air::ZeroCalError::kOffsetTooLarge);

  cal.Reset();
  for (int i = 0; i < 50; ++i) (void)cal.AddSample(1.0);
  EXPECT_EQ(cal.Finish().error(), air::ZeroCalError::kNotEnoughSamples);
  EXPECT_EQ(cal.AddSample(std::numeric_limits<double>::quiet_NaN()), air::ZeroCalError::kNotFinite);
  EXPECT_EQ(cal.count(), 50u);  // NaN not counted

  cal.Reset();
  for (uint32_t i = 0; i < air::ZeroOffsetCalibrator<double>::kMaxSamples; ++i) (void)cal.AddSample(1.0);
  EXPECT_EQ(cal.AddSample(1.0), air::ZeroCalError::kFull);
  ASSERT_TRUE(cal.Finish().ok());
  EXPECT_DOUBLE_EQ(cal.Finish()->offset_Pa, 1.0);
}

namespace {
struct QuadraticModel {
  double c0, c1;
};
double QuadraticHook(double raw, double temp_K, const void* ctx) {
  const auto* m = static_cast<const QuadraticModel*>(ctx);
  const double dt = temp_K - 298.15;
  return raw - (m->c0 + m->c1 * dt * dt);
}
}  // namespace

TEST(TempComp, LinearModelInvertsForwardSensorModel) {
  // Forward sensor model: raw = p (1 + g dT) + o + oc dT.
  air::PressureTempComp<double> comp;
  comp.ref_K = 298.15;
  comp.offset_Pa = 12.0;
  comp.offset_tc_PapK = -0.8;
  comp.gain_tc_perK = 2e-5;
  for (double p : {30000.0, 101325.0}) {
    for (double ts : {253.15, 298.15, 333.15}) {
      const double dT = ts - 298.15;
      const double raw = p * (1.0 + 2e-5 * dT) + 12.0 - 0.8 * dT;
      EXPECT_NEAR(air::ApplyTempComp_Pa(comp, raw, ts), p, 1e-6);
      EXPECT_NEAR(air::CompensatePressure_Pa<double>(comp, nullptr, nullptr, raw, ts), p, 1e-6);
    }
  }
  // Identity by default.
  EXPECT_DOUBLE_EQ(air::ApplyTempComp_Pa(air::PressureTempComp<double>{}, 5000.0, 250.0), 5000.0);
  // A user hook replaces the model.
  const QuadraticModel m{3.0, 0.01};
  EXPECT_NEAR(
      air::CompensatePressure_Pa<double>(comp, &QuadraticHook, &m, 100.0 + 3.0 + 0.01 * 100.0, 308.15), 100.0,
      1e-9);
}
