// Steady-pose detection: finds still intervals in a continuous 3-axis stream (windowed variance under a
// threshold) and averages each into a Pose with its mean temperature. Pure and bounded: samples arrive one at
// a time through Add(); poses go into a fixed-capacity PoseSet.
#pragma once

#include <cmath>
#include <cstdint>

#include "calib/pose.hpp"

namespace tn::calib {

template <typename S>
struct StillParams {
  int window_samples = 50;  ///< samples per variance window (e.g. 0.25 s at 200 Hz)
  S max_std_raw = S(10);    ///< a window is still when every axis' sample std is below this, raw units
  int min_windows = 4;      ///< consecutive still windows needed to form a pose
  int trim_windows = 1;  ///< still windows dropped at each end of an interval (settling), 0..kMaxTrimWindows
  S max_temp_dev_c = S(1);  ///< pose temperature further than this from the session mean -> warning
  /// Two consecutive still windows whose means differ by more than this on any axis are different poses (a
  /// step that falls on a window boundary leaves both windows still); <= 0: max_std_raw.
  S max_step_raw = S(0);
};

/// Most still windows trimmed at an interval's end (the detector delays this many windows).
inline constexpr int kMaxTrimWindows = 4;

/// Streams samples in, emits averaged still poses. One detector for the host tool (tnav calibrate's stream
/// input, thresholds from the data) and the unit (SELF_CALIBRATE, fixed thresholds). Memory: one window, a
/// delay line of trim_windows windows and one interval accumulator, whatever the interval's length.
template <typename S, int N = kMaxPoses>
class StillDetector {
 public:
  explicit StillDetector(const StillParams<S>& p) : p_(p) {
    if (p_.trim_windows < 0) p_.trim_windows = 0;
    if (p_.trim_windows > kMaxTrimWindows) p_.trim_windows = kMaxTrimWindows;
  }

  /// Adds one sample (raw units, degC; temp ignored when !has_temp). Non-finite samples end the current
  /// interval and are counted in rejected(). Returns false only when a pose was found but the set was full.
  [[nodiscard]] bool Add(const Vec3<S>& raw, S temp_c, bool has_temp) {
    if (!std::isfinite(raw.x()) || !std::isfinite(raw.y()) || !std::isfinite(raw.z()) ||
        (has_temp && !std::isfinite(temp_c))) {
      ++rejected_;
      ResetWindow();
      const bool ok = CloseInterval();
      ++index_;
      return ok;
    }
    if (win_n_ == 0) {
      win_first_ = index_;
      win_ref_ = raw;  // shift for numerically safe variance in float
    }
    const Vec3<S> d = raw - win_ref_;
    win_sum_ += d;
    win_sq_ += d.cwiseProduct(d);
    win_t_ += has_temp ? temp_c : S(0);
    win_has_temp_ = has_temp;
    ++win_n_;
    ++index_;
    if (win_n_ < p_.window_samples) return true;
    const S n = static_cast<S>(win_n_);
    const Vec3<S> mean_d = win_sum_ / n;
    const Vec3<S> var = (win_sq_ / n - mean_d.cwiseProduct(mean_d)) * (n / (n - S(1)));
    const bool still = var.maxCoeff() < p_.max_std_raw * p_.max_std_raw;
    bool ok = true;
    if (still) {
      Window w;
      w.mean = win_ref_ + mean_d;
      w.var = var.mean();
      w.temp = win_t_ / n;
      w.first = win_first_;
      w.last = index_ - 1;
      const S step = p_.max_step_raw > S(0) ? p_.max_step_raw : p_.max_std_raw;
      if (int_windows_ > 0 && (w.mean - prev_mean_).cwiseAbs().maxCoeff() > step) ok = CloseInterval();
      prev_mean_ = w.mean;
      AddWindow(w, win_has_temp_);
    } else {
      ok = CloseInterval();
    }
    ResetWindow();
    return ok;
  }

  /// Ends the stream: closes the last interval and marks poses far from the session's mean temperature.
  [[nodiscard]] bool Finish() {
    const bool ok = CloseInterval();
    S t_sum = S(0);
    int n_t = 0;
    for (int k = 0; k < poses_.size(); ++k) {
      if (poses_[k].has_temp) {
        t_sum += poses_[k].temp_c;
        ++n_t;
      }
    }
    if (n_t > 0) {
      mean_temp_c_ = t_sum / static_cast<S>(n_t);
      for (int k = 0; k < poses_.size(); ++k) {
        if (poses_[k].has_temp && std::abs(poses_[k].temp_c - mean_temp_c_) > p_.max_temp_dev_c)
          ++temp_warnings_;
      }
    }
    return ok;
  }

