// tnav calibrate array: calibration of the gyro-free accelerometer array as a whole from a CSV
// session: each sensor's General Sensor Model from the still poses (calib/fit.hpp), then the decoder's P
// matrix from uniform rotations at known rates (calib/array_calib.hpp). Called from tnav_calibrate.cpp's
// dispatch.
#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "calib/array_calib.hpp"
#include "calib/fit.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/tools/array_description.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_calibrate.hpp"
#include "host_sim/tools/tnav_calibrate_array_self.hpp"
#include "math/accel_array.hpp"
#include "math/units.hpp"
#include "math/wgs84.hpp"

namespace {

using tn::host::tools::csv::ParseNumber;
using tn::host::tools::csv::SplitCsv;

constexpr int kMaxSensors = 8;
using Vec3 = Eigen::Vector3d;

const char kArrayUsage[] =
    "usage: tnav calibrate array --input FILE.csv [--cube-side-m S | --positions FILE.csv]\n"
    "                            [--g-mps2 G | --lat-deg L --alt-m H] [--json]\n"
    "       tnav calibrate array --self --input FILE.csv --positions FILE.csv [--g-mps2 G | --lat-deg L]\n"
    "                            [--saturation-mps2 A] [--saturation-radps W] [--accel-motion] [--json]\n"
    "\n"
    "Calibrates N = 4..8 triaxial accelerometers mounted as a gyro-free array: each sensor's bias and full\n"
    "3x3 matrix (raw -> body frame, m/s^2) from the still poses, then the decoder's pseudo-inverse P (N x "
    "3,\n"
    "1/m) from uniform rotations at known rates, absorbing position errors of the assembly. Still poses "
    "only\n"
    "(no rotation poses; rate_radps 0 or absent) calibrate the sensors and keep the nominal P (not "
    "estimated).\n"
    "\n"
    "  --input FILE.csv  header t_s,a1x_mps2,a1y_mps2,a1z_mps2,...,aNx_mps2,aNy_mps2,aNz_mps2 (raw "
    "readings,\n"
    "                    sensor axes, nominally m/s^2) plus optional columns:\n"
    "                      pose               rows with the same label are averaged into one pose (without "
    "it\n"
    "                                         every row is one pose)\n"
    "                      ref_x,ref_y,ref_z  still poses: known direction of the specific force (up), body\n"
    "                                         frame; needed for the 12-parameter per-sensor models\n"
    "                      rate_radps         0 (or empty column) for still poses; the turntable rate "
    "otherwise\n"
    "                      axis_x,axis_y,axis_z  rotation axis, body frame (needed only with non-zero "
    "rates)\n"
    "                      temp_c             sensor temperature, degC\n"
    "  --cube-side-m S   nominal layout: alternate corners of a cube of side S (default 0.1; N = 4), as in\n"
    "                    tnav decode\n"
    "  --positions FILE  array description as in tnav decode: nominal positions x_m,y_m,z_m, one row per\n"
    "                    sensor, optionally each sensor's rotation to the array frame (r11..r33 or\n"
    "                    roll_deg,pitch_deg,yaw_deg): the readings are turned into the array frame before "
    "the\n"
    "                    fits, and each reported matrix maps the sensor's raw axes to the body frame\n"
    "  --g-mps2 G, --lat-deg L [--alt-m H]  reference gravity (default 9.80665)\n"
    "  --json            one JSON object: per-sensor bias/matrix/std errors/residuals/verdict, P, "
    "P_nominal,\n"
    "                    rotation residuals with both, verdict\n"
    "At least 9 still poses (with ref_x..z for 12 parameters) and, for P, 3 rotation poses spanning all "
    "axes.\n"
    "--self: self-calibration without a turntable of an array with an accelerometer and a gyro at every\n"
    "  position, from still poses plus a hand-rotated motion: every accelerometer's and gyro's bias and\n"
    "  matrix (scale, misalignment; the array as a whole keeps its nominal axes and scale) and the "
    "positions.\n"
    "  Header a1x_mps2..aNz_mps2, g1x_radps..gNz_radps (raw readings, sensor axes) and pose: the still "
    "pose's\n"
    "  label, empty on the rows of the motion. At least 9 still poses and 100 motion rows turning about\n"
    "  three axes. --saturation-mps2/--saturation-radps: rows with any reading at or beyond the limit are\n"
    "  left out of the motion. --accel-motion: the accelerometers are fitted to the still poses and the\n"
    "  motion together (the rigid-body model, omega from the calibrated gyros). The verdict compares each "
    "block's residual with the noise (within-pose\n"
    "  scatter): good within 3x; unusable when an accelerometer's magnitude error exceeds 0.5 % of g.\n"
    "Exit: 0 usable, 1 bad data or unusable calibration, 2 bad arguments.\n";

using tn::host::tools::calibrate::ArgError;
using tn::host::tools::calibrate::DataError;

using tn::host::tools::calibrate::Mat;
using tn::host::tools::calibrate::Num;
using tn::host::tools::calibrate::Vec;
template <int N>
std::string MatN3(const Eigen::Matrix<double, N, 3>& p) {
  std::string o = "[";
  for (int i = 0; i < N; ++i) o += (i ? ", " : "") + Vec(p.row(i).transpose());
  return o + "]";
}

// One averaged pose of the whole array.
struct ArrayPose {
  std::string label;
  std::vector<Vec3> sum;  // per sensor
  int n = 0;
  double rate = 0, temp_sum = 0;
  Vec3 axis = Vec3::Zero(), ref = Vec3::Zero();
  bool has_ref = false;
  int first_line = 0;
};

struct Session {
  int n_sensors = 0;
  bool has_temp = false;
  std::vector<ArrayPose> poses;
};

// The session's columns.
struct ArrayHeader {
  std::vector<std::string> head;
  std::map<std::string, int> col;
  std::vector<int> acol;  // a1x..aNz
  int n = 0;
  bool has_ref = false, has_axis = false, has_rate = false, has_pose = false, has_temp = false;
  bool has(const std::string& c) const { return col.count(c) > 0; }
  int at(const std::string& c) const { return col.at(c); }
};

int ReadArrayHeader(const std::string& line, ArrayHeader* h) {
  h->head = SplitCsv(line);
  for (std::size_t i = 0; i < h->head.size(); ++i) h->col[h->head[i]] = static_cast<int>(i);
  while (h->has("a" + std::to_string(h->n + 1) + "x_mps2")) ++h->n;
  if (h->n < 4)
    return DataError("header needs columns a1x_mps2,a1y_mps2,a1z_mps2 ... for at least 4 sensors");
  if (h->n > kMaxSensors) return DataError("at most " + std::to_string(kMaxSensors) + " sensors supported");
  for (int i = 1; i <= h->n; ++i) {
    for (const char* ax : {"x", "y", "z"}) {
      const std::string c = "a" + std::to_string(i) + ax + "_mps2";
      if (!h->has(c)) return DataError("missing column '" + c + "'");
      h->acol.push_back(h->at(c));
    }
  }
  h->has_ref = h->has("ref_x") && h->has("ref_y") && h->has("ref_z");
  h->has_axis = h->has("axis_x") && h->has("axis_y") && h->has("axis_z");
  h->has_rate = h->has("rate_radps");
  h->has_pose = h->has("pose");
  h->has_temp = h->has("temp_c");
  return 0;
}

// One data row.
struct ArrayRow {
  std::vector<Vec3> f;  // per sensor
  double rate = 0, temp = 0;
  Vec3 axis = Vec3::Zero(), ref = Vec3::Zero();
  bool has_ref = false;
  std::string label;
};

// A ref_x..z or axis_x..z triple, normalised; false when not finite or shorter than 0.5.
bool UnitTriple(const std::vector<std::string>& cells, const ArrayHeader& h, const char* prefix, Vec3* v) {
  for (int k = 0; k < 3; ++k) {
    const std::string c = std::string(prefix) + "xyz"[k];
    if (!ParseNumber(cells[static_cast<std::size_t>(h.at(c))], &(*v)(k))) return false;
  }
  if (!(v->norm() > 0.5)) return false;
  v->normalize();
  return true;
}

int ParseArrayRow(const std::string& line, int line_no, const ArrayHeader& h, ArrayRow* r) {
  const std::string at = "line " + std::to_string(line_no) + ": ";
  const auto cells = SplitCsv(line);
  if (cells.size() != h.head.size())
    return DataError(at + "expected " + std::to_string(h.head.size()) + " columns, got " +
                     std::to_string(cells.size()));
  // A value far outside any reading (1e308) would leave only non-finite sums for the fit.
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double v = 0;
    if (h.has_pose && static_cast<int>(c) == h.at("pose")) continue;
    if (!ParseNumber(cells[c], &v)) continue;  // said below, per column
    if (const std::string why = tn::host::tools::calibrate::ImplausibleCell(h.head[c], v); !why.empty())
      return DataError(at + why);
  }
  auto num = [&](int c, double* v) { return ParseNumber(cells[static_cast<std::size_t>(c)], v); };
  r->f.assign(static_cast<std::size_t>(h.n), Vec3::Zero());
  for (int i = 0; i < 3 * h.n; ++i) {
    const int c = h.acol[static_cast<std::size_t>(i)];
    if (!num(c, &r->f[static_cast<std::size_t>(i / 3)](i % 3)))
      return DataError(at + "column '" + h.head[static_cast<std::size_t>(c)] + "' is not a finite number");
  }
  r->rate = 0;
  r->axis = r->ref = Vec3::Zero();
  if (h.has_rate && !num(h.at("rate_radps"), &r->rate))
    return DataError(at + "rate_radps is not a finite number");
  r->has_ref = h.has_ref && !cells[static_cast<std::size_t>(h.at("ref_x"))].empty();
  if (r->has_ref && !UnitTriple(cells, h, "ref_", &r->ref))
    return DataError(at + "ref_x,ref_y,ref_z must be a finite non-zero vector");
  if (r->rate != 0.0 && !h.has_axis)
    return DataError(at + "a non-zero rate_radps needs axis_x,axis_y,axis_z columns (rotation axis)");
  if (r->rate != 0.0 && !UnitTriple(cells, h, "axis_", &r->axis))
    return DataError(at + "axis_x,axis_y,axis_z must be a finite non-zero vector");
  if (h.has_temp && !num(h.at("temp_c"), &r->temp)) return DataError(at + "temp_c is not a finite number");
  r->label = h.has_pose ? cells[static_cast<std::size_t>(h.at("pose"))] : std::to_string(line_no);
  return 0;
}

