// General Sensor Model fit: two-pass least squares of calibrated = k(T) A (raw - b(T)) to reference
// magnitudes (and, for poses where it is known, reference directions), with the quality report the
// calibration needs.
//
// Pass one: axis-aligned ellipsoid (bias and per-axis scale) by linear least squares, or, when at least four
// poses carry a known reference vector, the linear fit A raw + d = m dir. Pass two: Levenberg-Marquardt on
// the residuals |k A (x_k - b)| - m_k (magnitude poses) and k A (x_k - b) - m_k dir_k (poses with a known
// direction).
//
// A magnitude-only fit cannot see a rotation of A: without known directions A is upper triangular (9
// parameters with b); with known directions of at least two non-parallel poses A is full (12 parameters).
// Temperature terms (bias drift b1, scale drift c) are added when the poses span at least
// FitParams::min_temp_span_c.
//
// Target use: SensorFitter keeps all state in itself (fixed size, no heap); Begin() once, then Step()
// performs exactly one LM iteration per call (one pass over the poses and one 16x16 solve), so a background
// task can run the fit a slice at a time; MakeReport() at the end. Precision: float on the target. The fit
// runs on normalised coordinates (raw centred and scaled per axis to about +-1, output divided by the mean
// reference magnitude), so the unknowns are O(1) near the identity and J^T J is well conditioned (condition
// number ~10-100 for a covered sphere); float's 6e-8 relative resolution then gives ~1e-6 relative parameter
// resolution, 50x below the 5e-5 (0.05 mg) needed for 0.5 mg calibrated-magnitude accuracy. The host tools
// use double.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "calib/pose.hpp"
#include "calib/sensor_model.hpp"

