// Calibration poses: averaged raw readings of one still (or uniformly rotating) attitude, in bounded storage.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Maximum number of poses one calibration session holds (static storage, compile-time). 256 covers the
/// original procedure's 96 poses with room for repeats; each pose costs sizeof(Pose<float>) = 52 bytes, so a
/// full set is 13 KB of the STM32F405's 192 KB RAM.
inline constexpr int kMaxPoses = 256;

/// One averaged pose of a 3-axis sensor.
template <typename S>
struct Pose {
  Vec3<S> raw = Vec3<S>::Zero();  ///< mean raw reading, raw units
  Vec3<S> ref_dir =
      Vec3<S>::Zero();     ///< known unit direction of the reference vector, body frame (if has_ref_dir)
  S ref_magnitude = S(1);  ///< magnitude the calibrated vector must have: m/s^2, nT or rad/s (>= 0;
                           ///< 0 for a still gyro pose, whose reference vector is then zero)
  S temp_c = S(0);         ///< mean sensor temperature, degC (if has_temp)
  S raw_std = S(0);        ///< RMS over axes of the per-axis sample standard deviation, raw units
  /// Direction-binned poses (calib/direction_bins.hpp): mean squared distance of the cell's samples from
  /// their mean less the noise, raw units^2, spread across the field direction; the fit adds its share to the
  /// magnitude (averaging points of a curved surface lands inside it). 0 for ordinary poses.
  S spread2 = S(0);
  std::uint32_t n_samples = 1;     ///< samples averaged into this pose
  std::uint32_t first_sample = 0;  ///< index of the first stream sample in this pose (stream input)
  std::uint32_t last_sample = 0;   ///< index of the last stream sample in this pose (stream input)
  bool has_ref_dir = false;
  bool has_temp = false;
};

/// What the fitter reads poses from: a count and sequential access by index. The fitter visits poses in
/// index order in each pass (0, 1, ..., count() - 1, then again from 0), so a source may stream them (the
/// host tool re-reads a file of single samples each pass: any number of poses in bounded memory); PoseSet
/// holds them in memory. at(k) stays valid until the next at() call.
template <typename S>
class PoseSource {
 public:
  virtual int count() const = 0;
  virtual const Pose<S>& at(int k) const = 0;

 protected:
  ~PoseSource() = default;
};

/// A bounded, fixed-capacity list of poses (no heap). Add() refuses when full instead of growing.
template <typename S, int N = kMaxPoses>
class PoseSet final : public PoseSource<S> {
 public:
  static constexpr int kCapacity = N;

  /// Appends a pose; returns false (and changes nothing) when the set already holds N poses.
  [[nodiscard]] bool Add(const Pose<S>& p) {
    if (size_ >= N) return false;
    poses_[static_cast<std::size_t>(size_++)] = p;
    return true;
  }
  void Clear() { size_ = 0; }
  int size() const { return size_; }
  const Pose<S>& operator[](int i) const { return poses_[static_cast<std::size_t>(i)]; }
  Pose<S>& operator[](int i) { return poses_[static_cast<std::size_t>(i)]; }
  int count() const override { return size_; }
  const Pose<S>& at(int k) const override { return poses_[static_cast<std::size_t>(k)]; }
  /// Removes the poses for which keep(pose) is false, keeping the order of the rest.
  template <typename Keep>
  void Compact(Keep keep) {
    int w = 0;
    for (int r = 0; r < size_; ++r) {
      if (keep(poses_[static_cast<std::size_t>(r)]))
        poses_[static_cast<std::size_t>(w++)] = poses_[static_cast<std::size_t>(r)];
    }
    size_ = w;
  }
  /// Sets the number of poses (0..N); poses beyond the old size keep their stored values.
  void Resize(int n) { size_ = n < 0 ? 0 : (n > N ? N : n); }

 private:
  std::array<Pose<S>, static_cast<std::size_t>(N)> poses_{};
  int size_ = 0;
};

}  // namespace tn::calib
