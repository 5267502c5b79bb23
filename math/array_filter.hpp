// Accelerometer-array decoder that uses the dynamics: an extended Kalman filter with the angular rate omega,
// the angular acceleration alpha and the centroid specific force a_c as states (Skog, Nilsson, Händel &
// Nehorai, "Inertial sensor arrays, maximum likelihood, and Cramér-Rao bound", IEEE TSP 64(16), 2016,
// sections II-III: the measurement model; Carlsson, Skog & Jaldén, "Self-calibration of inertial sensor
// arrays", IEEE Sensors Journal 21(6), 2021: the state-space form with omega propagated by alpha).
//
// State x = [omega (3), alpha (3), a_c (3)], body frame. Process model over a step dt:
//
//   omega <- omega + alpha dt,   alpha <- phi alpha + w_alpha,   a_c <- a_c + w_a,
//
// alpha a first-order Gauss-Markov process (phi = exp(-dt / tau); tau = 0: a random walk, phi = 1) driven by
// a white angular jerk of density q_alpha = alpha_walk^2 ((rad/s^2)^2 / s), so the discrete noise of (omega,
// alpha) per axis is q_alpha [dt^3/3, dt^2/2; dt^2/2, dt] (exact for the random walk, first order in dt / tau
// for the Gauss-Markov case), plus an optional omega random walk; a_c is a random walk (q_a = accel_walk^2
// dt).
//
// Measurements: every triaxial accelerometer i (position r_i from the centroid of the positions) reads, after
// its mounting rotation C_body_from_sensor,
//
//   f_i = a_c + alpha x r_i + omega x (omega x r_i),
//   d f_i / d omega = (omega . r_i) I + omega r_i^T - 2 r_i omega^T,  d f_i / d alpha = -[r_i]x,  d f_i / d
//   a_c = I,
//
// and, when the array carries gyros (one triaxial gyro per position, e.g. the MIMU4444 board), gyro i reads
// omega (after the same rotation). All 3N accelerometer readings (and 3N gyro readings) correct the state,
// one sensor (a 3 x 3 innovation) at a time, each relinearised at the latest estimate.
//
// Why a filter: one sample's readings fix omega only through the centripetal products omega omega^T, i.e. up
// to its sign and with a noise that grows as the rate falls (math/accel_array.hpp). Here omega is a state
// carried by the measured angular acceleration, so its sign comes from the dynamics, and near zero rate the
// estimate is the integral of alpha (zero-mean noise), not the square root of a noisy square (biased upward).
// The filter also works on planar arrays (e.g. the 2 mm thick MIMU4444 board): there the readings alone
// cannot give all of W, but with alpha = d omega / dt the state is observable while the array turns.
//
// Pure math: no heap, no I/O, fixed-size Eigen, bounded loops; float on the unit, double on the host
// (reference, tnav decode --filter). See docs/accel_array.md "The array filter".
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "math/result.hpp"

