// Gyro-free accelerometer-array decoder (Parsa, Angeles & Misra, "Rigid-body pose and twist estimation using
// an accelerometer array", Archive of Applied Mechanics 74, 2004).
//
// N >= 4 triaxial accelerometers at non-coplanar body positions r_i sense, on a rigid body,
//
//   f_i = a_c + alpha x r_i + omega x (omega x r_i) = a_c + W r_i,   W = [alpha]x + [omega]x^2,
//
// with r_i measured from the array centroid and a_c the specific force at the centroid. Stacking the relative
// readings A = [f_1 - a_c ... f_N - a_c] (3 x N) and positions R = [r_1 ... r_N] (3 x N) gives A = W R, so
// W = A P with P = pinv(R) = R^T (R R^T)^-1 (N x 3, R P = I), precomputed once at init. Then
//
//   alpha = 0.5 [W32 - W23, W13 - W31, W21 - W12]             (skew part of W)
//   Ws = 0.5 (W + W^T) = omega omega^T - |omega|^2 I           (symmetric part)
//   sp = 0.5 trace(Ws) = -|omega|^2,   |omega_k| = sqrt(Ws_kk - sp)
//
// The symmetric part is quadratic in omega, so one sample fixes omega only up to its overall sign. The
// decoder takes the relative signs (and, for full float precision, the small components) from the
// off-diagonal terms Ws_ij = omega_i omega_j of the dominant axis, and the overall sign from the previous
// estimate propagated by alpha dt; a small state machine (AccelArraySign: resolved, held, unknown) says how
// far that sign can be trusted. See docs/accel_array.md for the method, the state machine, the noise study
// and where sign resolution fails.
//
// Pure math: no heap, no I/O, fixed-size Eigen; float on target, double on host as reference.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>

#include "math/result.hpp"