namespace tn::calib {

/// Why a fit is unusable. kNone: the fit is usable (warnings may still apply).
enum class FitError : std::uint8_t {
  kNone = 0,
  kTooFewPoses,       ///< no more residuals than unknowns (or fewer than FitParams::min_poses included poses)
  kNonFinite,         ///< a pose holds NaN/Inf, or a negative reference magnitude
  kCoplanar,          ///< the raw readings lie (nearly) in one plane: the ellipsoid is not determined
  kNoReference,       ///< every reference magnitude is zero
  kSingular,          ///< J^T J is singular at the solution: some parameter is not determined by the poses
  kDiverged,          ///< the cost became non-finite or the solve failed
  kNotConverged,      ///< max_iterations reached without convergence
  kResidualTooLarge,  ///< no noise estimate: residual RMS above FitParams::max_residual_rel of the reference
  kNotStarted,        ///< MakeReport() before Begin() succeeded
  kAboveNoise,        ///< residual RMS more than FitParams::max_noise_ratio times the noise floor (and above
                ///< FitParams::residual_tolerance_rel): a disturbance during the capture or a wrong model
};

/// Human-readable reason for an error (static string).
const char* FitErrorText(FitError e);

/// Non-blocking findings, as bit flags in FitReport::warnings.
enum FitWarning : std::uint32_t {
  kWarnPoorCoverage = 1u << 0,  ///< poses cover the sphere poorly (e.g. one hemisphere)
  kWarnOutliers = 1u << 1,      ///< at least one pose residual above outlier_sigma standard errors
  kWarnTemperatureSpread =
      1u << 2,                 ///< a pose more than max_temp_dev_c from the session mean, no temperature fit
  kWarnFewSpareDof = 1u << 3,  ///< fewer residuals than FitParams::good_dof_factor x unknowns: the fit is
                               ///< determined, but its residual (and so the standard errors) means little
};

/// Where FitReport::noise_out came from.
enum class NoiseSource : std::uint8_t {
  kNone = 0,  ///< no estimate: the verdict uses the fixed FitParams::max_residual_rel
  kGiven,     ///< FitParams::noise_out (a datasheet value, e.g. tnav calibrate --noise-nt)
  kSamples,   ///< FitParams::noise_raw (estimated from the samples by the caller, e.g. NoiseEstimator)
  kPoses,     ///< pooled within-pose scatter (Pose::raw_std of poses averaged from several samples)
};

/// Tunables of the fit.
template <typename S>
struct FitParams {
  int max_iterations = 100;  ///< LM iterations before kNotConverged
  int min_poses = 0;       ///< fewer included poses -> kTooFewPoses (0: only the residuals-vs-unknowns rule)
  S outlier_sigma = S(5);  ///< flag a pose whose residual exceeds this many residual standard errors
  S min_temp_span_c = S(5);     ///< degC span of pose temperatures needed to fit temperature terms
  bool fit_temperature = true;  ///< allow temperature terms when the span allows
  bool use_ref_dirs = true;     ///< use known directions (12 parameters) when at least two are non-parallel
  /// Without a noise estimate: residual RMS / mean reference magnitude above this -> kResidualTooLarge.
  S max_residual_rel = S(0.02);
  /// Per-sample noise (standard deviation per axis) in the output unit, e.g. a datasheet figure; 0: unknown.
  S noise_out = S(0);
  /// Per-sample noise per axis in raw units estimated from the data (converted with the fitted scale); 0:
  /// unknown.
  S noise_raw = S(0);
  /// With a noise estimate: residual RMS above this many times the noise floor (the residual RMS that the
  /// noise alone gives: noise / sqrt(samples per pose)) and above residual_tolerance_rel -> kAboveNoise.
  S max_noise_ratio = S(3);
  /// A residual below this fraction of the reference magnitude is accepted whatever the noise (averaged poses
  /// of a quiet sensor sit far below their own systematic errors: 0.5% is 5 mg or 250 nT).
  S residual_tolerance_rel = S(0.005);
  /// GOOD needs at least this many residuals per unknown; fewer (but more than the unknowns) -> usable with
  /// kWarnFewSpareDof. 2: e.g. the classic six poses with known directions (18 residuals, 12 unknowns) are
  /// usable but not GOOD.
  S good_dof_factor = S(2);
  S coplanar_ratio = S(1e-4);  ///< min/max eigenvalue of the raw scatter below this -> kCoplanar
  S max_temp_dev_c = S(1);     ///< pose temperature further from the session mean -> warning (no temp fit)
  /// Weight of the component of a known-direction residual perpendicular to the reference direction, relative
  /// to the radial (magnitude) component. 1: plain vector residual. Below 1 when the poses' directions are
  /// known less well than the reference magnitude (a hand-levelled vise: ~1 degree, i.e. 17 mg tangential vs
  /// a few mg of noise); the magnitude is then matched first and the directions still fix the rotation.
  S tangential_weight = S(1);
  /// Poses evaluated per Step() (0: all). With a block size the cost evaluations of Begin() and of each
  /// Levenberg-Marquardt iteration are spread over several Step() calls, each bounded by the block (the
  /// target's background slices); the results are identical, only the number of calls grows.
  int poses_per_step = 0;
};

/// How well the poses cover the sphere of directions (computed from the calibrated pose directions).
template <typename S>
struct Coverage {
  int axes_covered = 0;  ///< of the 6 body directions +-x, +-y, +-z, how many have a pose within 30 degrees
  S mean_resultant =
      S(0);             ///< |mean of the unit pose directions|: ~0 for a full sphere, ~0.5 for a hemisphere
  S min_spread = S(0);  ///< smallest eigenvalue of mean(u u^T): 1/3 isotropic, 0 when all poses in a plane
  bool poor = true;  ///< axes_covered < 6, mean_resultant > 0.3 or min_spread < 0.05; true when not assessed
                     ///< (no fit: a verdict without coverage is never "ok")
};

/// Everything a fit determined and how much to trust it. Units: bias in raw units, matrix in output unit per
/// raw unit (calibrated = matrix (raw - bias) at t_cal_c), residuals in the output unit.
template <typename S, int N = kMaxPoses>
struct FitReport {
  SensorModel<S> model;  ///< the fitted model (valid numbers even when !usable, for diagnosis)
  FitError error = FitError::kNotStarted;
  bool usable = false;              ///< error == kNone; only a usable report may be committed
  std::uint32_t warnings = 0;       ///< FitWarning bits
  int parameters_determined = 0;    ///< 9 (A triangular) or 12 (A full), not counting temperature terms
  int n_unknowns = 0;               ///< parameters fitted, temperature terms included (the DOF rule's count)
  bool temperature_fitted = false;  ///< bias_drift and scale_drift were fitted
  int iterations = 0;
  int n_poses_used = 0;
  int n_residuals = 0;
  S residual_rms = S(0);    ///< RMS over all residual components, output unit
  S residual_sigma = S(0);  ///< robust residual standard error used for outlier flags, output unit
  NoiseSource noise_source = NoiseSource::kNone;
  S noise_out = S(0);                    ///< per-sample noise per axis, output unit (0 when unknown)
  S noise_floor = S(0);                  ///< residual RMS the noise alone gives for these poses, output unit
  S noise_ratio = S(0);                  ///< residual_rms / noise_floor (0 when the noise is unknown)
  Vec3<S> bias_std = Vec3<S>::Zero();    ///< standard errors of model.bias, raw units
  Mat3<S> matrix_std = Mat3<S>::Zero();  ///< standard errors of model.matrix, output unit per raw unit
  Vec3<S> bias_drift_std = Vec3<S>::Zero();
  S scale_drift_std = S(0);
  Coverage<S> coverage;
  // Per-pose arrays: the first N poses (a streamed PoseSource may hold more; counts cover all of them).
  std::array<S, N>
      pose_residual{};             ///< per pose: magnitude residual, or the largest vector component (signed)
  std::array<bool, N> outlier{};   ///< per pose: |residual| > outlier_sigma * residual_sigma
  std::array<bool, N> excluded{};  ///< per pose: left out of this fit by the caller
  std::array<bool, N> temp_off{};  ///< per pose: temperature more than max_temp_dev_c from the mean
  int n_outliers = 0;
};

/// Replaces *stored by report.model only when the report is usable; returns whether it did. A bad fit never
/// replaces stored parameters.
template <typename S, int N>
bool CommitIfUsable(const FitReport<S, N>& report, SensorModel<S>* stored) {
  if (stored == nullptr || !report.usable) return false;
  *stored = report.model;
  return true;
}

/// Sets out->noise_source and out->noise_out as every fit states its noise (SensorFitter::MakeReport keeps
/// its own copy of these lines: calling this there costs the board image 192 B of flash):
/// FitParams::noise_out (output unit) if given, else FitParams::noise_raw, else the poses' pooled scatter
/// sqrt(pooled_sq / pooled_dof) (both raw units, converted with `scale`, output unit per raw unit); nothing
/// when none is known.
template <typename S, int N>
void SetReportNoise(const FitParams<S>& params, S pooled_sq, S pooled_dof, S scale, FitReport<S, N>* out) {
  if (params.noise_out > S(0)) {
    out->noise_source = NoiseSource::kGiven;
    out->noise_out = params.noise_out;
  } else if (params.noise_raw > S(0)) {
    out->noise_source = NoiseSource::kSamples;
    out->noise_out = params.noise_raw * scale;
  } else if (pooled_dof > S(0) && pooled_sq > S(0)) {
    out->noise_source = NoiseSource::kPoses;
    out->noise_out = std::sqrt(pooled_sq / pooled_dof) * scale;
  }
}

enum class FitState : std::uint8_t { kIdle, kRunning, kConverged, kFailed };

/// Resumable General Sensor Model fitter (see file comment). Holds a pointer to the PoseSet passed to
/// Begin(): the poses must stay alive and unchanged until MakeReport().
template <typename S, int N = kMaxPoses>
class SensorFitter {
 public:
  static constexpr int kMaxParams = 16;
  using VecP = Eigen::Matrix<S, kMaxParams, 1>;
  using MatP = Eigen::Matrix<S, kMaxParams, kMaxParams>;