namespace tn::math {

/// Errors from building or running an ArrayFilter.
enum class ArrayFilterError : uint8_t {
  kNone = 0,
  kNonFinitePosition,  ///< a position or rotation entry is NaN or infinite
  kDegenerateLayout,   ///< all positions coincide (largest spread below 1 mm^2): no rotation is observable
  kBadRotation,        ///< a mounting rotation is not orthonormal with det +1 (tolerance 1e-3)
  kBadParams,          ///< a noise parameter is not finite or not positive (time constants: negative)
  kNonFiniteInput,     ///< a reading is NaN or infinite (filter state unchanged)
  kBadTimeStep,        ///< dt_s is negative or not finite (filter state unchanged)
  kDiverged,           ///< the update gave a non-finite state; the filter was restarted at rest (Reset())
  kAnisotropicLayout,  ///< ArrayRateFilter: P^T P of the layout is not a multiple of I (within 1e-3)
};

/// Human-readable text for an ArrayFilterError (static storage).
const char* ArrayFilterErrorText(ArrayFilterError e);

/// Tunables: noise densities and initial uncertainty. Defaults suit the seed's 100 mm cube (5 mg per axis at
/// 200 Hz, hand-held motion); docs/accel_array.md "The array filter" gives the values chosen for the MIMU4444
/// board.
template <typename T>
struct ArrayFilterParams {
  T accel_noise_mps2 = T(0.049);         ///< white noise of one accelerometer axis, 1 sigma, m/s^2 per sample
  T gyro_noise_radps = T(0.01);          ///< white noise of one gyro axis, 1 sigma, rad/s per sample
  T alpha_walk_radps2_per_rts = T(100);  ///< angular jerk density sqrt(q_alpha), rad/s^2 per sqrt(s)
  T alpha_time_constant_s = T(0);        ///< Gauss-Markov time constant of alpha, s (0: random walk)
  T omega_walk_radps_per_rts = T(0);     ///< extra omega random walk (model error), rad/s per sqrt(s)
  T accel_walk_mps2_per_rts = T(50);     ///< centroid specific-force random walk, m/s^2 per sqrt(s)
  T initial_omega_sigma_radps = T(0.01);  ///< 1 sigma of omega at start and after Reset(), rad/s
  T initial_alpha_sigma_radps2 = T(1);    ///< 1 sigma of alpha at start and after Reset(), rad/s^2
  T initial_accel_sigma_mps2 = T(20);     ///< 1 sigma of a_c at start and after Reset(), m/s^2
  /// A sensor whose reading has an axis at or beyond this magnitude is skipped for the sample (saturation),
  /// m/s^2; 0: no limit.
  T accel_limit_mps2 = T(0);
  /// Same for the gyros, rad/s; 0: no limit.
  T gyro_limit_radps = T(0);
  /// Measurement update: 1 corrects one sensor at a time (a 3 x 3 innovation each, relinearised after each
  /// sensor: the cheapest form, for the unit); K > 1 runs K Gauss-Newton iterations of the whole update at
  /// once (iterated EKF in information form, 9 x 9 solves; all sensors linearised at each iterate). 1..8.
  int update_iterations = 1;
};

/// One filtered sample, body frame, with its 1-sigma uncertainties (square roots of the covariance diagonal).
template <typename T>
struct ArrayFilterOutput {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Vec3 a_c_mps2 = Vec3::Zero();            ///< specific force at the centroid of the positions, m/s^2
  Vec3 alpha_radps2 = Vec3::Zero();        ///< angular acceleration, rad/s^2
  Vec3 omega_radps = Vec3::Zero();         ///< angular rate, rad/s
  Vec3 omega_sigma_radps = Vec3::Zero();   ///< 1 sigma of omega per axis, rad/s
  Vec3 alpha_sigma_radps2 = Vec3::Zero();  ///< 1 sigma of alpha per axis, rad/s^2
  uint8_t accels_used = 0;                 ///< accelerometers that corrected this sample (others saturated)
  uint8_t gyros_used = 0;                  ///< gyros that corrected this sample
};

template <typename T>
class ArrayRateFilter;

/// Extended Kalman filter for N triaxial accelerometers (and optionally N triaxial gyros at the same
/// positions), N >= 2 fixed at compile time; no heap.
template <typename T, int N>
class ArrayFilter {
  static_assert(N >= 2 && N <= 32, "an array filter needs 2..32 triaxial sensors");

 public:
  static constexpr int kStates = 9;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using VecX = Eigen::Matrix<T, kStates, 1>;
  using MatX = Eigen::Matrix<T, kStates, kStates>;
  using Positions = std::array<Vec3, N>;
  using Rotations = std::array<Mat3, N>;
  using Readings = std::array<Vec3, N>;

  ArrayFilter() = default;  ///< unusable placeholder; build with Create

  /// Builds a filter from the sensor positions r_body_m (body frame, m, any origin: a_c refers to their
  /// centroid) and optional mounting rotations C_body_from_sensor (nullptr: aligned with the body axes; the
  /// gyro at position i shares rotation i). Starts at rest (omega = alpha = 0, a_c unknown). Errors:
  /// kNonFinitePosition, kDegenerateLayout, kBadRotation, kBadParams.
  static Result<ArrayFilter, ArrayFilterError> Create(const Positions& r_body_m,
                                                      const Rotations* c_body_from_sensor,
                                                      const ArrayFilterParams<T>& params);

  /// One sample: propagates by dt_s (0 allowed: no propagation) and corrects with the N accelerometer
  /// readings (sensor frames, m/s^2) and, when gyro_radps is not null, the N gyro readings (sensor frames,
  /// rad/s). Errors: kNonFiniteInput, kBadTimeStep (state unchanged); kDiverged (the filter restarted at
  /// rest).
  Result<ArrayFilterOutput<T>, ArrayFilterError> Update(const Readings& accel_mps2,
                                                        const Readings* gyro_radps, T dt_s);

  /// Restarts at a known rate (at rest: zero; or a gyro reading) with the initial uncertainties of the
  /// params.
  void Reset(const Vec3& omega_radps = Vec3::Zero());

