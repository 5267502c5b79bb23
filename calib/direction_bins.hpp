// Direction binning on the sphere: reduces any number of samples of a 3-axis field sensor turned through many
// orientations (a hand-rotated magnetometer) to at most N poses that keep the coverage, as a bounded stream.
//
// Cells: a cube projected on the sphere (equal-angle), 6 faces of k x k cells, 6 k^2 <= max cells (k = 6: 216
// cells for 256). A sample goes to the cell of its direction from the current centre estimate (a running
// least-squares sphere through the samples, |x|^2 = 2 c.x + d, refreshed every 8 samples; the midpoint of the
// per-axis minimum and maximum until the sphere is determined; or a centre fixed by the caller); each cell
// keeps the running mean and the scatter (Welford) of its samples in the pose storage itself. A sample
// further than two cell widths from its cell's mean restarts the cell (the centre estimate moved since the
// cell was filled). Finish() turns each filled cell into one pose: its mean, with Pose::spread2 (mean squared
// distance of its samples from the mean, less the noise 3 sigma^2), which the fit adds to the magnitude so
// that averaging points of a curved surface does not pull the pose inside it; empty cells are dropped.
// Coverage (cells with data, per cube face) is available at any time, for the live feedback of SELF_CALIBRATE
// MAG and the host report.
#pragma once

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "calib/pose.hpp"

namespace tn::calib {

/// The cube faces, in the order of DirectionBinner::face_covered(): +X, -X, +Y, -Y, +Z, -Z.
inline const char* FaceName(int f) {
  static constexpr const char* kNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return f >= 0 && f < 6 ? kNames[f] : "?";
}

template <typename S, int N = kMaxPoses>
class DirectionBinner {
 public:
  /// Cells per face edge for at most max_cells cells (and at most N): floor(sqrt(max_cells / 6)), >= 2.
  static int EdgeFor(int max_cells) {
    const int m = max_cells < N ? max_cells : N;
    int k = 2;
    while (6 * (k + 1) * (k + 1) <= m) ++k;
    return k;
  }

  /// Starts binning into *out (cleared; it holds one pose per cell until Finish()). max_cells >= 24 and <= N.
  /// Returns false (nothing changed) for a bad max_cells or a null set.
  [[nodiscard]] bool Begin(PoseSet<S, N>* out, int max_cells) {
    if (out == nullptr || max_cells < 24 || max_cells > N) return false;
    out_ = out;
    k_ = EdgeFor(max_cells);
    cells_ = 6 * k_ * k_;
    out_->Resize(cells_);
    for (int c = 0; c < cells_; ++c) {
      Pose<S>& p = (*out_)[c];
      p = Pose<S>{};
      p.n_samples = 0;
    }
    lo_ = Vec3<S>::Constant(std::numeric_limits<S>::max());
    hi_ = -lo_;
    fixed_centre_ = false;
    sphere_ok_ = false;
    ata_.setZero();
    atb_.setZero();
    covered_ = 0;
    face_cov_ = {};
    samples_ = 0;
    restarts_ = 0;
    rejected_ = 0;
    return true;
  }
  /// Bins around a known centre (e.g. from a first pass over a file) instead of the running estimate.
  void SetCentre(const Vec3<S>& c) {
    centre_ = c;
    fixed_centre_ = true;
  }

  /// Adds one sample (raw units). Non-finite samples are counted in rejected() and ignored.
  void Add(const Vec3<S>& x) {
    if (out_ == nullptr) return;
    if (!x.allFinite()) {
      ++rejected_;
      return;
    }
    const std::uint32_t index = samples_++;
    lo_ = lo_.cwiseMin(x);
    hi_ = hi_.cwiseMax(x);
    AddToSphere(x);
    const Vec3<S> c = Centre();
    const Vec3<S> d = x - c;
    const S dn = d.norm();
    const S radius = Radius();
    if (!(dn > S(0)) || !(radius > S(0))) return;
    const int cell = CellOf(d);
    Pose<S>& p = (*out_)[cell];
    const S width = radius * S(1.5707963) / static_cast<S>(k_);  // one cell's edge on the sphere
    if (p.n_samples > 0 && (x - p.raw).norm() > S(2) * width) {
      p.n_samples = 0;  // the centre moved since this cell was filled: start it again
      ++restarts_;
    }
    if (p.n_samples == 0) {
      p.raw = x;
      p.raw_std = S(0);  // holds the Welford sum of squares until Finish()
      p.first_sample = index;
      p.n_samples = 1;
      if (!p.has_temp) {  // has_temp marks "ever covered" until Finish()
        p.has_temp = true;
        ++covered_;
        ++face_cov_[static_cast<std::size_t>(cell / (k_ * k_))];
      }
    } else {
      ++p.n_samples;
      const Vec3<S> delta = x - p.raw;
      p.raw += delta / static_cast<S>(p.n_samples);
      p.raw_std += delta.dot(x - p.raw);
    }
    p.last_sample = index;
  }

