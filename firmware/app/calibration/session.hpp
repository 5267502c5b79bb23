// SELF_CALIBRATE: an on-unit calibration session. Collecting: every raw accelerometer/gyro sample (an
// observer of the sensor front end's kStreamImu, firmware/app/front_end.hpp) goes through calib's
// steady-pose detector, one per sensor (the array's four accelerometers for ACCEL, the gyro triad for GYRO);
// still intervals become averaged poses (at most calib::kMaxPoses = 256 per sensor), kept in a compact record
// (StoredPose, 36 B instead of calib::Pose<float>'s 56: the values the fit reads, bit for bit) in a pose
// memory outside the Session object (PoseMemory, built by main and handed to Services), which the board
// places in CCM (TN_CCM_BSS; docs/performance.md "Memory"). MAG: every magnetometer reading (the front end's
// kStreamMag) is binned by direction (calib/direction_bins.hpp, 216 cells of a calib::PoseSet in the same
// pose memory), however long the user keeps turning the unit, with the noise estimated from second
// differences (calib/noise_estimate.hpp); the console shows the coverage as it grows. DONE (or the requested
// pose count) starts the fit as the background job AppHooks::calibration: one slice = one bounded step (a
// Levenberg-Marquardt iteration, or pass one) of one sensor's calib::SensorFitter, so the scheduler fits it
// into idle time and the 200 Hz chain never waits. At the end the verdict is printed and the models are
// stored in the record store only if every sensor's fit is usable; otherwise nothing changes.
#pragma once

#include <cstddef>
#include <cstdint>

#include "calib/direction_bins.hpp"
#include "calib/fit.hpp"
#include "calib/noise_estimate.hpp"
#include "calib/still_detector.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/format.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/status.hpp"
#include "math/units.hpp"

namespace tn::app::calibration {

enum class SensorKind : std::uint8_t { kAccel, kGyro, kMag };
const char* KindName(SensorKind k);  ///< "ACCEL", "GYRO", "MAG"
const char* UnitName(SensorKind k);  ///< the reference unit: "m/s^2", "rad/s", "nT"

enum class SessionState : std::uint8_t { kIdle, kCollecting, kFitting };
const char* StateName(SessionState s);

struct SessionConfig {
  SensorKind kind = SensorKind::kAccel;
  float ref_magnitude = math::kStandardGravityF_mps2;  ///< m/s^2 (ACCEL), nT (MAG); 0 for GYRO (omega = 0)
  std::uint32_t auto_poses = 0;     ///< start the fit at this many poses (0: wait for DONE)
  calib::StillParams<float> still;  ///< window 0.25 s of samples (DefaultConfig), thresholds per kind
};

/// Default configuration of a kind (still-detection thresholds in the sensor's unit).
SessionConfig DefaultConfig(SensorKind kind);

/// Outcome of the last finished session (kept for STATUS and tests).
/// One still pose as the session stores it: 36 B instead of calib::Pose<float>'s 56. Dropped against Pose:
/// the reference magnitude (the session's own, one for all poses), the known direction (an index into the
/// session's few label directions), spread2 (0 for still poses; MAG's binned poses stay full calib::Poses).
/// The kept fields are the detector's float values unchanged, so the fit sees the same poses bit for bit.
struct StoredPose {
  float raw[3];
  float temp_c;
  float raw_std;
  std::uint32_t n_samples;
  std::uint32_t first_sample;
  std::uint32_t last_sample;
  std::uint8_t label;  ///< 0: no known direction; k: the session's label direction k - 1
  bool has_temp;
};

/// The session's pose memory (docs/performance.md "Memory"): kMaxPoses StoredPose records per channel for
/// ACCEL/GYRO, or the MAG session's direction cells (a full calib::PoseSet, which is smaller than the
/// records). Outside the Session object so that the board can place it in CCM (no DMA touches it; TN_CCM_BSS
/// in firmware/boards/stm32f405/main.cpp); QEMU and the host have no CCM and keep it in .bss.
union PoseMemory {
  StoredPose still[4 * static_cast<std::size_t>(calib::kMaxPoses)];
  alignas(calib::PoseSet<float>) unsigned char cells[sizeof(calib::PoseSet<float>)];
};

/// The poses of one session channel as the fitter reads them (calib::PoseSource): StoredPose records decoded
/// into calib::Pose<float> one at a time (at(k) is valid until the next at(), as PoseSource allows), or, for
/// a MAG session, the direction cells' calib::PoseSet directly.
class SessionPoses final : public calib::PoseSource<float> {
 public:
  /// Out of line (session.cpp, -O2): the -Os reports call it too, and a virtual's copy is kept out of line.
  int count() const override;
  const calib::Pose<float>& at(int k) const override;
  int size() const { return count(); }
  calib::Pose<float> operator[](int k) const { return at(k); }