// Adds a row to its pose (a new label opens one); a pose whose rate, axis or reference changes is refused.
int AddToPose(const ArrayRow& r, int line_no, std::map<std::string, std::size_t>* by_label, Session* s) {
  auto it = by_label->find(r.label);
  if (it == by_label->end()) {
    ArrayPose p;
    p.label = r.label;
    p.sum.assign(static_cast<std::size_t>(s->n_sensors), Vec3::Zero());
    p.rate = r.rate;
    p.axis = r.axis;
    p.ref = r.ref;
    p.has_ref = r.has_ref;
    p.first_line = line_no;
    it = by_label->emplace(r.label, s->poses.size()).first;
    s->poses.push_back(p);
  }
  ArrayPose& p = s->poses[it->second];
  if (p.rate != r.rate || (r.rate != 0.0 && (p.axis - r.axis).norm() > 1e-9) || p.has_ref != r.has_ref ||
      (r.has_ref && (p.ref - r.ref).norm() > 1e-9))
    return DataError("line " + std::to_string(line_no) + ": pose '" + r.label +
                     "' changes its rate, axis or reference direction (first at line " +
                     std::to_string(p.first_line) + ")");
  for (int i = 0; i < s->n_sensors; ++i)
    p.sum[static_cast<std::size_t>(i)] += r.f[static_cast<std::size_t>(i)];
  p.temp_sum += r.temp;
  ++p.n;
  return 0;
}