  /// Validates the poses, chooses the model (9 or 12 parameters, temperature terms), runs pass one and
  /// evaluates the cost (with FitParams::poses_per_step > 0 the evaluation is left to the first Step()
  /// calls). `exclude` (optional, N entries, for the first N poses) leaves poses out (e.g. flagged outliers).
  /// Errors: kTooFewPoses, kNonFinite, kCoplanar, kNoReference, kSingular (pass one degenerate).
  [[nodiscard]] FitError Begin(const PoseSource<S>& poses, const FitParams<S>& params,
                               const bool* exclude = nullptr);

  /// One Levenberg-Marquardt iteration (one pass over the poses), or with FitParams::poses_per_step > 0 one
  /// block of it (the solve, then poses_per_step poses per call). Returns kRunning until converged or failed.
  FitState Step();

  /// Begin() then Step() until done (host convenience; bounded by max_iterations).
  FitState Run(const PoseSource<S>& poses, const FitParams<S>& params, const bool* exclude = nullptr);

  FitState state() const { return state_; }
  int iterations() const { return iterations_; }

  /// Fills *out with the model in raw/output units, standard errors, per-pose residuals, outliers, coverage,
  /// warnings and the verdict.
  void MakeReport(FitReport<S, N>* out) const;

 private:
  struct Eval {
    MatP H;
    VecP g;
    S cost;
    int n_res;
  };
  Vec3<S> NormRaw(const Pose<S>& p) const;
  S DeltaT(const Pose<S>& p) const;
  bool UsesVector(const Pose<S>& p) const;
  Mat3<S> MatA(const VecP& p) const;
  // Calibrated (normalised) output z of pose k, its derivative dz/dp (3 x n_params).
  Vec3<S> Model(const VecP& p, const Pose<S>& pose, Eigen::Matrix<S, 3, kMaxParams>* dz) const;
  S MagnitudeOf(const VecP& p, const Pose<S>& pose, const Vec3<S>& z) const;
  bool Evaluate(const VecP& p, Eval* e) const;
  // Adds poses [*next, *next + count) (count <= 0: all remaining) to *e; true when the last pose is done.
  bool EvaluateBlock(const VecP& p, Eval* e, int* next, int count) const;
  FitState Decide();  // accept or reject trial_ (its cost in acc_), convergence test
  bool PassOneEllipsoid(VecP* p) const;
  bool PassOneLinear(VecP* p) const;
  void AlignToReferences(VecP* p) const;