  const VecX& state() const { return x_; }
  const MatX& covariance() const { return P_; }
  const ArrayFilterParams<T>& params() const { return params_; }
  /// Positions relative to their centroid, body frame, m.
  const Positions& r_centred_m() const { return r_; }
  /// Sensors skipped so far because a reading reached its limit (accelerometers + gyros).
  uint32_t saturated_count() const { return saturated_count_; }

 private:
  friend class ArrayRateFilter<T>;  // shares the parameter check
  static bool ParamsOk(const ArrayFilterParams<T>& p);
  void Propagate(T dt_s);
  // Corrects with one 3-vector measurement z = h(x) + v, v ~ N(0, r_var I), Jacobian H (3 x 9).
  void Correct(const Vec3& innovation, const Eigen::Matrix<T, 3, kStates>& H, T r_var);
  // Accelerometer i's body-frame reading model at x: h and its Jacobian.
  void AccelModel(const VecX& x, int i, Vec3* h, Eigen::Matrix<T, 3, kStates>* H) const;
  // The iterated update over all used sensors (update_iterations > 1). use[i]: accelerometer i not saturated.
  void CorrectIterated(const Readings& f_body, const std::array<bool, N>& use, const Readings* g_body,
                       const std::array<bool, N>& use_g);
  ArrayFilterOutput<T> Output() const;

