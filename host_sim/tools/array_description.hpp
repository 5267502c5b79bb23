// The accelerometer-array description file (`--positions` of tnav decode and tnav calibrate array; format in
// docs/formats.md "Array description"): one row per sensor position, header x_m,y_m,z_m and optional columns
//   r11,r12,r13,r21,r22,r23,r31,r32,r33          C_array_from_sensor, row-major, or
//   roll_deg,pitch_deg,yaw_deg                    the same as Rz(yaw) Ry(pitch) Rx(roll) (math/rotation.hpp),
//   has_gyro                                      0 or 1: a gyro triad sits at this position,
//   g11..g33 or gyro_roll_deg,gyro_pitch_deg,gyro_yaw_deg   C_array_from_gyro (default: the accelerometer's).
// A file with x_m,y_m,z_m alone is the plain positions file (every sensor aligned with the array axes).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "math/array_geometry.hpp"
#include "math/units.hpp"

namespace tn::host::tools {

/// One row of the description file.
struct ArraySensorDescription {
  Eigen::Vector3d r_array_m = Eigen::Vector3d::Zero();                ///< position, array frame, m
  Eigen::Matrix3d C_array_from_sensor = Eigen::Matrix3d::Identity();  ///< accelerometer axes -> array frame
  bool has_gyro = false;                                              ///< a gyro triad at this position
  Eigen::Matrix3d C_array_from_gyro = Eigen::Matrix3d::Identity();    ///< gyro axes -> array frame
};

/// The whole file, any number of rows (the tools check it against their input's sensor count).
struct HostArrayDescription {
  std::vector<ArraySensorDescription> sensors;
  bool has_rotations = false;  ///< the file gave rotation columns (otherwise every rotation is the identity)

  std::vector<Eigen::Vector3d> Positions() const {
    std::vector<Eigen::Vector3d> p;
    for (const auto& s : sensors) p.push_back(s.r_array_m);
    return p;
  }
  /// The first N rows as the library's fixed-size description (N <= sensors.size()).
  template <int N>
  tn::math::ArrayDescription<double, N> Fixed() const {
    tn::math::ArrayDescription<double, N> d;
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      d.r_array_m[i] = sensors[i].r_array_m;
      d.C_array_from_sensor[i] = sensors[i].C_array_from_sensor;
      d.has_gyro[i] = sensors[i].has_gyro;
      d.C_array_from_gyro[i] = sensors[i].C_array_from_gyro;
    }
    return d;
  }
  /// The same built from positions alone (the --cube-side-m layouts): every sensor aligned, no gyros.
  static HostArrayDescription FromPositions(const std::vector<Eigen::Vector3d>& pos) {
    HostArrayDescription d;
    for (const auto& r : pos) {
      ArraySensorDescription s;
      s.r_array_m = r;
      d.sensors.push_back(s);
    }
    return d;
  }
};