  bool Excluded(int k) const { return k < N && excluded_[static_cast<std::size_t>(k)]; }
  const PoseSource<S>* poses_ = nullptr;
  FitParams<S> params_{};
  std::array<bool, N> excluded_{};
  FitState state_ = FitState::kIdle;
  FitError error_ = FitError::kNotStarted;
  bool full12_ = false;
  bool temp_ = false;
  int n_params_ = 0;
  int ib1_ = 0;
  int ic_ = 0;
  int iterations_ = 0;
  Vec3<S> offset_ = Vec3<S>::Zero();    // raw centre used for normalisation
  Vec3<S> halfspan_ = Vec3<S>::Ones();  // raw half range used for normalisation
  S mag_scale_ = S(1);                  // mean non-zero reference magnitude
  S t_cal_c_ = S(0);
  S lambda_ = S(1e-3);
  VecP p_ = VecP::Zero();
  Eval cur_{};
  // Block-wise evaluation (FitParams::poses_per_step > 0).
  enum class Phase : std::uint8_t { kInitialCost, kSolve, kTrialCost };
  Phase phase_ = Phase::kSolve;
  int next_pose_ = 0;
  Eval acc_{};
  VecP trial_ = VecP::Zero();
  VecP delta_ = VecP::Zero();
  std::uint32_t warnings_ = 0;
};

}  // namespace tn::calib
