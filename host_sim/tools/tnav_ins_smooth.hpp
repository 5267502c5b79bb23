// tnav ins --smooth: the forward filter's rows and smoother nodes kept in scratch files, the backward
// Rauch-Tung-Striebel pass over the nodes (math/ins/ins_smoother.hpp), then the rows corrected in time order
// (docs/estimator.md, "Smoother"). Memory does not grow with the file's length: two nodes and one row at a
// time; the scratch files (in $TMPDIR, else /tmp; unlinked as soon as they are open, so nothing is left
// behind even after a crash) take about 6.7 kB per node (12.4 kB with --scale-factors) and 304 bytes per IMU
// sample.
#pragma once

#include <stdlib.h>  // mkstemp
#include <unistd.h>  // unlink, close

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "math/geodesy.hpp"
#include "math/ins/ins_smoother.hpp"
#include "math/rotation.hpp"

namespace tn::host::tools {

/// One output row of tnav ins (FILE.nav, .std, .err), in double whatever the filter's precision.
struct InsRow {
  double t_s = 0;
  uint64_t t_us = 0;
  bool aligned = false;
  bool pos_ok = false;
  double lat_rad = 0, lon_rad = 0, h_m = 0;
  double vel_ned_mps[3] = {};
  double q_wxyz[4] = {1, 0, 0, 0};
  double euler_rad[3] = {};  // roll pitch yaw
  double pos_std_m[3] = {}, vel_std_mps[3] = {}, att_std_rad[3] = {};
  double gyro_bias_radps[3] = {}, accel_bias_mps2[3] = {}, baro_bias_m = 0;
  double gyro_scale[3] = {}, accel_scale[3] = {};
  double wind_ne_mps[2] = {}, airspeed_scale = 0;  // --airspeed (S = kNumStatesAir)
};

/// The error state's correction (ins_filter.hpp conventions) applied to a row: position (NED metres at the
/// row), velocity, attitude (q = exp(phi) q), biases, scale factors (S = 22), and the smoothed 1-sigma.
template <int S>
void ApplySmoothed(const Eigen::Matrix<double, S, 1>& dx, const Eigen::Matrix<double, S, 1>& var, InsRow* r) {
  using tn::math::Vec3;
  const double sl = std::sin(r->lat_rad);
  const double rm = tn::math::MeridianRadiusFromSin_m<double>(sl) + r->h_m;
  const double rn = tn::math::PrimeVerticalRadiusFromSin_m<double>(sl) + r->h_m;
  r->lat_rad += dx(0) / rm;
  r->lon_rad += dx(1) / (rn * std::cos(r->lat_rad));
  r->h_m -= dx(2);
  for (int k = 0; k < 3; ++k) r->vel_ned_mps[k] += dx(3 + k);
  const tn::math::Quat<double> q0(r->q_wxyz[0], r->q_wxyz[1], r->q_wxyz[2], r->q_wxyz[3]);
  const tn::math::Quat<double> q =
      (tn::math::QuatFromRotationVector<double>(Vec3<double>(dx(6), dx(7), dx(8))) * q0).normalized();
  r->q_wxyz[0] = q.w();
  r->q_wxyz[1] = q.x();
  r->q_wxyz[2] = q.y();
  r->q_wxyz[3] = q.z();
  const tn::math::Euler<double> e = tn::math::EulerFromQuat<double>(q);
  r->euler_rad[0] = e.roll_rad;
  r->euler_rad[1] = e.pitch_rad;
  r->euler_rad[2] = e.yaw_rad;
  for (int k = 0; k < 3; ++k) {
    r->gyro_bias_radps[k] += dx(9 + k);
    r->accel_bias_mps2[k] += dx(12 + k);
    r->pos_std_m[k] = std::sqrt(std::fmax(var(k), 0.0));
    r->vel_std_mps[k] = std::sqrt(std::fmax(var(3 + k), 0.0));
    r->att_std_rad[k] = std::sqrt(std::fmax(var(6 + k), 0.0));
  }
  r->baro_bias_m += dx(15);
  if constexpr (S > 16) {
    for (int k = 0; k < 3; ++k) {
      r->gyro_scale[k] += dx(16 + k);
      r->accel_scale[k] += dx(19 + k);
    }
  }
}

/// A scratch file of fixed-size records (trivially copyable): appended, then written and read by index.
template <typename Rec>
class RecordFile {
 public:
  RecordFile() = default;
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;
  ~RecordFile() {
    if (f_ != nullptr) std::fclose(f_);
  }
  /// A new file in `dir`, already unlinked (std::tmpfile would ignore TMPDIR on glibc).
  bool Open(const std::string& dir) {
    std::string path = dir + "/tnav-smooth-XXXXXX";
    const int fd = mkstemp(&path[0]);
    if (fd < 0) return false;
    unlink(path.c_str());
    f_ = fdopen(fd, "w+b");
    if (f_ == nullptr) close(fd);
    return f_ != nullptr;
  }
  /// At the end; only before the first Write or Read (no seek: appending streams through the stdio buffer).
  bool Append(const Rec& r) {
    if (f_ == nullptr || std::fwrite(&r, sizeof(Rec), 1, f_) != 1) return false;
    ++count_;
    return true;
  }
  bool Write(uint64_t i, const Rec& r) {
    if (f_ == nullptr || std::fseek(f_, static_cast<long>(i * sizeof(Rec)), SEEK_SET) != 0) return false;
    if (std::fwrite(&r, sizeof(Rec), 1, f_) != 1) return false;
    if (i >= count_) count_ = i + 1;
    return true;
  }
  bool Read(uint64_t i, Rec* r) {
    if (f_ == nullptr || i >= count_ || std::fseek(f_, static_cast<long>(i * sizeof(Rec)), SEEK_SET) != 0)
      return false;
    return std::fread(r, sizeof(Rec), 1, f_) == 1;
  }
  bool Rewind() { return f_ != nullptr && std::fseek(f_, 0, SEEK_SET) == 0; }
  bool ReadNext(Rec* r) { return f_ != nullptr && std::fread(r, sizeof(Rec), 1, f_) == 1; }
  uint64_t count() const { return count_; }

