// General Sensor Model fit: template definitions of SensorFitter (see fit.hpp). Included only by the
// instantiation files calib/fit_float.cpp (every build) and calib/fit_double.cpp (host only), which compile
// in parallel; do not include it elsewhere (callers use the explicit instantiations through fit.hpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "calib/fit.hpp"
#include "math/numeric.hpp"

namespace tn::calib {

namespace {
// Index of A(r, c) in the parameter vector (after the 3 bias entries).
inline int AIndex(bool full, int r, int c) {
  if (full) return 3 + 3 * r + c;
  // upper triangle, row major: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2)
  static constexpr int kTri[3][3] = {{0, 1, 2}, {-1, 3, 4}, {-1, -1, 5}};
  return kTri[r][c] < 0 ? -1 : 3 + kTri[r][c];
}
}  // namespace

template <typename S, int N>
Vec3<S> SensorFitter<S, N>::NormRaw(const Pose<S>& p) const {
  return (p.raw - offset_).cwiseQuotient(halfspan_);
}

template <typename S, int N>
S SensorFitter<S, N>::DeltaT(const Pose<S>& p) const {
  return temp_ ? p.temp_c - t_cal_c_ : S(0);
}

template <typename S, int N>
bool SensorFitter<S, N>::UsesVector(const Pose<S>& p) const {
  return full12_ && p.has_ref_dir;
}

template <typename S, int N>
Mat3<S> SensorFitter<S, N>::MatA(const VecP& p) const {
  Mat3<S> a = Mat3<S>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int i = AIndex(full12_, r, c);
      if (i >= 0) a(r, c) = p(i);
    }
  }
  return a;
}

template <typename S, int N>
Vec3<S> SensorFitter<S, N>::Model(const VecP& p, const Pose<S>& pose,
                                  Eigen::Matrix<S, 3, kMaxParams>* dz) const {
  const Vec3<S> x = NormRaw(pose);
  const S dt = DeltaT(pose);
  const Mat3<S> a = MatA(p);
  const Vec3<S> b = p.template segment<3>(0);
  Vec3<S> d = x - b;
  S k = S(1);
  if (temp_) {
    d -= p.template segment<3>(ib1_) * dt;
    k += p(ic_) * dt;
  }
  const Vec3<S> y = a * d;
  if (dz != nullptr) {
    dz->setZero();
    dz->template block<3, 3>(0, 0) = -k * a;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const int i = AIndex(full12_, r, c);
        if (i >= 0) (*dz)(r, i) = k * d(c);
      }
    }
    if (temp_) {
      dz->template block<3, 3>(0, ib1_) = -k * dt * a;
      dz->col(ic_) = y * dt;
    }
  }
  return k * y;
}

// RMS calibrated magnitude of a pose: |z|, or for a binned pose with a spread (Pose::spread2, the mean
// squared distance of its samples from their mean, taken as spread evenly across the field direction)
// sqrt(|z|^2 + tr(A S A^T)), S = spread2 / 2 (I - u u^T) in raw units, u the raw direction from the bias. The
// spread term's own derivative is left out of the Jacobian (it is ~0.5% of |z|).
template <typename S, int N>
S SensorFitter<S, N>::MagnitudeOf(const VecP& p, const Pose<S>& pose, const Vec3<S>& z) const {
  if (!(pose.spread2 > S(0))) return z.norm();
  const Mat3<S> ad = MatA(p) * halfspan_.cwiseInverse().asDiagonal();  // normalised output per raw unit
  const Vec3<S> d = halfspan_.cwiseProduct(NormRaw(pose) - p.template segment<3>(0));
  const S dn = d.norm();
  if (!(dn > S(0))) return z.norm();
  const S t = ad.squaredNorm() - (ad * (d / dn)).squaredNorm();
  return std::sqrt(z.squaredNorm() + S(0.5) * pose.spread2 * t);
}

