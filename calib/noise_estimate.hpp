// Sensor noise from the samples themselves, in bounded memory: the second difference of consecutive samples,
// d_k = x_k - 2 x_(k-1) + x_(k-2), removes a constant and a linearly changing reading (a unit turned slowly
// between samples), so for white noise of standard deviation sigma per axis, Var(d) = 6 sigma^2. The median
// of |d| over all axes (robust against a few jumps: a magnet passing by, a bump) gives sigma = 1.4826 median
// / sqrt(6). Motion faster than the sample rate resolves adds to d: the estimate is then an upper bound on
// the noise. The median comes from a logarithmic histogram (kPerOctave bins per factor two, linear
// interpolation inside a bin: about 1% resolution), so memory does not grow with the number of samples.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Bounded quantiles of positive values: kOctaves octaves from `lo`, kPerOctave bins each; values below lo
/// (zero included) count in an underflow bin taken as 0, values above the range in the top bin.
template <typename S, int kOctaves, int kPerOctave = 8>
class LogHistogram {
 public:
  static constexpr int kBins = kOctaves * kPerOctave;
  explicit LogHistogram(S lo = S(1)) : lo_(lo) {}

  void Add(S v) {
    if (!std::isfinite(v)) return;
    ++total_;
    if (!(v >= lo_)) {
      ++under_;
      return;
    }
    int b = static_cast<int>(std::floor(std::log2(v / lo_) * static_cast<S>(kPerOctave)));
    if (b >= kBins) b = kBins - 1;
    if (b < 0) b = 0;
    ++bins_[static_cast<std::size_t>(b)];
  }
  std::uint32_t count() const { return total_; }
  /// The q-quantile (0..1), interpolated inside its bin; 0 when empty.
  S Quantile(S q) const {
    if (total_ == 0) return S(0);
    const S target = q * static_cast<S>(total_);
    S below = static_cast<S>(under_);
    if (target <= below) return S(0);
    for (int b = 0; b < kBins; ++b) {
      const S c = static_cast<S>(bins_[static_cast<std::size_t>(b)]);
      if (below + c >= target && c > S(0)) {
        const S f = (target - below) / c;
        const S e0 = static_cast<S>(b) / static_cast<S>(kPerOctave);
        return lo_ * std::exp2(e0 + f / static_cast<S>(kPerOctave));
      }
      below += c;
    }
    return lo_ * std::exp2(static_cast<S>(kOctaves));
  }

 private:
  S lo_;
  std::array<std::uint32_t, static_cast<std::size_t>(kBins)> bins_{};
  std::uint32_t under_ = 0;
  std::uint32_t total_ = 0;
};

/// Per-axis noise standard deviation of a 3-axis stream (raw units), from second differences (file comment).
template <typename S, int kOctaves = 64, int kPerOctave = 8>
class NoiseEstimator {
 public:
  /// `lo`: the smallest |second difference| resolved (raw units); with the default 64 octaves the range is
  /// lo .. 1.8e19 lo.
  explicit NoiseEstimator(S lo = S(1e-9)) : hist_(lo) {}

  /// Adds the next sample in time order. Non-finite samples restart the differences.
  void Add(const Vec3<S>& x) {
    if (!x.allFinite()) {
      n_ = 0;
      return;
    }
    if (n_ >= 2) {
      const Vec3<S> d = x - S(2) * x1_ + x2_;
      for (int i = 0; i < 3; ++i) hist_.Add(std::abs(d(i)));
    }
    x2_ = x1_;
    x1_ = x;
    if (n_ < 2) ++n_;
  }
  /// Restarts the differences (a gap in the stream) without forgetting what was counted.
  void Break() { n_ = 0; }
  std::uint32_t differences() const { return hist_.count() / 3u; }
  /// sigma per axis, raw units (0 with fewer than 8 differences).
  S Sigma() const {
    if (differences() < 8) return S(0);
    return S(1.4826) * hist_.Quantile(S(0.5)) / std::sqrt(S(6));
  }

 private:
  LogHistogram<S, kOctaves, kPerOctave> hist_;
  Vec3<S> x1_ = Vec3<S>::Zero();
  Vec3<S> x2_ = Vec3<S>::Zero();
  int n_ = 0;
};

}  // namespace tn::calib