 private:
  std::FILE* f_ = nullptr;
  uint64_t count_ = 0;
};

/// The smoothing run: attach tap() to the filter (InsFilter::SetSmootherTap), AddRow every forward row, then
/// Finish writes the corrected rows through `write` in time order.
template <int S>
class InsSmoothing {
 public:
  using Node = tn::math::ins::SmootherNode<double, S>;
  using Smoothed = tn::math::ins::SmoothedNode<double, S>;
  using Point = tn::math::ins::SmoothedPoint<double, S>;

  bool Open(std::string* err) {
    const char* env = std::getenv("TMPDIR");
    const std::string dir = env != nullptr && *env != '\0' ? env : "/tmp";
    if (!nodes_.Open(dir) || !rows_.Open(dir) || !smoothed_.Open(dir)) {
      *err = "--smooth: cannot create a scratch file in '" + dir + "' (set TMPDIR to a writable directory)";
      return false;
    }
    tap_.sink = &InsSmoothing::Sink;
    tap_.ctx = this;
    return true;
  }
  tn::math::ins::SmootherTap<double, S>* tap() { return &tap_; }
  bool AddRow(const InsRow& r) {
    return rows_.Append(r) || Fail("--smooth: cannot write the scratch file (disk full?)");
  }
  uint64_t nodes() const { return nodes_.count(); }
  uint64_t cuts() const { return cuts_; }
  const std::string& error() const { return err_; }

  /// Backward pass, then the rows in order through write(const InsRow&). False (error()) on a scratch I/O
  /// error.
  template <typename Write>
  bool Finish(Write&& write) {
    if (!err_.empty()) return false;
    const uint64_t n = nodes_.count();
    if (n > 0) {
      Node next, cur;
      Smoothed s_next;
      if (!nodes_.Read(n - 1, &next)) return Fail("--smooth: cannot read the scratch file");
      s_next = tn::math::ins::RtsEnd(next);
      if (!smoothed_.Write(n - 1, tn::math::ins::PointOf(s_next)))
        return Fail("--smooth: cannot write the scratch file");
      for (uint64_t i = n - 1; i-- > 0;) {
        if (!nodes_.Read(i, &cur)) return Fail("--smooth: cannot read the scratch file");
        Smoothed s_cur;
        if (!tn::math::ins::RtsStep(cur, next, s_next, &s_cur)) ++cuts_;
        if (!smoothed_.Write(i, tn::math::ins::PointOf(s_cur)))
          return Fail("--smooth: cannot write the scratch file");
        next = cur;
        s_next = s_cur;
      }
    }
    // Rows in time order, each corrected between the smoothed nodes around it.
    Point a, b;
    bool have_a = false, have_b = false;
    if (!smoothed_.Rewind() || !rows_.Rewind()) return Fail("--smooth: cannot read the scratch file");
    uint64_t loaded = 0;
    bool read_error = false;
    auto load = [&](Point* dst) {
      if (loaded == n) return false;
      if (!smoothed_.ReadNext(dst)) {
        read_error = true;
        return false;
      }
      ++loaded;
      return true;
    };
    have_b = load(&b);
    InsRow r;
    for (uint64_t k = 0; k < rows_.count(); ++k) {
      if (!rows_.ReadNext(&r)) return Fail("--smooth: cannot read the scratch file");
      while (have_b && b.t_us <= r.t_us) {
        a = b;
        have_a = true;
        have_b = load(&b);
      }
      if (r.aligned && have_a) {
        ApplySmoothed<S>(tn::math::ins::CorrectionAt(r.t_us, a, have_b ? &b : nullptr),
                         tn::math::ins::VarianceAt(r.t_us, a, have_b ? &b : nullptr), &r);
      }
      write(r);
    }
    return !read_error || Fail("--smooth: cannot read the scratch file");
  }

 private:
  static void Sink(void* ctx, const Node& node) {
    auto* self = static_cast<InsSmoothing*>(ctx);
    if (!self->nodes_.Append(node)) self->Fail("--smooth: cannot write the scratch file (disk full?)");
  }
  bool Fail(const char* m) {
    if (err_.empty()) err_ = m;
    return false;
  }

  tn::math::ins::SmootherTap<double, S> tap_;
  RecordFile<Node> nodes_;
  RecordFile<InsRow> rows_;
  RecordFile<Point> smoothed_;
  uint64_t cuts_ = 0;
  std::string err_;
};

}  // namespace tn::host::tools
