// tnav calibrate array --self: self-calibration of an inertial-sensor array (accelerometer + gyro at each
// position) without a turntable, from still poses plus a hand-rotated motion, after Carlsson, Skog and Jalden
// 2021: every accelerometer's and gyro's bias and full matrix (scale, misalignment) and the positions
// (calib/array_selfcal.hpp, calib/gyro_array_selfcal.hpp). The input is streamed: one pass collects the
// still poses, then each iteration of the gyro and position blocks reads the file again (memory does not grow
// with its length). Reached from tnav_calibrate_array.cpp's RunCalibrateArray.
#include "host_sim/tools/tnav_calibrate_array_self.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "calib/array_selfcal.hpp"
#include "calib/gyro_array_selfcal.hpp"
#include "host_sim/host_io.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_calibrate.hpp"

namespace tn::host::tools {
namespace {

using calibrate::DataError;
using csv::ParseNumber;
using csv::SplitCsv;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr int kMax = 8;
constexpr int kMaxStillPoses = 64;

// Column layout of the session.
struct Columns {
  int n = 0;
  int pose = -1;
  std::size_t width = 0;
  std::vector<std::string> head;
  int acc[kMax][3] = {}, gyr[kMax][3] = {};
};

// One row: every sensor's raw reading, the pose label ("" for motion).
struct Row {
  std::array<Vec3, kMax> a{}, g{};
  std::string label;
  bool saturated = false;
  long line = 0;
};

struct StillPose {
  std::array<Vec3, kMax> a_sum{}, g_sum{};
  long n = 0;
};

// What the first pass finds.
struct Session {
  Columns cols;
  std::vector<StillPose> poses;
  std::array<Vec3, kMax> a_sq{}, g_sq{};  // within-pose sums of squares (deviations from the pose mean)
  long n_still = 0, n_motion = 0, n_saturated = 0;
};

std::string ReadHeader(const std::vector<std::string>& head, Columns* c) {
  std::map<std::string, int> col;
  for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = static_cast<int>(i);
  while (col.count("a" + std::to_string(c->n + 1) + "x_mps2")) ++c->n;
  if (c->n < 4) return "--self needs columns a1x_mps2,a1y_mps2,a1z_mps2 ... for at least 4 sensors";
  if (c->n > kMax) return "at most 8 sensors supported";
  const char* ax[3] = {"x", "y", "z"};
  for (int i = 0; i < c->n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::string an = "a" + std::to_string(i + 1) + ax[k] + "_mps2";
      const std::string gn = "g" + std::to_string(i + 1) + ax[k] + "_radps";
      if (!col.count(an)) return "missing column '" + an + "'";
      if (!col.count(gn)) return "--self needs a gyro at every position: missing column '" + gn + "'";
      c->acc[i][k] = col[an];
      c->gyr[i][k] = col[gn];
    }
  }
  if (!col.count("pose"))
    return "--self needs a pose column (the still pose's label; empty on the rows of the motion)";
  c->pose = col["pose"];
  c->head = head;
  c->width = head.size();
  return "";
}

// Parses one data row; "" or the error. Readings at or beyond the saturation limits mark the row saturated.
std::string ParseRow(const std::string& line, const Columns& c, const SelfOptions& o, Row* r) {
  const auto cells = SplitCsv(line);
  if (cells.size() != c.width)
    return "expected " + std::to_string(c.width) + " columns, got " + std::to_string(cells.size());
  r->label = cells[static_cast<std::size_t>(c.pose)];
  r->saturated = false;
  auto get = [&](int col, double* v) -> std::string {
    const std::string& name = c.head[static_cast<std::size_t>(col)];
    if (!ParseNumber(cells[static_cast<std::size_t>(col)], v))
      return "column '" + name + "' is not a finite number";
    return calibrate::ImplausibleCell(name, *v);
  };
  for (int i = 0; i < c.n; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (std::string e = get(c.acc[i][k], &r->a[static_cast<std::size_t>(i)](k)); !e.empty()) return e;
      if (std::string e = get(c.gyr[i][k], &r->g[static_cast<std::size_t>(i)](k)); !e.empty()) return e;
      r->saturated = r->saturated || std::abs(r->a[static_cast<std::size_t>(i)](k)) >= o.saturation_mps2 ||
                     std::abs(r->g[static_cast<std::size_t>(i)](k)) >= o.saturation_radps;
    }
  }
  return "";
}