namespace tn::math {

/// Errors from building or running an AccelArrayDecoder.
enum class AccelArrayError : uint8_t {
  kNone = 0,
  kNonFinitePosition,  ///< a position (or rotation) entry is NaN or infinite
  kCoplanarLayout,    ///< positions are coplanar, collinear or coincident (R R^T singular or ill-conditioned)
  kBadRotation,       ///< a mounting rotation is not orthonormal with det +1 (tolerance 1e-3)
  kBadPseudoInverse,  ///< explicit P is non-finite, rank-deficient, or R P is far from I (max |R P - I| >
                      ///< 0.25)
  kNonFiniteInput,    ///< a specific-force sample is NaN or infinite (decoder state unchanged)
  kBadTimeStep,       ///< dt_s is negative or not finite (decoder state unchanged)
};

/// Human-readable text for an AccelArrayError (static storage).
const char* AccelArrayErrorText(AccelArrayError e);

/// How far the overall sign of a decoded omega can be trusted (docs/accel_array.md "Sign resolution"). The
/// decoder keeps a sign reference (the last resolved rate, propagated by the measured alpha) and a trust bit;
/// each sample falls in one of three states:
enum class AccelArraySign : uint8_t {
  /// The sign is a guess: a clear rate (measured |omega|^2 > 4 floor) appeared that the propagated reference
  /// does not explain (the decoder was switched on, or reset, while the array was already turning). Entered
  /// on such a sample from any state; kept (whatever the rate) until a rest or Reset(). Nothing is flagged
  /// resolved in this state.
  kUnknown = 0,
  /// The sign is known: either (turning) the rate along the trusted prediction is above the floor and the
  /// decoded omega follows the prediction, or (at rest) the measured |omega|^2 stayed at or below the floor
  /// for
  /// rest_time_s, so omega is indistinguishable from zero, its sign does not matter and the reference is set
  /// to
  /// zero; it stays "resolved from rest" until a rate rises above the floor, which the alpha-propagated
  /// reference then tracks from zero. The decoder starts here (it assumes it is switched on at rest), and
  /// Reset() returns here.
  kResolved = 1,
  /// The rate is below the floor in the middle of a motion (a slow reversal, a pass through zero, a pause
  /// shorter than rest_time_s): the last resolved sign is carried by the alpha-propagated reference. Left for
  /// kResolved when the rate rises above the floor along the reference or when the pause becomes a rest, for
  /// kUnknown on a clear rate the reference does not explain.
  kHeld = 2,
};

/// Tunables of the decoder's sign resolution.
template <typename T>
struct AccelArrayParams {
  /// Noise floor of the entries of M = Ws - sp I = omega omega^T, (rad/s)^2. The overall sign is resolved
  /// when the rate along the prediction satisfies (omega . u_hat)^2 > floor, and component k when, in
  /// addition, omega_k^2 > floor. Rule of thumb: 3 sigma of one symmetric-part entry, about 3
  /// sigma_accel_mps2 * sqrt(sum_i P_ik^2) / sqrt(2); 5 mg per axis on the 100 mm cube gives about 1.0. The
  /// default suits noise-free or float-rounding-only data.
  T omega_sq_floor_radps2 = T(1e-4);
  /// The prediction (previous rate + alpha dt) must be at least this long to fix the overall sign, rad/s:
  /// above the noise of the alpha dt increments (5 mg on the 100 mm cube at 200 Hz: about 3 x 0.35 x 0.005).
  /// The default only rejects a prediction made of rounding noise.
  T prediction_floor_radps = T(1e-6);
  /// The measured |omega|^2 must stay at or below omega_sq_floor_radps2 this long, s, for the array to count
  /// as at rest (AccelArraySign::kResolved from rest: the sign reference is set to zero, and set to zero
  /// again after every further rest_time_s of rest). Longer than a pass through zero of a fast motion (2
  /// sqrt(floor) / |alpha|: 0.16 s at 12.6 rad/s^2 with the 5 mg floor), short enough that a rest is seen at
  /// once. 0: every sample at or below the floor counts as rest.
  T rest_time_s = T(0.25);
};

/// One decoded sample, body frame.
template <typename T>
struct AccelArrayMotion {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  Vec3 a_c_mps2 = Vec3::Zero();         ///< specific force at the array centroid, body frame, m/s^2
  Vec3 alpha_radps2 = Vec3::Zero();     ///< angular acceleration, body frame, rad/s^2
  Vec3 omega_radps = Vec3::Zero();      ///< angular rate with resolved signs, body frame, rad/s
  Vec3 omega_abs_radps = Vec3::Zero();  ///< |omega_k| = sqrt(max(0, Ws_kk - sp)) (original formula), rad/s
  /// M = Ws - sp I, the measured omega omega^T (rad/s)^2, diagonal NOT clamped: linear in the readings, so
  /// its noise is zero-mean at every rate and it carries no sign ambiguity (the INS array-rate aiding uses
  /// it).
  Mat3 omega_outer_radps2 = Mat3::Zero();
  /// Per component: true when the sign of omega_k is determined (overall sign supported by the prediction
  /// above the floor, and omega_k^2 above the floor). False components are below the noise floor or carry a
  /// guessed sign; their values are still finite.
  std::array<bool, 3> omega_resolved = {false, false, false};
  /// State of the overall sign for this sample (see AccelArraySign). omega_resolved[k] is true only in
  /// kResolved while turning (at rest no component is above the floor).
  AccelArraySign sign = AccelArraySign::kResolved;
  bool clamped = false;  ///< at least one radicand Ws_kk - sp was negative (noise) and clamped to 0
};

/// Decoder for N triaxial accelerometers (N >= 4, fixed at compile time; no heap).
template <typename T, int N>
class AccelArrayDecoder {
  static_assert(N >= 4, "an accelerometer array needs at least 4 triaxial sensors");

 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using MatP = Eigen::Matrix<T, N, 3>;  ///< pseudo-inverse P, N x 3
  using MatR = Eigen::Matrix<T, 3, N>;  ///< positions R (columns r_i - centroid), 3 x N
  using Positions = std::array<Vec3, N>;
  using Rotations = std::array<Mat3, N>;

  AccelArrayDecoder() = default;  ///< unusable placeholder (P = 0); build with Create / FromPseudoInverse

  /// Builds a decoder from sensor positions r_body_m (body frame, metres, any origin: the centroid is
  /// removed) and optional mounting rotations C_body_from_sensor (nullptr: every sensor is aligned with the
  /// body axes). Computes P = pinv(R) once. Errors: kNonFinitePosition, kCoplanarLayout (smallest eigenvalue
  /// of R R^T below 1e-6 of the largest, or all positions coincident), kBadRotation.
  static Result<AccelArrayDecoder, AccelArrayError> Create(const Positions& r_body_m,
                                                           const Rotations* r_body_from_sensor = nullptr,
                                                           const AccelArrayParams<T>& params = {});