namespace array_description_detail {

inline const char* const kMatrixCols[9] = {"r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"};
inline const char* const kGyroMatrixCols[9] = {"g11", "g12", "g13", "g21", "g22", "g23", "g31", "g32", "g33"};
inline const char* const kEulerCols[3] = {"roll_deg", "pitch_deg", "yaw_deg"};
inline const char* const kGyroEulerCols[3] = {"gyro_roll_deg", "gyro_pitch_deg", "gyro_yaw_deg"};

// Column indices of one rotation given either as nine matrix columns or three Euler columns. Returns "" or
// the header error.
struct RotationCols {
  int matrix[9] = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  int euler[3] = {-1, -1, -1};
  bool given() const { return matrix[0] >= 0 || euler[0] >= 0; }
};

inline std::string FindRotationCols(const std::map<std::string, int>& col, const char* const* mat,
                                    const char* const* eul, RotationCols* out) {
  int n_mat = 0, n_eul = 0;
  for (int k = 0; k < 9; ++k) {
    const auto it = col.find(mat[k]);
    if (it != col.end()) out->matrix[k] = it->second, ++n_mat;
  }
  for (int k = 0; k < 3; ++k) {
    const auto it = col.find(eul[k]);
    if (it != col.end()) out->euler[k] = it->second, ++n_eul;
  }
  const std::string names = std::string(mat[0]) + ".." + mat[8];
  const std::string enames = std::string(eul[0]) + "," + eul[1] + "," + eul[2];
  if (n_mat != 0 && n_mat != 9) return "positions header has some of " + names + " but not all nine";
  if (n_eul != 0 && n_eul != 3) return "positions header has some of " + enames + " but not all three";
  if (n_mat != 0 && n_eul != 0)
    return "positions header gives both " + names + " and " + enames + " (one of them)";
  return "";
}

// The rotation of one row; "" or the error (without the line prefix).
inline std::string RowRotation(const RotationCols& rc, const std::vector<double>& v, const char* what,
                               Eigen::Matrix3d* C) {
  if (rc.matrix[0] >= 0) {
    for (int k = 0; k < 9; ++k) (*C)(k / 3, k % 3) = v[static_cast<std::size_t>(rc.matrix[k])];
  } else {
    const double d2r = tn::math::kPi / 180.0;
    *C = tn::math::RotationFromRollPitchYaw(v[static_cast<std::size_t>(rc.euler[0])] * d2r,
                                            v[static_cast<std::size_t>(rc.euler[1])] * d2r,
                                            v[static_cast<std::size_t>(rc.euler[2])] * d2r);
  }
  if (!tn::math::IsProperRotation(*C))
    return std::string(what) +
           " is not a proper rotation (rows must be orthonormal within 1e-3 and the determinant +1, no "
           "mirror)";
  return "";
}

// The columns of a description's header: which hold the accelerometers' and gyros' rotations and has_gyro.
struct DescriptionColumns {
  std::vector<std::string> head;
  RotationCols acc, gyro;
  int has_gyro_col = -1;
};

// Checks the header line and finds its columns. "" or the error.
inline std::string ReadDescriptionHeader(const std::string& line, DescriptionColumns* cols) {
  const auto head = csv::SplitCsv(line);
  cols->head = head;
  if (head.size() < 3 || head[0] != "x_m" || head[1] != "y_m" || head[2] != "z_m")
    return "positions header must start with x_m,y_m,z_m";
  std::map<std::string, int> col;
  for (std::size_t c = 0; c < head.size(); ++c) {
    if (!col.emplace(head[c], static_cast<int>(c)).second)
      return "positions header repeats column '" + head[c] + "'";
  }
  RotationCols& acc = cols->acc;
  RotationCols& gyro = cols->gyro;
  if (std::string e = FindRotationCols(col, kMatrixCols, kEulerCols, &acc); !e.empty()) return e;
  if (std::string e = FindRotationCols(col, kGyroMatrixCols, kGyroEulerCols, &gyro); !e.empty()) return e;
  const auto gyro_col = col.find("has_gyro");
  const int has_gyro_col = gyro_col == col.end() ? -1 : gyro_col->second;
  cols->has_gyro_col = has_gyro_col;
  // Every column must be one of the known ones: a misspelt rotation column would otherwise be ignored
  // silently.
  std::size_t known = 3 + (acc.matrix[0] >= 0 ? 9 : 0) + (acc.euler[0] >= 0 ? 3 : 0) +
                      (gyro.matrix[0] >= 0 ? 9 : 0) + (gyro.euler[0] >= 0 ? 3 : 0) +
                      (has_gyro_col >= 0 ? 1 : 0);
  if (known != head.size()) {
    for (const std::string& h : head) {
      bool ok = h == "x_m" || h == "y_m" || h == "z_m" || h == "has_gyro";
      for (int k = 0; k < 9 && !ok; ++k) ok = h == kMatrixCols[k] || h == kGyroMatrixCols[k];
      for (int k = 0; k < 3 && !ok; ++k) ok = h == kEulerCols[k] || h == kGyroEulerCols[k];
      if (!ok)
        return "positions header: unknown column '" + h +
               "' (x_m,y_m,z_m, then optionally r11..r33 or roll_deg,pitch_deg,yaw_deg, has_gyro, g11..g33 "
               "or "
               "gyro_roll_deg,gyro_pitch_deg,gyro_yaw_deg)";
    }
  }
  return "";
}

// One sensor from a row's numbers v (one per header column). "" or the error (without the line prefix).
inline std::string SensorFromRow(const DescriptionColumns& cols, const std::vector<double>& v,
                                 ArraySensorDescription* s) {
  const RotationCols& acc = cols.acc;
  const RotationCols& gyro = cols.gyro;
  s->r_array_m = Eigen::Vector3d(v[0], v[1], v[2]);
  if (acc.given()) {
    if (std::string e = RowRotation(acc, v, acc.matrix[0] >= 0 ? "r11..r33" : "roll_deg,pitch_deg,yaw_deg",
                                    &s->C_array_from_sensor);
        !e.empty())
      return e;
  }
  if (cols.has_gyro_col >= 0) {
    const double g = v[static_cast<std::size_t>(cols.has_gyro_col)];
    if (g != 0.0 && g != 1.0) return "has_gyro must be 0 or 1";
    s->has_gyro = g == 1.0;
  }
  s->C_array_from_gyro = s->C_array_from_sensor;
  if (gyro.given()) {
    if (std::string e = RowRotation(
            gyro, v, gyro.matrix[0] >= 0 ? "g11..g33" : "gyro_roll_deg,gyro_pitch_deg,gyro_yaw_deg",
            &s->C_array_from_gyro);
        !e.empty())
      return e;
  }
  return "";
}

}  // namespace array_description_detail

