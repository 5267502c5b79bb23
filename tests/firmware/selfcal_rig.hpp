// Test rig for SELF_CALIBRATE / RECORD: the whole App (real task table and scheduler) on a stepped clock, a
// capturing UART, two RAM record slots (tests/support/app_rig.hpp), and an independent forward model of the
// sensors.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/services.hpp"
#include "tests/calib/synth_session.hpp"
#include "tests/support/app_rig.hpp"

namespace tn::selfcal_test {

inline constexpr double kG0 = 9.80665;             // standard gravity [m/s^2] (CGPM 1901)
inline constexpr double kNoise_mps2 = 5e-3 * kG0;  // 5 mg per axis

// The App rig and its clock, UART and cycle counter are the shared ones (tests/support/app_rig.hpp); this rig
// starts the App at once.
using tn::test::CaptureUart;
using tn::test::StepClock;
using tn::test::UsCounter;

struct Rig : tn::test::AppRig<1024> {
  Rig() {
    app.Start();
    uart.tx.clear();
  }
};

struct TruthAccel {
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();       // calibrated = a (raw - bias), sensor frame
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();        // b0 [m/s^2] at t_ref_c
  Eigen::Vector3d bias_drift = Eigen::Vector3d::Zero();  // b1 [m/s^2 per C]
  double scale_drift = 0.0;                              // c [1/C]
  double t_ref_c = 25.0;
  Eigen::Matrix3d r_sensor_from_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d Raw(const Eigen::Vector3d& f_body, const Eigen::Vector3d& noise,
                      double temp_c = 25.0) const {
    const double dt = temp_c - t_ref_c;
    return a.inverse() * (r_sensor_from_body * f_body + noise) / (1.0 + scale_drift * dt) + bias +
           bias_drift * dt;
  }
};

// Four sensors like the worst case: bias up to 10% of the H48C's +-3 g, scale errors up to 10%,
// cross-axis coupling 2%, 1 degree misalignment, each mounted in its own orientation.
inline std::vector<TruthAccel> MakeArray() {
  std::vector<TruthAccel> s(4);
  const double scales[4][3] = {
      {1.10, 0.92, 1.05}, {0.95, 1.07, 0.97}, {1.03, 0.94, 1.09}, {0.91, 1.02, 1.04}};
  const double biases[4][3] = {
      {0.29, -0.24, 0.18}, {-0.12, 0.21, -0.27}, {0.05, -0.09, 0.25}, {-0.22, 0.13, 0.08}};
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix3d cross;
    cross << 1.0, 0.02, -0.015, -0.018, 1.0, 0.02, 0.012, -0.02, 1.0;
    const Eigen::Matrix3d mis =
        Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d(0.3 + i, -0.5, 0.8).normalized()).toRotationMatrix();
    s[i].a = mis * cross * Eigen::Vector3d(scales[i][0], scales[i][1], scales[i][2]).asDiagonal();
    s[i].bias = Eigen::Vector3d(biases[i][0], biases[i][1], biases[i][2]) * kG0;
    s[i].r_sensor_from_body = Eigen::AngleAxisd(M_PI / 2.0 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return s;
}

// The original procedure's 96 poses (tests/calib/synth_session.hpp): 32 steps of 11.25 degrees about each
// body axis, three great circles that include the six vise poses X, Y, Z up and down.
inline std::vector<Eigen::Vector3d> ViseDirections96() { return tn::calib::test::ProcedureDirections96(); }

// Upper-triangular U (positive diagonal) with A = Q U: what a magnitude-only fit can determine (|A x| = |U
// x|).
inline Eigen::Matrix3d TriangularPart(const Eigen::Matrix3d& a) {
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(a);
  Eigen::Matrix3d u = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int r = 0; r < 3; ++r) {
    if (u(r, r) < 0) u.row(r) *= -1.0;
  }
  return u;
}

