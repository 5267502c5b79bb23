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
// TN_GYRO_TEMP_TABLE=1 prints the full table (docs/estimator.md); ctest runs the rows the assertions need.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "firmware/app/nav/unit_ins_params.hpp"
#include "tests/math/ins_gyro_temp_prior.hpp"
#include "tests/math/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

enum class Profile { kHold, kWarmUp, kHot, kCold, kWarmUpFlat };
enum class Variant { kNone, kCalK, kCalK70, kLearned, kCalKLearned };

const char* Name(Profile p) {
  switch (p) {
    case Profile::kHold: return "thermostat holds 38-40 C";
    case Profile::kWarmUp: return "warm-up from 5 C";
    case Profile::kHot: return "hot, ambient 55 C";
    case Profile::kCold: return "cold, ambient -30 C";
    case Profile::kWarmUpFlat: return "warm-up from 5 C, bias independent of temperature";
  }
  return "";
}
const char* Name(Variant v) {
  switch (v) {
    case Variant::kNone: return "none";
    case Variant::kCalK: return "calibration k";
    case Variant::kCalK70: return "calibration k -30 %";
    case Variant::kLearned: return "learned on line";
    case Variant::kCalKLearned: return "calibration k, then learned";
  }
  return "";
}

const Eigen::Vector3d kTempCoef = Eigen::Vector3d(0.05, -0.04, 0.06) * kDeg;  // rad/s per degC
const Eigen::Vector3d kBias0 = Eigen::Vector3d(0.3, -0.2, 0.4) * kDeg;

// Plate temperature at 0.1 s steps: dT/dt = (T_amb - T) / tau + heater * 0.1 C/s, thermostat TL 38 / TH 40.
class PlateTemperature {
 public:
  PlateTemperature(Profile p, double duration_s) {
    double amb = 20, t_c = 39;
    bool heater = false;
    switch (p) {
      case Profile::kHold: amb = 20; t_c = 39; break;
      case Profile::kWarmUp:
      case Profile::kWarmUpFlat: amb = 5; t_c = 5; heater = true; break;
      case Profile::kHot: amb = 55; t_c = 39; break;
      case Profile::kCold: amb = -30; t_c = 39; break;
    }
    const int n = static_cast<int>(duration_s / kStep) + 2;
    temp_.resize(n);
    for (int i = 0; i < n; ++i) {
      temp_[i] = t_c;
      if (t_c < 38.0) heater = true;
      if (t_c > 40.0) heater = false;
      t_c += kStep * ((amb - t_c) / 400.0 + (heater ? 0.1 : 0.0));
    }
  }
  double At(double t) const {
    const double x = t / kStep;
    const int i = std::min(static_cast<int>(x), static_cast<int>(temp_.size()) - 2);
    return temp_[i] + (x - i) * (temp_[i + 1] - temp_[i]);
  }
  // DS1620: 9-bit reading, 0.5 C steps.
  double Reading(double t) const { return 0.5 * std::round(At(t) / 0.5); }

 private:
  static constexpr double kStep = 0.1;
  std::vector<double> temp_;
};

struct Result {
  double yaw_max_outage_deg = 0, tilt_max_outage_deg = 0;
  double yaw_rms_deg = 0;       // after 60 s, outside the outage
  double bias_rms_dps = 0;      // norm of the total bias error, after 60 s
  double bias_end_outage_dps = 0;
  double temp_min = 1e9, temp_max = -1e9;
  Eigen::Vector3d k_end = Eigen::Vector3d::Zero();
};