int ReadSession(const std::string& path, Session* s) {
  tn::host::tools::calibrate::CsvInput csv;
  std::string line;
  if (const std::string e = csv.Open(path, &line); !e.empty()) return DataError(e);
  tn::host::LineReader& in = csv.reader();
  tn::host::LineReader::Status st;
  ArrayHeader h;
  if (const int rc = ReadArrayHeader(line, &h)) return rc;
  s->has_temp = h.has_temp;
  s->n_sensors = h.n;
  std::map<std::string, std::size_t> by_label;
  ArrayRow row;
  int line_no = 1;
  while ((st = in.Next(line)) == tn::host::LineReader::kLine) {
    ++line_no;
    if (line.empty()) continue;
    if (const int rc = ParseArrayRow(line, line_no, h, &row)) return rc;
    if (const int rc = AddToPose(row, line_no, &by_label, s)) return rc;
  }
  if (st == tn::host::LineReader::kError) return DataError("'" + path + "': " + in.error());
  if (s->poses.empty()) return DataError("'" + path + "' has no data rows");
  return 0;
}

/// Writes the array calibration's report (JSON or text). `pfit` is null when P was not estimated (still poses
/// only): p_out is then the nominal P.
template <int N>
int Report(const std::vector<Vec3>& positions, double g, const std::string& g_source, bool json,
           const std::vector<std::unique_ptr<tn::calib::FitReport<double>>>& reports, std::size_t n_still,
           std::size_t n_rot, const Eigen::Matrix<double, N, 3>& p_out,
           const Eigen::Matrix<double, N, 3>& p_nominal, const tn::calib::ArrayPFit<double, N>* pfit,
           bool all_usable, const std::vector<std::string>& reasons) {
  const std::string verdict = !all_usable ? "unusable" : (reasons.empty() ? "good" : "usable with warnings");

  if (json) {
    std::string o =
        "{\n  \"sensor\": \"array\",\n  \"unit\": \"m/s^2\",\n  \"n_sensors\": " + std::to_string(N) +
        ",\n  \"reference_magnitude\": " + Num(g) + ",\n  \"reference_source\": \"" + g_source +
        "\",\n  \"n_still_poses\": " + std::to_string(n_still) +
        ",\n  \"n_rotation_poses\": " + std::to_string(n_rot) + ",\n  \"sensors\": [";
    for (int i = 0; i < N; ++i) {
      const tn::calib::FitReport<double>& r = *reports[static_cast<std::size_t>(i)];
      o += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(i + 1) +
           ", \"bias\": " + Vec(r.model.bias) + ", \"matrix\": " + Mat(r.model.matrix) +
           ", \"residual_rms\": " + Num(r.residual_rms) + ", \"std_errors\": {\"bias\": " + Vec(r.bias_std) +
           ", \"matrix\": " + Mat(r.matrix_std) +
           "}, \"parameters_determined\": " + std::to_string(r.parameters_determined) + ", \"outliers\": [";
      bool first = true;
      for (std::size_t k = 0; k < n_still; ++k) {
        if (!r.outlier[k]) continue;
        o += (first ? "" : ", ") + std::to_string(k);
        first = false;
      }
      o += "], \"coverage_poor\": " + std::string(r.coverage.poor ? "true" : "false") + ", \"verdict\": \"" +
           tn::calib::FitErrorText(r.error) + "\"}";
    }
    o += "\n  ],\n  \"positions_m\": [";
    for (int i = 0; i < N; ++i) o += (i ? ", " : "") + Vec(positions[static_cast<std::size_t>(i)]);
    o += "],\n  \"P\": " + MatN3<N>(p_out) + ",\n  \"P_nominal\": " + MatN3<N>(p_nominal) + ",\n";
    o += "  \"P_estimated\": " + std::string(pfit ? "true" : "false") + ",\n";
    o += "  \"rotation_residual_rms_radps2\": " + (pfit ? Num(pfit->residual_rms_radps2) : "null") +
         ",\n  \"rotation_residual_rms_nominal_radps2\": " + (pfit ? Num(pfit->nominal_rms_radps2) : "null") +
         ",\n";
    o += "  \"verdict\": {\"usable\": " + std::string(all_usable ? "true" : "false") + ", \"text\": \"" +
         verdict + "\", \"reasons\": [";
    for (std::size_t i = 0; i < reasons.size(); ++i) o += (i ? ", \"" : "\"") + reasons[i] + "\"";
    o += "]}\n}\n";
    std::fputs(o.c_str(), stdout);
  } else {
    std::printf("tnav calibrate array: %d sensors, %zu still poses, %zu rotation poses\n", N, n_still, n_rot);
    for (int i = 0; i < N; ++i) {
      const tn::calib::FitReport<double>& r = *reports[static_cast<std::size_t>(i)];
      std::printf("sensor %d: %d parameters, residual rms %s m/s^2, %s\n  bias %s\n  matrix %s\n", i + 1,
                  r.parameters_determined, Num(r.residual_rms).c_str(), tn::calib::FitErrorText(r.error),
                  Vec(r.model.bias).c_str(), Mat(r.model.matrix).c_str());
    }
    std::printf("P (1/m)            %s%s\n", MatN3<N>(p_out).c_str(),
                pfit ? "" : " (nominal positions: not estimated from still poses)");
    if (pfit) {
      std::printf("rotation residual  %s rad/s^2 (nominal P: %s)\n", Num(pfit->residual_rms_radps2).c_str(),
                  Num(pfit->nominal_rms_radps2).c_str());
    } else {
      std::printf("rotation residual  none (still poses only)\n");
    }
    std::printf("verdict            %s\n", verdict.c_str());
    for (const auto& r : reasons) std::printf("  - %s\n", r.c_str());
  }
  return all_usable ? 0 : 1;
}