  /// Builds a decoder from an explicit (e.g. calibrated) pseudo-inverse P (N x 3, R P = I for the centred
  /// positions). P is used as given apart from removing its component along (1,...,1), which multiplies the
  /// zero-sum relative readings by zero anyway (so A P = F P exactly). Errors: kNonFinitePosition,
  /// kCoplanarLayout, kBadRotation, kBadPseudoInverse (non-finite, or max |R P - I| > 0.25).
  static Result<AccelArrayDecoder, AccelArrayError> FromPseudoInverse(
      const Positions& r_body_m, const MatP& P, const Rotations* r_body_from_sensor = nullptr,
      const AccelArrayParams<T>& params = {});

  /// Decodes one sample: specific_force_mps2[i] is sensor i's reading in its own frame (body frame when no
  /// rotations were given), m/s^2; dt_s is the time since the previous sample (0 allowed: no propagation).
  /// Errors (state unchanged): kNonFiniteInput, kBadTimeStep. Never produces NaN from finite input.
  Result<AccelArrayMotion<T>, AccelArrayError> Decode(const std::array<Vec3, N>& specific_force_mps2, T dt_s);

  /// Forgets the sign history and seeds it with a known rate (e.g. at rest: zero, or a gyro reading): the
  /// state becomes AccelArraySign::kResolved (from rest when |omega_radps|^2 is at or below the floor).
  void Reset(const Vec3& omega_radps = Vec3::Zero()) {
    omega_ref_radps_ = omega_radps;
    alpha_prev_radps2_.setZero();
    sign_known_ = true;
    at_rest_ = !(omega_radps.squaredNorm() > params_.omega_sq_floor_radps2);
    rest_elapsed_s_ = T(0);
    sign_ = AccelArraySign::kResolved;
  }

  /// P in use (N x 3), after removing its (1,...,1) component: W = F P for raw readings F, R P = I.
  const MatP& P() const { return P_; }
  /// Positions relative to the centroid, 3 x N (columns).
  const MatR& R() const { return R_; }
  /// Centroid of the given positions, body frame, m (a_c refers to this point).
  const Vec3& centroid_body_m() const { return centroid_body_m_; }
  /// Mounting rotations were given (otherwise every sensor is aligned with the body axes).
  bool has_rotations() const { return has_rotations_; }
  /// Mounting rotations in use, C_body_from_sensor per sensor (identity when none were given).
  const Rotations& rotations() const { return rot_; }
  const AccelArrayParams<T>& params() const { return params_; }
  void set_params(const AccelArrayParams<T>& params) { params_ = params; }
  /// Sign reference for the next sample (last resolved rate, or the alpha-propagated prediction), rad/s.
  const Vec3& omega_ref_radps() const { return omega_ref_radps_; }
  /// False after the decoder had to guess the overall sign (a clear rate the reference did not explain, i.e.
  /// state kUnknown); a rest or Reset() makes it true again. Same as sign_state() != kUnknown.
  bool sign_known() const { return sign_known_; }
  /// State of the overall sign after the last decoded sample (or Reset()); kResolved at construction.
  AccelArraySign sign_state() const { return sign_; }

 private:
  static AccelArrayError Prepare(const Positions& r_body_m, const Rotations* rot, AccelArrayDecoder* out);

