// The real imucal session in tests/data/calib/imucal (see its README): the annotated samples, the six static
// poses' known directions, and imucal's own Ferraris result shipped beside it, read independently of the code
// under test (shared by the calib and tnav calibrate tests).
#pragma once

#include <Eigen/Dense>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/json_numbers.hpp"

namespace tn::calib::test {

struct ImucalSample {
  std::string part;     // x_p, x_a, ... (static poses), x_rot, ... (rotations)
  Eigen::Vector3d acc;  // raw counts
  Eigen::Vector3d gyr;  // raw counts
};

/// Every row of annotated_session.csv (part,samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z).
inline std::vector<ImucalSample> ReadImucalSession() {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/imucal/annotated_session.csv");
  std::vector<ImucalSample> out;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    ImucalSample s;
    std::string f;
    std::getline(ss, s.part, ',');
    std::getline(ss, f, ',');
    double v[6];
    for (double& x : v) {
      std::getline(ss, f, ',');
      x = std::stod(f);
    }
    s.acc = Eigen::Vector3d(v[0], v[1], v[2]);
    s.gyr = Eigen::Vector3d(v[3], v[4], v[5]);
    out.push_back(s);
  }
  return out;
}

/// Known direction of the specific force (up) in the sensor frame for each static pose: x_p = +x up.
inline const std::map<std::string, Eigen::Vector3d>& ImucalPoseDirections() {
  static const std::map<std::string, Eigen::Vector3d> d = {
      {"x_p", Eigen::Vector3d::UnitX()}, {"x_a", -Eigen::Vector3d::UnitX()},
      {"y_p", Eigen::Vector3d::UnitY()}, {"y_a", -Eigen::Vector3d::UnitY()},
      {"z_p", Eigen::Vector3d::UnitZ()}, {"z_a", -Eigen::Vector3d::UnitZ()}};
  return d;
}

/// imucal's accelerometer calibration from reference_ferraris_calibration.json: acc = matrix (raw - bias),
/// matrix = R_a^-1 K_a^-1 (m/s^2 per count), bias = b_a (counts). ok false when the file is missing or short.
struct ImucalFerraris {
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  bool ok = false;
};

inline ImucalFerraris ReadImucalFerraris() {
  std::ifstream in(TETRANAV_TEST_DATA_DIR "/calib/imucal/reference_ferraris_calibration.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto k = tn::test::JsonNumbers(ss.str(), "K_a", 9), r = tn::test::JsonNumbers(ss.str(), "R_a", 9),
             b = tn::test::JsonNumbers(ss.str(), "b_a", 3);
  ImucalFerraris f;
  if (k.size() != 9u || r.size() != 9u || b.size() != 3u) return f;
  const Eigen::Matrix3d km = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  const Eigen::Matrix3d rm = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
  f.matrix = rm.inverse() * km.inverse();
  f.bias = Eigen::Vector3d(b[0], b[1], b[2]);
  f.ok = true;
  return f;
}

}  // namespace tn::calib::test