// The fits' state shared by the stages.
template <int N>
struct ArrayFitState {
  std::array<tn::calib::SensorModel<double>, N> models{};
  std::vector<std::unique_ptr<tn::calib::FitReport<double>>> reports;
  bool all_usable = true;
  std::vector<std::string> reasons;
};

// Stage 1: each sensor's model from the still poses (readings turned to the array frame, the model turned
// back to the sensor's raw axes). Returns 0 or the exit code of a fit that cannot run.
template <int N>
int FitSensorModels(const Session& s, const std::vector<const ArrayPose*>& still,
                    const std::array<Eigen::Matrix3d, N>& C_array_from_sensor, double g,
                    ArrayFitState<N>* st) {
  using tn::calib::FitReport;
  using tn::calib::PoseSet;
  using tn::calib::SensorFitter;
  for (int i = 0; i < N; ++i) {
    auto poses = std::make_unique<PoseSet<double>>();
    for (const ArrayPose* ap : still) {
      tn::calib::Pose<double> p;
      // Readings turned into the array frame first: the fit then starts from the identity (and a 9-parameter
      // fit, without reference directions, still comes out in the array frame).
      p.raw =
          C_array_from_sensor[static_cast<std::size_t>(i)] * (ap->sum[static_cast<std::size_t>(i)] / ap->n);
      p.ref_magnitude = g;
      p.ref_dir = ap->ref;
      p.has_ref_dir = ap->has_ref;
      p.n_samples = static_cast<std::uint32_t>(ap->n);
      p.has_temp = s.has_temp;
      p.temp_c = ap->temp_sum / ap->n;
      (void)poses->Add(p);
    }
    auto fitter = std::make_unique<SensorFitter<double>>();
    fitter->Run(*poses, tn::calib::FitParams<double>{});
    auto r = std::make_unique<FitReport<double>>();
    fitter->MakeReport(r.get());
    if (r->error == tn::calib::FitError::kTooFewPoses || r->error == tn::calib::FitError::kCoplanar ||
        r->error == tn::calib::FitError::kNonFinite)
      return DataError("sensor " + std::to_string(i + 1) + ": " + tn::calib::FitErrorText(r->error));
    if (!r->usable) {
      st->all_usable = false;
      st->reasons.push_back("sensor " + std::to_string(i + 1) + ": " + tn::calib::FitErrorText(r->error));
    } else if (r->parameters_determined < 12) {
      st->reasons.push_back(
          "sensor " + std::to_string(i + 1) +
          ": no reference directions, sensor-to-body alignment not determined (9 parameters)");
    }
    if (r->n_outliers > 0)
      st->reasons.push_back("sensor " + std::to_string(i + 1) + ": " + std::to_string(r->n_outliers) +
                            " outlier pose(s)");
    if (r->coverage.poor)
      st->reasons.push_back("sensor " + std::to_string(i + 1) + ": poses cover the sphere poorly");
    // Back to raw sensor axes: Apply(m, raw) = k M' (C raw - b' - b1' dT) = k (M' C) (raw - C^T b' - C^T b1'
    // dT).
    const Eigen::Matrix3d& C = C_array_from_sensor[static_cast<std::size_t>(i)];
    r->model.matrix = r->model.matrix * C;
    r->model.bias = C.transpose() * r->model.bias;
    r->model.bias_drift_per_c = C.transpose() * r->model.bias_drift_per_c;
    // Standard errors carried along the same way, variances through C's squared entries (exact for the signed
    // axis permutations of real boards; correlations between the fitted entries are not kept for others).
    const Eigen::Matrix3d C2 = C.cwiseProduct(C);
    r->bias_std = (C2.transpose() * r->bias_std.cwiseProduct(r->bias_std)).cwiseSqrt();
    r->matrix_std = (r->matrix_std.cwiseProduct(r->matrix_std) * C2).cwiseSqrt();
    st->models[static_cast<std::size_t>(i)] = r->model;
    st->reports.push_back(std::move(r));
  }

  return 0;
}