  MatP P_ = MatP::Zero();
  MatR R_ = MatR::Zero();
  Vec3 centroid_body_m_ = Vec3::Zero();
  Rotations rot_{};
  bool has_rotations_ = false;
  AccelArrayParams<T> params_{};
  Vec3 omega_ref_radps_ = Vec3::Zero();  // starts at rest
  Vec3 alpha_prev_radps2_ = Vec3::Zero();
  T rest_elapsed_s_ =
      T(0);  // time the measured |omega|^2 has stayed at or below the floor (since the last zeroing)
  bool sign_known_ = true;  // the reference's sign is not a guess
  bool at_rest_ = true;     // a rest was seen and no rate has risen above the floor since
  AccelArraySign sign_ = AccelArraySign::kResolved;
};

/// Forward model (for tools and tests of callers): sensor readings in body frame for a rigid-body motion,
/// f_i = a_c + alpha x r_i + omega x (omega x r_i), with r_i relative to the centroid.
template <typename T, int N>
std::array<Eigen::Matrix<T, 3, 1>, N> AccelArrayForward(
    const std::array<Eigen::Matrix<T, 3, 1>, N>& r_centred_m, const Eigen::Matrix<T, 3, 1>& a_c_mps2,
    const Eigen::Matrix<T, 3, 1>& alpha_radps2, const Eigen::Matrix<T, 3, 1>& omega_radps) {
  std::array<Eigen::Matrix<T, 3, 1>, N> f;
  for (int i = 0; i < N; ++i) {
    const auto& r = r_centred_m[static_cast<size_t>(i)];
    f[static_cast<size_t>(i)] = a_c_mps2 + alpha_radps2.cross(r) + omega_radps.cross(omega_radps.cross(r));
  }
  return f;
}

/// The original design's arrangement: four sensors on alternate corners of a cube of side side_m,
/// r1 = (-s,-s,s), r2 = (s,s,s), r3 = (s,-s,-s), r4 = (-s,s,-s) with s = side_m / 2.
template <typename T>
std::array<Eigen::Matrix<T, 3, 1>, 4> CubeArrayPositions(T side_m) {
  const T s = side_m / T(2);
  using V = Eigen::Matrix<T, 3, 1>;
  return {V(-s, -s, s), V(s, s, s), V(s, -s, -s), V(-s, s, -s)};
}

// ---------------------------------------------------------------------------------------------------------------
// Implementation (header-only template; explicit instantiations for <float,4> and <double,4> in
// accel_array.cpp).

template <typename T, int N>
AccelArrayError AccelArrayDecoder<T, N>::Prepare(const Positions& r_body_m, const Rotations* rot,
                                                 AccelArrayDecoder* out) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& r : r_body_m) {
    if (!r.allFinite()) return AccelArrayError::kNonFinitePosition;
    c += r;
  }
  c /= T(N);
  out->centroid_body_m_ = c;
  for (int i = 0; i < N; ++i) out->R_.col(i) = r_body_m[static_cast<size_t>(i)] - c;

  // Non-coplanarity: R R^T (3x3, symmetric PSD) must be well conditioned. Eigenvalues in double for a robust
  // test even when T = float (init-time only).
  const Eigen::Matrix3d RRt = (out->R_ * out->R_.transpose()).template cast<double>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(RRt, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev(2) > 0.0) || !(ev(0) > 1e-6 * ev(2))) return AccelArrayError::kCoplanarLayout;

  out->has_rotations_ = rot != nullptr;
  for (int i = 0; i < N; ++i) {
    const size_t k = static_cast<size_t>(i);
    if (rot == nullptr) {
      out->rot_[k].setIdentity();
      continue;
    }
    const Mat3& C = (*rot)[k];
    if (!C.allFinite()) return AccelArrayError::kNonFinitePosition;
    const T orth = (C.transpose() * C - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (!(orth < T(1e-3)) || !(C.determinant() > T(0))) return AccelArrayError::kBadRotation;
    out->rot_[k] = C;
  }
  return AccelArrayError::kNone;
}

template <typename T, int N>
Result<AccelArrayDecoder<T, N>, AccelArrayError> AccelArrayDecoder<T, N>::Create(
    const Positions& r_body_m, const Rotations* rot, const AccelArrayParams<T>& params) {
  AccelArrayDecoder d;
  const AccelArrayError e = Prepare(r_body_m, rot, &d);
  if (e != AccelArrayError::kNone) return e;
  // P = R^T (R R^T)^-1; condition checked above. Computed in double, stored in T.
  const Eigen::Matrix<double, 3, N> Rd = d.R_.template cast<double>();
  const Eigen::Matrix3d RRt_inv = (Rd * Rd.transpose()).inverse();
  d.P_ = (Rd.transpose() * RRt_inv).template cast<T>();
  d.params_ = params;
  return d;
}

