// Six-pose calibration (Ferraris, Grimaldi and Parvis, "Procedure for effortless in-field calibration of
// three-axial rate gyro and accelerometers", Sensors and Materials 7(5), 1995): the classic six static poses,
// each body axis pointing along and against the reference vector (gravity), give the bias and the full 3x3
// matrix in closed form from the +/- pairs.
//
// Why not the least-squares fit of calib/fit.hpp: with six poses the 12-parameter vector fit has only 6 spare
// residuals, and it takes the poses' directions as exact. A hand-levelled pose is off by a few tenths of a
// degree (the imucal session's z pair: 0.7 deg, 12 mg across the direction), and the fit spreads that
// direction error into the bias and the scale (imucal: 7.6 counts of y bias, a 3.9 mg magnitude error on the
// poses). The pairs separate the two:
//   - the difference of a pair, raw(+i) - raw(-i) = C (m+ d+ - m- d-), has no bias; the three differences
//   give
//     C = matrix^-1 (columns: the sensor's reading per unit reference along each body axis). A levelling
//     error turns a difference, which is misalignment, not scale: the magnitude is right to second order;
//   - the bias of axis i comes from the pair along axis i only, b_i = (raw_i(+i) + raw_i(-i)) / 2 (less C
//   times
//     the pair's mean reference when the two poses are not exactly opposite): there axis i reads +-m, where a
//     tilt changes its reading by m (1 - cos tilt), second order. The mean of all six poses would take the
//     other axes' readings of that pair too, first order in the tilt.
// This is imucal's FerrarisCalibration for the accelerometer (its b_a and R_a^-1 K_a^-1, to rounding).
//
// The report is the SensorFitter's (calib/fit.hpp), so callers show and commit both the same way. Target use:
// float, bounded (six poses, one 3x3 inverse), no heap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "calib/fit.hpp"
#include "calib/pose.hpp"
#include "math/units.hpp"