  Positions r_{};
  Rotations rot_{};
  bool has_rotations_ = false;
  ArrayFilterParams<T> params_{};
  VecX x_ = VecX::Zero();
  MatX P_ = MatX::Identity();
  uint32_t saturated_count_ = 0;
};

// ---------------------------------------------------------------------------------------------------------------
// Implementation (header-only template; explicit instantiations for <float,4>, <double,4>, <double,8> in
// array_filter.cpp).

template <typename T, int N>
bool ArrayFilter<T, N>::ParamsOk(const ArrayFilterParams<T>& p) {
  const T positive[] = {p.accel_noise_mps2,        p.gyro_noise_radps,          p.alpha_walk_radps2_per_rts,
                        p.accel_walk_mps2_per_rts, p.initial_omega_sigma_radps, p.initial_alpha_sigma_radps2,
                        p.initial_accel_sigma_mps2};
  for (T v : positive) {
    if (!(v > T(0)) || !std::isfinite(v)) return false;
  }
  const T non_negative[] = {p.alpha_time_constant_s, p.omega_walk_radps_per_rts, p.accel_limit_mps2,
                            p.gyro_limit_radps};
  for (T v : non_negative) {
    if (!(v >= T(0)) || !std::isfinite(v)) return false;
  }
  return p.update_iterations >= 1 && p.update_iterations <= 8;
}

template <typename T, int N>
Result<ArrayFilter<T, N>, ArrayFilterError> ArrayFilter<T, N>::Create(const Positions& r_body_m,
                                                                      const Rotations* c_body_from_sensor,
                                                                      const ArrayFilterParams<T>& params) {
  ArrayFilter f;
  Vec3 c = Vec3::Zero();
  for (const Vec3& r : r_body_m) {
    if (!r.allFinite()) return ArrayFilterError::kNonFinitePosition;
    c += r;
  }
  c /= T(N);
  T spread_m2 = T(0);
  for (int i = 0; i < N; ++i) {
    const size_t k = static_cast<size_t>(i);
    f.r_[k] = r_body_m[k] - c;
    spread_m2 += f.r_[k].squaredNorm();
  }
  if (!(spread_m2 >= T(1e-6))) return ArrayFilterError::kDegenerateLayout;
  f.has_rotations_ = c_body_from_sensor != nullptr;
  for (int i = 0; i < N; ++i) {
    const size_t k = static_cast<size_t>(i);
    if (c_body_from_sensor == nullptr) {
      f.rot_[k].setIdentity();
      continue;
    }
    const Mat3& C = (*c_body_from_sensor)[k];
    if (!C.allFinite()) return ArrayFilterError::kNonFinitePosition;
    const T orth = (C.transpose() * C - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (!(orth < T(1e-3)) || !(C.determinant() > T(0))) return ArrayFilterError::kBadRotation;
    f.rot_[k] = C;
  }
  if (!ParamsOk(params)) return ArrayFilterError::kBadParams;
  f.params_ = params;
  f.Reset();
  return f;
}

template <typename T, int N>
void ArrayFilter<T, N>::Reset(const Vec3& omega_radps) {
  x_.setZero();
  x_.template segment<3>(0) = omega_radps;
  P_.setZero();
  const T so = params_.initial_omega_sigma_radps, sa = params_.initial_alpha_sigma_radps2,
          sf = params_.initial_accel_sigma_mps2;
  for (int k = 0; k < 3; ++k) {
    P_(k, k) = so * so;
    P_(3 + k, 3 + k) = sa * sa;
    P_(6 + k, 6 + k) = sf * sf;
  }
}

template <typename T, int N>
void ArrayFilter<T, N>::Propagate(T dt_s) {
  if (!(dt_s > T(0))) return;
  const T phi = params_.alpha_time_constant_s > T(0) ? std::exp(-dt_s / params_.alpha_time_constant_s) : T(1);
  // x <- F x with F = [I dt I 0; 0 phi I 0; 0 0 I]; P <- F P F^T + Q, written out per 3x3 block (F is
  // sparse).
  x_.template segment<3>(0) += dt_s * x_.template segment<3>(3);
  x_.template segment<3>(3) *= phi;
  // Rows: omega rows += dt * alpha rows; alpha rows *= phi. Then the same on the columns.
  for (int c = 0; c < kStates; ++c) {
    for (int k = 0; k < 3; ++k) {
      P_(k, c) += dt_s * P_(3 + k, c);
      P_(3 + k, c) *= phi;
    }
  }
  for (int r = 0; r < kStates; ++r) {
    for (int k = 0; k < 3; ++k) {
      P_(r, k) += dt_s * P_(r, 3 + k);
      P_(r, 3 + k) *= phi;
    }
  }
  const T qa = params_.alpha_walk_radps2_per_rts * params_.alpha_walk_radps2_per_rts;
  const T qw = params_.omega_walk_radps_per_rts * params_.omega_walk_radps_per_rts;
  const T qf = params_.accel_walk_mps2_per_rts * params_.accel_walk_mps2_per_rts;
  const T dt2 = dt_s * dt_s;
  for (int k = 0; k < 3; ++k) {
    P_(k, k) += qa * dt2 * dt_s / T(3) + qw * dt_s;
    P_(k, 3 + k) += qa * dt2 / T(2);
    P_(3 + k, k) += qa * dt2 / T(2);
    P_(3 + k, 3 + k) += qa * dt_s;
    P_(6 + k, 6 + k) += qf * dt_s;
  }
}

template <typename T, int N>
void ArrayFilter<T, N>::Correct(const Vec3& innovation, const Eigen::Matrix<T, 3, kStates>& H, T r_var) {
  const Eigen::Matrix<T, kStates, 3> PHt = P_ * H.transpose();
  Mat3 S = H * PHt;
  for (int k = 0; k < 3; ++k) S(k, k) += r_var;
  const Mat3 S_inv =
      S.inverse();  // 3 x 3, symmetric positive definite (r_var > 0): closed-form cofactor inverse
  const Eigen::Matrix<T, kStates, 3> K = PHt * S_inv;
  x_ += K * innovation;
  // P <- P - K H P = P - K (P H^T)^T; symmetrised to keep float rounding from making it asymmetric.
  P_ -= K * PHt.transpose();
  const MatX Ps = T(0.5) * (P_ + P_.transpose());
  P_ = Ps;
}

template <typename T, int N>
void ArrayFilter<T, N>::AccelModel(const VecX& x, int i, Vec3* h, Eigen::Matrix<T, 3, kStates>* H) const {
  const Vec3 w = x.template segment<3>(0);
  const Vec3 al = x.template segment<3>(3);
  const Vec3 ac = x.template segment<3>(6);
  const Vec3& r = r_[static_cast<size_t>(i)];
  *h = ac + al.cross(r) + w.cross(w.cross(r));
  Mat3 r_skew;
  r_skew << T(0), -r(2), r(1), r(2), T(0), -r(0), -r(1), r(0), T(0);
  H->template block<3, 3>(0, 0) = w.dot(r) * Mat3::Identity() + w * r.transpose() - T(2) * r * w.transpose();
  H->template block<3, 3>(0, 3) = -r_skew;
  H->template block<3, 3>(0, 6).setIdentity();
}

template <typename T, int N>
void ArrayFilter<T, N>::CorrectIterated(const Readings& f_body, const std::array<bool, N>& use,
                                        const Readings* g_body, const std::array<bool, N>& use_g) {
  // Gauss-Newton on the MAP cost |x - x0|^2_{P0^-1} + sum |z - h(x)|^2 / r (Bell & Cathey's iterated EKF):
  // x <- x + A^-1 (H^T (z - h(x)) / r - P0^-1 (x - x0)), A = P0^-1 + H^T H / r; P = A^-1 at the last iterate.
  const VecX x0 = x_;
  const Eigen::LDLT<MatX> p0_ldlt(P_);
  const MatX P0_inv = p0_ldlt.solve(MatX::Identity());
  const T ra_inv = T(1) / (params_.accel_noise_mps2 * params_.accel_noise_mps2);
  const T rg_inv = T(1) / (params_.gyro_noise_radps * params_.gyro_noise_radps);
  VecX x = x0;
  MatX A = P0_inv;
  for (int it = 0; it < params_.update_iterations; ++it) {
    A = P0_inv;
    VecX b = -(P0_inv * (x - x0));
    Eigen::Matrix<T, 3, kStates> H;
    Vec3 h;
    for (int i = 0; i < N; ++i) {
      if (!use[static_cast<size_t>(i)]) continue;
      AccelModel(x, i, &h, &H);
      A.noalias() += ra_inv * H.transpose() * H;
      b.noalias() += ra_inv * H.transpose() * (f_body[static_cast<size_t>(i)] - h);
    }
    if (g_body != nullptr) {
      for (int i = 0; i < N; ++i) {
        if (!use_g[static_cast<size_t>(i)]) continue;
        A.template block<3, 3>(0, 0).diagonal().array() += rg_inv;
        b.template segment<3>(0) += rg_inv * ((*g_body)[static_cast<size_t>(i)] - x.template segment<3>(0));
      }
    }
    x += A.ldlt().solve(b);
  }
  x_ = x;
  const MatX P = A.ldlt().solve(MatX::Identity());
  P_ = T(0.5) * (P + P.transpose());
}

template <typename T, int N>
ArrayFilterOutput<T> ArrayFilter<T, N>::Output() const {
  ArrayFilterOutput<T> out;
  out.omega_radps = x_.template segment<3>(0);
  out.alpha_radps2 = x_.template segment<3>(3);
  out.a_c_mps2 = x_.template segment<3>(6);
  for (int k = 0; k < 3; ++k) {
    out.omega_sigma_radps(k) = std::sqrt(std::max(T(0), P_(k, k)));
    out.alpha_sigma_radps2(k) = std::sqrt(std::max(T(0), P_(3 + k, 3 + k)));
  }
  return out;
}

template <typename T, int N>
Result<ArrayFilterOutput<T>, ArrayFilterError> ArrayFilter<T, N>::Update(const Readings& accel_mps2,
                                                                         const Readings* gyro_radps, T dt_s) {
  if (!(dt_s >= T(0)) || !std::isfinite(dt_s)) return ArrayFilterError::kBadTimeStep;
  for (const Vec3& f : accel_mps2) {
    if (!f.allFinite()) return ArrayFilterError::kNonFiniteInput;
  }
  if (gyro_radps != nullptr) {
    for (const Vec3& g : *gyro_radps) {
      if (!g.allFinite()) return ArrayFilterError::kNonFiniteInput;
    }
  }
  Propagate(dt_s);
  uint8_t accels_used = 0, gyros_used = 0;
  // Body-frame readings and which sensors count (not at their limits).
  Readings f_body, g_body;
  std::array<bool, N> use{}, use_g{};
  for (int i = 0; i < N; ++i) {
    const size_t k = static_cast<size_t>(i);
    const Vec3& f_raw = accel_mps2[k];
    use[k] = !(params_.accel_limit_mps2 > T(0) && f_raw.cwiseAbs().maxCoeff() >= params_.accel_limit_mps2);
    f_body[k] = has_rotations_ ? Vec3(rot_[k] * f_raw) : f_raw;
    if (use[k]) {
      ++accels_used;
    } else {
      ++saturated_count_;
    }
    if (gyro_radps == nullptr) continue;
    const Vec3& g_raw = (*gyro_radps)[k];
    use_g[k] = !(params_.gyro_limit_radps > T(0) && g_raw.cwiseAbs().maxCoeff() >= params_.gyro_limit_radps);
    g_body[k] = has_rotations_ ? Vec3(rot_[k] * g_raw) : g_raw;
    if (use_g[k]) {
      ++gyros_used;
    } else {
      ++saturated_count_;
    }
  }
  if (params_.update_iterations > 1) {
    CorrectIterated(f_body, use, gyro_radps != nullptr ? &g_body : nullptr, use_g);
  } else {
    const T ra = params_.accel_noise_mps2 * params_.accel_noise_mps2;
    const T rg = params_.gyro_noise_radps * params_.gyro_noise_radps;
    Eigen::Matrix<T, 3, kStates> H;
    // Gyros first: they are linear in omega, so the accelerometers' centripetal terms are then linearised at
    // a rate that already carries the gyros' information.
    if (gyro_radps != nullptr) {
      H.setZero();
      H.template block<3, 3>(0, 0).setIdentity();
      for (int i = 0; i < N; ++i) {
        if (use_g[static_cast<size_t>(i)])
          Correct(g_body[static_cast<size_t>(i)] - x_.template segment<3>(0), H, rg);
      }
    }
    for (int i = 0; i < N; ++i) {
      if (!use[static_cast<size_t>(i)]) continue;
      Vec3 h;
      AccelModel(x_, i, &h, &H);
      Correct(f_body[static_cast<size_t>(i)] - h, H, ra);
    }
  }
  if (!x_.allFinite() || !P_.allFinite()) {
    Reset();
    return ArrayFilterError::kDiverged;
  }
  ArrayFilterOutput<T> out = Output();
  out.accels_used = accels_used;
  out.gyros_used = gyros_used;
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// The unit's form: the same model on (omega, alpha) alone, corrected by the decoded W.
//
// The readings are linear in (a_c, W) with W = [alpha]x + omega omega^T - |omega|^2 I (f_i = a_c + W r_i),
// so the least-squares W = F P of one sample (the algebraic decoder's, math/accel_array.hpp) holds all the
// readings say about (omega, alpha), and, with the positions centred, its noise is uncorrelated with the
// centroid's (sum_i P_i = 0): a_c drops out and the filter keeps 6 states. When P^T P = m I (the cube, any
// mounting), the nine entries of W have independent noise of variance sigma^2 m, so W splits into nine
// scalar measurements: alpha_x = (W_zy - W_yz) / 2 (variance sigma^2 m / 2, and likewise y, z), the diagonal
// W_jj = omega_j^2 - |omega|^2 (sigma^2 m) and the symmetric off-diagonal (W_jk + W_kj) / 2 = omega_j omega_k
// (sigma^2 m / 2), each a scalar update on two states at most, relinearised at the latest estimate. The
// propagation is ArrayFilter's on the omega, alpha block. Same information as ArrayFilter's per-sensor
// update; it differs only by where the centripetal terms are linearised (measured against ArrayFilter in
// docs/accel_array.md "The array filter on the unit"). About 1/14 of ArrayFilter's instructions per update.
//
// Uses of ArrayFilterParams: accel_noise_mps2, alpha_walk_radps2_per_rts, omega_walk_radps_per_rts,
// initial_omega_sigma_radps, initial_alpha_sigma_radps2 (the a_c, gyro, limit and iteration fields do not
// apply); alpha is a random walk (alpha_time_constant_s must be 0: no exp on the unit's path).
template <typename T>
class ArrayRateFilter {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;

  ArrayRateFilter() = default;  ///< unusable placeholder; build with Create

  /// Builds the filter for the decoder's pseudo-inverse P (N x 3, W = F P for body-frame readings F, 3 x N;
  /// AccelArrayDecoder::P()). Starts at rest. Errors: kNonFinitePosition (P not finite), kAnisotropicLayout
  /// (P^T P not m I within 1e-3 m, or m not positive), kBadParams (as ArrayFilter's, or a non-zero
  /// alpha_time_constant_s).
  template <int N>
  static Result<ArrayRateFilter, ArrayFilterError> Create(const Eigen::Matrix<T, N, 3>& P,
                                                          const ArrayFilterParams<T>& params);

  /// Which of W's nine scalar measurements a sample's update uses.
  enum class Part : uint8_t {
    kAll = 0,      ///< all nine (the per-sample filter)
    kAlpha,        ///< the antisymmetric part (alpha) only
    kDiagonal,     ///< the diagonal (omega_j^2 - |omega|^2) only
    kOffDiagonal,  ///< the symmetric off-diagonal (omega_j omega_k) only
  };

  /// One sample: propagates by dt_s (0: none) and corrects with the decoded W (body frame, rad/s^2), all of
  /// it or one Part (the unit cycles through the three parts, one per sample: a third of the work per
  /// sample; docs/accel_array.md "The array filter on the unit"). The output's a_c_mps2 is zero (the
  /// centroid's specific force is the mean of the readings) and its sensor counts are zero. Errors:
  /// kNonFiniteInput, kBadTimeStep (state unchanged); kDiverged (restarted at rest).
  Result<ArrayFilterOutput<T>, ArrayFilterError> Update(const Mat3& W_radps2, T dt_s, Part part = Part::kAll);

  /// Restarts at a known rate with the params' initial uncertainties.
  void Reset(const Vec3& omega_radps = Vec3::Zero());

  Vec3 omega_radps() const { return Vec3(x_[0], x_[1], x_[2]); }
  Vec3 alpha_radps2() const { return Vec3(x_[3], x_[4], x_[5]); }
  /// Variance of one entry of W, (rad/s^2)^2.
  T w_var() const { return w_var_; }

 private:
  static constexpr int kS = 6;
  void Propagate(T dt_s);
  // z = h(x) + v with dh/dx = ha e_a + hb e_b (a != b), v ~ N(0, r).
  void Correct2(T innovation, int a, T ha, int b, T hb, T r);
  // z = x_a + v.
  void Correct1(T innovation, int a, T r);
  void CorrectWithPHt(T innovation, const T* pht, T s);

  // All zero until Create (a static filter is zero-initialised: no initialised data on the board).
  T qa_ = T(0), qw_ = T(0);              // alpha_walk^2, omega_walk^2
  T p0_omega_ = T(0), p0_alpha_ = T(0);  // initial variances
  T w_var_ = T(0);
  T x_[kS] = {};
  T P_[kS][kS] = {};  // symmetric, both halves kept
};

template <typename T>
template <int N>
Result<ArrayRateFilter<T>, ArrayFilterError> ArrayRateFilter<T>::Create(const Eigen::Matrix<T, N, 3>& P,
                                                                        const ArrayFilterParams<T>& params) {
  if (!P.allFinite()) return ArrayFilterError::kNonFinitePosition;
  T M[3][3] = {};  // P^T P
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < N; ++i) M[j][k] += P(i, j) * P(i, k);
    }
  }
  const T m = (M[0][0] + M[1][1] + M[2][2]) / T(3);
  bool isotropic = m > T(0);
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k)
      isotropic = isotropic && std::fabs(M[j][k] - (j == k ? m : T(0))) <= T(1e-3) * m;
  }
  if (!isotropic) return ArrayFilterError::kAnisotropicLayout;
  if (!ArrayFilter<T, 2>::ParamsOk(params) || params.alpha_time_constant_s != T(0)) {
    return ArrayFilterError::kBadParams;
  }
  ArrayRateFilter f;
  f.qa_ = params.alpha_walk_radps2_per_rts * params.alpha_walk_radps2_per_rts;
  f.qw_ = params.omega_walk_radps_per_rts * params.omega_walk_radps_per_rts;
  f.p0_omega_ = params.initial_omega_sigma_radps * params.initial_omega_sigma_radps;
  f.p0_alpha_ = params.initial_alpha_sigma_radps2 * params.initial_alpha_sigma_radps2;
  f.w_var_ = params.accel_noise_mps2 * params.accel_noise_mps2 * m;
  f.Reset();
  return f;
}

