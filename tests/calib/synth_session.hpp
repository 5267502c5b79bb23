// Independent forward model for the calibration tests: a sensor with known bias, scale, cross-axis coupling
// and misalignment produces raw readings of known reference vectors; poses average noisy samples.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "calib/pose.hpp"

namespace tn::calib::test {

inline constexpr double kG = 9.80665;  // standard gravity, m/s^2 (CGPM 1901)
inline constexpr double kMg = kG * 1e-3;

/// raw = T_raw_from_body ref + bias (+ temperature terms): the sensor's forward model, written independently
/// of calib/sensor_model.hpp. truth A = T^-1.
struct TruthSensor {
  Eigen::Matrix3d t_raw_from_body = Eigen::Matrix3d::Identity();  // raw units per output unit
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();                 // raw units at t_cal
  Eigen::Vector3d bias_drift = Eigen::Vector3d::Zero();           // raw units per degC
  double scale_drift = 0.0;                                       // output = (1 + c dT) A (raw - b): c
  double t_cal_c = 25.0;

  Eigen::Matrix3d A() const { return t_raw_from_body.inverse(); }
  Eigen::Vector3d Raw(const Eigen::Vector3d& ref, double temp_c) const {
    const double dt = temp_c - t_cal_c;
    // Invert output = (1 + c dt) A (raw - b(T)) for raw.
    return t_raw_from_body * ref / (1.0 + scale_drift * dt) + bias + bias_drift * dt;
  }
};

/// An accelerometer like the worst case: counts_per_g nominal, bias up to 10% of full scale
/// (fs_g), scale errors up to 10%, cross-axis coupling 2%, small misalignment.
inline TruthSensor MakeAccel(double counts_per_g = 1000.0, double fs_g = 3.0) {
  TruthSensor s;
  const double k = counts_per_g / kG;
  Eigen::Matrix3d scale = Eigen::Vector3d(k * 1.10, k * 0.92, k * 1.05).asDiagonal();
  Eigen::Matrix3d cross;
  cross << 1.0, 0.02, -0.015, -0.018, 1.0, 0.02, 0.012, -0.02, 1.0;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  s.t_raw_from_body = scale * cross * rot.transpose();
  s.bias = Eigen::Vector3d(0.10, -0.08, 0.06) * fs_g * counts_per_g;
  return s;
}

/// The original procedure's 96 poses: the unit is turned in 32 steps of 11.25 degrees about each body axis
/// (three great circles, which include the six vise poses X, Y, Z up and down).
inline std::vector<Eigen::Vector3d> ProcedureDirections96() {
  std::vector<Eigen::Vector3d> d;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 32; ++i) {
      const double a = 2.0 * M_PI * i / 32.0;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u((axis + 1) % 3) = std::cos(a);
      u((axis + 2) % 3) = std::sin(a);
      d.push_back(u);
    }
  }
  return d;
}

inline std::vector<Eigen::Vector3d> RandomDirections(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) d.push_back(Eigen::Vector3d(nd(rng), nd(rng), nd(rng)).normalized());
  return d;
}

/// Averages `samples` noisy readings (noise_out per axis in the output unit, applied before the sensor) of
/// reference vector magnitude*dir into one pose.
template <typename S>
Pose<S> MakePose(const TruthSensor& s, const Eigen::Vector3d& dir, double magnitude, double noise_out,
                 int samples, double temp_c, std::mt19937& rng, bool with_dir, bool with_temp) {
  std::normal_distribution<double> nd(0.0, noise_out);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d f = magnitude * dir + Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
    sum += s.Raw(f, temp_c);
  }
  Pose<S> p;
  p.raw = (sum / samples).cast<S>();
  p.ref_magnitude = static_cast<S>(magnitude);
  p.ref_dir = dir.cast<S>();
  p.has_ref_dir = with_dir;
  p.temp_c = static_cast<S>(temp_c);
  p.has_temp = with_temp;
  p.n_samples = static_cast<std::uint32_t>(samples);
  return p;
}

/// Upper-triangular factor U with positive diagonal of A = Q U: what a magnitude-only fit can recover.
inline Eigen::Matrix3d TriangularPart(const Eigen::Matrix3d& a) {
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(a);
  Eigen::Matrix3d u = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int r = 0; r < 3; ++r) {
    if (u(r, r) < 0) u.row(r) *= -1.0;
  }
  return u;
}

/// A magnetometer with the errors a hand-held unit sees: hard iron (bias, nT), soft iron (a symmetric matrix
/// with 6% scale differences and 3% coupling) and a 2 degree misalignment; raw in nT.
inline TruthSensor MakeMag() {
  TruthSensor s;
  Eigen::Matrix3d soft;
  soft << 1.06, 0.03, -0.02, 0.03, 0.95, 0.025, -0.02, 0.025, 1.01;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.035, Eigen::Vector3d(-0.2, 0.6, 0.4).normalized()).toRotationMatrix();
  s.t_raw_from_body = soft * rot.transpose();
  s.bias = Eigen::Vector3d(3200.0, -1800.0, 2500.0);
  return s;
}

/// The field direction seen by a hand-rotated unit over n samples: a spiral from one pole to the other with
/// `turns` turns and a small wobble, consecutive samples about 2 pi turns / n rad apart (smooth motion).
inline std::vector<Eigen::Vector3d> HandRotatedDirections(int n, double turns = 20.0) {
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) {
    const double t = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
    const double theta = std::acos(1.0 - 2.0 * t) + 0.05 * std::sin(37.0 * t);
    const double phi = 2.0 * M_PI * turns * t;
    d.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  }
  return d;
}

}  // namespace tn::calib::test