// Streams the data rows of `path` through `fn`; returns 0 or the exit code (the error said).
int ForEachRow(const std::string& path, const SelfOptions& o, Columns* cols,
               const std::function<int(const Row&)>& fn) {
  calibrate::CsvInput csv;
  std::string line;
  if (const std::string e = csv.Open(path, &line); !e.empty()) return DataError(e);
  tn::host::LineReader& in = csv.reader();
  tn::host::LineReader::Status st;
  if (cols->n == 0) {
    if (std::string e = ReadHeader(SplitCsv(line), cols); !e.empty()) return DataError(e);
  }
  Row row;
  while ((st = in.Next(line)) == tn::host::LineReader::kLine) {
    if (line.empty()) continue;
    row.line = in.line_no();
    if (std::string e = ParseRow(line, *cols, o, &row); !e.empty())
      return DataError("line " + std::to_string(row.line) + ": " + e);
    if (const int rc = fn(row)) return rc;
  }
  if (st == tn::host::LineReader::kError) return DataError("'" + path + "': " + in.error());
  return 0;
}

// First pass: the still poses (sums per label), the within-pose scatter (Welford's running sum of squared
// deviations: no second pass), the motion count.
int ReadStill(const SelfOptions& o, Session* s) {
  std::map<std::string, std::size_t> by_label;
  const int rc = ForEachRow(o.input, o, &s->cols, [&](const Row& r) {
    if (r.label.empty()) {
      ++s->n_motion;
      s->n_saturated += r.saturated ? 1 : 0;
      return 0;
    }
    auto it = by_label.find(r.label);
    if (it == by_label.end()) {
      if (static_cast<int>(s->poses.size()) >= kMaxStillPoses)
        return DataError("more than " + std::to_string(kMaxStillPoses) + " still poses");
      it = by_label.emplace(r.label, s->poses.size()).first;
      s->poses.emplace_back();
    }
    StillPose& p = s->poses[it->second];
    for (std::size_t i = 0; i < static_cast<std::size_t>(s->cols.n); ++i) {
      if (p.n > 0) {  // running deviation from the pose mean so far (n/(n+1) of the squared step)
        const double w = static_cast<double>(p.n) / static_cast<double>(p.n + 1);
        s->a_sq[i] += w * (r.a[i] - p.a_sum[i] / p.n).cwiseAbs2();
        s->g_sq[i] += w * (r.g[i] - p.g_sum[i] / p.n).cwiseAbs2();
      }
      p.a_sum[i] += r.a[i];
      p.g_sum[i] += r.g[i];
    }
    ++p.n;
    ++s->n_still;
    return 0;
  });
  if (rc) return rc;
  if (s->poses.size() < 9)
    return DataError("only " + std::to_string(s->poses.size()) +
                     " still poses (labelled rows), at least 9 needed");
  if (s->n_motion - s->n_saturated < 100)
    return DataError("--self needs the motion: rows with an empty pose label (" +
                     std::to_string(s->n_motion - s->n_saturated) + " unsaturated, at least 100)");
  return 0;
}

// Streams the unsaturated rows once more through fn(accel, gyro, still).
int Pass(const SelfOptions& o, const std::function<void(const Row&)>& fn) {
  Columns cols;
  return ForEachRow(o.input, o, &cols, [&](const Row& r) {
    if (!r.saturated) fn(r);
    return 0;
  });
}

using AccelCal = tn::calib::AccelArrayStillCal<double, kMax, kMaxStillPoses>;
using GyroCal = tn::calib::GyroArraySelfCal<double, kMax>;
using PosCal = tn::calib::ArrayPositionCal<double, kMax>;

// The fitted blocks (large: kept on the heap of the host tool).
struct Fits {
  AccelCal acc;
  GyroCal gyr;
  PosCal pos;
  int gyro_passes = 0, position_passes = 0, accel_motion_passes = 0;
};

int FitAccel(const Session& s, const HostArrayDescription& desc, double g, AccelCal* acc) {
  std::array<Mat3, kMax> nominal{};
  for (int i = 0; i < s.cols.n; ++i)
    nominal[static_cast<std::size_t>(i)] = desc.sensors[static_cast<std::size_t>(i)].C_array_from_sensor;
  if (acc->Begin(s.cols.n, nominal.data(), g) != tn::calib::ArraySelfCalError::kNone)
    return DataError("bad accelerometer mountings in the array description");
  for (const StillPose& p : s.poses) {
    std::array<Vec3, kMax> y{};
    for (std::size_t i = 0; i < static_cast<std::size_t>(s.cols.n); ++i) y[i] = p.a_sum[i] / p.n;
    if (acc->AddPose(y.data()) != tn::calib::ArraySelfCalError::kNone)
      return DataError("still poses: non-finite readings");
  }
  const auto e = acc->Solve(5000, 1e-12);
  if (e == tn::calib::ArraySelfCalError::kSingular)
    return DataError("the still poses do not span three directions (turn the array to more orientations)");
  if (e != tn::calib::ArraySelfCalError::kNone) return DataError("still poses: the accelerometer fit failed");
  return 0;
}