template <typename S, int N>
bool SensorFitter<S, N>::Evaluate(const VecP& p, Eval* e) const {
  e->H.setZero();
  e->g.setZero();
  e->cost = S(0);
  e->n_res = 0;
  int next = 0;
  EvaluateBlock(p, e, &next, 0);
  return std::isfinite(e->cost);
}

template <typename S, int N>
bool SensorFitter<S, N>::EvaluateBlock(const VecP& p, Eval* e, int* next, int count) const {
  Eigen::Matrix<S, 3, kMaxParams> dz;
  const int remaining = poses_->count() - *next;
  const int end = count > 0 && count < remaining ? *next + count : poses_->count();  // no int overflow
  for (int k = *next; k < end; ++k) {
    if (Excluded(k)) continue;
    const Pose<S>& pose = poses_->at(k);
    const Vec3<S> z = Model(p, pose, &dz);
    const S m = pose.ref_magnitude / mag_scale_;
    if (UsesVector(pose)) {
      Vec3<S> r = z - m * pose.ref_dir;
      if (m > S(0) && params_.tangential_weight != S(1)) {
        const Vec3<S> u = pose.ref_dir.normalized();
        const Mat3<S> w =
            u * u.transpose() + params_.tangential_weight * (Mat3<S>::Identity() - u * u.transpose());
        r = w.lazyProduct(r).eval();
        dz = w.lazyProduct(dz).eval();
      }
      e->H.noalias() += dz.transpose().lazyProduct(dz);
      e->g.noalias() += dz.transpose().lazyProduct(r);
      e->cost += r.squaredNorm();
      e->n_res += 3;
    } else {
      const S nz = MagnitudeOf(p, pose, z);
      if (!(nz > S(0))) continue;  // exactly zero output: no defined gradient; contributes nothing
      const S r = nz - m;
      const Eigen::Matrix<S, 1, kMaxParams> j = (z / nz).transpose().lazyProduct(dz);
      e->H.noalias() += j.transpose().lazyProduct(j);
      e->g.noalias() += j.transpose() * r;
      e->cost += r * r;
      e->n_res += 1;
    }
  }
  *next = end;
  return end >= poses_->count();
}

// Axis-aligned ellipsoid: sum_i u_i x_i^2 + v_i x_i + w = m^2 (7 unknowns, linear), then
// b_i = -v_i / (2 u_i), s_i = sqrt(u_i) rescaled so that the mean reference magnitude is met.
template <typename S, int N>
bool SensorFitter<S, N>::PassOneEllipsoid(VecP* p) const {
  Eigen::Matrix<S, 7, 7> ata = Eigen::Matrix<S, 7, 7>::Zero();
  Eigen::Matrix<S, 7, 1> atb = Eigen::Matrix<S, 7, 1>::Zero();
  S m2_sum = S(0);
  int n = 0;
  for (int k = 0; k < poses_->count(); ++k) {
    if (Excluded(k)) continue;
    const Pose<S>& pose = poses_->at(k);
    if (!(pose.ref_magnitude > S(0))) continue;
    const Vec3<S> x = NormRaw(pose);
    const S m = pose.ref_magnitude / mag_scale_;
    Eigen::Matrix<S, 7, 1> row;
    row << x.x() * x.x(), x.y() * x.y(), x.z() * x.z(), x.x(), x.y(), x.z(), S(1);
    ata.noalias() += row * row.transpose();
    atb += row * (m * m);
    m2_sum += m * m;
    ++n;
  }
  if (n < 7) return false;
  Eigen::LDLT<Eigen::Matrix<S, 7, 7>> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Matrix<S, 7, 1> sol = ldlt.solve(atb);
  if (!sol.allFinite()) return false;
  Vec3<S> b;
  Vec3<S> u;
  S ub2 = S(0);
  for (int i = 0; i < 3; ++i) {
    u(i) = sol(i);
    if (!(u(i) > S(0))) return false;
    b(i) = -sol(3 + i) / (S(2) * u(i));
    ub2 += u(i) * b(i) * b(i);
  }
  const S m2_mean = m2_sum / static_cast<S>(n);
  const S gamma = S(1) + (ub2 - sol(6)) / m2_mean;
  if (!(gamma > S(0))) return false;
  p->setZero();
  p->template segment<3>(0) = b;
  for (int i = 0; i < 3; ++i) (*p)(AIndex(full12_, i, i)) = std::sqrt(u(i) / gamma);
  return true;
}

