#include "firmware/app/calibration/session.hpp"

#include <cmath>
#include <limits>
#include <new>

#include "calib/still_bias.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/app/unit_context.hpp"
#include "math/units.hpp"

namespace tn::app::calibration {
namespace {

using Det = calib::StillDetector<float, 1>;

constexpr std::uint64_t kSamplePeriodUs = kImuPeriod_us;  // one raw sample per acquisition run

static_assert(sizeof(StoredPose) == 36, "StoredPose: 36 bytes");
static_assert(sizeof(PoseMemory) == Session::kPoseMemoryBytes, "Session::kPoseMemoryBytes");
static_assert(sizeof(calib::PoseSet<float>) <= sizeof(PoseMemory::still), "MAG cells fit the pose memory");

}  // namespace

int SessionPoses::count() const { return cells_ != nullptr ? cells_->size() : n_; }

const calib::Pose<float>& SessionPoses::at(int k) const {
  if (cells_ != nullptr) return cells_->at(k);
  const StoredPose& s = store_[static_cast<std::size_t>(k)];
  calib::Pose<float>& p = scratch_;
  p.raw = calib::Vec3<float>(s.raw[0], s.raw[1], s.raw[2]);
  p.has_ref_dir = s.label != 0;
  p.ref_dir = p.has_ref_dir ? dirs_[s.label - 1] : calib::Vec3<float>::Zero().eval();
  p.ref_magnitude = ref_magnitude_;
  p.temp_c = s.temp_c;
  p.has_temp = s.has_temp;
  p.raw_std = s.raw_std;
  p.spread2 = 0.0f;
  p.n_samples = s.n_samples;
  p.first_sample = s.first_sample;
  p.last_sample = s.last_sample;
  return p;
}

const char* UnitName(SensorKind k) {
  switch (k) {
    case SensorKind::kAccel:
      return "m/s^2";
    case SensorKind::kGyro:
      return "rad/s";
    case SensorKind::kMag:
      return "nT";
  }
  return "";
}

const char* KindName(SensorKind k) {
  switch (k) {
    case SensorKind::kAccel:
      return "ACCEL";
    case SensorKind::kGyro:
      return "GYRO";
    case SensorKind::kMag:
      return "MAG";
  }
  return "?";
}

const char* StateName(SessionState s) {
  switch (s) {
    case SessionState::kIdle:
      return "idle";
    case SessionState::kCollecting:
      return "collecting";
    case SessionState::kFitting:
      return "fitting";
  }
  return "?";
}

SessionConfig DefaultConfig(SensorKind kind) {
  SessionConfig c;
  c.kind = kind;
  c.still.window_samples = static_cast<int>(kImuRate_hz / 4);  // 0.25 s of IMU samples
  c.still.min_windows = 6;  // >= 1.5 s still (1 s after trimming one window at each end)
  c.still.trim_windows = 1;
  switch (kind) {
    case SensorKind::kAccel:
      c.ref_magnitude = math::kStandardGravityF_mps2;
      c.still.max_std_raw = 0.15f;  // m/s^2 (15 mg; H48C noise is ~5 mg)
      break;
    case SensorKind::kGyro:
      c.ref_magnitude = 0.0f;
      c.still.max_std_raw = 0.02f;  // rad/s
      break;
    case SensorKind::kMag:
      c.ref_magnitude = 50000.0f;
      c.still.window_samples = static_cast<int>(kMagRate_hz / 4);  // 12: 0.24 s at 50 Hz
      c.still.max_std_raw = 800.0f;                                // nT
      break;
  }
  return c;
}

Session::Session(PoseMemory& pose_memory)
    : pose_memory_(pose_memory),
      det_{Det(calib::StillParams<float>{}), Det(calib::StillParams<float>{}),
           Det(calib::StillParams<float>{}), Det(calib::StillParams<float>{})} {}

bool SessionActive(UnitContext& unit) { return unit.session.state() != SessionState::kIdle; }

Status Session::Start(UnitContext& unit, const SessionConfig& cfg, TextOut& out) {
  if (state_ != SessionState::kIdle) return Status::kBusy;
  if (unit.hooks.calibration != nullptr) return Status::kBusy;
  if (!std::isfinite(cfg.ref_magnitude) || cfg.ref_magnitude < 0.0f ||
      (cfg.kind != SensorKind::kGyro && cfg.ref_magnitude <= 0.0f) || cfg.still.window_samples < 2 ||
      cfg.still.min_windows < 1 || cfg.auto_poses > static_cast<std::uint32_t>(calib::kMaxPoses)) {
    return Status::kInvalidArgument;
  }
  unit_ = &unit;
  cfg_ = cfg;
  switch (cfg.kind) {
    case SensorKind::kAccel:
      n_ch_ = 4;
      slot0_ = kAccel0;
      break;
    case SensorKind::kGyro:
      n_ch_ = 1;
      slot0_ = kGyro;
      break;
    case SensorKind::kMag:
      n_ch_ = 1;
      slot0_ = kMag;
      break;
  }
  for (auto& d : det_) {
    d.~Det();
    new (&d) Det(cfg.still);
  }
  noise_ = calib::NoiseEstimator<float, 24>(1.0f);
  shown_coverage_ = 0;
  n_label_dirs_ = 0;
  for (std::size_t c = 0; c < kMaxChannels; ++c) {
    poses_[c] = SessionPoses{};
    poses_[c].store_ = &pose_memory_.still[c * static_cast<std::size_t>(calib::kMaxPoses)];
    poses_[c].dirs_ = label_dirs_;
  }
  if (cfg.kind == SensorKind::kMag) {
    calib::PoseSet<float>* cells = new (pose_memory_.cells) calib::PoseSet<float>();
    if (!bins_.Begin(cells, calib::kMaxPoses)) return Status::kInvalidArgument;
    poses_[0].cells_ = cells;
  }
  const std::uint8_t stream = cfg.kind == SensorKind::kMag ? kStreamMag : kStreamImu;
  if (!unit.front_end.Attach(this, stream)) return Status::kUnavailable;
  samples_ = 0;
  gaps_ = 0;
  last_t_us_ = 0;
  slices_ = 0;
  full_ = false;
  label_ = Label{};
  result_ = SessionResult{};
  state_ = SessionState::kCollecting;
  SetBypass(unit, true);
  out.Str("SELF_CALIBRATE ")
      .Str(KindName(cfg.kind))
      .Str(" collecting: reference ")
      .Fixed(cfg.ref_magnitude, cfg.kind == SensorKind::kMag ? 0 : 5)
      .Char(' ')
      .Str(UnitName(cfg.kind));
  if (cfg.kind == SensorKind::kMag) {
    out.Str(", turn the unit slowly through every direction (")
        .Int(bins_.cells())
        .Str(" direction cells), then SELF_CALIBRATE DONE")
        .Line();
  } else {
    out.Str(", hold each pose still >= ")
        .Fixed(static_cast<float>(cfg.still.window_samples * cfg.still.min_windows) /
                   static_cast<float>(kImuRate_hz),
               2)
        .Str(" s, then SELF_CALIBRATE DONE")
        .Line();
  }
  return Status::kOk;
}

void Session::Detach(UnitContext& unit) {
  unit.front_end.Detach(this);
  SetBypass(unit, false);
}

int Session::poses(std::size_t ch) const {
  if (ch >= n_ch_) return 0;
  if (cfg_.kind == SensorKind::kMag && state_ == SessionState::kCollecting) return bins_.covered();
  return poses_[ch].size();
}

void Session::Add(UnitContext& unit, std::size_t ch, const float v[3], float temp_c) {
  const bool has_temp = ImuTempUsable(temp_c);
  if (!det_[ch].Add(calib::Vec3<float>(v[0], v[1], v[2]), has_temp ? temp_c : 0.0f, has_temp)) full_ = true;
  Drain(ch);
  if (label_.active) ResolveLabel(ch, false);
  static_cast<void>(unit);
}

void Session::Drain(std::size_t ch) {
  calib::PoseSet<float, 1>& found = det_[ch].poses();
  SessionPoses& ps = poses_[ch];
  for (int i = 0; i < found.size(); ++i) {
    if (ps.n_ >= calib::kMaxPoses) {  // as a full PoseSet: the pose is refused and the session ends
      full_ = true;
      continue;
    }
    const calib::Pose<float>& p = found[i];
    StoredPose& s = ps.store_[static_cast<std::size_t>(ps.n_++)];
    for (int a = 0; a < 3; ++a) s.raw[a] = p.raw(a);
    s.temp_c = p.temp_c;
    s.raw_std = p.raw_std;
    s.n_samples = p.n_samples;
    s.first_sample = p.first_sample;
    s.last_sample = p.last_sample;
    s.label = 0;
    s.has_temp = p.has_temp;
  }
  found.Clear();
}

Status Session::LabelPose(const float up_body[3], const char* name, TextOut& out) {
  if (state_ != SessionState::kCollecting || cfg_.kind != SensorKind::kAccel) {
    return Status::kFailedPrecondition;
  }
  const calib::Vec3<float> up(up_body[0], up_body[1], up_body[2]);
  if (!up.allFinite() || !(up.norm() > 0.5f)) return Status::kInvalidArgument;
  const calib::Vec3<float> dir = up.normalized();
  int d = 0;
  while (d < n_label_dirs_ && label_dirs_[d] != dir) ++d;
  if (d == kMaxLabelDirs) return Status::kInvalidArgument;
  if (label_.active) {
    out.Str("SELF_CALIBRATE POSE ").Str(label_.name).Str(": replaced before its pose ended").Line();
  }
  label_ = Label{};
  label_.active = true;
  if (d == n_label_dirs_) label_dirs_[n_label_dirs_++] = dir;
  label_.up_body = dir;
  label_.dir = static_cast<std::uint8_t>(d);
  for (std::size_t i = 0; i + 1 < sizeof(label_.name) && name != nullptr && name[i] != '\0'; ++i) {
    label_.name[i] = name[i];
  }
  label_.sample = samples_;
  for (std::size_t c = 0; c < n_ch_; ++c) label_.next[c] = poses_[c].size();
  out.Str("SELF_CALIBRATE POSE ")
      .Str(label_.name)
      .Str(": keep the unit still; labelled when the pose ends")
      .Line();
  return Status::kOk;
}

int Session::labelled_poses(std::size_t ch) const {
  if (ch >= n_ch_) return 0;
  int n = 0;
  const SessionPoses& ps = poses_[ch];
  if (ps.cells_ != nullptr) return 0;  // MAG: direction cells carry no labels
  for (int k = 0; k < ps.size(); ++k) n += ps.store_[k].label != 0 ? 1 : 0;
  return n;
}

void Session::ResolveLabel(std::size_t ch, bool finishing) {
  if (!label_.active || ch >= n_ch_ || label_.resolved[ch]) return;
  SessionPoses& ps = poses_[ch];
  const std::uint32_t w = cfg_.still.window_samples;
  const std::uint32_t slack = w * static_cast<std::uint32_t>(cfg_.still.trim_windows + 1);  // trimmed ends
  const std::uint32_t soon = 2u * kImuRate_hz;  // 2 s of IMU samples
  while (label_.next[ch] < ps.size()) {
    StoredPose& p = ps.store_[static_cast<std::size_t>(label_.next[ch])];
    if (p.last_sample + slack < label_.sample) {  // ended before the command: an earlier pose
      ++label_.next[ch];
      continue;
    }
    label_.resolved[ch] = true;
    if (p.first_sample > label_.sample + soon) {
      label_.pose[ch] = -1;
      break;
    }
    const float c = calib::Vec3<float>(p.raw[0], p.raw[1], p.raw[2]).normalized().dot(label_.up_body);
    constexpr float kCos30 = 0.8660254f;
    if (!(c >= kCos30)) {
      label_.pose[ch] = -2;
      label_.off_deg[ch] = std::acos(std::fmax(-1.0f, std::fmin(1.0f, c))) * math::kDegPerRadF;
      break;
    }
    p.label = static_cast<std::uint8_t>(label_.dir + 1);
    label_.pose[ch] = label_.next[ch];
    break;
  }
  if (finishing && !label_.resolved[ch]) {
    label_.resolved[ch] = true;
    label_.pose[ch] = -1;
  }
  for (std::size_t c = 0; c < n_ch_; ++c) {
    if (!label_.resolved[c]) return;
  }
  // Every channel has its outcome: one line.
  TextOut& out = unit_->out;
  out.Str("SELF_CALIBRATE POSE ").Str(label_.name).Char(':');
  bool all = true;
  for (std::size_t c = 0; c < n_ch_; ++c) all = all && label_.pose[c] >= 0;
  if (all) {
    out.Str(" pose ").Int(label_.pose[0]).Str(" labelled");
  } else {
    for (std::size_t c = 0; c < n_ch_; ++c) {
      if (label_.pose[c] >= 0) continue;
      out.Char(' ').Str(SlotName(slot0_ + c));
      if (label_.pose[c] == -1) {
        out.Str(" no still pose at the command;");
      } else {
        out.Str(" pose points ").Fixed(label_.off_deg[c], 0).Str(" deg away;");
      }
    }
    out.Str(" not labelled there");
  }
  out.Line();
  label_.active = false;
}

void Session::AfterSample(UnitContext& unit) {
  ++samples_;
  int min_poses = calib::kMaxPoses;
  for (std::size_t c = 0; c < n_ch_; ++c) min_poses = poses(c) < min_poses ? poses(c) : min_poses;
  if (full_ || (cfg_.auto_poses > 0 && static_cast<std::uint32_t>(min_poses) >= cfg_.auto_poses)) {
    static_cast<void>(Done(unit, unit.out));
  }
}

void Session::OnImu(UnitContext& unit, const ImuRaw& raw) {
  if (state_ != SessionState::kCollecting) return;
  if (samples_ > 0 && raw.t_us > last_t_us_ + kSamplePeriodUs + kSamplePeriodUs / 2) ++gaps_;
  last_t_us_ = raw.t_us;
  if (cfg_.kind == SensorKind::kAccel) {
    for (std::size_t c = 0; c < 4; ++c) Add(unit, c, raw.accel_sensor_mps2[c], raw.imu_temp_c);
  } else if (cfg_.kind == SensorKind::kGyro) {
    Add(unit, 0, raw.gyro_axis_radps, raw.imu_temp_c);
  }
  AfterSample(unit);
}

void Session::OnMag(UnitContext& unit, const nav::MagFrame& raw) {
  if (state_ != SessionState::kCollecting || cfg_.kind != SensorKind::kMag) return;
  last_t_us_ = raw.t_us;
  const calib::Vec3<float> x(raw.mag_sensor_nt[0], raw.mag_sensor_nt[1], raw.mag_sensor_nt[2]);
  noise_.Add(x);
  bins_.Add(x);
  // Live coverage: one line per 10% step, so the user sees which way to turn the unit.
  const int step = static_cast<int>(10.0f * bins_.covered_fraction());
  if (step > shown_coverage_) {
    shown_coverage_ = step;
    PrintCoverage(unit.out);
  }
  AfterSample(unit);
}

Status Session::Done(UnitContext& unit, TextOut& out) {
  if (state_ != SessionState::kCollecting) return Status::kFailedPrecondition;
  if (unit.hooks.calibration != nullptr && unit.hooks.calibration != this) return Status::kBusy;
  Detach(unit);
  if (cfg_.kind == SensorKind::kMag) {
    PrintCoverage(out);
    static_cast<void>(bins_.Finish(noise_.Sigma()));
  }
  for (std::size_t c = 0; c < n_ch_; ++c) {
    if (cfg_.kind != SensorKind::kMag) {
      if (!det_[c].Finish()) full_ = true;
      Drain(c);
    }
    ResolveLabel(c, true);  // the last pose closes here
    poses_[c].ref_magnitude_ = cfg_.ref_magnitude;
    if (cfg_.kind == SensorKind::kMag) {
      calib::PoseSet<float>& cells = *poses_[c].cells_;
      for (int k = 0; k < cells.size(); ++k) cells[k].ref_magnitude = cfg_.ref_magnitude;
    }
    report_[c] = Report{};
  }
  params_ = calib::FitParams<float>{};
  params_.poses_per_step = kPosesPerSlice;  // one background slice = pass one, the solve, or 32 poses
  if (cfg_.kind == SensorKind::kMag) params_.noise_raw = noise_.Sigma();  // binned poses carry no noise
  cur_ch_ = 0;
  begun_ = false;
  report_due_ = false;
  printed_ = 0;
  state_ = SessionState::kFitting;
  unit.hooks.calibration = this;
  out.Str("SELF_CALIBRATE ").Str(KindName(cfg_.kind)).Str(" fitting: poses");
  for (std::size_t c = 0; c < n_ch_; ++c) out.Char(' ').Int(poses_[c].size());
  out.Str(" samples ").Uint(samples_).Str(" gaps ").Uint(gaps_).Line();
  return Status::kOk;
}

bool Session::Abort(UnitContext& unit, TextOut& out) {
  if (state_ == SessionState::kIdle) return false;
  if (state_ == SessionState::kCollecting) Detach(unit);
  if (unit.hooks.calibration == this) unit.hooks.calibration = nullptr;
  state_ = SessionState::kIdle;
  label_.active = false;
  result_ = SessionResult{};
  result_.aborted = true;
  result_.kind = cfg_.kind;
  out.Str("SELF_CALIBRATE aborted, stored calibration unchanged").Line();
  return true;
}

void Session::GyroBias(std::size_t ch) {
  // Still poses of a rate gyro: the bias (and its temperature line) alone (calib/still_bias.hpp).
  calib::FitGyroBiasLine(poses_[ch], Active(*unit_).model[kGyro], &report_[ch]);
}

bool Session::Step() {
  if (state_ != SessionState::kFitting) return false;
  ++slices_;
  // One bounded piece of work per slice: a gyro bias, the fitter's Begin(), one of its Step()s, its
  // MakeReport(), one channel's printed report, then the verdict and the save (docs/performance.md).
  if (cur_ch_ < n_ch_) {
    if (cfg_.kind == SensorKind::kGyro) {
      GyroBias(cur_ch_);
      ++cur_ch_;
    } else if (report_due_) {
      fitter_.MakeReport(&report_[cur_ch_]);
      report_due_ = false;
      begun_ = false;
      ++cur_ch_;
    } else if (!begun_) {
      begun_ = true;
      report_due_ = fitter_.Begin(poses_[cur_ch_], params_) != calib::FitError::kNone;
    } else {
      report_due_ = fitter_.Step() != calib::FitState::kRunning;
    }
    return true;
  }
  if (printed_ < n_ch_) {
    PrintReport(printed_++, unit_->out);
    return true;
  }
  FinishFit();
  return false;
}

void Session::FinishFit() {
  UnitContext& unit = *unit_;
  TextOut& out = unit.out;
  result_ = SessionResult{};
  result_.finished = true;
  result_.kind = cfg_.kind;
  result_.channels = n_ch_;
  CalibrationSet set = Active(unit);
  bool all_usable = true;
  for (std::size_t c = 0; c < n_ch_; ++c) {  // the reports were printed by the slices before (Step)
    const Report& r = report_[c];
    if (!r.usable) {
      all_usable = false;
      continue;
    }
    const std::size_t slot = slot0_ + c;
    set.model[slot] = r.model;
    set.valid_mask |= 1u << slot;
    set.residual_rms[slot] = r.residual_rms;
    set.poses[slot] = static_cast<std::uint16_t>(r.n_poses_used);
    set.parameters[slot] = static_cast<std::uint8_t>(r.parameters_determined);
  }
  result_.candidate = set;
  if (all_usable) {
    result_.save_status = SaveAndActivate(unit, set);
    result_.stored = result_.save_status == Status::kOk;
  }
  bool few_dof = false;
  for (std::size_t c = 0; c < n_ch_; ++c)
    few_dof = few_dof || (report_[c].warnings & calib::kWarnFewSpareDof) != 0;
  out.Str("SELF_CALIBRATE ")
      .Str(KindName(cfg_.kind))
      .Str(" verdict ")
      .Str(!all_usable ? "BAD" : (few_dof ? "USABLE (few spare degrees of freedom)" : "GOOD"));
  if (result_.stored) {
    out.Str(", stored (record ").Uint(StoredSequence(unit)).Str(")");
  } else if (all_usable) {
    out.Str(", NOT stored: save failed (").Str(ToString(result_.save_status)).Str(")");
  } else {
    out.Str(", NOT stored: previous calibration kept");
  }
  out.Str(" slices ").Uint(slices_).Line();
  state_ = SessionState::kIdle;
}

}  // namespace tn::app::calibration