template <typename T>
void ArrayRateFilter<T>::Reset(const Vec3& omega_radps) {
  for (int i = 0; i < kS; ++i) {
    x_[i] = i < 3 ? omega_radps(i) : T(0);
    for (int j = 0; j < kS; ++j) P_[i][j] = T(0);
  }
  for (int k = 0; k < 3; ++k) {
    P_[k][k] = p0_omega_;
    P_[3 + k][3 + k] = p0_alpha_;
  }
}

template <typename T>
void ArrayRateFilter<T>::Propagate(T dt_s) {
  if (!(dt_s > T(0))) return;
  const T dt2 = dt_s * dt_s;
  // P = [A B; B^T C] (omega, alpha blocks), F = [I dt I; 0 I]: A <- A + dt (B + B^T) + dt^2 C, B <- B + dt C
  // (ArrayFilter::Propagate's row and column steps in closed form, phi = 1), then the noise of the header
  // comment; the upper triangle, mirrored.
  for (int i = 0; i < 3; ++i) {
    x_[i] += dt_s * x_[3 + i];
    for (int j = 0; j < 3; ++j) {
      const T c = P_[3 + i][3 + j];
      if (j >= i) P_[i][j] += dt_s * (P_[i][3 + j] + P_[j][3 + i]) + dt2 * c;
      P_[i][3 + j] += dt_s * c;
    }
  }
  for (int i = 0; i < 3; ++i) {
    P_[i][i] += qa_ * dt2 * dt_s / T(3) + qw_ * dt_s;
    P_[i][3 + i] += qa_ * dt2 / T(2);
    P_[3 + i][3 + i] += qa_ * dt_s;
  }
  for (int i = 0; i < kS; ++i) {
    for (int j = 0; j < i; ++j) P_[i][j] = P_[j][i];
  }
}