  /// Turns the filled cells into poses (file comment) and drops the empty ones. noise_raw: per-axis noise
  /// sigma in raw units (0: unknown). Returns the number of poses.
  int Finish(S noise_raw) {
    if (out_ == nullptr) return 0;
    const S noise2 = S(3) * noise_raw * noise_raw;
    for (int k = 0; k < cells_; ++k) {
      Pose<S>& p = (*out_)[k];
      p.has_temp = false;
      if (p.n_samples == 0) continue;
      const S s2 = p.raw_std / static_cast<S>(p.n_samples) - noise2;
      p.spread2 = s2 > S(0) ? s2 : S(0);
      p.raw_std = S(0);  // the cell's scatter is motion across the cell, not noise
    }
    out_->Compact([](const Pose<S>& p) { return p.n_samples > 0; });
    const int n = out_->size();
    out_ = nullptr;
    return n;
  }

  int cells() const { return cells_; }
  int edge() const { return k_; }
  int covered() const { return covered_; }  ///< cells that received data
  S covered_fraction() const { return cells_ > 0 ? static_cast<S>(covered_) / static_cast<S>(cells_) : S(0); }
  /// Cells with data on cube face f (FaceName(f)), of edge()^2.
  int face_covered(int f) const { return f >= 0 && f < 6 ? face_cov_[static_cast<std::size_t>(f)] : 0; }
  std::uint32_t samples() const { return samples_; }
  std::uint32_t restarts() const { return restarts_; }
  std::uint32_t rejected() const { return rejected_; }
  Vec3<S> Centre() const {
    if (fixed_centre_ || sphere_ok_) return centre_;
    return (lo_ + hi_) / S(2);
  }

  /// The cell of direction d (any length > 0): face * k^2 + row * k + column.
  int CellOf(const Vec3<S>& d) const {
    const Vec3<S> a = d.cwiseAbs();
    int axis = 0;
    if (a(1) > a(axis)) axis = 1;
    if (a(2) > a(axis)) axis = 2;
    const int face = 2 * axis + (d(axis) < S(0) ? 1 : 0);
    const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
    auto index = [&](S u) {
      const S t = std::atan(u / a(axis)) / S(1.5707963) + S(0.5);  // equal angle, 0..1
      int i = static_cast<int>(t * static_cast<S>(k_));
      return i < 0 ? 0 : (i >= k_ ? k_ - 1 : i);
    };
    return face * k_ * k_ + index(d(ia)) * k_ + index(d(ib));
  }

 private:
  // Sphere |x|^2 = 2 c.x + d by linear least squares on x - x0 (x0 the first sample). Double: the sums of
  // fourth powers of readings need more than float's 7 digits (about 30 flops per sample; 50 Hz on the unit).
  void AddToSphere(const Vec3<S>& x) {
    if (fixed_centre_) return;
    if (samples_ == 1) x0_ = x.template cast<double>();
    const Eigen::Vector3d v = x.template cast<double>() - x0_;
    Eigen::Vector4d row(v.x(), v.y(), v.z(), 1.0);
    ata_.noalias() += row * row.transpose();
    atb_ += row * v.squaredNorm();
    if (samples_ < 10 || samples_ % 8 != 0) return;
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(ata_);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.rcond() > 1e-12)) return;
    const Eigen::Vector4d sol = ldlt.solve(atb_);
    const Eigen::Vector3d c = sol.head<3>() / 2.0;
    const double r2 = sol(3) + c.squaredNorm();
    if (!sol.allFinite() || !(r2 > 0.0)) return;
    centre_ = (x0_ + c).template cast<S>();
    sphere_ok_ = true;
  }
  S Radius() const {
    if (samples_ < 2) return S(0);
    return (hi_ - lo_).mean() / S(2);
  }

  PoseSet<S, N>* out_ = nullptr;
  int k_ = 6;
  int cells_ = 0;
  Vec3<S> lo_ = Vec3<S>::Zero();
  Vec3<S> hi_ = Vec3<S>::Zero();
  Vec3<S> centre_ = Vec3<S>::Zero();
  bool fixed_centre_ = false;
  bool sphere_ok_ = false;
  Eigen::Vector3d x0_ = Eigen::Vector3d::Zero();
  Eigen::Matrix4d ata_ = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb_ = Eigen::Vector4d::Zero();
  int covered_ = 0;
  std::array<int, 6> face_cov_{};
  std::uint32_t samples_ = 0;
  std::uint32_t restarts_ = 0;
  std::uint32_t rejected_ = 0;
};

}  // namespace tn::calib
