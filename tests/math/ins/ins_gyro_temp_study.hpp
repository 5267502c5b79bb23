// The gyro-temperature study's scenario (the header comment of test_ins_gyro_temp.cpp says what it models):
// one generated run per plate-temperature profile and prior variant, with known truth. Shared by the ctest
// (tests/math/ins/test_ins_gyro_temp.cpp, the rows its assertions need) and the report that prints the whole
// table for docs/estimator.md (tests/math/ins/report_ins_gyro_temp.cpp, a documented command, not a test).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "firmware/app/nav/unit_ins_params.hpp"
#include "tests/math/ins/ins_gyro_temp_prior.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace tn::test::gyro_temp {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

enum class Profile { kHold, kWarmUp, kHot, kCold, kWarmUpFlat };
enum class Variant { kNone, kCalK, kCalK70, kLearned, kCalKLearned };

inline const char* Name(Profile p) {
  switch (p) {
    case Profile::kHold:
      return "thermostat holds 38-40 C";
    case Profile::kWarmUp:
      return "warm-up from 5 C";
    case Profile::kHot:
      return "hot, ambient 55 C";
    case Profile::kCold:
      return "cold, ambient -30 C";
    case Profile::kWarmUpFlat:
      return "warm-up from 5 C, bias independent of temperature";
  }
  return "";
}
inline const char* Name(Variant v) {
  switch (v) {
    case Variant::kNone:
      return "none";
    case Variant::kCalK:
      return "calibration k";
    case Variant::kCalK70:
      return "calibration k -30 %";
    case Variant::kLearned:
      return "learned on line";
    case Variant::kCalKLearned:
      return "calibration k, then learned";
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
      case Profile::kHold:
        amb = 20;
        t_c = 39;
        break;
      case Profile::kWarmUp:
      case Profile::kWarmUpFlat:
        amb = 5;
        t_c = 5;
        heater = true;
        break;
      case Profile::kHot:
        amb = 55;
        t_c = 39;
        break;
      case Profile::kCold:
        amb = -30;
        t_c = 39;
        break;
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
  double yaw_rms_deg = 0;   // after 60 s, outside the outage
  double bias_rms_dps = 0;  // norm of the total bias error, after 60 s
  double bias_end_outage_dps = 0;
  double temp_min = 1e9, temp_max = -1e9;
  Eigen::Vector3d k_end = Eigen::Vector3d::Zero();
};

inline Result RunCase(Profile prof, Variant var, bool outage, double duration_s = 900, unsigned seed = 1) {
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
        const Eigen::Vector3d b_est =
            o.gyro_bias_radps + (use_prior ? prior.correction_radps() : Eigen::Vector3d::Zero());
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

inline void PrintRow(Profile p, Variant v, bool outage, const Result& r) {
  std::printf("| %s (%.1f-%.1f C) | %s | %s | %.2f | %.2f | %.3f | %.4f | %.4f | %.3f %.3f %.3f |\n", Name(p),
              r.temp_min, r.temp_max, outage ? "60 s outage at 300 s" : "all", Name(v), r.yaw_max_outage_deg,
              r.tilt_max_outage_deg, r.yaw_rms_deg, r.bias_rms_dps, r.bias_end_outage_dps, r.k_end.x(),
              r.k_end.y(), r.k_end.z());
}
}  // namespace tn::test::gyro_temp