template <typename T, int N>
Result<AccelArrayDecoder<T, N>, AccelArrayError> AccelArrayDecoder<T, N>::FromPseudoInverse(
    const Positions& r_body_m, const MatP& P, const Rotations* rot, const AccelArrayParams<T>& params) {
  AccelArrayDecoder d;
  const AccelArrayError e = Prepare(r_body_m, rot, &d);
  if (e != AccelArrayError::kNone) return e;
  if (!P.allFinite()) return AccelArrayError::kBadPseudoInverse;
  // Remove the (1,...,1) component: P <- (I - 11^T/N) P. R has zero row sums, so R P is unchanged.
  MatP Pc = P;
  const Eigen::Matrix<T, 1, 3> mean_row = P.colwise().sum() / T(N);
  Pc.rowwise() -= mean_row;
  const T dev = (d.R_ * Pc - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (!(dev <= T(0.25))) return AccelArrayError::kBadPseudoInverse;
  d.P_ = Pc;
  d.params_ = params;
  return d;
}

template <typename T, int N>
Result<AccelArrayMotion<T>, AccelArrayError> AccelArrayDecoder<T, N>::Decode(
    const std::array<Vec3, N>& specific_force_mps2, T dt_s) {
  if (!(dt_s >= T(0)) || !std::isfinite(dt_s)) return AccelArrayError::kBadTimeStep;
  AccelArrayMotion<T> out;
  // Plain scalar loops: the hot path stays small and inlined at -Os on the Cortex-M4 (Eigen's expression
  // templates are not inlined there), same arithmetic as the matrix form in the header comment.
  T F[3][N];
  for (int i = 0; i < N; ++i) {
    const T* f = specific_force_mps2[static_cast<size_t>(i)].data();
    if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2]))
      return AccelArrayError::kNonFiniteInput;
    if (has_rotations_) {
      const T* C = rot_[static_cast<size_t>(i)].data();  // column-major: C(j, c) = C[j + 3 c]
      for (int j = 0; j < 3; ++j) F[j][i] = C[j] * f[0] + C[j + 3] * f[1] + C[j + 6] * f[2];
    } else {
      for (int j = 0; j < 3; ++j) F[j][i] = f[j];
    }
  }
  // a_c = mean; A = F - a_c (subtracting first keeps the products small: gravity cancels before the rounding
  // in A P); W = A P.
  T ac[3];
  for (int j = 0; j < 3; ++j) {
    T sum = T(0);
    for (int i = 0; i < N; ++i) sum += F[j][i];
    ac[j] = sum * (T(1) / T(N));
    for (int i = 0; i < N; ++i) F[j][i] -= ac[j];
  }
  T W[3][3];
  const T* Pd = P_.data();  // column-major: P(i, k) = Pd[i + N k]
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) {
      T sum = T(0);
      for (int i = 0; i < N; ++i) sum += F[j][i] * Pd[i + N * k];
      W[j][k] = sum;
    }
  }
  out.a_c_mps2 = Vec3(ac[0], ac[1], ac[2]);
  const T al[3] = {T(0.5) * (W[2][1] - W[1][2]), T(0.5) * (W[0][2] - W[2][0]), T(0.5) * (W[1][0] - W[0][1])};
  out.alpha_radps2 = Vec3(al[0], al[1], al[2]);

  // M = Ws - sp I = omega omega^T (exactly, for noise-free data).
  const T sp = T(0.5) * (W[0][0] + W[1][1] + W[2][2]);
  T M[3][3];
  M[0][1] = M[1][0] = T(0.5) * (W[0][1] + W[1][0]);
  M[0][2] = M[2][0] = T(0.5) * (W[0][2] + W[2][0]);
  M[1][2] = M[2][1] = T(0.5) * (W[1][2] + W[2][1]);
  T mag[3];
  for (int k = 0; k < 3; ++k) {
    T dk = W[k][k] - sp;
    out.omega_outer_radps2(k, k) = dk;
    if (dk < T(0)) {
      out.clamped = true;
      dk = T(0);
    }
    M[k][k] = dk;
    mag[k] = std::sqrt(dk);
  }
  out.omega_abs_radps = Vec3(mag[0], mag[1], mag[2]);
  out.omega_outer_radps2(0, 1) = out.omega_outer_radps2(1, 0) = M[0][1];
  out.omega_outer_radps2(0, 2) = out.omega_outer_radps2(2, 0) = M[0][2];
  out.omega_outer_radps2(1, 2) = out.omega_outer_radps2(2, 1) = M[1][2];

  // Prediction of the rate from the sign reference: omega_ref + 0.5 (alpha_prev + alpha) dt.
  T pred[3];
  const T* wr = omega_ref_radps_.data();
  const T* ap = alpha_prev_radps2_.data();
  for (int k = 0; k < 3; ++k) pred[k] = wr[k] + (ap[k] + al[k]) * (T(0.5) * dt_s);
  const T floor = params_.omega_sq_floor_radps2;

  // Resolved path: one power-iteration step of M = omega omega^T seeded with the prediction u,
  // v = M u / sqrt(u^T M u) = omega sign(omega . u) exactly for noise-free M. It uses every entry of M (the
  // off-diagonal omega_i omega_j carry the relative signs), needs no square root of a small difference, and
  // comes out aligned with the prediction. Taken when the rate along the prediction, (u^T M u) / |u|^2 =
  // (omega . u_hat)^2, is above the floor, and the prediction itself above its own floor.
  T Mu[3];
  for (int j = 0; j < 3; ++j) Mu[j] = M[j][0] * pred[0] + M[j][1] * pred[1] + M[j][2] * pred[2];
  const T q = pred[0] * Mu[0] + pred[1] * Mu[1] + pred[2] * Mu[2];
  const T uu = pred[0] * pred[0] + pred[1] * pred[1] + pred[2] * pred[2];
  const T pf = params_.prediction_floor_radps;
  // Turning: the measured rate along the prediction is above the floor, and either the prediction itself (the
  // reference propagated by the measured alpha) is above half the floor's rate or the measured rate is clear
  // (|omega|^2 > 4 floor, w2 below). Without the second condition a noisy sample at rest or in a slow pass
  // through zero (reference near zero) would pose as a rate: there (omega . u_hat)^2 of pure noise exceeds a
  // 3-sigma floor about once a second at 200 Hz, and the reference would jump to that noise.
  const T w2 = -sp;  // measured |omega|^2 = trace(M)
  const bool along = uu > pf * pf && q > floor * uu && (T(4) * uu > floor || w2 > T(4) * floor);
  T vv[3] = {T(0), T(0), T(0)};
  if (along) {
    const T inv = T(1) / std::sqrt(q);
    for (int k = 0; k < 3; ++k) vv[k] = Mu[k] * inv;
  } else {
    // Unresolved path: dominant axis r; its column of M gives omega sign(omega_r), v_k = M_rk / sqrt(M_rr),
    // overall sign from the prediction when it has one.
    int r = 0;
    if (M[1][1] > M[r][r]) r = 1;
    if (M[2][2] > M[r][r]) r = 2;
    if (M[r][r] > T(0)) {
      const T inv = T(1) / mag[r];
      for (int k = 0; k < 3; ++k) vv[k] = M[r][k] * inv;
      vv[r] = mag[r];
    }
    if (vv[0] * pred[0] + vv[1] * pred[1] + vv[2] * pred[2] < T(0)) {
      for (T& x : vv) x = -x;
    }
  }
  const Vec3 v(vv[0], vv[1], vv[2]);
  out.omega_radps = v;

  // Sign state machine (AccelArraySign, docs/accel_array.md "Sign resolution"). Rest and "clear rate" are
  // judged on the measured |omega|^2 = trace(M) = -sp, which is linear in the readings (zero-mean noise,
  // unlike the clamped magnitudes) and independent of the prediction, so noise at rest can neither fake a
  // clear rate (4 floor is about 10 sigma of -sp for the floor's 3-sigma rule) nor stop a rest from being
  // seen.
  if (along) {
    // Turning, sign from the prediction: the decoded rate is the next reference.
    omega_ref_radps_ = v;
    at_rest_ = false;
    rest_elapsed_s_ = T(0);
  } else if (w2 > T(4) * floor) {
    // A clear rate the prediction does not explain (switched on while turning): adopt it, its sign a guess.
    omega_ref_radps_ = v;
    sign_known_ = false;
    at_rest_ = false;
    rest_elapsed_s_ = T(0);
  } else {
    // Below the floor: keep integrating alpha (a noisy sub-floor rate would randomise the reference). Once
    // the rate has stayed at or below the floor for rest_time_s the array is at rest: omega is zero within
    // the noise, so the reference restarts from zero (which also ends a guessed sign and bounds the random
    // walk of integrated alpha noise over a long rest).
    omega_ref_radps_ = Vec3(pred[0], pred[1], pred[2]);
    rest_elapsed_s_ = w2 > floor ? T(0) : rest_elapsed_s_ + dt_s;
    if (rest_elapsed_s_ >= params_.rest_time_s) {
      omega_ref_radps_.setZero();
      sign_known_ = true;
      at_rest_ = true;
      rest_elapsed_s_ = T(0);
    }
  }
  if (!sign_known_) {
    sign_ = AccelArraySign::kUnknown;
  } else if (along || at_rest_) {
    sign_ = AccelArraySign::kResolved;
  } else {
    sign_ = AccelArraySign::kHeld;
  }
  out.sign = sign_;
  const bool turning_resolved = along && sign_known_;
  for (int k = 0; k < 3; ++k)
    out.omega_resolved[static_cast<size_t>(k)] = turning_resolved && v(k) * v(k) > floor;
  alpha_prev_radps2_ = out.alpha_radps2;
  return out;
}

extern template class AccelArrayDecoder<float, 4>;
extern template class AccelArrayDecoder<double, 4>;

}  // namespace tn::math
