// `tnav ins --imu-format broad`: the attitude and heading reference (math/ins/attitude_filter.hpp) on BROAD
// CSV trials, and `tnav ins score SOL.nav TRIAL.csv --broad`: BROAD's error metric. `tnav ins` (tnav_ins.cpp)
// dispatches here; docs/estimator_attitude.md has the results and the commands.
//
// BROAD CSV (Laidig et al. 2021, converted as ../shared/data/README.md says): header naming the columns, at
// least t_s, gyr_{x,y,z}_radps, acc_{x,y,z}_mps2, mag_{x,y,z}_ut (sensor frame x forward, y left, z up), and
// for the scorer opt_q{w,x,y,z} (orientation of the sensor frame w.r.t. ENU with y = magnetic north; "nan"
// where the optical system lost the markers) and movement (1 = scored sample). Read one row at a time (memory
// does not depend on the file's length); a row with the wrong number of cells, a non-finite sensor value or a
// time not after the previous row's is an error naming the file and line.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdio>
#include <string>

#include "host_sim/host_io.hpp"

namespace tn::host {

/// `tnav ins --imu FILE --imu-format broad --out FILE.nav [options]`; argv[0] is the subcommand's name
/// ("ins") and is skipped. Returns 0, 1 (bad input data) or 2 (bad arguments), errors on stderr.
int RunInsBroad(int argc, char** argv);

/// `tnav ins score SOL.nav TRIAL.csv --broad [--json]`; argv[0] ("score") is skipped. Prints the RMS of
/// BROAD's total, heading and inclination errors over the trial's movement samples. Returns 0, 1 or 2 as
/// above.
int RunInsScoreBroad(int argc, char** argv);

/// One row of a BROAD trial.
struct BroadRow {
  long line = 0;                                     // line number in the file (header = 1)
  double t_s = 0;                                    // time (s)
  Eigen::Vector3d gyr_radps;                         // sensor frame (FLU)
  Eigen::Vector3d acc_mps2;                          // sensor frame (FLU), +g on z at rest
  Eigen::Vector3d mag_ut;                            // sensor frame (FLU)
  Eigen::Quaterniond q_enu_from_sensor{1, 0, 0, 0};  // optical truth (unit), valid only if has_truth
  bool has_truth = false;                            // opt_q* present and finite in this row
  bool movement = false;                             // scored sample
};

/// Streaming reader of a BROAD CSV file.
class BroadReader {
 public:
  /// Opens the file and reads its header. Returns "" or the error.
  std::string Open(const std::string& path);
  /// Next row: 1 = *row filled, 0 = end of file, -1 = error (error() says which line and why).
  int Next(BroadRow* row);
  const std::string& error() const { return error_; }
  bool has_truth_columns() const { return col_qw_ >= 0; }
  ~BroadReader();

 private:
  std::FILE* f_ = nullptr;
  LineReader lines_{nullptr};  // bounded lines (host_io.hpp)
  std::string path_;
  std::string error_;
  std::string line_;
  long line_no_ = 0;
  int ncols_ = 0;
  int col_t_ = -1, col_g_[3] = {-1, -1, -1}, col_a_[3] = {-1, -1, -1}, col_m_[3] = {-1, -1, -1};
  int col_qw_ = -1, col_q_[3] = {-1, -1, -1}, col_mv_ = -1;
  double last_t_s_ = 0;
  bool have_last_ = false;
};

/// BROAD's errors (rad) of one estimate: e = q_est * inv(q_opt) in the ENU earth frame; total 2 acos|w|,
/// heading 2 atan(|z| / |w|), inclination 2 acos sqrt(w^2 + z^2).
struct BroadError {
  double total_rad = 0;
  double heading_rad = 0;
  double inclination_rad = 0;
};
BroadError BroadErrorOf(const Eigen::Quaterniond& q_enu_from_sensor_est,
                        const Eigen::Quaterniond& q_enu_from_sensor_opt);

/// Conversions between BROAD's frames (ENU earth, FLU sensor) and the project's (NED, FRD).
Eigen::Quaterniond NedFrdFromEnuFlu(const Eigen::Quaterniond& q_enu_from_flu);
Eigen::Quaterniond EnuFluFromNedFrd(const Eigen::Quaterniond& q_ned_from_frd);

}  // namespace tn::host
