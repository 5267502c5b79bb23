// Bias of a sensor from still poses alone (FitBiasFromStillPoses, the host tool's; FitGyroBiasLine, the
// unit's SELF_CALIBRATE gyro fit with a temperature line, below): a gyro at rest reads its bias (plus the
// Earth's rotation, 7.3e-5 rad/s at most, projected on each axis), whatever the orientation, so the bias is
// the per-axis mean of the poses and its standard error the poses' scatter over sqrt(poses). Scale and
// misalignment need a non-zero reference (a rotation at a known rate) and are not estimated: the model's
// matrix stays the identity.
//
// The report is the SensorFitter's (calib/fit.hpp) with 3 unknowns, so callers show and commit both the same
// way; the verdict compares the poses' scatter with the noise floor (the per-sample noise over sqrt(samples
// per pose)), as the full fit compares its residual: a scatter above FitParams::max_noise_ratio times the
// floor means the sensor was not still or its bias wandered during the capture (kAboveNoise).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "calib/fit.hpp"
#include "calib/pose.hpp"

namespace tn::calib {

/// Bias-only fit (see file comment). Every pose of `poses` is taken as still (its ref_magnitude and ref_dir
/// are not read: the caller routes poses with a reference to SensorFitter). `exclude` (optional, N entries
/// for the first N poses) leaves poses out. Uses FitParams' noise (noise_out, noise_raw, else the poses'
/// pooled raw_std; the output unit is the raw unit since the matrix is the identity), max_noise_ratio,
/// outlier_sigma, good_dof_factor and max_temp_dev_c. Fills *out: model (bias, identity matrix, t_cal_c the
/// mean pose temperature), bias_std, residuals (pose mean - bias), noise floor and ratio, outliers and the
/// verdict. Errors: kTooFewPoses (fewer than 2 included poses: no scatter), kNonFinite (a pose holds
/// NaN/Inf), kAboveNoise (see file comment). Coverage is not assessed (a bias needs none): coverage.poor
/// stays true but kWarnPoorCoverage is not set.
template <typename S, int N>
void FitBiasFromStillPoses(const PoseSource<S>& poses, const FitParams<S>& params, FitReport<S, N>* out,
                           const bool* exclude = nullptr) {
  FitReport<S, N>& r = *out;
  r = FitReport<S, N>{};
  r.parameters_determined = 3;
  r.n_unknowns = 3;
  r.model.matrix = Mat3<S>::Identity();
  const int np = poses.count();
  auto excluded = [&](int k) { return exclude != nullptr && k < N && exclude[static_cast<std::size_t>(k)]; };
  for (int k = 0; k < N && k < np; ++k) r.excluded[static_cast<std::size_t>(k)] = excluded(k);

  // Pass 1: mean of the included poses, temperature mean, pooled within-pose scatter.
  Vec3<S> sum = Vec3<S>::Zero();
  S t_sum = S(0), floor_sum = S(0), pooled_sq = S(0), pooled_dof = S(0);
  int n = 0;
  bool has_temp = false;
  for (int k = 0; k < np; ++k) {
    const Pose<S>& p = poses.at(k);
    if (!p.raw.allFinite() || !std::isfinite(p.temp_c) || !std::isfinite(p.raw_std)) {
      r.error = FitError::kNonFinite;
      return;
    }
    if (excluded(k)) continue;
    const S ns = static_cast<S>(p.n_samples > 0 ? p.n_samples : 1u);
    sum += p.raw;
    t_sum += p.temp_c;
    has_temp = has_temp || p.has_temp;
    floor_sum += S(1) / ns;
    if (p.n_samples > 1) {
      pooled_sq += (ns - S(1)) * p.raw_std * p.raw_std;
      pooled_dof += ns - S(1);
    }
    ++n;
  }
  r.n_poses_used = n;
  r.n_residuals = 3 * n;
  if (n < 2) {
    r.error = FitError::kTooFewPoses;
    return;
  }
  const Vec3<S> bias = sum / static_cast<S>(n);
  r.model.bias = bias;
  r.model.t_cal_c = has_temp ? t_sum / static_cast<S>(n) : S(0);

  // Pass 2: scatter about the mean, per-pose residuals, robust sigma from a bounded sample of |residual|.
  Vec3<S> sq = Vec3<S>::Zero();
  const int stride = np > N ? (np + N - 1) / N : 1;
  std::array<S, N> absres{};
  int n_abs = 0;
  for (int k = 0; k < np; ++k) {
    const Pose<S>& p = poses.at(k);
    const Vec3<S> d = p.raw - bias;
    Eigen::Index i_max = 0;
    (void)d.cwiseAbs().maxCoeff(&i_max);
    const auto uk = static_cast<std::size_t>(k);
    if (k < N) {
      r.pose_residual[uk] = d(i_max);
      if (has_temp && p.has_temp && std::abs(p.temp_c - r.model.t_cal_c) > params.max_temp_dev_c)
        r.temp_off[uk] = true;
    }
    if (excluded(k)) continue;
    sq += d.cwiseProduct(d);
    for (int i = 0; i < 3 && n_abs < N; ++i)
      if (k % stride == 0) absres[static_cast<std::size_t>(n_abs++)] = std::abs(d(i));
  }
  r.residual_rms = std::sqrt(sq.sum() / static_cast<S>(3 * n));
  r.bias_std = (sq / static_cast<S>(n - 1)).cwiseSqrt() / std::sqrt(static_cast<S>(n));
  S sigma = S(0);
  if (n_abs > 0) {
    auto mid = absres.begin() + n_abs / 2;
    std::nth_element(absres.begin(), mid, absres.begin() + n_abs);
    sigma = S(1.4826) * *mid;
  }
  r.residual_sigma = sigma;
  for (int k = 0; k < np && sigma > S(0); ++k) {
    if (excluded(k)) continue;
    const S res =
        k < N ? r.pose_residual[static_cast<std::size_t>(k)] : (poses.at(k).raw - bias).cwiseAbs().maxCoeff();
    if (std::abs(res) > params.outlier_sigma * sigma) {
      if (k < N) r.outlier[static_cast<std::size_t>(k)] = true;
      ++r.n_outliers;
    }
  }
  if (r.n_outliers > 0) r.warnings |= kWarnOutliers;
  for (int k = 0; k < N && k < np; ++k)
    if (r.temp_off[static_cast<std::size_t>(k)]) r.warnings |= kWarnTemperatureSpread;

  // Noise, as SensorFitter::MakeReport takes it (the matrix is the identity: raw unit = output unit).
  if (params.noise_out > S(0)) {
    r.noise_source = NoiseSource::kGiven;
    r.noise_out = params.noise_out;
  } else if (params.noise_raw > S(0)) {
    r.noise_source = NoiseSource::kSamples;
    r.noise_out = params.noise_raw;
  } else if (pooled_dof > S(0) && pooled_sq > S(0)) {
    r.noise_source = NoiseSource::kPoses;
    r.noise_out = std::sqrt(pooled_sq / pooled_dof);
  }
  if (r.noise_source != NoiseSource::kNone) {
    r.noise_floor = r.noise_out * std::sqrt(floor_sum / static_cast<S>(n));
    if (r.noise_floor > S(0)) r.noise_ratio = r.residual_rms / r.noise_floor;
  }
  if (static_cast<S>(r.n_residuals) < params.good_dof_factor * static_cast<S>(r.n_unknowns))
    r.warnings |= kWarnFewSpareDof;
  r.error = r.noise_floor > S(0) && r.noise_ratio > params.max_noise_ratio ? FitError::kAboveNoise
                                                                           : FitError::kNone;
  r.usable = r.error == FitError::kNone;
}

/// The unit's SELF_CALIBRATE gyro fit (firmware/app/calibration/session.cpp): the bias of a rate gyro from
/// still poses, with its temperature drift when the poses span enough temperature. The reference rate is zero
/// (earth rate, 7.3e-5 rad/s, is below the LISY300's resolution), so the bias is the mean of the pose means;
/// scale and misalignment need a turntable and are kept from `stored` (the model in use). When every pose has
/// a temperature and they span at least FitParams::min_temp_span_c (3 poses or more), the bias drift is
/// fitted too, b(T) = b0 + b1 (T - T_cal), a least-squares straight line per axis through the pose means;
/// otherwise a stored drift is kept and b0 is referred to its T_cal. Standard errors are those of the line
/// (or of the mean) from the scatter of the pose means; a pose further than 5 sigma (3-axis) from the line is
/// an outlier. Errors in out->error: kTooFewPoses (fewer than 2 poses), kResidualTooLarge (pose means scatter
/// more than kMaxStillGyroScatter_radps: the unit was not still). Poses are read by index, several passes.
template <typename S>
inline constexpr S kMaxStillGyroScatter_radps = static_cast<S>(0.01);

template <typename S, int N>
void FitGyroBiasLine(const PoseSource<S>& ps, const SensorModel<S>& stored, FitReport<S, N>* out) {
  FitReport<S, N>& r = *out;
  r = FitReport<S, N>{};
  const int n = ps.count();
  r.n_poses_used = n;
  r.parameters_determined = 3;
  if (n < 2) {
    r.error = FitError::kTooFewPoses;
    return;
  }
  r.model = stored;
  bool all_temp = true;
  S t_min = S(0), t_max = S(0), t_sum = S(0);
  for (int k = 0; k < n; ++k) {
    const Pose<S> p = ps.at(k);
    if (!p.has_temp) {
      all_temp = false;
      break;
    }
    t_min = k == 0 ? p.temp_c : std::fmin(t_min, p.temp_c);
    t_max = k == 0 ? p.temp_c : std::fmax(t_max, p.temp_c);
    t_sum += p.temp_c;
  }
  const FitParams<S> fp{};
  const bool fit_drift = all_temp && n >= 3 && t_max - t_min >= fp.min_temp_span_c;
  if (fit_drift || (all_temp && !r.model.has_temperature)) r.model.t_cal_c = t_sum / static_cast<S>(n);
  const bool use_temp = all_temp && (fit_drift || r.model.has_temperature);
  // x_k = T_k - T_cal (0 without temperature); y_k = pose mean, minus the kept drift when it is not fitted.
  S xm = S(0);
  for (int k = 0; k < n; ++k) xm += use_temp ? ps.at(k).temp_c - r.model.t_cal_c : S(0);
  xm /= static_cast<S>(n);
  const Vec3<S> kept_drift = !fit_drift && use_temp ? r.model.bias_drift_per_c : Vec3<S>::Zero().eval();
  Vec3<S> ym = Vec3<S>::Zero();
  for (int k = 0; k < n; ++k) {
    const Pose<S> p = ps.at(k);
    ym += p.raw - kept_drift * (use_temp ? p.temp_c - r.model.t_cal_c : S(0));
  }
  ym /= static_cast<S>(n);
  Vec3<S> slope = kept_drift;
  S sxx = S(0);
  if (fit_drift) {
    Vec3<S> sxy = Vec3<S>::Zero();
    for (int k = 0; k < n; ++k) {
      const Pose<S> p = ps.at(k);
      const S dx = p.temp_c - r.model.t_cal_c - xm;
      sxx += dx * dx;
      sxy += dx * (p.raw - ym);
    }
    slope = sxy / sxx;
  }
  const Vec3<S> b0 = ym - slope * xm;
  Vec3<S> sq = Vec3<S>::Zero();
  for (int k = 0; k < n; ++k) {
    const Pose<S> p = ps.at(k);
    const S x = use_temp ? p.temp_c - r.model.t_cal_c : S(0);
    const Vec3<S> e = p.raw - b0 - slope * x;
    sq += e.cwiseProduct(e);
  }
  const int dof = n - (fit_drift ? 2 : 1);
  const Vec3<S> var = sq / static_cast<S>(dof);
  r.model.bias = b0;
  if (fit_drift) {
    r.model.bias_drift_per_c = slope;
    r.model.has_temperature = true;
    r.temperature_fitted = true;
    r.bias_std = (var * (S(1) / static_cast<S>(n) + xm * xm / sxx)).cwiseSqrt();
    r.bias_drift_std = (var / sxx).cwiseSqrt();
  } else {
    r.bias_std = (var / static_cast<S>(n)).cwiseSqrt();
  }
  r.residual_rms = std::sqrt(var.mean());
  r.residual_sigma = r.residual_rms;
  const S sqrt3 = static_cast<S>(1.7320508);
  for (int k = 0; k < n; ++k) {
    const Pose<S> p = ps.at(k);
    const S x = use_temp ? p.temp_c - r.model.t_cal_c : S(0);
    const S d = (p.raw - b0 - slope * x).norm();
    if (k < N) r.pose_residual[static_cast<std::size_t>(k)] = d;
    if (r.residual_rms > S(0) && d > S(5) * r.residual_rms * sqrt3) {
      if (k < N) r.outlier[static_cast<std::size_t>(k)] = true;
      ++r.n_outliers;
    }
  }
  if (r.residual_rms > kMaxStillGyroScatter_radps<S>) {
    r.error = FitError::kResidualTooLarge;
    return;
  }
  if (r.n_outliers > 0) r.warnings |= kWarnOutliers;
  r.error = FitError::kNone;
  r.usable = true;
}

}  // namespace tn::calib