// Stage 2: P from the rotation poses, then the report.
template <int N>
int FitRotations(const Session& s, const std::vector<Vec3>& positions, double g, const std::string& g_source,
                 bool json, const std::vector<const ArrayPose*>& still,
                 const std::vector<const ArrayPose*>& rot,
                 const typename tn::math::AccelArrayDecoder<double, N>::Positions& pos,
                 const Eigen::Matrix<double, N, 3>& p_nominal, ArrayFitState<N>* st) {
  const auto& models = st->models;
  const auto& reports = st->reports;
  bool all_usable = st->all_usable;
  std::vector<std::string>& reasons = st->reasons;
  std::vector<tn::calib::ArrayRotationPose<double, N>> rp(rot.size());
  for (std::size_t k = 0; k < rot.size(); ++k) {
    for (int i = 0; i < N; ++i)
      rp[k].raw[static_cast<std::size_t>(i)] = rot[k]->sum[static_cast<std::size_t>(i)] / rot[k]->n;
    rp[k].omega_body_radps = rot[k]->rate * rot[k]->axis;
    rp[k].temp_c = s.has_temp ? rot[k]->temp_sum / rot[k]->n : models[0].t_cal_c;
  }
  // P's relative columns are seen only through rotations about at least two non-parallel axes (one axis
  // leaves the readings along it unexcited; the library's eigenvalue test alone can be passed by noise).
  {
    Eigen::Matrix3d aa = Eigen::Matrix3d::Zero();
    for (const ArrayPose* p : rot) aa += p->axis * p->axis.transpose();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(aa).eigenvalues();
    if (!(ev(1) > 0.05 * ev(2)))
      return DataError("the rotations do not determine P (rotate about at least two non-parallel axes)");
  }
  const auto pfit =
      tn::calib::FitArrayPseudoInverse<double, N>(models, rp.data(), static_cast<int>(rp.size()), p_nominal);
  if (pfit.error == tn::calib::ArrayCalibError::kSingular)
    return DataError("the rotations do not determine P (rotate about more, non-parallel axes)");
  if (pfit.error != tn::calib::ArrayCalibError::kNone)
    return DataError("rotation poses: non-finite readings");
  auto calibrated = tn::math::AccelArrayDecoder<double, N>::FromPseudoInverse(pos, pfit.P);
  if (!calibrated.ok()) {
    all_usable = false;
    reasons.push_back(std::string("calibrated P rejected by the decoder: ") +
                      tn::math::AccelArrayErrorText(calibrated.error()));
  }
  const Eigen::Matrix<double, N, 3> p_out =
      calibrated.ok() ? Eigen::Matrix<double, N, 3>(calibrated->P()) : pfit.P;
  return Report<N>(positions, g, g_source, json, reports, still.size(), rot.size(), p_out, p_nominal, &pfit,
                   all_usable, reasons);
}