Result RunCase(Profile prof, Variant var, bool outage, double duration_s = 900, unsigned seed = 1) {
  SimConfig c;
  c.duration_s = duration_s;
  c.imu_dt = 0.005;
  c.arw = 0.002 * std::sqrt(c.imu_dt);  // 0.002 rad/s per sample
  c.vrw = 0.025 * std::sqrt(c.imu_dt);
  c.gnss_period_s = 1.0;
  c.gnss_pos_std = 1.5;
  c.gnss_vel_std = 0.2;
  if (outage) {
    c.outage_start = 300;
    c.outage_end = 360;
  }
  c.seed = seed;
  const PlateTemperature plate(prof, c.duration_s);
  const Eigen::Vector3d k_true = prof == Profile::kWarmUpFlat ? Eigen::Vector3d::Zero() : kTempCoef;
  c.gyro_bias_extra = [&](double t) { return Eigen::Vector3d(kBias0 + k_true * (plate.At(t) - 25.0)); };
  // The unit's noise, bias and initial-uncertainty tuning (firmware/app/nav/unit_ins_params.hpp) in double.
  // Not part of this study (no fusion delay, no compass, no still updates): the unit's fusion delay, GNSS
  // update spreading, compass sigma and ZARU sigma are left at the library defaults the study was measured
  // with.
  const mi::InsParams<double> lib;
  mi::InsParams<double> p = tn::app::nav::UnitInsParams<double>();
  p.mag_heading_std_rad = lib.mag_heading_std_rad;
  p.zaru_std_radps = lib.zaru_std_radps;
  p.fusion_delay_s = lib.fusion_delay_s;
  p.spread_gnss_update = lib.spread_gnss_update;

  GyroTempPriorParams<double> pp;
  if (var == Variant::kCalK || var == Variant::kCalKLearned) pp.k_radps_per_c = kTempCoef;
  if (var == Variant::kCalK70) pp.k_radps_per_c = 0.7 * kTempCoef;
  pp.learn = var == Variant::kLearned || var == Variant::kCalKLearned;
  if (const char* m = std::getenv("TN_GYRO_TEMP_MIN_STD")) pp.min_temp_std_c = std::atof(m);
  GyroTempPrior<double> prior(pp);
  const bool use_prior = var != Variant::kNone;

  Sim<double> sim(c, p);
  Result r;
  double next_temp = 0, next_learn = 0, yaw2 = 0, bias2 = 0;
  int n_yaw = 0, n_bias = 0;
  sim.Run(
      [&](const TruthState& s, const mi::InsFilter<double>& f) {
        const mi::InsOutput<double> o = f.Output();
        const Errors e = ErrorsOf(s, o, sim.trajectory());
        const double t = s.t;
        const Eigen::Vector3d b_true = kBias0 + k_true * (plate.At(t) - 25.0);
        const Eigen::Vector3d b_est = o.gyro_bias_radps + (use_prior ? prior.correction_radps() : Eigen::Vector3d::Zero());
        const double berr = (b_true - b_est).norm() / kDeg;
        const bool in_out = t >= c.outage_start && t <= c.outage_end;
        if (in_out) {
          r.yaw_max_outage_deg = std::max(r.yaw_max_outage_deg, e.yaw_deg);
          r.tilt_max_outage_deg = std::max(r.tilt_max_outage_deg, e.tilt_deg);
          r.bias_end_outage_dps = berr;
        } else if (t > 60) {
          yaw2 += e.yaw_deg * e.yaw_deg;
          ++n_yaw;
        }
        if (t > 60) {
          bias2 += berr * berr;
          ++n_bias;
        }
        if (t + 1e-9 >= next_learn) {
          next_learn += 1.0;
          prior.Learn(o);
        }
      },
      [&](double t, mi::ImuSample<double>* s) {
        if (t + 1e-9 >= next_temp) {
          next_temp += 1.0;
          const double tc = plate.Reading(t);
          r.temp_min = std::min(r.temp_min, tc);
          r.temp_max = std::max(r.temp_max, tc);
          (void)prior.SetTemperature(tc);
        }
        if (use_prior) prior.Correct(s);
      });
  r.yaw_rms_deg = std::sqrt(yaw2 / std::max(1, n_yaw));
  r.bias_rms_dps = std::sqrt(bias2 / std::max(1, n_bias));
  r.k_end = prior.k_radps_per_c() / kDeg;
  return r;
}

void PrintRow(Profile p, Variant v, bool outage, const Result& r) {
  std::printf("| %s (%.1f-%.1f C) | %s | %s | %.2f | %.2f | %.3f | %.4f | %.4f | %.3f %.3f %.3f |\n", Name(p),
              r.temp_min, r.temp_max, outage ? "60 s outage at 300 s" : "all", Name(v), r.yaw_max_outage_deg,
              r.tilt_max_outage_deg, r.yaw_rms_deg, r.bias_rms_dps, r.bias_end_outage_dps, r.k_end.x(), r.k_end.y(),
              r.k_end.z());
}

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

TEST(InsGyroTemp, ComparisonTable) {
  if (std::getenv("TN_GYRO_TEMP_TABLE") == nullptr) GTEST_SKIP() << "set TN_GYRO_TEMP_TABLE=1 for the full table";
  const char* only = std::getenv("TN_GYRO_TEMP_PROFILE");  // e.g. 4: only that profile
  std::printf(
      "| plate temperature | GNSS | prior | yaw max in outage (deg) | tilt max in outage (deg) | yaw RMS with GNSS "
      "(deg) | bias error RMS (deg/s) | bias error at outage end (deg/s) | k at end (deg/s/C) |\n");
  for (Profile p : {Profile::kHold, Profile::kWarmUp, Profile::kHot, Profile::kCold, Profile::kWarmUpFlat}) {
    if (only != nullptr && std::atoi(only) != static_cast<int>(p)) continue;
    for (bool outage : {false, true}) {
      for (Variant v :
           {Variant::kNone, Variant::kCalK, Variant::kCalK70, Variant::kLearned, Variant::kCalKLearned}) {
        PrintRow(p, v, outage, RunCase(p, v, outage));
      }
    }
  }
}

}  // namespace