template <typename T>
void ArrayRateFilter<T>::CorrectWithPHt(T innovation, const T* pht, T s) {
  if (!(s > T(0))) return;  // no information (cannot happen with r > 0 and P >= 0): skipped
  const T inv_s = T(1) / s;
  T k[kS];
#pragma GCC unroll 6
  for (int i = 0; i < kS; ++i) {
    k[i] = pht[i] * inv_s;
    x_[i] += k[i] * innovation;
  }
  // P <- P - K (P H^T)^T on the upper triangle, mirrored (keeps P exactly symmetric).
#pragma GCC unroll 6
  for (int i = 0; i < kS; ++i) {
#pragma GCC unroll 6
    for (int j = i; j < kS; ++j) {
      const T v = P_[i][j] - k[i] * pht[j];
      P_[i][j] = v;
      P_[j][i] = v;
    }
  }
}

template <typename T>
void ArrayRateFilter<T>::Correct2(T innovation, int a, T ha, int b, T hb, T r) {
  T pht[kS];
#pragma GCC unroll 6
  for (int i = 0; i < kS; ++i) pht[i] = P_[i][a] * ha + P_[i][b] * hb;
  CorrectWithPHt(innovation, pht, ha * pht[a] + hb * pht[b] + r);
}

template <typename T>
void ArrayRateFilter<T>::Correct1(T innovation, int a, T r) {
  T pht[kS];
#pragma GCC unroll 6
  for (int i = 0; i < kS; ++i) pht[i] = P_[i][a];
  CorrectWithPHt(innovation, pht, pht[a] + r);
}

