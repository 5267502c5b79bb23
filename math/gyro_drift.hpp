// In-mission gyro drift self-compensation (the brief's system item 6). The gyro bias is re-estimated in
// flight whenever the true body rate is known:
//   - the vehicle stands still: the true rate is the Earth rate (7.3e-5 rad/s, passed in by the caller, body
//     axes), and the accelerometers confirm it (specific force steady and |f| = g);
//   - it moves steadily in a straight line, or turns steadily: the true rate is the GPS track rate about the
//     local vertical rotated into the body (the caller derives it from consecutive fixes and the attitude).
// Each such window (window_samples gyro samples, 1 s at 200 Hz) gives one bias sample b_w = mean(omega_meas -
// omega_ref). It is used only when the gyro was steady inside the window (per-axis std below max_rate_std),
// when it agrees with the previous window (a steady rate stays steady from one window to the next) and, once
// an estimate exists, when it lies within `gate_radps` of it (slow drift is what is estimated; a rejected
// window changes nothing and is counted).
//
// Temperature: bias samples are kept in 1 C bins of the plate temperature (DS1620), each a running mean; when
// the populated bins span at least min_temp_span_c the bias is a least-squares line b(T) = b0 + b1 (T -
// T_ref) over the bins, otherwise their weighted mean. Bias(T) evaluates it, clamped to the span seen plus 5
// C. Pure and bounded: no heap, O(kBins) work per closed window, O(1) per sample.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

#include "math/units.hpp"

namespace tn::math {

template <typename T>
struct GyroDriftParams {
  int window_samples = 200;             ///< samples per window (1 s at 200 Hz)
  T max_rate_std_radps = T(0.03);       ///< per-axis std of omega_meas - omega_ref inside a window
  T still_accel_std_mps2 = T(0.05);     ///< still: per-axis std of the specific force inside the window
  T still_g_tol_mps2 = T(0.3);          ///< still: ||f| - g| of the window mean
  T g_mps2 = T(kStandardGravity_mps2);  /// gravity magnitude for the still test [m/s^2]
  T window_agree_radps = T(0.006);      ///< consecutive bias samples must agree within this (per axis)
  T gate_radps = T(0.02);               ///< a bias sample further than this from the estimate is rejected
  T max_bias_radps = T(0.3);            ///< a bias sample larger than this is rejected (not a bias)
  int max_per_bin = 30;                 ///< running-mean memory of a bin (windows): older samples fade
  T min_temp_span_c = T(3);             ///< span of populated bins needed to fit the temperature line
};

/// What the caller knows about the body rate during a sample.
enum class RateReference : std::uint8_t {
  kNone,    ///< unknown (manoeuvring): the window is not used
  kStill,   ///< standing still: omega_ref is the Earth rate in body axes; accelerometers must agree
  kSteady,  ///< steady straight motion or steady turn (from GPS): omega_ref is the turn rate in body axes
};

template <typename T>
class GyroDriftEstimator {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  static constexpr int kBins = 32;
  static constexpr T kBinWidth_c = T(1);

  explicit GyroDriftEstimator(const GyroDriftParams<T>& p = GyroDriftParams<T>{}) : p_(p) {}

  /// One gyro sample. `omega_meas_radps`: gyro rate (body, after the stored calibration); `omega_ref_radps`:
  /// the known true rate for `ref` (ignored for kNone); `f_body_mps2`: specific force (body) for the still
  /// test; `temp_c`: plate temperature (NaN: unknown). Non-finite rates or forces end the window unused.
  void Add(const Vec3& omega_meas_radps, RateReference ref, const Vec3& omega_ref_radps,
           const Vec3& f_body_mps2, T temp_c) {
    const bool finite =
        omega_meas_radps.allFinite() && omega_ref_radps.allFinite() && f_body_mps2.allFinite();
    if (!finite || ref == RateReference::kNone || (n_ > 0 && ref != win_ref_)) {
      if (!finite) ++rejected_;
      ResetWindow();
      prev_valid_ = false;  // the steady run is broken
      if (!finite || ref == RateReference::kNone) return;
    }
    const Vec3 r = omega_meas_radps - omega_ref_radps;
    if (n_ == 0) {
      win_ref_ = ref;
      has_temp_ = std::isfinite(temp_c);
      shift_r_ = r;  // sums of deviations from the first sample: a float variance without cancellation
      shift_f_ = f_body_mps2;
    }
    has_temp_ = has_temp_ && std::isfinite(temp_c);
    const Vec3 dr = r - shift_r_;
    const Vec3 df = f_body_mps2 - shift_f_;
    sum_r_ += dr;
    sq_r_ += dr.cwiseProduct(dr);
    sum_f_ += df;
    sq_f_ += df.cwiseProduct(df);
    sum_t_ += has_temp_ ? temp_c : T(0);
    if (++n_ >= p_.window_samples) CloseWindow();
  }