int FitGyros(const SelfOptions& o, const Session& s, const HostArrayDescription& desc, Fits* f) {
  std::array<Mat3, kMax> nominal{};
  std::array<Vec3, kMax> bias0{};
  for (std::size_t i = 0; i < static_cast<std::size_t>(s.cols.n); ++i) {
    nominal[i] = desc.sensors[i].C_array_from_gyro;
    for (const StillPose& p : s.poses) bias0[i] += p.g_sum[i] / p.n / static_cast<double>(s.poses.size());
  }
  if (f->gyr.Begin(s.cols.n, nominal.data(), bias0.data()) != tn::calib::GyroArrayError::kNone)
    return DataError("bad gyro mountings in the array description");
  double change = 1, bias_change = 1;
  for (f->gyro_passes = 0; f->gyro_passes < 100 && (change > 1e-10 || bias_change > 1e-9); ++f->gyro_passes) {
    if (const int rc = Pass(o, [&](const Row& r) { f->gyr.Add(r.g.data(), !r.label.empty()); })) return rc;
    const auto e = f->gyr.EndPass(&change, &bias_change);
    if (e == tn::calib::GyroArrayError::kNoRotation)
      return DataError("the motion does not turn the array about three axes (no rotation to calibrate from)");
    if (e != tn::calib::GyroArrayError::kNone) return DataError("the gyro self-calibration failed");
  }
  return 0;
}

// The calibrated gyros' consensus of one row (array frame, rad/s).
Vec3 GyroConsensus(const Fits& f, const Row& r, int n) {
  Vec3 w = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const auto& rg = f.gyr.result(i);
    w += rg.matrix * (r.g[static_cast<std::size_t>(i)] - rg.bias) / n;
  }
  return w;
}

int FitPositions(const SelfOptions& o, const Session& s, const HostArrayDescription& desc, Fits* f) {
  const int n = s.cols.n;
  std::array<Vec3, kMax> r0{};
  std::array<Mat3, kMax> m{};
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    r0[i] = desc.sensors[i].r_array_m;
    m[i] = f->acc.result(static_cast<int>(i)).matrix;
  }
  if (f->pos.Begin(n, r0.data()) != tn::calib::ArraySelfCalError::kNone)
    return DataError("bad positions in the array description");
  f->pos.SetAccelErrors(m.data(), f->acc.covariance());
  double change = 1;
  for (f->position_passes = 0; f->position_passes < 200 && change > 1e-9; ++f->position_passes) {
    const int rc = Pass(o, [&](const Row& r) {
      if (!r.label.empty()) return;
      std::array<Vec3, kMax> a{};
      for (int i = 0; i < n; ++i) {
        const auto& ra = f->acc.result(i);
        a[static_cast<std::size_t>(i)] = ra.matrix * (r.a[static_cast<std::size_t>(i)] - ra.bias);
      }
      f->pos.Add(a.data(), GyroConsensus(*f, r, n));
    });
    if (rc) return rc;
    const auto e = f->pos.EndPass(&change);
    if (e == tn::calib::ArraySelfCalError::kSingular)
      return DataError("the motion does not determine the positions (turn about three axes)");
    if (e != tn::calib::ArraySelfCalError::kNone) return DataError("the position fit failed");
  }
  return 0;
}

// --accel-motion: the accelerometers' joint fit on the still poses and the motion (positions and gyros held).
int FitAccelMotion(const SelfOptions& o, const Session& s, Fits* f) {
  const int n = s.cols.n;
  std::array<Vec3, kMax> r{};
  for (int i = 0; i < n; ++i) r[static_cast<std::size_t>(i)] = f->pos.result(i).r_array_m;
  double change = 1;
  for (f->accel_motion_passes = 0; f->accel_motion_passes < 20 && change > 1e-10; ++f->accel_motion_passes) {
    f->acc.BeginMotionPass(r.data());
    const int rc = Pass(o, [&](const Row& row) {
      if (row.label.empty()) f->acc.AddMotion(row.a.data(), GyroConsensus(*f, row, n));
    });
    if (rc) return rc;
    if (f->acc.EndMotionPass(&change) != tn::calib::ArraySelfCalError::kNone)
      return DataError("the accelerometers' joint fit on the still poses and the motion failed");
  }
  return 0;
}

using calibrate::Num;
const auto& V = calibrate::Vec;
const auto& M = calibrate::Mat;