// Linear fit A x + d = m dir over the poses with known reference vectors (each output axis separately).
template <typename S, int N>
bool SensorFitter<S, N>::PassOneLinear(VecP* p) const {
  Eigen::Matrix<S, 4, 4> xtx = Eigen::Matrix<S, 4, 4>::Zero();
  Eigen::Matrix<S, 4, 3> xty = Eigen::Matrix<S, 4, 3>::Zero();
  int n = 0;
  for (int k = 0; k < poses_->count(); ++k) {
    if (Excluded(k)) continue;
    const Pose<S>& pose = poses_->at(k);
    if (!pose.has_ref_dir) continue;
    Eigen::Matrix<S, 4, 1> row;
    row << NormRaw(pose), S(1);
    xtx.noalias() += row * row.transpose();
    xty.noalias() += row * ((pose.ref_magnitude / mag_scale_) * pose.ref_dir).transpose();
    ++n;
  }
  if (n < 4) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<S, 4, 4>> es(xtx);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > es.eigenvalues()(3) * S(1e-6))) return false;
  const Eigen::Matrix<S, 4, 3> sol = xtx.ldlt().solve(xty);
  const Mat3<S> a = sol.template topRows<3>().transpose();
  const Vec3<S> d = sol.row(3).transpose();
  // Closed-form 3x3 inverse (no LU solver type); A is O(1) in normalised coordinates.
  Mat3<S> a_inv;
  S det = S(0);
  bool invertible = false;
  const S amax = a.cwiseAbs().maxCoeff();
  a.computeInverseAndDetWithCheck(a_inv, det, invertible,
                                  std::numeric_limits<S>::epsilon() * S(100) * amax * amax * amax);
  if (!invertible) return false;
  p->setZero();
  p->template segment<3>(0) = -(a_inv * d);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*p)(AIndex(true, r, c)) = a(r, c);
  return p->allFinite();
}

// Rotates the pass-one A so the reference-direction poses line up (Wahba's problem by SVD).
template <typename S, int N>
void SensorFitter<S, N>::AlignToReferences(VecP* p) const {
  Mat3<S> bmat = Mat3<S>::Zero();
  for (int k = 0; k < poses_->count(); ++k) {
    if (Excluded(k)) continue;
    const Pose<S>& pose = poses_->at(k);
    if (!pose.has_ref_dir) continue;
    const Vec3<S> z = Model(*p, pose, nullptr);
    bmat.noalias() += pose.ref_dir * z.transpose();
  }
  const Eigen::JacobiSVD<Mat3<S>> svd(bmat, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3<S> d = Mat3<S>::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < S(0) ? S(-1) : S(1);
  const Mat3<S> rot = svd.matrixU() * d * svd.matrixV().transpose();
  const Mat3<S> a = rot * MatA(*p);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*p)(AIndex(true, r, c)) = a(r, c);
}