template <int N>
int Calibrate(const Session& s, const tn::host::tools::HostArrayDescription& desc, double g,
              const std::string& g_source, bool json) {
  const std::vector<Vec3> positions = desc.Positions();
  typename tn::math::AccelArrayDecoder<double, N>::Positions pos;
  for (int i = 0; i < N; ++i) pos[static_cast<std::size_t>(i)] = positions[static_cast<std::size_t>(i)];
  auto nominal = tn::math::AccelArrayDecoder<double, N>::Create(pos);
  if (!nominal.ok())
    return DataError(std::string("bad sensor positions: ") + tn::math::AccelArrayErrorText(nominal.error()));

  std::array<Eigen::Matrix3d, N> C_array_from_sensor;
  for (int i = 0; i < N; ++i)
    C_array_from_sensor[static_cast<std::size_t>(i)] =
        desc.sensors[static_cast<std::size_t>(i)].C_array_from_sensor;
  std::vector<const ArrayPose*> still, rot;
  for (const auto& p : s.poses) (p.rate == 0.0 ? still : rot).push_back(&p);
  if (still.size() < 9)
    return DataError("only " + std::to_string(still.size()) + " still poses (rate 0), at least 9 needed");
  if (static_cast<int>(still.size()) > tn::calib::kMaxPoses)
    return DataError("more than " + std::to_string(tn::calib::kMaxPoses) + " still poses");
  // Still poses alone give every sensor's model (bias, scale, misalignment) but not P: the decoder then keeps
  // the nominal positions' pseudo-inverse.
  const bool still_only = rot.empty();
  if (!still_only && rot.size() < 3)
    return DataError("only " + std::to_string(rot.size()) +
                     " rotation poses (rate_radps != 0), at least 3 needed (or none: still poses only)");

  ArrayFitState<N> st;
  if (const int rc = FitSensorModels<N>(s, still, C_array_from_sensor, g, &st)) return rc;
  // Stage 2: P from the rotations.
  if (still_only) {
    st.reasons.push_back(
        "still poses only: P not estimated (the nominal positions' pseudo-inverse is kept; rotations "
        "at known rates give it)");
    return Report<N>(positions, g, g_source, json, st.reports, still.size(), 0, nominal->P(), nominal->P(),
                     nullptr, st.all_usable, st.reasons);
  }
  return FitRotations<N>(s, positions, g, g_source, json, still, rot, pos, nominal->P(), &st);
}

}  // namespace