// Every block's noise ratio (residual over what the noise alone leaves) and the verdict's reasons.
struct Verdict {
  std::array<double, kMax> acc_ratio{}, gyr_ratio{}, pos_ratio{};
  std::vector<std::string> reasons;
  bool usable = true;
  std::string text() const { return !usable ? "unusable" : reasons.empty() ? "good" : "poor"; }
};

Verdict Judge(const Session& s, const Fits& f, double g) {
  Verdict v;
  const double mean_n = static_cast<double>(s.n_still) / static_cast<double>(s.poses.size());
  const double dof = static_cast<double>(std::max<long>(s.n_still - static_cast<long>(s.poses.size()), 1));
  for (int i = 0; i < s.cols.n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double a_noise = (s.a_sq[k] / dof).cwiseSqrt().maxCoeff(),
                 g_noise = (s.g_sq[k] / dof).cwiseSqrt().maxCoeff();
    const auto& ra = f.acc.result(i);
    v.acc_ratio[k] = ra.residual_rms.maxCoeff() / std::max(a_noise / std::sqrt(mean_n), 1e-12);
    v.gyr_ratio[k] = tn::calib::GyroArrayNoiseRatio(f.gyr.result(i), g_noise, s.cols.n);
    v.pos_ratio[k] = f.pos.result(i).residual_rms_mps2.maxCoeff() / std::max(a_noise, 1e-12);
    const std::string who = "sensor " + std::to_string(i + 1) + ": ";
    if (v.acc_ratio[k] > 3)
      v.reasons.push_back(who + "accelerometer still-pose residual " + Num(ra.residual_rms.maxCoeff()) +
                          " = " + Num(v.acc_ratio[k]) + " x the pose noise (magnitude error " +
                          Num(ra.magnitude_rms_mps2) + " m/s^2)");
    if (ra.magnitude_rms_mps2 > 0.005 * g) v.usable = false;
    if (v.gyr_ratio[k] > 3)
      v.reasons.push_back(who + "gyro residual against the consensus " +
                          Num(f.gyr.result(i).residual_rms.maxCoeff()) + " rad/s = " + Num(v.gyr_ratio[k]) +
                          " x the noise");
    if (v.pos_ratio[k] > 3)
      v.reasons.push_back(who + "motion residual " + Num(f.pos.result(i).residual_rms_mps2.maxCoeff()) +
                          " m/s^2 = " + Num(v.pos_ratio[k]) + " x the noise");
  }
  return v;
}

std::string Json(const Session& s, const Fits& f, const Verdict& v, const SelfOptions& o,
                 const HostArrayDescription& desc) {
  std::string j =
      "{\n  \"sensor\": \"array\",\n  \"method\": \"self-calibration (still poses + motion)\",\n  \"unit\": "
      "\"m/s^2\",\n"
      "  \"n_sensors\": " +
      std::to_string(s.cols.n) + ",\n  \"reference_magnitude\": " + Num(o.g_mps2) +
      ",\n  \"reference_source\": \"" + o.g_source +
      "\",\n  \"n_still_poses\": " + std::to_string(s.poses.size()) +
      ",\n  \"n_still_samples\": " + std::to_string(s.n_still) +
      ",\n  \"n_motion_samples\": " + std::to_string(s.n_motion) +
      ",\n  \"n_saturated_samples\": " + std::to_string(s.n_saturated) +
      ",\n  \"iterations\": {\"still\": " + std::to_string(f.acc.iterations()) +
      ", \"gyro_passes\": " + std::to_string(f.gyro_passes) +
      ", \"position_passes\": " + std::to_string(f.position_passes) +
      ", \"accel_motion_passes\": " + std::to_string(f.accel_motion_passes) +
      "},\n  \"accel_motion\": " + (o.accel_motion ? "true" : "false") + ",\n  \"sensors\": [";
  for (int i = 0; i < s.cols.n; ++i) {
    const auto& r = f.acc.result(i);
    j += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(i + 1) +
         ", \"bias\": " + V(r.bias) + ", \"matrix\": " + M(r.matrix) +
         ", \"residual_rms\": " + V(r.residual_rms) +
         ", \"magnitude_error_rms_mps2\": " + Num(r.magnitude_rms_mps2) +
         (o.accel_motion ? ", \"motion_residual_rms\": " + V(r.motion_residual_rms) : std::string()) +
         ", \"noise_ratio\": " + Num(v.acc_ratio[static_cast<std::size_t>(i)]) +
         ", \"std_errors\": {\"bias\": " + V(r.bias_std) + ", \"matrix\": " + M(r.matrix_std) + "}}";
  }
  j += "\n  ],\n  \"gyros\": [";
  for (int i = 0; i < s.cols.n; ++i) {
    const auto& r = f.gyr.result(i);
    j += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(i + 1) +
         ", \"bias\": " + V(r.bias) + ", \"matrix\": " + M(r.matrix) +
         ", \"residual_rms\": " + V(r.residual_rms) +
         ", \"noise_ratio\": " + Num(v.gyr_ratio[static_cast<std::size_t>(i)]) +
         ", \"std_errors\": {\"bias\": " + V(r.bias_std) + ", \"T\": " + M(r.t_std) + "}}";
  }
  j += "\n  ],\n  \"positions\": [";
  for (int i = 0; i < s.cols.n; ++i) {
    const auto& r = f.pos.result(i);
    j += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(i + 1) +
         ", \"position_m\": " + V(r.r_array_m) +
         ", \"nominal_m\": " + V(desc.sensors[static_cast<std::size_t>(i)].r_array_m) +
         ", \"std_m\": " + V(r.r_std_m) + ", \"residual_rms_mps2\": " + V(r.residual_rms_mps2) +
         ", \"noise_ratio\": " + Num(v.pos_ratio[static_cast<std::size_t>(i)]) + "}";
  }
  j += "\n  ],\n  \"verdict\": {\"usable\": " + std::string(v.usable ? "true" : "false") + ", \"text\": \"" +
       v.text() + "\", \"reasons\": [";
  for (std::size_t i = 0; i < v.reasons.size(); ++i) j += (i ? ", \"" : "\"") + v.reasons[i] + "\"";
  return j + "]}\n}\n";
}