template <typename S, int N>
FitError SensorFitter<S, N>::Begin(const PoseSource<S>& poses, const FitParams<S>& params,
                                   const bool* exclude) {
  state_ = FitState::kFailed;
  error_ = FitError::kNotStarted;
  poses_ = &poses;
  params_ = params;
  iterations_ = 0;
  warnings_ = 0;
  lambda_ = S(1e-3);
  n_params_ = 0;
  const int np = poses.count();
  for (int k = 0; k < N; ++k)
    excluded_[static_cast<std::size_t>(k)] = (exclude != nullptr && k < np && exclude[k]);

  // Validate and gather ranges.
  int n_used = 0;
  Vec3<S> lo = Vec3<S>::Constant(std::numeric_limits<S>::max());
  Vec3<S> hi = -lo;
  S mag_sum = S(0);
  int mag_n = 0;
  S t_min = std::numeric_limits<S>::max();
  S t_max = -t_min;
  S t_sum = S(0);
  bool all_temp = true;
  for (int k = 0; k < np; ++k) {
    const Pose<S>& p = poses.at(k);
    if (!math::AllFinite(p.raw) || !std::isfinite(p.ref_magnitude) || p.ref_magnitude < S(0) ||
        (p.has_ref_dir && !math::AllFinite(p.ref_dir)) || (p.has_temp && !std::isfinite(p.temp_c))) {
      return error_ = FitError::kNonFinite;
    }
    if (Excluded(k)) continue;
    ++n_used;
    lo = lo.cwiseMin(p.raw);
    hi = hi.cwiseMax(p.raw);
    if (p.ref_magnitude > S(0)) {
      mag_sum += p.ref_magnitude;
      ++mag_n;
    }
    if (p.has_temp) {
      t_min = std::min(t_min, p.temp_c);
      t_max = std::max(t_max, p.temp_c);
      t_sum += p.temp_c;
    } else {
      all_temp = false;
    }
  }
  // The minimum follows from the unknowns (checked below: more residuals than unknowns), not a fixed count.
  if (n_used < params_.min_poses || n_used < 4) return error_ = FitError::kTooFewPoses;
  if (mag_n == 0) return error_ = FitError::kNoReference;
  mag_scale_ = mag_sum / static_cast<S>(mag_n);
  offset_ = (lo + hi) / S(2);
  halfspan_ = (hi - lo) / S(2);
  for (int i = 0; i < 3; ++i) {
    if (!(halfspan_(i) > S(0))) return error_ = FitError::kCoplanar;
  }
  t_cal_c_ = all_temp ? t_sum / static_cast<S>(n_used) : S(25);

  // Coplanarity: smallest/largest eigenvalue of the scatter of the readings, scaled by one common factor (a
  // per-axis scale would stretch a tilted plane's thin direction).
  {
    const S common = halfspan_.maxCoeff();
    Vec3<S> mean = Vec3<S>::Zero();
    for (int k = 0; k < np; ++k)
      if (!Excluded(k)) mean += (poses.at(k).raw - offset_) / common;
    mean /= static_cast<S>(n_used);
    Mat3<S> scatter = Mat3<S>::Zero();
    for (int k = 0; k < np; ++k) {
      if (Excluded(k)) continue;
      const Vec3<S> d = (poses.at(k).raw - offset_) / common - mean;
      scatter.noalias() += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Mat3<S>> es(scatter);
    if (es.info() != Eigen::Success ||
        !(es.eigenvalues()(0) > params_.coplanar_ratio * es.eigenvalues()(2))) {
      return error_ = FitError::kCoplanar;
    }
  }

  // Model choice: full A when two non-parallel reference directions are known.
  full12_ = false;
  if (params_.use_ref_dirs) {
    bool have_first = false;
    Vec3<S> first_dir = Vec3<S>::Zero();
    for (int k = 0; k < np && !full12_; ++k) {
      const Pose<S>& p = poses.at(k);
      if (Excluded(k) || !p.has_ref_dir || !(p.ref_magnitude > S(0))) continue;
      if (!have_first) {
        have_first = true;
        first_dir = p.ref_dir;
      } else if (p.ref_dir.cross(first_dir).norm() > S(0.3)) {
        full12_ = true;
      }
    }
  }
  temp_ = params_.fit_temperature && all_temp && (t_max - t_min) >= params_.min_temp_span_c;
  if (!temp_ && all_temp) {
    for (int k = 0; k < np; ++k) {
      if (std::abs(poses.at(k).temp_c - t_cal_c_) > params_.max_temp_dev_c)
        warnings_ |= kWarnTemperatureSpread;
    }
  }
  const int n_a = full12_ ? 9 : 6;
  ib1_ = 3 + n_a;
  ic_ = ib1_ + 3;
  n_params_ = 3 + n_a + (temp_ ? 4 : 0);

  // Pass one. The temperature terms start at zero.
  p_.setZero();
  bool ok = false;
  if (full12_) ok = PassOneLinear(&p_);
  if (!ok) {
    ok = PassOneEllipsoid(&p_);
    if (!ok) {  // fall back to the normalisation itself: centred, unit half range
      p_.setZero();
      for (int i = 0; i < 3; ++i) p_(AIndex(full12_, i, i)) = S(1);
      ok = true;
    }
    if (full12_) AlignToReferences(&p_);
  }
  phase_ = Phase::kSolve;
  if (params_.poses_per_step > 0) {
    // The first cost comes from the first Step() calls; the residual count is known now.
    int n_res = 0;
    for (int k = 0; k < np; ++k) {
      if (!Excluded(k)) n_res += UsesVector(poses.at(k)) ? 3 : 1;
    }
    if (n_res <= n_params_) return error_ = FitError::kTooFewPoses;
    phase_ = Phase::kInitialCost;
    next_pose_ = 0;
    acc_ = Eval{MatP::Zero(), VecP::Zero(), S(0), 0};
  } else {
    if (!Evaluate(p_, &cur_)) return error_ = FitError::kDiverged;
    if (cur_.n_res <= n_params_) return error_ = FitError::kTooFewPoses;
  }
  state_ = FitState::kRunning;
  error_ = FitError::kNone;
  return error_;
}

template <typename S, int N>
FitState SensorFitter<S, N>::Step() {
  if (state_ != FitState::kRunning) return state_;
  const int block = params_.poses_per_step;
  if (phase_ == Phase::kInitialCost) {
    if (!EvaluateBlock(p_, &acc_, &next_pose_, block)) return state_;
    cur_ = acc_;
    if (!std::isfinite(cur_.cost)) {
      error_ = FitError::kDiverged;
      return state_ = FitState::kFailed;
    }
    if (cur_.n_res <= n_params_) {
      error_ = FitError::kTooFewPoses;
      return state_ = FitState::kFailed;
    }
    phase_ = Phase::kSolve;
    return state_;
  }
  if (phase_ == Phase::kTrialCost) {
    if (!EvaluateBlock(trial_, &acc_, &next_pose_, block)) return state_;
    phase_ = Phase::kSolve;
    return Decide();
  }
  ++iterations_;
  if (iterations_ > params_.max_iterations) {
    error_ = FitError::kNotConverged;
    return state_ = FitState::kFailed;
  }
  MatP a = cur_.H;
  for (int i = 0; i < kMaxParams; ++i) {
    if (i < n_params_) {
      a(i, i) += lambda_ * std::max(cur_.H(i, i), S(1e-12));
    } else {
      a(i, i) = S(1);  // unused parameters: identity row, zero gradient -> zero step
    }
  }
  Eigen::LDLT<MatP> ldlt(a);
  delta_ = ldlt.solve(-cur_.g);
  if (ldlt.info() != Eigen::Success || !delta_.allFinite()) {
    error_ = FitError::kDiverged;
    return state_ = FitState::kFailed;
  }
  trial_ = p_ + delta_;
  acc_ = Eval{MatP::Zero(), VecP::Zero(), S(0), 0};
  next_pose_ = 0;
  if (block > 0) {
    phase_ = Phase::kTrialCost;  // the trial's cost over the next calls
    return state_;
  }
  EvaluateBlock(trial_, &acc_, &next_pose_, 0);
  return Decide();
}

template <typename S, int N>
FitState SensorFitter<S, N>::Decide() {
  const Eval& e = acc_;
  const bool finite = std::isfinite(e.cost);
  // Convergence tolerances scale with the scalar's resolution.
  const S eps = std::numeric_limits<S>::epsilon();
  const S step_tol = std::sqrt(eps) * S(0.1);
  if (finite && e.cost <= cur_.cost) {
    const S decrease = cur_.cost - e.cost;
    p_ = trial_;
    cur_ = e;
    lambda_ = std::max(lambda_ * S(0.1), S(1e-9));
    if (delta_.norm() < step_tol * (S(1) + p_.norm()) || decrease <= eps * S(10) * (cur_.cost + eps)) {
      return state_ = FitState::kConverged;
    }
  } else {
    lambda_ *= S(10);
    if (lambda_ > S(1e8)) {
      // No descent even with a tiny gradient step: at the numerical floor of the minimum.
      if (std::isfinite(cur_.cost)) return state_ = FitState::kConverged;
      error_ = FitError::kDiverged;
      return state_ = FitState::kFailed;
    }
  }
  return state_;
}

template <typename S, int N>
FitState SensorFitter<S, N>::Run(const PoseSource<S>& poses, const FitParams<S>& params,
                                 const bool* exclude) {
  if (Begin(poses, params, exclude) != FitError::kNone) return state_;
  while (Step() == FitState::kRunning) {
  }
  return state_;
}

template <typename S, int N>
void SensorFitter<S, N>::MakeReport(FitReport<S, N>* out) const {
  FitReport<S, N>& r = *out;
  r = FitReport<S, N>{};
  r.error = error_;
  r.iterations = iterations_;
  r.warnings = warnings_;
  if (poses_ == nullptr || error_ == FitError::kNotStarted ||
      (state_ != FitState::kConverged && state_ != FitState::kFailed)) {
    if (state_ == FitState::kRunning) r.error = FitError::kNotConverged;
    return;
  }
  if (state_ == FitState::kFailed && n_params_ == 0) return;  // Begin() failed: nothing was fitted
  const int np = poses_->count();
  r.parameters_determined = full12_ ? 12 : 9;
  r.temperature_fitted = temp_;
  r.n_residuals = cur_.n_res;
  r.n_unknowns = n_params_;
  for (int k = 0; k < np; ++k) {
    if (k < N) r.excluded[static_cast<std::size_t>(k)] = Excluded(k);
    if (!Excluded(k)) ++r.n_poses_used;
  }

  // Model in raw/output units: A_out = M A' diag(1/h), b = o + h .* b', b1 = h .* b1'.
  const Mat3<S> a_norm = MatA(p_);
  SensorModel<S>& m = r.model;
  m.matrix = mag_scale_ * a_norm * halfspan_.cwiseInverse().asDiagonal();
  m.bias = offset_ + halfspan_.cwiseProduct(p_.template segment<3>(0));
  m.t_cal_c = t_cal_c_;
  m.has_temperature = temp_;
  if (temp_) {
    m.bias_drift_per_c = halfspan_.cwiseProduct(p_.template segment<3>(ib1_));
    m.scale_drift_per_c = p_(ic_);
  }

  // Standard errors from sigma^2 (J^T J)^-1.
  const int dof = cur_.n_res - n_params_;
  const S sigma2 = dof > 0 ? cur_.cost / static_cast<S>(dof) : S(0);
  r.residual_rms = mag_scale_ * std::sqrt(cur_.cost / static_cast<S>(std::max(cur_.n_res, 1)));
  MatP h = cur_.H;
  for (int i = n_params_; i < kMaxParams; ++i) h(i, i) = S(1);
  // Jacobi-scale H so that the reciprocal condition estimate measures parameter determinacy, not units.
  VecP dscale;
  for (int i = 0; i < kMaxParams; ++i)
    dscale(i) = S(1) / std::sqrt(std::max(h(i, i), std::numeric_limits<S>::min()));
  const MatP hs = dscale.asDiagonal() * h * dscale.asDiagonal();
  const Eigen::LDLT<MatP> ldlt(hs);
  const bool singular = ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
                        !(ldlt.rcond() > std::numeric_limits<S>::epsilon() * S(1000));
  if (!singular) {
    // Only the diagonal of the covariance is reported: one vector solve per parameter (no matrix solve, whose
    // blocked triangular kernels cost more compile time than the whole rest of the fit).
    VecP cov_diag = VecP::Zero();
    for (int i = 0; i < n_params_; ++i) {
      const VecP col = ldlt.solve(VecP::Unit(i));
      cov_diag(i) = dscale(i) * dscale(i) * col(i) * sigma2;
    }
    for (int i = 0; i < 3; ++i) r.bias_std(i) = halfspan_(i) * std::sqrt(std::max(cov_diag(i), S(0)));
    for (int rr = 0; rr < 3; ++rr) {
      for (int c = 0; c < 3; ++c) {
        const int i = AIndex(full12_, rr, c);
        if (i >= 0) r.matrix_std(rr, c) = mag_scale_ / halfspan_(c) * std::sqrt(std::max(cov_diag(i), S(0)));
      }
    }
    if (temp_) {
      for (int i = 0; i < 3; ++i)
        r.bias_drift_std(i) = halfspan_(i) * std::sqrt(std::max(cov_diag(ib1_ + i), S(0)));
      r.scale_drift_std = std::sqrt(std::max(cov_diag(ic_), S(0)));
    }
  }

  // Per-pose residuals, robust sigma (1.4826 MAD of the residual components), outliers, coverage. With more
  // than N poses (a streamed source) the median comes from every stride-th pose and the per-pose arrays hold
  // the first N; the outlier count covers all poses (a second pass).
  auto residual_of = [&](const Pose<S>& pose, Vec3<S>* z_out) {
    const Vec3<S> z = Model(p_, pose, nullptr);
    if (z_out != nullptr) *z_out = z;
    const S mk = pose.ref_magnitude / mag_scale_;
    if (UsesVector(pose)) {
      const Vec3<S> rv = z - mk * pose.ref_dir;
      Eigen::Index imax = 0;
      rv.cwiseAbs().maxCoeff(&imax);
      return rv(imax);
    }
    return MagnitudeOf(p_, pose, z) - mk;
  };
  const int stride = np > N ? (np + N - 1) / N : 1;
  std::array<S, N> absres{};
  int n_abs = 0;
  Vec3<S> u_sum = Vec3<S>::Zero();
  Mat3<S> uu = Mat3<S>::Zero();
  int n_u = 0;
  static constexpr S kAxisCos = S(0.8660254);  // cos 30 deg
  std::array<bool, 6> axis_hit{};
  S floor_sum = S(0);  // sum over residual components of 1 / samples of the pose (noise floor)
  S pooled_sq = S(0);  // sum of (n - 1) raw_std^2 over averaged poses
  S pooled_dof = S(0);
  const S tw2 = params_.tangential_weight * params_.tangential_weight;
  for (int k = 0; k < np; ++k) {
    const Pose<S>& pose = poses_->at(k);
    Vec3<S> z;
    const S res = residual_of(pose, &z);
    const auto uk = static_cast<std::size_t>(k);
    if (k < N) r.pose_residual[uk] = res * mag_scale_;
    if (!Excluded(k) && k % stride == 0 && n_abs < N)
      absres[static_cast<std::size_t>(n_abs++)] = std::abs(res);
    if (k < N && std::abs(pose.temp_c - t_cal_c_) > params_.max_temp_dev_c && pose.has_temp)
      r.temp_off[uk] = true;
    if (Excluded(k)) continue;
    const S ns = static_cast<S>(pose.n_samples > 0 ? pose.n_samples : 1u);
    floor_sum += (UsesVector(pose) ? S(1) + S(2) * tw2 : S(1)) / ns;
    if (pose.n_samples > 1) {
      pooled_sq += (ns - S(1)) * pose.raw_std * pose.raw_std;
      pooled_dof += ns - S(1);
    }
    const S nz = z.norm();
    if (pose.ref_magnitude > S(0) && nz > S(0)) {
      const Vec3<S> u = z / nz;
      u_sum += u;
      uu.noalias() += u * u.transpose();
      ++n_u;
      for (int i = 0; i < 3; ++i) {
        if (u(i) > kAxisCos) axis_hit[static_cast<std::size_t>(2 * i)] = true;
        if (u(i) < -kAxisCos) axis_hit[static_cast<std::size_t>(2 * i + 1)] = true;
      }
    }
  }
  S sigma = S(0);
  if (n_abs > 0) {
    auto mid = absres.begin() + n_abs / 2;
    std::nth_element(absres.begin(), mid, absres.begin() + n_abs);
    sigma = S(1.4826) * *mid;
  }
  // Floor: never flag below 1e-6 of the reference magnitude (noise-free synthetic data).
  sigma = std::max(sigma, S(1e-6));
  r.residual_sigma = sigma * mag_scale_;
  for (int k = 0; k < np; ++k) {
    const S res = k < N ? r.pose_residual[static_cast<std::size_t>(k)]
                        : residual_of(poses_->at(k), nullptr) * mag_scale_;
    if (std::abs(res) > params_.outlier_sigma * r.residual_sigma) {
      if (k < N) r.outlier[static_cast<std::size_t>(k)] = true;
      ++r.n_outliers;
    }
  }
  if (r.n_outliers > 0) r.warnings |= kWarnOutliers;

  // Noise: per-sample noise in the output unit (given, estimated from the samples in raw units, or pooled
  // from the poses' own scatter), converted with the fitted scale |det A|^(1/3) (output unit per raw unit).
  const S scale = std::cbrt(std::abs(m.matrix.determinant()));
  if (params_.noise_out > S(0)) {
    r.noise_source = NoiseSource::kGiven;
    r.noise_out = params_.noise_out;
  } else if (params_.noise_raw > S(0)) {
    r.noise_source = NoiseSource::kSamples;
    r.noise_out = params_.noise_raw * scale;
  } else if (pooled_dof > S(0) && pooled_sq > S(0)) {
    r.noise_source = NoiseSource::kPoses;
    r.noise_out = std::sqrt(pooled_sq / pooled_dof) * scale;
  }
  if (r.noise_source != NoiseSource::kNone && cur_.n_res > 0) {
    r.noise_floor = r.noise_out * std::sqrt(floor_sum / static_cast<S>(cur_.n_res));
    if (r.noise_floor > S(0)) r.noise_ratio = r.residual_rms / r.noise_floor;
  }
  if (static_cast<S>(cur_.n_res) < params_.good_dof_factor * static_cast<S>(n_params_))
    r.warnings |= kWarnFewSpareDof;
  Coverage<S>& cov = r.coverage;
  for (bool hit : axis_hit) cov.axes_covered += hit ? 1 : 0;
  if (n_u > 0) {
    cov.mean_resultant = (u_sum / static_cast<S>(n_u)).norm();
    Eigen::SelfAdjointEigenSolver<Mat3<S>> ues(uu / static_cast<S>(n_u));
    cov.min_spread = ues.eigenvalues()(0);
  }
  cov.poor = cov.axes_covered < 6 || cov.mean_resultant > S(0.3) || cov.min_spread < S(0.05);
  if (cov.poor) r.warnings |= kWarnPoorCoverage;

  // Verdict.
  if (r.error == FitError::kNone) {
    if (singular) {
      r.error = FitError::kSingular;
    } else if (r.noise_floor > S(0)) {
      if (r.noise_ratio > params_.max_noise_ratio &&
          r.residual_rms > params_.residual_tolerance_rel * mag_scale_)
        r.error = FitError::kAboveNoise;
    } else if (r.residual_rms > params_.max_residual_rel * mag_scale_) {
      r.error = FitError::kResidualTooLarge;
    }
  }
  r.usable = r.error == FitError::kNone && state_ == FitState::kConverged;
}

}  // namespace tn::calib