  /// Bias estimate at temperature `temp_c` (NaN: at the reference temperature). Zero until the first window.
  Vec3 Bias(T temp_c) const {
    if (!line_ || !std::isfinite(temp_c)) return b0_;
    const T t = std::fmin(std::fmax(temp_c, t_min_ - T(5)), t_max_ + T(5));
    return b0_ + b1_ * (t - t_ref_);
  }
  bool valid() const { return windows_used_ > 0; }
  bool temperature_model() const { return line_; }  ///< b1 is fitted (bins span min_temp_span_c)
  const Vec3& bias_drift_per_c() const { return b1_; }
  T t_ref_c() const { return t_ref_; }
  std::uint32_t windows_used() const { return windows_used_; }
  std::uint32_t windows_rejected() const { return windows_rejected_; }
  std::uint32_t samples_rejected() const { return rejected_; }
  /// The reference given so far was short by `missing_ref_radps` (e.g. the Earth rate, unknown in body axes
  /// until the alignment): every bias sample learned so far is corrected by it. The open window is dropped.
  void CorrectReference(const Vec3& missing_ref_radps) {
    if (!missing_ref_radps.allFinite()) return;
    for (Bin& b : bins_) b.mean -= missing_ref_radps;
    no_temp_.mean -= missing_ref_radps;
    ResetWindow();
    prev_valid_ = false;
    if (windows_used_ > 0) Refit();
  }
  /// Forgets everything (e.g. after a new stored calibration).
  void Reset() { *this = GyroDriftEstimator(p_); }

 private:
  struct Bin {
    Vec3 mean = Vec3::Zero();
    T temp_c = T(0);
    int n = 0;
  };

  void ResetWindow() {
    n_ = 0;
    sum_r_.setZero();
    sq_r_.setZero();
    sum_f_.setZero();
    sq_f_.setZero();
    sum_t_ = T(0);
  }

  void CloseWindow() {
    const T n = static_cast<T>(n_);
    const Vec3 dmean_r = sum_r_ / n;
    const Vec3 var_r = (sq_r_ / n - dmean_r.cwiseProduct(dmean_r)) * (n / (n - T(1)));
    const Vec3 dmean_f = sum_f_ / n;
    const Vec3 var_f = (sq_f_ / n - dmean_f.cwiseProduct(dmean_f)) * (n / (n - T(1)));
    const Vec3 mean_r = shift_r_ + dmean_r;
    const Vec3 mean_f = shift_f_ + dmean_f;
    const T temp = has_temp_ ? sum_t_ / n : std::numeric_limits<T>::quiet_NaN();
    const RateReference ref = win_ref_;
    const bool had_temp = has_temp_;
    ResetWindow();
    bool ok = var_r.maxCoeff() < p_.max_rate_std_radps * p_.max_rate_std_radps &&
              mean_r.cwiseAbs().maxCoeff() < p_.max_bias_radps;
    if (ok && ref == RateReference::kStill) {
      ok = var_f.maxCoeff() < p_.still_accel_std_mps2 * p_.still_accel_std_mps2 &&
           std::fabs(mean_f.norm() - p_.g_mps2) < p_.still_g_tol_mps2;
    }
    if (!ok) {
      ++windows_rejected_;
      prev_valid_ = false;
      return;
    }
    // Steady from one window to the next, and near the estimate once there is one.
    const bool agrees = prev_valid_ && (mean_r - prev_).cwiseAbs().maxCoeff() < p_.window_agree_radps;
    prev_ = mean_r;
    prev_valid_ = true;
    if (!agrees) return;  // the first window of a steady run only arms the check
    if (valid() && (mean_r - Bias(temp)).cwiseAbs().maxCoeff() > p_.gate_radps) {
      ++windows_rejected_;
      return;
    }
    Bin& b = had_temp ? bins_[BinIndex(temp)] : no_temp_;
    b.n = b.n < p_.max_per_bin ? b.n + 1 : p_.max_per_bin;
    const T k = T(1) / static_cast<T>(b.n);
    b.mean += k * (mean_r - b.mean);
    b.temp_c = had_temp ? b.temp_c + k * (temp - b.temp_c) : T(0);
    ++windows_used_;
    Refit();
  }