template <typename T>
Result<ArrayFilterOutput<T>, ArrayFilterError> ArrayRateFilter<T>::Update(const Mat3& W_radps2, T dt_s,
                                                                          Part part) {
  if (!(dt_s >= T(0)) || !std::isfinite(dt_s)) return ArrayFilterError::kBadTimeStep;
  if (!W_radps2.allFinite()) return ArrayFilterError::kNonFiniteInput;
  Propagate(dt_s);
  const Mat3& W = W_radps2;
  const T r_half = T(0.5) * w_var_;
  // alpha from the antisymmetric part: linear, first, so that the centripetal terms are linearised at a rate
  // already carried by the measured alpha.
  static constexpr int kJ[3] = {2, 0, 1}, kK[3] = {1, 2, 0};  // alpha_k = (W(J,K) - W(K,J)) / 2
  for (int k = 0; k < 3 && (part == Part::kAll || part == Part::kAlpha); ++k) {
    Correct1(T(0.5) * (W(kJ[k], kK[k]) - W(kK[k], kJ[k])) - x_[3 + k], 3 + k, r_half);
  }
  // Diagonal: W_jj = -(omega_k^2 + omega_l^2), k, l the other two axes.
  for (int j = 0; j < 3 && (part == Part::kAll || part == Part::kDiagonal); ++j) {
    const int k = (j + 1) % 3, l = (j + 2) % 3;
    const T h = -(x_[k] * x_[k] + x_[l] * x_[l]);
    Correct2(W(j, j) - h, k, T(-2) * x_[k], l, T(-2) * x_[l], w_var_);
  }
  // Off-diagonal: (W_jk + W_kj) / 2 = omega_j omega_k.
  static constexpr int kA[3] = {0, 0, 1}, kB[3] = {1, 2, 2};
  for (int n = 0; n < 3 && (part == Part::kAll || part == Part::kOffDiagonal); ++n) {
    const int j = kA[n], k = kB[n];
    Correct2(T(0.5) * (W(j, k) + W(k, j)) - x_[j] * x_[k], j, x_[k], k, x_[j], r_half);
  }
  ArrayFilterOutput<T> out;
  for (int k = 0; k < 3; ++k) {
    out.omega_radps(k) = x_[k];
    out.alpha_radps2(k) = x_[3 + k];
    out.omega_sigma_radps(k) = std::sqrt(std::max(T(0), P_[k][k]));
    out.alpha_sigma_radps2(k) = std::sqrt(std::max(T(0), P_[3 + k][3 + k]));
  }
  if (!out.omega_radps.allFinite() || !out.alpha_radps2.allFinite() || !std::isfinite(P_[0][0])) {
    Reset();
    return ArrayFilterError::kDiverged;
  }
  return out;
}

extern template class ArrayRateFilter<float>;
extern template class ArrayRateFilter<double>;
extern template class ArrayFilter<float, 4>;
extern template class ArrayFilter<double, 4>;
extern template class ArrayFilter<double, 8>;

}  // namespace tn::math