namespace tn::host::tools {
namespace {

// tnav calibrate array's options.
struct ArrayArgs {
  std::string input, positions_path;
  bool json = false, cube_given = false, self = false, accel_motion = false;
  double cube = 0.1, g = NAN, lat = NAN, alt = NAN;
  double saturation_mps2 = INFINITY, saturation_radps = INFINITY;
};

// Returns -1 when the options are good, else the exit code (0 for --help, 2 with the error said).
int ParseArrayArgs(int argc, char** argv, ArrayArgs* a) {
  for (int i = 2; i < argc; ++i) {
    const std::string o = argv[i];
    auto need = [&](double* v) {
      if (i + 1 >= argc || !ParseNumber(argv[i + 1], v)) return false;
      ++i;
      return true;
    };
    if (o == "--help" || o == "-h") {
      std::fputs(kArrayUsage, stdout);
      return 0;
    } else if (o == "--input" && i + 1 < argc) {
      a->input = argv[++i];
    } else if (o == "--positions" && i + 1 < argc) {
      a->positions_path = argv[++i];
    } else if (o == "--cube-side-m") {
      if (!need(&a->cube) || !(a->cube > 0.0 && a->cube < 10.0))
        return ArgError("--cube-side-m needs a length in (0, 10) m");
      a->cube_given = true;
    } else if (o == "--json") {
      a->json = true;
    } else if (o == "--self") {
      a->self = true;
    } else if (o == "--accel-motion") {
      a->accel_motion = true;
    } else if (o == "--saturation-mps2") {
      if (!need(&a->saturation_mps2) || !(a->saturation_mps2 > 0.0))
        return ArgError("--saturation-mps2 needs a positive limit");
    } else if (o == "--saturation-radps") {
      if (!need(&a->saturation_radps) || !(a->saturation_radps > 0.0))
        return ArgError("--saturation-radps needs a positive limit");
    } else if (o == "--g-mps2") {
      if (!need(&a->g) || !(a->g >= 1.0 && a->g <= 100.0))
        return ArgError("--g-mps2 must be in [1, 100] m/s^2");
    } else if (o == "--lat-deg") {
      if (!need(&a->lat) || std::abs(a->lat) > 90.0) return ArgError("--lat-deg must be within [-90, 90]");
    } else if (o == "--alt-m") {
      if (!need(&a->alt) || std::abs(a->alt) > 20000.0) return ArgError("--alt-m must be within +-20000");
    } else {
      return ArgError("unknown or incomplete option '" + o + "' for array");
    }
  }
  if (a->input.empty()) return ArgError("--input FILE.csv is required");
  if (a->cube_given && !a->positions_path.empty())
    return ArgError("give either --cube-side-m or --positions, not both");
  if (!std::isnan(a->g) && !std::isnan(a->lat))
    return ArgError("give either --g-mps2 or --lat-deg/--alt-m, not both");
  if (!a->self && (std::isfinite(a->saturation_mps2) || std::isfinite(a->saturation_radps)))
    return ArgError("--saturation-mps2/--saturation-radps go with --self");
  if (!a->self && a->accel_motion) return ArgError("--accel-motion goes with --self");
  return -1;
}

// The reference gravity and where it came from.
double Gravity(const ArrayArgs& a, std::string* source) {
  if (!std::isnan(a.g)) {
    *source = "--g-mps2";
    return a.g;
  }
  if (!std::isnan(a.lat)) {
    *source = "WGS84 normal gravity";
    return tn::math::wgs84::NormalGravitySimple_mps2(a.lat * tn::math::kPi / 180.0,
                                                     std::isnan(a.alt) ? 0.0 : a.alt);
  }
  *source = "standard gravity (default)";
  return tn::math::kStandardGravity_mps2;
}

// The array description (--positions, or the cube); n_sensors < 0: not checked here.
int LoadDescription(const ArrayArgs& a, int n_sensors, HostArrayDescription* pos) {
  if (!a.positions_path.empty()) {
    const std::string perr = ReadArrayDescription(a.positions_path, pos);
    if (!perr.empty()) return DataError(perr);
    if (n_sensors >= 0 && static_cast<int>(pos->sensors.size()) != n_sensors)
      return DataError("positions file has " + std::to_string(pos->sensors.size()) + " sensors, input has " +
                       std::to_string(n_sensors));
    return 0;
  }
  if (n_sensors >= 0 && n_sensors != 4)
    return DataError("--cube-side-m describes 4 sensors; input has " + std::to_string(n_sensors) +
                     " (give --positions)");
  const auto c = tn::math::CubeArrayPositions<double>(a.cube);
  *pos = HostArrayDescription::FromPositions({c.begin(), c.end()});
  return 0;
}

}  // namespace

// argv[0] is "calibrate"... as passed to tnav_calibrate.cpp's Run; argv[1] is "array".
int RunCalibrateArray(int argc, char** argv) {
  ArrayArgs a;
  if (const int rc = ParseArrayArgs(argc, argv, &a); rc >= 0) return rc;
  std::string g_source;
  const double g = Gravity(a, &g_source);
  if (a.self) {
    HostArrayDescription pos;
    if (const int rc = LoadDescription(a, -1, &pos)) return rc;
    SelfOptions o;
    o.input = a.input;
    o.g_mps2 = g;
    o.g_source = g_source;
    o.json = a.json;
    o.saturation_mps2 = a.saturation_mps2;
    o.saturation_radps = a.saturation_radps;
    o.accel_motion = a.accel_motion;
    return RunCalibrateArraySelf(o, pos);
  }
  Session s;
  if (int rc = ReadSession(a.input, &s)) return rc;
  HostArrayDescription pos;
  if (const int rc = LoadDescription(a, s.n_sensors, &pos)) return rc;
  switch (s.n_sensors) {
    case 4:
      return Calibrate<4>(s, pos, g, g_source, a.json);
    case 5:
      return Calibrate<5>(s, pos, g, g_source, a.json);
    case 6:
      return Calibrate<6>(s, pos, g, g_source, a.json);
    case 7:
      return Calibrate<7>(s, pos, g, g_source, a.json);
    default:
      return Calibrate<8>(s, pos, g, g_source, a.json);
  }
}

}  // namespace tn::host::tools