namespace tn::calib {

/// The six poses of a six-pose session: pose[2 i] has its reference along +axis i of the body, pose[2 i + 1]
/// along -axis i (i = 0, 1, 2: x, y, z); indices into the PoseSource.
struct SixPoses {
  std::array<int, 6> pose{};
};

/// Whether the included poses of `poses` are exactly the classic six: six poses with a known direction and a
/// non-zero reference magnitude, one within `max_tilt_deg` of each of +x, -x, +y, -y, +z, -z, and no other
/// included pose. `exclude` (optional, N entries for the first N poses) leaves poses out, as in the fits.
/// Fills *out (when not null) with their indices.
template <typename S, int N = kMaxPoses>
bool FindSixPoses(const PoseSource<S>& poses, SixPoses* out, const bool* exclude = nullptr,
                  S max_tilt_deg = S(10)) {
  const S cos_max = std::cos(max_tilt_deg * static_cast<S>(math::kRadPerDeg));
  SixPoses six;
  six.pose.fill(-1);
  const int np = poses.count();
  int n = 0;
  for (int k = 0; k < np; ++k) {
    if (exclude != nullptr && k < N && exclude[static_cast<std::size_t>(k)]) continue;
    if (++n > 6) return false;
    const Pose<S>& p = poses.at(k);
    if (!p.has_ref_dir || !(p.ref_magnitude > S(0))) return false;
    Eigen::Index axis = 0;
    const S c = p.ref_dir.cwiseAbs().maxCoeff(&axis);
    if (!(c >= cos_max * p.ref_dir.norm())) return false;
    const auto slot = static_cast<std::size_t>(2 * axis + (p.ref_dir(axis) < S(0) ? 1 : 0));
    if (six.pose[slot] >= 0) return false;  // two poses on one axis direction
    six.pose[slot] = k;
  }
  if (n != 6) return false;
  if (out != nullptr) *out = six;
  return true;
}

/// Six-pose (Ferraris) fit of the poses `six` of `poses` (see file comment and FindSixPoses). Uses FitParams'
/// noise (noise_out, noise_raw, else the poses' pooled raw_std), max_noise_ratio, residual_tolerance_rel,
/// max_residual_rel, good_dof_factor and max_temp_dev_c; no temperature terms. Fills *out like
/// SensorFitter::MakeReport: model (bias, full matrix, t_cal_c the mean pose temperature), 12 unknowns, 18
/// residuals (the vector residuals matrix (raw - bias) - m dir of the six poses), residual RMS, noise floor
/// and ratio, coverage and the verdict. Standard errors are the pose-noise ones (raw_std over sqrt(samples)
/// of each pose, propagated through the closed form): six poses carry no redundancy that would measure
/// levelling errors. No pose is flagged as an outlier (the pairs share their residuals: none can be singled
/// out). Errors: kNonFinite (a pose holds NaN/Inf), kSingular (the pair differences do not span 3D),
/// kAboveNoise, kResidualTooLarge (as in the least-squares fit).
template <typename S, int N>
void FitSixPoses(const PoseSource<S>& poses, const SixPoses& six, const FitParams<S>& params,
                 FitReport<S, N>* out) {
  FitReport<S, N>& r = *out;
  r = FitReport<S, N>{};
  r.parameters_determined = 12;
  r.n_unknowns = 12;
  r.n_residuals = 18;
  r.n_poses_used = 6;
  const int np = poses.count();
  for (int k = 0; k < N && k < np; ++k) r.excluded[static_cast<std::size_t>(k)] = true;
  for (int k : six.pose) {
    if (k < 0 || k >= np) {
      r.error = FitError::kTooFewPoses;
      return;
    }
    const Pose<S>& p = poses.at(k);
    if (!p.raw.allFinite() || !std::isfinite(p.temp_c) || !std::isfinite(p.raw_std) ||
        !p.ref_dir.allFinite() || !std::isfinite(p.ref_magnitude)) {
      r.error = FitError::kNonFinite;
      return;
    }
    if (k < N) r.excluded[static_cast<std::size_t>(k)] = false;
  }
  // Pair differences and sums: raw(+i) - raw(-i) = C dv_i, C = matrix^-1.
  Mat3<S> d_raw, d_ref;
  Vec3<S> var_pair_raw[3];  // per pair: variance of each raw component of the difference (pose noise)
  S t_sum = S(0);
  bool has_temp = false;
  for (int i = 0; i < 3; ++i) {
    const Pose<S>& pp = poses.at(six.pose[static_cast<std::size_t>(2 * i)]);
    const Pose<S>& pm = poses.at(six.pose[static_cast<std::size_t>(2 * i + 1)]);
    d_raw.col(i) = pp.raw - pm.raw;
    d_ref.col(i) = pp.ref_magnitude * pp.ref_dir.normalized() - pm.ref_magnitude * pm.ref_dir.normalized();
    const S vp = pp.raw_std * pp.raw_std / static_cast<S>(pp.n_samples > 0 ? pp.n_samples : 1u);
    const S vm = pm.raw_std * pm.raw_std / static_cast<S>(pm.n_samples > 0 ? pm.n_samples : 1u);
    var_pair_raw[i] = Vec3<S>::Constant(vp + vm);
    t_sum += pp.temp_c + pm.temp_c;
    has_temp = has_temp || pp.has_temp || pm.has_temp;
  }
  const Eigen::FullPivLU<Mat3<S>> lu_raw(d_raw), lu_ref(d_ref);
  if (!lu_raw.isInvertible() || !lu_ref.isInvertible()) {
    r.error = FitError::kSingular;
    return;
  }
  const Mat3<S> w = lu_ref.inverse();          // dv^-1
  const Mat3<S> c = d_raw * w;                 // raw per unit reference
  const Mat3<S> m = d_ref * lu_raw.inverse();  // output unit per raw unit
  if (!m.allFinite()) {
    r.error = FitError::kSingular;
    return;
  }
  Vec3<S> bias;
  for (int i = 0; i < 3; ++i) {
    const Pose<S>& pp = poses.at(six.pose[static_cast<std::size_t>(2 * i)]);
    const Pose<S>& pm = poses.at(six.pose[static_cast<std::size_t>(2 * i + 1)]);
    const Vec3<S> ref_sum =
        pp.ref_magnitude * pp.ref_dir.normalized() + pm.ref_magnitude * pm.ref_dir.normalized();
    bias(i) = (pp.raw(i) + pm.raw(i) - (c * ref_sum)(i)) / S(2);
  }
  r.model.matrix = m;
  r.model.bias = bias;
  r.model.t_cal_c = has_temp ? t_sum / S(6) : S(0);

  // Standard errors from the poses' noise. Bias i: half the noise of the pair's sum on axis i. Matrix: C's
  // column i is the pair difference times dv^-1, so var C(a, j) = sum_i var d_raw(a, i) w(i, j)^2, and
  // d matrix = -matrix dC matrix.
  Mat3<S> var_c = Mat3<S>::Zero();
  for (int a = 0; a < 3; ++a)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) var_c(a, j) += var_pair_raw[i](a) * w(i, j) * w(i, j);
  for (int i = 0; i < 3; ++i) r.bias_std(i) = std::sqrt(var_pair_raw[i](i)) / S(2);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      S v = S(0);
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) v += m(a, k) * m(a, k) * var_c(k, l) * m(l, b) * m(l, b);
      r.matrix_std(a, b) = std::sqrt(v);
    }

  // Residuals, noise, coverage.
  S sq = S(0), floor_sum = S(0), pooled_sq = S(0), pooled_dof = S(0), mag_sum = S(0);
  std::array<S, 18> absres{};
  Vec3<S> u_sum = Vec3<S>::Zero();
  Mat3<S> uu = Mat3<S>::Zero();
  for (int s = 0; s < 6; ++s) {
    const int k = six.pose[static_cast<std::size_t>(s)];
    const Pose<S>& p = poses.at(k);
    const Vec3<S> z = m * (p.raw - bias);
    const Vec3<S> rv = z - p.ref_magnitude * p.ref_dir.normalized();
    Eigen::Index imax = 0;
    (void)rv.cwiseAbs().maxCoeff(&imax);
    const auto uk = static_cast<std::size_t>(k);
    if (k < N) {
      r.pose_residual[uk] = rv(imax);
      if (has_temp && p.has_temp && std::abs(p.temp_c - r.model.t_cal_c) > params.max_temp_dev_c) {
        r.temp_off[uk] = true;
        r.warnings |= kWarnTemperatureSpread;
      }
    }
    sq += rv.squaredNorm();
    for (int i = 0; i < 3; ++i) absres[static_cast<std::size_t>(3 * s + i)] = std::abs(rv(i));
    const S ns = static_cast<S>(p.n_samples > 0 ? p.n_samples : 1u);
    floor_sum += S(3) / ns;
    if (p.n_samples > 1) {
      pooled_sq += (ns - S(1)) * p.raw_std * p.raw_std;
      pooled_dof += ns - S(1);
    }
    mag_sum += p.ref_magnitude;
    const S nz = z.norm();
    if (nz > S(0)) {
      u_sum += z / nz;
      uu.noalias() += (z / nz) * (z / nz).transpose();
    }
  }
  r.residual_rms = std::sqrt(sq / S(18));
  auto mid = absres.begin() + 9;
  std::nth_element(absres.begin(), mid, absres.end());
  r.residual_sigma = S(1.4826) * *mid;
  SetReportNoise(params, pooled_sq, pooled_dof, std::cbrt(std::abs(m.determinant())), &r);
  if (r.noise_source != NoiseSource::kNone) {
    r.noise_floor = r.noise_out * std::sqrt(floor_sum / S(18));
    if (r.noise_floor > S(0)) r.noise_ratio = r.residual_rms / r.noise_floor;
  }
  if (S(18) < params.good_dof_factor * S(12)) r.warnings |= kWarnFewSpareDof;
  Coverage<S>& cov = r.coverage;
  cov.axes_covered = 6;  // FindSixPoses: one pose on each axis direction
  cov.mean_resultant = (u_sum / S(6)).norm();
  const Eigen::SelfAdjointEigenSolver<Mat3<S>> ues(uu / S(6));
  cov.min_spread = ues.eigenvalues()(0);  // ~1/3: the six axis directions
  cov.poor = cov.mean_resultant > S(0.3) || cov.min_spread < S(0.05);
  if (cov.poor) r.warnings |= kWarnPoorCoverage;

  const S mag_scale = mag_sum / S(6);
  if (r.noise_floor > S(0)) {
    if (r.noise_ratio > params.max_noise_ratio && r.residual_rms > params.residual_tolerance_rel * mag_scale)
      r.error = FitError::kAboveNoise;
    else
      r.error = FitError::kNone;
  } else {
    r.error =
        r.residual_rms > params.max_residual_rel * mag_scale ? FitError::kResidualTooLarge : FitError::kNone;
  }
  r.usable = r.error == FitError::kNone;
}

}  // namespace tn::calib