 private:
  friend class Session;
  calib::PoseSet<float>* cells_ = nullptr;  ///< MAG: the direction cells
  StoredPose* store_ = nullptr;             ///< ACCEL/GYRO: calib::kMaxPoses records
  int n_ = 0;
  const calib::Vec3<float>* dirs_ = nullptr;  ///< label directions (StoredPose::label - 1)
  float ref_magnitude_ = 1.0f;                ///< calib::Pose's default until DONE sets the session's
  mutable calib::Pose<float> scratch_;
};

struct SessionResult {
  bool finished = false;
  bool stored = false;  ///< the new models were saved (all fits usable and the save succeeded)
  bool aborted = false;
  SensorKind kind = SensorKind::kAccel;
  std::size_t channels = 0;
  CalibrationSet candidate;  ///< the set that was (or would have been) stored
  Status save_status = Status::kOk;
};

class Session final : public SensorObserver, public BackgroundJob {
 public:
  static constexpr std::size_t kMaxChannels = 4;
  /// Poses per fit slice (calib::FitParams::poses_per_step): ~60k instructions on the Cortex-M4, well inside
  /// the cal_optimizer budget (docs/performance.md).
  static constexpr int kPosesPerSlice = 32;
  /// Distinct label directions per session (SELF_CALIBRATE POSE names six; LabelPose takes any vector).
  static constexpr int kMaxLabelDirs = 16;
  /// Size of the PoseMemory the constructor is given (main owns it: app::OwnedServices on the host and in the
  /// QEMU images, a TN_CCM_BSS static in firmware/boards/stm32f405/main.cpp): kMaxPoses StoredPose records
  /// per channel (session.cpp checks sizeof(PoseMemory) against it).
  static constexpr std::size_t kPoseMemoryBytes =
      kMaxChannels * static_cast<std::size_t>(calib::kMaxPoses) * sizeof(StoredPose);
  using Report = calib::FitReport<float, calib::kMaxPoses>;