  const PoseSet<S, N>& poses() const { return poses_; }
  PoseSet<S, N>& poses() { return poses_; }
  int temperature_warnings() const { return temp_warnings_; }  ///< poses > max_temp_dev_c from the mean
  S mean_temp_c() const { return mean_temp_c_; }
  std::uint32_t rejected() const { return rejected_; }
  const StillParams<S>& params() const { return p_; }

 private:
  struct Window {
    Vec3<S> mean = Vec3<S>::Zero();
    S var = S(0);
    S temp = S(0);
    std::uint32_t first = 0;
    std::uint32_t last = 0;
  };
  void ResetWindow() {
    win_n_ = 0;
    win_sum_.setZero();
    win_sq_.setZero();
    win_t_ = S(0);
  }
  // The first trim_windows windows of an interval are dropped; later ones pass a delay line of trim_windows
  // windows before they are accumulated, so the last trim_windows are still in the line (dropped) at close.
  void AddWindow(const Window& w, bool has_temp) {
    ++int_windows_;
    int_has_temp_ = has_temp;
    if (int_windows_ <= p_.trim_windows) return;
    if (p_.trim_windows == 0) {
      Accumulate(w);
      return;
    }
    if (delay_n_ == p_.trim_windows) {
      Accumulate(delay_[delay_head_]);
      delay_[delay_head_] = w;
      delay_head_ = (delay_head_ + 1) % p_.trim_windows;
    } else {
      delay_[(delay_head_ + delay_n_) % p_.trim_windows] = w;
      ++delay_n_;
    }
  }
  void Accumulate(const Window& w) {
    if (acc_n_ == 0) {
      acc_ref_ = w.mean;
      acc_first_ = w.first;
    }
    acc_sum_ += w.mean - acc_ref_;
    acc_var_ += w.var;
    acc_t_ += w.temp;
    acc_last_ = w.last;
    ++acc_n_;
  }
  bool CloseInterval() {
    const int n_w = int_windows_;
    const int kept = acc_n_;
    const Vec3<S> sum = acc_sum_;
    const S var = acc_var_, t = acc_t_;
    const Vec3<S> ref = acc_ref_;
    const std::uint32_t first = acc_first_, last = acc_last_;
    int_windows_ = 0;
    delay_n_ = 0;
    delay_head_ = 0;
    acc_n_ = 0;
    acc_sum_.setZero();
    acc_var_ = S(0);
    acc_t_ = S(0);
    if (n_w < p_.min_windows || kept < 1) return true;
    Pose<S> pose;
    const S nw = static_cast<S>(kept);
    pose.raw = ref + sum / nw;
    pose.temp_c = t / nw;
    pose.has_temp = int_has_temp_;
    pose.raw_std = std::sqrt(var / nw);
    pose.n_samples = static_cast<std::uint32_t>(kept) * static_cast<std::uint32_t>(p_.window_samples);
    pose.first_sample = first;
    pose.last_sample = last;
    return poses_.Add(pose);
  }

  StillParams<S> p_;
  PoseSet<S, N> poses_;
  Vec3<S> win_ref_ = Vec3<S>::Zero();
  Vec3<S> win_sum_ = Vec3<S>::Zero();
  Vec3<S> win_sq_ = Vec3<S>::Zero();
  S win_t_ = S(0);
  bool win_has_temp_ = false;
  int win_n_ = 0;
  std::uint32_t win_first_ = 0;
  std::uint32_t index_ = 0;
  int int_windows_ = 0;
  bool int_has_temp_ = false;
  Vec3<S> prev_mean_ = Vec3<S>::Zero();
  Window delay_[kMaxTrimWindows];
  int delay_n_ = 0;
  int delay_head_ = 0;
  Vec3<S> acc_ref_ = Vec3<S>::Zero();
  Vec3<S> acc_sum_ = Vec3<S>::Zero();
  S acc_var_ = S(0);
  S acc_t_ = S(0);
  int acc_n_ = 0;
  std::uint32_t acc_first_ = 0;
  std::uint32_t acc_last_ = 0;
  int temp_warnings_ = 0;
  S mean_temp_c_ = S(0);
  std::uint32_t rejected_ = 0;
};

}  // namespace tn::calib