/// Reads an array description file (see the file comment) into *out. Returns "" or the error message, which
/// names the line of a bad row ("positions line 4: r11..r33 is not a proper rotation ...").
inline std::string ReadArrayDescription(const std::string& path, HostArrayDescription* out) {
  namespace detail = array_description_detail;
  using csv::ParseNumber;
  using csv::SplitCsv;
  std::string err;
  std::FILE* f = tn::host::OpenInput(path, err);
  if (f == nullptr) return "positions: " + err;
  const tn::host::InputCloser closer(f);
  tn::host::LineReader in(f);
  std::string line;
  auto st = in.Next(line);
  if (st == tn::host::LineReader::kError) return "positions '" + path + "': " + in.error();
  if (st == tn::host::LineReader::kEnd) return "positions file is empty (expected header x_m,y_m,z_m)";
  detail::DescriptionColumns cols;
  if (std::string e = detail::ReadDescriptionHeader(line, &cols); !e.empty()) return e;
  const std::vector<std::string>& head = cols.head;
  out->has_rotations = cols.acc.given() || cols.gyro.given();
  std::vector<double> v(head.size());
  while ((st = in.Next(line)) == tn::host::LineReader::kLine) {
    const std::string at = "positions line " + std::to_string(in.line_no()) + ": ";
    if (line.empty()) continue;
    const auto cells = SplitCsv(line);
    if (cells.size() != head.size())
      return at + "expected " + std::to_string(head.size()) + " columns, got " + std::to_string(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!ParseNumber(cells[c], &v[c])) return at + "column '" + head[c] + "' is not a finite number";
    }
    ArraySensorDescription s;
    if (std::string e = detail::SensorFromRow(cols, v, &s); !e.empty()) return at + e;
    out->sensors.push_back(s);
  }
  if (st == tn::host::LineReader::kError) return "positions '" + path + "': " + in.error();
  return "";
}

/// The geometry check's verdict as the tools print it: "" when every asked term is observable, else one line
/// naming the unobservable terms (and saying "coplanar" or "collinear" when that is why).
inline std::string GeometryRefusal(const tn::math::ArrayGeometryReport& rep) {
  if (rep.ok()) return "";
  std::string names;
  for (int t = 0; t < tn::math::kArrayTermCount; ++t) {
    if ((rep.unobservable & rep.asked & (1u << t)) == 0) continue;
    names += (names.empty() ? "" : ", ") + std::string(tn::math::ArrayTermName(t));
  }
  const double lmax = rep.spread_m2(2);
  int flat = 0;
  for (int m = 0; m < 3; ++m) flat += rep.spread_m2(m) > 1e-6 * lmax ? 0 : 1;
  const char* why = !(lmax > 0.0) || flat >= 3 ? "the positions coincide"
                    : flat == 2                ? "the positions are collinear"
                                               : "the positions are coplanar";
  char axis[96];
  const Eigen::Vector3d n = rep.spread_axes.col(0);
  std::snprintf(axis, sizeof axis, " (no spread along %.3g,%.3g,%.3g)", n.x(), n.y(), n.z());
  return std::string("array geometry cannot observe ") + names + ": " + why + (flat == 1 ? axis : "");
}

/// The geometry check as a table (tnav decode --check): spread, condition and every term's noise gain and
/// status.
inline std::string GeometryTable(const tn::math::ArrayGeometryReport& rep, int n_sensors) {
  std::string o;
  char b[256];
  std::snprintf(b, sizeof b,
                "array geometry: %d sensors, spread (eigenvalues of R R^T) %.4g %.4g %.4g m^2, "
                "condition of R %.4g\n",
                n_sensors, rep.spread_m2(0), rep.spread_m2(1), rep.spread_m2(2), rep.condition);
  o += b;
  o += "term,noise_gain_per_m,status\n";
  for (int t = 0; t < tn::math::kArrayTermCount; ++t) {
    const double g = rep.noise_gain_per_m[static_cast<std::size_t>(t)];
    const unsigned bit = 1u << t;
    const char* status = (rep.unobservable & bit) != 0 ? "unobservable"
                         : (rep.asked & bit) == 0      ? "not asked"
                         : (rep.weak & bit) != 0       ? "weak"
                                                       : "ok";
    if (std::isfinite(g)) {
      std::snprintf(b, sizeof b, "%s,%.4g,%s\n", tn::math::ArrayTermName(t), g, status);
    } else {
      std::snprintf(b, sizeof b, "%s,inf,%s\n", tn::math::ArrayTermName(t), status);
    }
    o += b;
  }
  std::string weak;
  for (int t = 0; t < tn::math::kArrayTermCount; ++t) {
    if ((rep.weak & (1u << t)) != 0)
      weak += (weak.empty() ? "" : ", ") + std::string(tn::math::ArrayTermName(t));
  }
  const std::string refusal = GeometryRefusal(rep);
  o += "verdict: " + (refusal.empty() ? std::string("observable") : "refused: " + refusal) +
       (weak.empty() ? "" : "; weak (noise gain > 3x the best term): " + weak) + "\n";
  return o;
}

}  // namespace tn::host::tools