std::string Text(const Session& s, const Fits& f, const Verdict& v) {
  char b[512];
  std::snprintf(b, sizeof b,
                "tnav calibrate array --self: %d sensors, %zu still poses (%ld samples), %ld motion samples "
                "(%ld saturated, left out)\n",
                s.cols.n, s.poses.size(), s.n_still, s.n_motion, s.n_saturated);
  std::string t = b;
  for (int i = 0; i < s.cols.n; ++i) {
    const auto& a = f.acc.result(i);
    const auto& g = f.gyr.result(i);
    const auto& p = f.pos.result(i);
    t += "sensor " + std::to_string(i + 1) + ":\n  accel bias " + V(a.bias) + " +- " + V(a.bias_std) +
         "\n  accel matrix " + M(a.matrix) + "\n  accel magnitude error rms " + Num(a.magnitude_rms_mps2) +
         " m/s^2, residual " + Num(v.acc_ratio[static_cast<std::size_t>(i)]) + " x the noise\n  gyro bias " +
         V(g.bias) + " +- " + V(g.bias_std) + "\n  gyro matrix " + M(g.matrix) + "\n  gyro residual " +
         Num(v.gyr_ratio[static_cast<std::size_t>(i)]) + " x the noise\n  position " + V(p.r_array_m) +
         " +- " + V(p.r_std_m) + " m, residual " + Num(v.pos_ratio[static_cast<std::size_t>(i)]) +
         " x the noise\n";
  }
  t += "verdict            " + v.text() + "\n";
  for (const auto& r : v.reasons) t += "  - " + r + "\n";
  return t;
}

}  // namespace

int RunCalibrateArraySelf(const SelfOptions& o, const HostArrayDescription& desc) {
  auto s = std::make_unique<Session>();
  if (const int rc = ReadStill(o, s.get())) return rc;
  if (static_cast<int>(desc.sensors.size()) != s->cols.n)
    return DataError("positions file has " + std::to_string(desc.sensors.size()) + " sensors, input has " +
                     std::to_string(s->cols.n));
  auto f = std::make_unique<Fits>();
  if (const int rc = FitAccel(*s, desc, o.g_mps2, &f->acc)) return rc;
  if (const int rc = FitGyros(o, *s, desc, f.get())) return rc;
  if (const int rc = FitPositions(o, *s, desc, f.get())) return rc;
  if (o.accel_motion) {  // then the positions again, on the jointly fitted accelerometers
    if (const int rc = FitAccelMotion(o, *s, f.get())) return rc;
    if (const int rc = FitPositions(o, *s, desc, f.get())) return rc;
  }
  const Verdict v = Judge(*s, *f, o.g_mps2);
  const std::string out = o.json ? Json(*s, *f, v, o, desc) : Text(*s, *f, v);
  if (std::fputs(out.c_str(), stdout) < 0 || std::fflush(stdout) != 0)
    return DataError("cannot write the report");
  return v.usable ? 0 : 1;
}

}  // namespace tn::host::tools