  /// `pose_memory` holds the poses (outlives the session; one per session).
  explicit Session(PoseMemory& pose_memory);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Starts collecting. Errors (nothing changed): kBusy (a session is running, or AppHooks::calibration holds
  /// another job), kInvalidArgument (bad config), kUnavailable (the front end's observer table is full).
  Status Start(UnitContext& unit, const SessionConfig& cfg, TextOut& out);
  /// Ends collecting and starts the background fit. Errors: kFailedPrecondition (not collecting), kBusy
  /// (AppHooks::calibration taken).
  Status Done(UnitContext& unit, TextOut& out);
  /// Stops collecting or fitting; nothing is stored. false when there was nothing to abort.
  bool Abort(UnitContext& unit, TextOut& out);
  /// SELF_CALIBRATE POSE: labels the still pose held now (ACCEL sessions) with the body direction that points
  /// up, i.e. the direction of the specific force in the body frame (`name` e.g. "+X", for messages). The
  /// label goes to the still interval that contains the command, or one starting within 2 s after it; a pose
  /// whose raw mean points more than 30 degrees away is not labelled (a typing slip must not spoil the fit).
  /// The outcome is printed when the pose ends. Two non-parallel labels give the full 12-parameter model with
  /// the sensor-to-body alignment (the sensors' axes are taken to be the body axes, docs/wiring.md).
  /// Errors (nothing changed): kFailedPrecondition (no ACCEL session collecting), kInvalidArgument (zero
  /// vector, or a direction beyond the kMaxLabelDirs distinct ones of this session).
  Status LabelPose(const float up_body[3], const char* name, TextOut& out);
  /// Poses of channel `ch` that carry a label.
  int labelled_poses(std::size_t ch) const;
  void PrintStatus(TextOut& out) const;

  SessionState state() const { return state_; }
  std::size_t channels() const { return n_ch_; }
  /// Poses found so far (MAG while collecting: direction cells with data).
  int poses(std::size_t ch) const;
  const SessionPoses& pose_set(std::size_t ch) const { return poses_[ch < kMaxChannels ? ch : 0]; }
  const Report& report(std::size_t ch) const { return report_[ch < kMaxChannels ? ch : 0]; }
  const SessionResult& last_result() const { return result_; }
  std::uint32_t slices() const { return slices_; }
  std::uint32_t samples() const { return samples_; }
  std::uint32_t sample_gaps() const { return gaps_; }
  /// MAG: the direction binning (coverage: covered(), cells(), face_covered()).
  const calib::DirectionBinner<float>& bins() const { return bins_; }
  /// MAG: per-axis noise estimated from the readings, nT (0 before enough readings).
  float mag_noise_nt() const { return noise_.Sigma(); }

  // Sensor front end observer (raw samples).
  void OnImu(UnitContext& unit, const ImuRaw& raw) override;
  void OnMag(UnitContext& unit, const nav::MagFrame& raw) override;
  // BackgroundJob: one bounded slice of the fit.
  bool Step() override;

  /// Prints the verdict of one channel (used at the end of the fit and by tests).
  void PrintReport(std::size_t ch, TextOut& out) const;

 private:
  void Add(UnitContext& unit, std::size_t ch, const float v[3], float temp_c);  ///< temp_c NaN: unknown
  void Drain(
      std::size_t ch);  ///< moves the detector's new pose (if any) into the channel's StoredPose records
  void AfterSample(UnitContext& unit);
  void Detach(UnitContext& unit);
  void FinishFit();
  void GyroBias(std::size_t ch);
  void ResolveLabel(std::size_t ch, bool finishing);
  void PrintCoverage(TextOut& out) const;

  struct Label {
    bool active = false;
    calib::Vec3<float> up_body = calib::Vec3<float>::Zero();
    std::uint8_t dir = 0;  ///< index of up_body in label_dirs_
    char name[4] = {};
    std::uint32_t sample = 0;     ///< samples_ when the command arrived
    int next[kMaxChannels] = {};  ///< first pose index per channel that may take the label
    bool resolved[kMaxChannels] = {};
    int pose[kMaxChannels] = {};  ///< labelled pose index; -1 no still pose at the command; -2 direction off
    float off_deg[kMaxChannels] = {};  ///< angle between the pose's raw mean and the label [deg]
  };

  PoseMemory& pose_memory_;
  UnitContext* unit_ = nullptr;
  SessionConfig cfg_;
  SessionState state_ = SessionState::kIdle;
  std::size_t n_ch_ = 0;
  std::size_t slot0_ = 0;
  /// Detectors with room for one pose: each Add() closes at most one interval, and Drain() empties it at
  /// once.
  calib::StillDetector<float, 1> det_[kMaxChannels];
  SessionPoses poses_[kMaxChannels];
  calib::Vec3<float> label_dirs_[kMaxLabelDirs];
  int n_label_dirs_ = 0;
  calib::DirectionBinner<float> bins_;            ///< MAG: bins into the pose memory's cells
  calib::NoiseEstimator<float, 24> noise_{1.0f};  ///< MAG: 1 nT .. 16.8 mT second differences
  int shown_coverage_ = 0;                        ///< MAG: last coverage step printed (10% steps)
  calib::SensorFitter<float> fitter_;
  Report report_[kMaxChannels];
  calib::FitParams<float> params_;
  std::size_t cur_ch_ = 0;
  bool begun_ = false;
  bool report_due_ = false;  ///< the fitter of channel cur_ch_ has finished: MakeReport() in the next slice
  std::size_t printed_ = 0;  ///< channels whose report is printed (one per slice after the fits)
  bool full_ = false;
  std::uint32_t slices_ = 0;
  std::uint32_t samples_ = 0;
  std::uint32_t gaps_ = 0;
  std::uint64_t last_t_us_ = 0;
  Label label_;
  SessionResult result_;
};

/// True while `unit` has a session collecting or fitting (unit.session).
bool SessionActive(UnitContext& unit);

}  // namespace tn::app::calibration
