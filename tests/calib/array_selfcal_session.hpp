// The generated MIMU4444-like array session shared by tests/calib/test_array_selfcal.cpp and
// tests/host_sim/tools/test_tnav_calibrate_array_self.cpp: eight accelerometer + gyro chips at +-9.45 mm,
// +-1 mm (the bottom four rotated by [[0,-1,0],[-1,0,0],[0,0,-1]]), each with its own accelerometer bias (up
// to 0.5 m/s^2), scale (+-2 %) and misalignment (+-1 deg), its own gyro errors and a position error of up to
// +-0.5 mm; a closed-form hand-like rotation (up to ~20 rad/s) with its closed-form angular acceleration and
// translation. The errors are put into the fits' gauge, so the truth is what the fit must return.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

namespace tn::calib::test {

inline constexpr int kN = 8;
inline constexpr double kDt_s = 1.0 / 62.5;
inline constexpr double kAccNoise = 0.02;    // m/s^2 per sample per axis (MPU-9150 at +-16 g)
inline constexpr double kGyroNoise = 0.003;  // rad/s per sample per axis
inline constexpr int kPoseSamples = 300;
inline constexpr int kStillSamples = 20 * 60;  // gyro samples at rest
inline constexpr int kMotionSamples = 2500;
inline constexpr double kG = 9.8183;

inline Eigen::Matrix3d Bottom() {
  Eigen::Matrix3d r;
  r << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  return r;
}
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct Chip {
  Eigen::Matrix3d c_array_from_chip;  // nominal mounting
  Eigen::Vector3d r0_m, r_m;          // nominal and true position
  Eigen::Matrix3d ta, tg;             // true raw per unit: y = T x + b
  Eigen::Vector3d ba, bg;
};

// Closed-form motion: omega(t) three sines per axis, alpha its derivative, a_c a rotating gravity plus sway.
inline Eigen::Vector3d Omega(double t) {
  return {12 * std::sin(1.3 * t) + 6 * std::sin(4.1 * t + 0.3),
          10 * std::sin(1.7 * t + 1.0) + 7 * std::sin(3.3 * t),
          11 * std::sin(0.9 * t + 2.0) + 5 * std::sin(5.2 * t + 0.7)};
}
inline Eigen::Vector3d Alpha(double t) {
  return {12 * 1.3 * std::cos(1.3 * t) + 6 * 4.1 * std::cos(4.1 * t + 0.3),
          10 * 1.7 * std::cos(1.7 * t + 1.0) + 7 * 3.3 * std::cos(3.3 * t),
          11 * 0.9 * std::cos(0.9 * t + 2.0) + 5 * 5.2 * std::cos(5.2 * t + 0.7)};
}
inline Eigen::Vector3d Ac(double t) {
  return kG * Eigen::Vector3d(std::sin(0.7 * t), std::cos(0.7 * t) * std::sin(0.4 * t),
                              std::cos(0.7 * t) * std::cos(0.4 * t)) +
         Eigen::Vector3d(3 * std::sin(2.9 * t), 2 * std::sin(3.7 * t + 1), 4 * std::sin(2.3 * t + 2));
}

// Rotation closest to m (polar factor), as the gauge.
inline Eigen::Matrix3d Polar(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// Generated chips, their errors put into the fit's gauge (M0 the nominal mountings): the accelerometers'
// mean M0 T has no rotation (symmetric), the gyros' mean M0 T is the identity, the mean position is the
// nominal mean.
inline std::vector<Chip> MakeChips(std::mt19937& rng) {
  std::uniform_real_distribution<double> sc(-0.02, 0.02), mis(-M_PI / 180, M_PI / 180), ba(-0.5, 0.5),
      bg(-0.05, 0.05), dr(-0.0005, 0.0005);
  std::vector<Chip> c(kN);
  auto err = [&]() {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) += i == j ? sc(rng) : mis(rng);
    return m;
  };
  Eigen::Matrix3d ta_mean = Eigen::Matrix3d::Zero(), tg_mean = Eigen::Matrix3d::Zero();
  Eigen::Vector3d dr_mean = Eigen::Vector3d::Zero();
  for (int s = 0; s < kN; ++s) {
    Chip& x = c[static_cast<std::size_t>(s)];
    x.c_array_from_chip = s % 2 ? Bottom() : Eigen::Matrix3d::Identity();
    x.r0_m =
        Eigen::Vector3d(s < 4 ? -0.00945 : 0.00945, (s / 2) % 2 ? -0.00945 : 0.00945, s % 2 ? -0.001 : 0.001);
    x.r_m = x.r0_m + Eigen::Vector3d(dr(rng), dr(rng), dr(rng));
    x.ta = err() * x.c_array_from_chip.transpose();
    x.tg = err() * x.c_array_from_chip.transpose();
    x.ba = Eigen::Vector3d(ba(rng), ba(rng), ba(rng));
    x.bg = Eigen::Vector3d(bg(rng), bg(rng), bg(rng));
    ta_mean += x.c_array_from_chip * x.ta / kN;
    tg_mean += x.c_array_from_chip * x.tg / kN;
    dr_mean += (x.r_m - x.r0_m) / kN;
  }
  const Eigen::Matrix3d qa = Polar(ta_mean.inverse()), gg = tg_mean.inverse();
  for (auto& x : c) {
    x.ta = x.ta * qa;
    x.tg = x.tg * gg;
    x.r_m -= dr_mean;
  }
  return c;
}

}  // namespace tn::calib::test
