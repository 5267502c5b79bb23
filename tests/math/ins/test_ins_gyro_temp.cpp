// Gyro bias and the plate temperature: does a temperature prior (GyroTempPrior,
// ins_gyro_temp_prior.hpp) help the estimator's Gauss-Markov bias states? Measured on generated runs with
// known truth, nothing from math/ins in the truth:
//  - vehicle motion, ideal increments, GNSS: the independent forward model of ins_test_trajectory.hpp via
//    ins_test_sim.hpp (GeographicLib gravity and radii, closed-form trajectory);
//  - LISY300 bias b(t) = b0 + k (T_plate(t) - 25 C), k = (0.05, -0.04, 0.06) deg/s/C (about 0.05 deg/s/C,
//    see docs/estimator.md for where the figure comes from), b0 = (0.3, -0.2, 0.4) deg/s, white rate noise
//    0.002 rad/s per 200 Hz sample (the unit's LISY300 figure);
//  - plate temperature from a first-order thermal model of the heated plate, tau 400 s, heater 0.1 C/s
//    (40 C above ambient at full power), driven by the DS1620 thermostat of docs/wiring.md (heater on below
//    TL = 38 C, off above TH = 40 C); the DS1620 reads it at 1 Hz in 0.5 C steps. Profiles: the thermostat
//    holding its set point (ambient 20 C), a warm-up from a cold start (ambient and plate 5 C), a hot
//    environment (ambient 55 C: the heater is off and the plate rises) and a cold one (ambient -30 C: the
//    heater at full power cannot hold 38 C);
//  - the unit's filter tuning (UnitInsParams, firmware/app/nav/unit_ins_params.hpp: ARW 2e-4, VRW 3e-3, gyro
//  bias Gauss-Markov 0.05 deg/s
//    over 300 s, initial bias sigma 1 deg/s), GNSS 1 Hz 1.5 m / 0.2 m/s, no compass (the case where only the
//    gyro holds the heading; with a compass the heading is observed throughout), 900 s, outage 300-360 s.
// Variants: no prior (the unit today); the calibration's temperature line (k exact, and k 30 % low); k
// learned on line from the filter's own bias estimates.
//
// ctest runs the rows the assertions need; build/<preset>/tests/report_ins_gyro_temp prints the full table of
// docs/estimator.md (tests/math/ins/report_ins_gyro_temp.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/math/ins/ins_gyro_temp_study.hpp"

namespace {

using namespace tn::test::gyro_temp;

// GIVEN a warm-up from a cold start (5 -> 40 C, the bias moves by about 1.5 deg/s) and a 60 s GNSS outage
// at 300 s WHEN the estimator input carries the temperature prior THEN the heading error in the outage drops:
// the decision criterion of docs/estimator.md (learned on line: by more than 20 %; the calibration's line:
// by more than 80 %), and learning on top of a calibration line costs at most 0.5 deg; the learned slope
// (GNSS throughout) is within 40 % of the generator's by 400 s (7 % by 900 s, the table).
// The ctest runs stop 5 s after the outage (the outage figures are those of the 900 s table rows).
constexpr double kShort_s = 365;

TEST(InsGyroTemp, WarmUpOutageHeadingImproved) {
  const Result none = RunCase(Profile::kWarmUp, Variant::kNone, true, kShort_s);
  const Result cal = RunCase(Profile::kWarmUp, Variant::kCalK, true, kShort_s);
  const Result learned = RunCase(Profile::kWarmUp, Variant::kLearned, true, kShort_s);
  const Result both = RunCase(Profile::kWarmUp, Variant::kCalKLearned, true, kShort_s);
  EXPECT_GT(none.yaw_max_outage_deg, 10.0);  // the problem exists without a prior
  EXPECT_LT(cal.yaw_max_outage_deg, 0.2 * none.yaw_max_outage_deg);
  EXPECT_LT(learned.yaw_max_outage_deg, 0.8 * none.yaw_max_outage_deg);
  EXPECT_LT(learned.tilt_max_outage_deg, 0.8 * none.tilt_max_outage_deg);
  EXPECT_LT(learned.bias_rms_dps, 0.8 * none.bias_rms_dps);
  EXPECT_LT(both.yaw_max_outage_deg, cal.yaw_max_outage_deg + 0.5);
  const Result learned_gnss = RunCase(Profile::kWarmUp, Variant::kLearned, false, 400);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(learned_gnss.k_end(i), kTempCoef(i) / kDeg, 0.4 * std::fabs(kTempCoef(i) / kDeg)) << i;
  }
}

// GIVEN the same warm-up but a bias that does not depend on temperature WHEN a temperature line is applied
// anyway THEN the heading is lost (the calibration must fit its line only from a real temperature span, as
// calib/ does), while the learner in the pure filter learns nothing and costs little (on the unit's replay it
// learned spurious slopes: docs/estimator.md).
TEST(InsGyroTemp, WarmUpWithoutTemperatureDependence) {
  const Result none = RunCase(Profile::kWarmUpFlat, Variant::kNone, true, kShort_s);
  const Result cal = RunCase(Profile::kWarmUpFlat, Variant::kCalK, true, kShort_s);
  const Result learned = RunCase(Profile::kWarmUpFlat, Variant::kLearned, true, kShort_s);
  EXPECT_LT(none.yaw_max_outage_deg, 3.0);
  EXPECT_GT(cal.yaw_max_outage_deg, 5.0 * none.yaw_max_outage_deg);
  EXPECT_LT(learned.yaw_max_outage_deg, 1.25 * none.yaw_max_outage_deg);
}

// Bad input changes nothing: a NaN or infinite temperature is refused, a learning sample without a fix or
// with a non-finite bias is ignored.
TEST(InsGyroTemp, BadInputChangesNothing) {
  GyroTempPriorParams<float> pp;
  pp.k_radps_per_c = Eigen::Vector3f(1e-3f, -1e-3f, 2e-3f);
  pp.learn = true;
  GyroTempPrior<float> prior(pp);
  EXPECT_TRUE(prior.SetTemperature(20.0f));
  EXPECT_TRUE(prior.SetTemperature(22.0f));
  const Eigen::Vector3f c = prior.correction_radps();
  EXPECT_FLOAT_EQ(c.z(), 4e-3f);  // 2 C x 2e-3
  EXPECT_FALSE(prior.SetTemperature(std::nanf("")));
  EXPECT_FALSE(prior.SetTemperature(INFINITY));
  EXPECT_EQ(prior.correction_radps(), c);
  mi::InsOutput<float> o;
  o.flags = mi::kFlagPositionValid;
  o.gyro_bias_radps = Eigen::Vector3f(NAN, 0, 0);
  for (int i = 0; i < 100; ++i) prior.Learn(o);
  o.flags = 0;
  o.gyro_bias_radps.setZero();
  for (int i = 0; i < 100; ++i) prior.Learn(o);
  EXPECT_EQ(prior.k_radps_per_c(), pp.k_radps_per_c);
  EXPECT_TRUE(prior.SetTemperature(23.0f));
  EXPECT_FLOAT_EQ(prior.correction_radps().z(), 6e-3f);
  mi::ImuSample<float> s;
  s.dt_s = 0.005f;
  s.dtheta_body_rad = Eigen::Vector3f(0, 0, 1e-3f);
  prior.Correct(&s);
  EXPECT_FLOAT_EQ(s.dtheta_body_rad.z(), 1e-3f - 6e-3f * 0.005f);
}

}  // namespace
