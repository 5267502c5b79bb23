// What tnav calibrate's two sources share: tnav_calibrate.cpp (accel, mag, gyro; the subcommand) and
// tnav_calibrate_array.cpp (array, reached through RunCalibrateArray).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "host_sim/host_io.hpp"

namespace tn::host::tools {

/// `tnav calibrate array ...` (argv[1] == "array").
int RunCalibrateArray(int argc, char** argv);

namespace calibrate {

/// Prints "tnav calibrate: error: <msg>" on stderr; returns the exit code 2 (bad arguments).
inline int ArgError(const std::string& msg) {
  std::fprintf(stderr, "tnav calibrate: error: %s\n", msg.c_str());
  return 2;
}
/// The same for bad data or an unusable fit: exit code 1.
inline int DataError(const std::string& msg) {
  std::fprintf(stderr, "tnav calibrate: error: %s\n", msg.c_str());
  return 1;
}

/// Largest |value| of a session cell: far above any reading in SI units, nT or raw counts of a 24-bit
/// converter (8.4e6), and small enough that the fit's sums of squares stay finite and meaningful (a 1e308 row
/// would otherwise leave only non-finite sums: "readings lie in one plane").
inline constexpr double kMaxAbsCell = 1e9;
/// "" or why a session cell's value is refused: "column 'x' value 1e+308 is implausible (|value| above
/// 1e+09)".
inline std::string ImplausibleCell(const std::string& column, double v) {
  if (std::fabs(v) <= kMaxAbsCell) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return "column '" + column + "' value " + b + " is implausible (|value| above 1e9)";
}

/// A session CSV opened for streaming (closed on destruction): Open() reads the header line.
class CsvInput {
 public:
  CsvInput() = default;
  CsvInput(const CsvInput&) = delete;
  CsvInput& operator=(const CsvInput&) = delete;
  ~CsvInput() {
    if (f_ != nullptr) tn::host::CloseInput(f_);
  }
  /// "" or the error: unreadable, a read error, or empty ("'path' is empty (expected a header)").
  std::string Open(const std::string& path, std::string* header) {
    std::string err;
    f_ = tn::host::OpenInput(path, err);
    if (f_ == nullptr) return err;
    in_ = std::make_unique<tn::host::LineReader>(f_);
    const auto st = in_->Next(*header);
    if (st == tn::host::LineReader::kError) return "'" + path + "': " + in_->error();
    if (st == tn::host::LineReader::kEnd) return "'" + path + "' is empty (expected a header)";
    return "";
  }
  tn::host::LineReader& reader() { return *in_; }

 private:
  std::FILE* f_ = nullptr;
  std::unique_ptr<tn::host::LineReader> in_;
};

/// The reports' numbers: 10 significant digits, vectors and row-major matrices as JSON arrays.
inline std::string Num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
inline std::string Vec(const Eigen::Vector3d& v) {
  return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]";
}
inline std::string Mat(const Eigen::Matrix3d& m) {
  return "[" + Vec(m.row(0).transpose()) + ", " + Vec(m.row(1).transpose()) + ", " +
         Vec(m.row(2).transpose()) + "]";
}

}  // namespace calibrate
}  // namespace tn::host::tools