  int BinIndex(T temp_c) {
    if (!have_origin_) {
      origin_c_ = std::floor(temp_c) - static_cast<T>(kBins / 2) * kBinWidth_c;
      have_origin_ = true;
    }
    const T idx = std::floor((temp_c - origin_c_) / kBinWidth_c);
    return idx < T(0) ? 0 : (idx >= static_cast<T>(kBins) ? kBins - 1 : static_cast<int>(idx));
  }

  void Refit() {
    T w_sum = T(0), t_sum = T(0);
    Vec3 b_sum = Vec3::Zero();
    T t_lo = T(0), t_hi = T(0);
    bool first = true;
    for (const Bin& b : bins_) {
      if (b.n == 0) continue;
      const T w = static_cast<T>(b.n);
      w_sum += w;
      t_sum += w * b.temp_c;
      b_sum += w * b.mean;
      t_lo = first ? b.temp_c : std::fmin(t_lo, b.temp_c);
      t_hi = first ? b.temp_c : std::fmax(t_hi, b.temp_c);
      first = false;
    }
    if (w_sum == T(0)) {  // only windows without temperature
      b0_ = no_temp_.mean;
      line_ = false;
      return;
    }
    t_ref_ = t_sum / w_sum;
    t_min_ = t_lo;
    t_max_ = t_hi;
    const Vec3 b_mean = b_sum / w_sum;
    line_ = t_hi - t_lo >= p_.min_temp_span_c;
    if (!line_) {
      b0_ = b_mean;
      b1_.setZero();
      return;
    }
    T sxx = T(0);
    Vec3 sxy = Vec3::Zero();
    for (const Bin& b : bins_) {
      if (b.n == 0) continue;
      const T w = static_cast<T>(b.n);
      const T dx = b.temp_c - t_ref_;
      sxx += w * dx * dx;
      sxy += w * dx * (b.mean - b_mean);
    }
    b1_ = sxy / sxx;
    b0_ = b_mean;
  }

  GyroDriftParams<T> p_;
  // Current window.
  int n_ = 0;
  RateReference win_ref_ = RateReference::kNone;
  bool has_temp_ = false;
  Vec3 sum_r_ = Vec3::Zero(), sq_r_ = Vec3::Zero(), sum_f_ = Vec3::Zero(), sq_f_ = Vec3::Zero();
  Vec3 shift_r_ = Vec3::Zero(), shift_f_ = Vec3::Zero();
  T sum_t_ = T(0);
  // Steady-run check.
  Vec3 prev_ = Vec3::Zero();
  bool prev_valid_ = false;
  // Bins and the fitted model.
  Bin bins_[kBins];
  Bin no_temp_;
  bool have_origin_ = false;
  T origin_c_ = T(0);
  Vec3 b0_ = Vec3::Zero(), b1_ = Vec3::Zero();
  T t_ref_ = T(0), t_min_ = T(0), t_max_ = T(0);
  bool line_ = false;
  std::uint32_t windows_used_ = 0, windows_rejected_ = 0, rejected_ = 0;
};

}  // namespace tn::math