// Scripted acquisition: a session of still poses (specific force g * dir in body FRD, held `still_s`) joined
// by `move_s` of rotation, 200 Hz, 5 mg noise, gyros at rest (noise 0.002 rad/s, bias `gyro_bias`).
class ScriptedImu final : public app::ImuSource {
 public:
  ScriptedImu(std::vector<TruthAccel> sensors, std::vector<Eigen::Vector3d> dirs, double g, double still_s,
              double move_s, StepClock* clock, std::uint32_t cost_us, unsigned seed = 7)
      : sensors_(std::move(sensors)),
        dirs_(std::move(dirs)),
        g_(g),
        still_s_(still_s),
        move_s_(move_s),
        clock_(clock),
        cost_us_(cost_us),
        rng_(seed) {}

  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_drift = Eigen::Vector3d::Zero();  // [rad/s per C] about the sensors' t_ref_c
  // Plate temperature: NaN (no thermometer) or temp0_c + temp_rate_cps * t (a unit warming up).
  double temp0_c = std::nan("");
  double temp_rate_cps = 0.0;
  std::uint32_t reads = 0;
  double Temperature(double t_s) const { return temp0_c + temp_rate_cps * t_s; }
  double SessionSeconds() const { return static_cast<double>(dirs_.size()) * (still_s_ + move_s_); }

  Eigen::Vector3d Direction(double t) const {
    const double seg = still_s_ + move_s_;
    std::size_t k = static_cast<std::size_t>(t / seg);
    if (k >= dirs_.size()) return dirs_.back();
    const double in = t - static_cast<double>(k) * seg;
    if (in < still_s_ || k + 1 >= dirs_.size()) return dirs_[k];
    const double w = (in - still_s_) / move_s_;
    Eigen::Vector3d u = (1.0 - w) * dirs_[k] + w * dirs_[k + 1];
    if (u.norm() < 1e-3) u = dirs_[k] + Eigen::Vector3d(0.3, 0.2, 0.1);  // opposite poses: go round
    return u.normalized();
  }

  // Body rate while turning from one pose to the next (zero while still).
  Eigen::Vector3d Rate(double t) const {
    const double seg = still_s_ + move_s_;
    const std::size_t k = static_cast<std::size_t>(t / seg);
    if (k + 1 >= dirs_.size() || t - static_cast<double>(k) * seg < still_s_) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d axis = dirs_[k].cross(dirs_[k + 1]);
    const double angle = std::atan2(axis.norm(), dirs_[k].dot(dirs_[k + 1]));
    if (axis.norm() < 1e-9) return Eigen::Vector3d(0.0, 0.0, M_PI / move_s_);
    return axis.normalized() * (angle / move_s_);
  }

  app::Status Read(std::uint64_t t_us, app::ImuRaw& out) override {
    ++reads;
    if (clock_ != nullptr) clock_->now_us += cost_us_;  // the acquisition's execution time
    std::normal_distribution<double> nd(0.0, kNoise_mps2);
    const double t_s = static_cast<double>(t_us) * 1e-6;
    const Eigen::Vector3d f = g_ * Direction(t_s);
    const double temp_c = Temperature(t_s);
    const double model_temp_c = std::isnan(temp_c) ? 25.0 : temp_c;
    out.t_us = t_us;
    out.imu_temp_c = static_cast<float>(temp_c);
    for (std::size_t s = 0; s < 4; ++s) {
      const Eigen::Vector3d raw =
          sensors_[s].Raw(f, Eigen::Vector3d(nd(rng_), nd(rng_), nd(rng_)), model_temp_c);
      for (int i = 0; i < 3; ++i) out.accel_sensor_mps2[s][i] = static_cast<float>(raw(i));
    }
    std::normal_distribution<double> ng(0.0, 0.002);
    const Eigen::Vector3d w = Rate(t_s) + gyro_bias + gyro_bias_drift * (model_temp_c - 25.0);
    for (int i = 0; i < 3; ++i) out.gyro_axis_radps[i] = static_cast<float>(w(i) + ng(rng_));
    out.valid = true;
    return app::Status::kOk;
  }

 private:
  std::vector<TruthAccel> sensors_;
  std::vector<Eigen::Vector3d> dirs_;
  double g_, still_s_, move_s_;
  StepClock* clock_;
  std::uint32_t cost_us_;
  std::mt19937 rng_;
};

inline int CountOf(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

/// A magnetometer reading from a test's magnetometer hook, handed to the unit's sensor front end as
/// NavSystem's hook does with a feed reading (the observers see it raw; the calibrated result is not needed).
inline void FeedMag(app::UnitContext& unit, std::uint64_t t_us, const float mag_nt[3]) {
  app::nav::MagFrame m;
  m.t_us = t_us;
  for (int k = 0; k < 3; ++k) m.mag_sensor_nt[k] = mag_nt[k];
  static_cast<void>(unit.front_end.Mag(unit, m));
}

}  // namespace tn::selfcal_test
