// NavSystem: the hook implementations (see nav_system.hpp and docs/navigation.md).
#include "firmware/app/nav/nav_system.hpp"

#include <cmath>

#include "drivers/gps/gps.hpp"
#include "firmware/app/calibration/apply.hpp"
#include "firmware/app/sensor_feed.hpp"
#include "math/civil_time.hpp"
#include "math/geodesy.hpp"
#include "math/rotation.hpp"

namespace tn::app::nav {
namespace {

using Vec3f = math::Vec3<float>;
constexpr float kPi = 3.14159265358979f;
constexpr double kPiD = 3.14159265358979323846;
constexpr float kNominalDt_s = 0.005f;  // 200 Hz chain

float WrapPi(float a) { return std::remainder(a, 2.0f * kPi); }

bool Finite3(const float* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

using math::CivilFromDays;

bool IsLeap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

const App* g_apps[4] = {};
NavSystem* g_navs[4] = {};
unsigned g_next = 0;

}  // namespace

NavSystem::NavSystem(SensorFeed& feed, const NavParams& params) : feed_(feed), params_(params) {}

const NavSystem* NavSystem::Of(const App& app) {
  for (unsigned i = 0; i < 4; ++i) {
    if (g_apps[i] == &app) return g_navs[i];
  }
  return nullptr;
}

NavSystem* NavSystem::Of(App& app) {
  for (unsigned i = 0; i < 4; ++i) {
    if (g_apps[i] == &app) return g_navs[i];
  }
  return nullptr;
}

drivers::Status NavSystem::SetQnh(float qnh_pa) {
  if (!(qnh_pa >= kMinQnh_Pa && qnh_pa <= kMaxQnh_Pa)) return drivers::Status::kInvalidArgument;
  qnh_pa_ = qnh_pa;
  state_.qnh_pa = qnh_pa;
  return drivers::Status::kOk;
}

drivers::Status NavSystem::Install(App& app) {
  const FeedConfig cfg = feed_.Config();
  if (!(cfg.array_cube_side_m > 0.0f) || !std::isfinite(cfg.array_cube_side_m)) {
    return drivers::Status::kInvalidArgument;
  }
  const auto positions = math::CubeArrayPositions<float>(cfg.array_cube_side_m);
  auto array = math::AccelArrayDecoder<float, 4>::Create(positions);
  if (!array.ok()) return drivers::Status::kInvalidArgument;
  // LISY300 sensitive axes along body x, y, z (docs/wiring.md); a calibration record may replace them.
  const std::array<Vec3f, 3> axes = {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1)};
  auto gyros = math::Imu6<float>::Create(axes);
  if (!gyros.ok()) return drivers::Status::kInvalidArgument;
  gyros_ = *gyros;
  gyro_array_ = math::GyroArrayImu<float, 4>(gyros_, *array);
  AppHooks& h = app.hooks();
  h.imu_source = &imu_;
  h.array_decoder = &decoder_;
  h.mechanizer = &mech_;
  h.magnetometer = &mag_;
  h.gps = &gps_;
  h.air_data = &air_;
  bool found = false;
  for (unsigned i = 0; i < 4; ++i) {
    if (g_apps[i] == &app) {
      g_navs[i] = this;
      found = true;
    }
  }
  if (!found) {
    g_apps[g_next] = &app;
    g_navs[g_next] = this;
    g_next = (g_next + 1) % 4;
  }
  installed_ = true;
  return drivers::Status::kOk;
}

// ---- acquisition
// ---------------------------------------------------------------------------------------------

drivers::Status NavSystem::Imu::Read(std::uint64_t t_us, ImuRaw& out) {
  InertialFrame f;
  if (!s_.feed_.ReadInertial(t_us, f)) return drivers::Status::kUnavailable;
  s_.health_.OnInertial(f);  // sensor health (nav_health.cpp)
  if (!f.has_array || !f.has_gyro) return drivers::Status::kUnavailable;
  out.t_us = f.t_us;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) out.accel_sensor_mps2[i][k] = f.array_mps2[i][k];
  }
  for (int k = 0; k < 3; ++k) out.omega_body_radps[k] = f.gyro_radps[k];  // raw readings; Imu6 maps them
  out.imu_temp_c = s_.imu_temp_c_;  // NaN until the first DS1620 reading
  if (f.has_triad) {
    for (int k = 0; k < 3; ++k) s_.triad_[k] = f.triad_mps2[k];
  }
  out.valid = true;
  return drivers::Status::kOk;
}

// ---- array decoder + gyros
// -----------------------------------------------------------------------------------

drivers::Status NavSystem::Decoder::Decode(const ImuRaw& raw, ImuSample& out) {
  NavSystem& s = s_;
  float dt = kNominalDt_s;
  if (s.have_decode_time_ && raw.t_us > s.last_decode_us_) {
    dt = static_cast<float>(raw.t_us - s.last_decode_us_) * 1e-6f;
  }
  std::array<Vec3f, 4> arr;
  for (int i = 0; i < 4; ++i) {
    arr[static_cast<std::size_t>(i)] =
        Vec3f(raw.accel_sensor_mps2[i][0], raw.accel_sensor_mps2[i][1], raw.accel_sensor_mps2[i][2]);
  }
  const Vec3f g(raw.omega_body_radps[0], raw.omega_body_radps[1], raw.omega_body_radps[2]);
  if (s.DegradedArray(raw.t_us)) return s.DecodeDegraded(raw, arr, g, out);  // nav_health.cpp
  const auto r = s.gyro_array_.Update(arr, g, dt);
  if (!r.ok()) {
    ++s.state_.decode_errors;
    return drivers::Status::kCorrupt;
  }
  s.last_decode_us_ = raw.t_us;
  s.have_decode_time_ = true;
  const math::GyroArraySample<float>& m = *r;
  // In-mission gyro drift: the true rate is known while standing still (the Earth rate) or moving steadily
  // (the GPS track rate about the vertical); math/gyro_drift.hpp learns the bias there and it is removed here.
  Vec3f w_gyro = m.omega_gyro_radps;
  if (s.params_.gyro_drift_compensation) {
    const Vec3f b_now = s.drift_.Bias(s.imu_temp_c_);
    const bool still = std::fabs(m.a_c_mps2.norm() - 9.80665f) < s.params_.still_accel_tol_mps2 &&
                       (w_gyro - b_now).norm() < s.params_.still_rate_tol_radps;
    math::RateReference ref = math::RateReference::kNone;
    Vec3f w_ref = Vec3f::Zero();
    if (s.state_.aligned) {
      const math::Quat<float>& q = s.ins_.q_ned_from_body();
      const Vec3f earth_ned = math::EarthRateNed_radps<float>(s.state_.lat_rad);
      if (still) {
        ref = math::RateReference::kStill;
        w_ref = q.conjugate() * earth_ned;
      } else if (raw.t_us < s.steady_until_us_) {
        ref = math::RateReference::kSteady;
        w_ref = q.conjugate() * (earth_ned + Vec3f(0.0f, 0.0f, s.steady_turn_radps_));
      }
    } else if (still) {
      ref = math::RateReference::kStill;  // attitude unknown yet: the Earth rate is taken out at the alignment
    }
    s.drift_.Add(w_gyro, ref, w_ref, m.a_c_mps2, s.imu_temp_c_);
    const Vec3f b = s.drift_.Bias(s.imu_temp_c_);
    w_gyro -= b;
    for (int k = 0; k < 3; ++k) s.state_.gyro_bias_radps[k] = b(k);
    s.state_.gyro_drift_windows = s.drift_.windows_used();
    s.state_.gyro_drift_temp_model = s.drift_.temperature_model();
  }
  for (int k = 0; k < 3; ++k) {
    out.specific_force_body_mps2[k] = m.a_c_mps2(k);
    out.omega_body_radps[k] = w_gyro(k);
    s.state_.omega_gyro_radps[k] = w_gyro(k);
    s.state_.omega_array_radps[k] = m.omega_array_radps(k);
    s.state_.alpha_array_radps2[k] = m.alpha_array_radps2(k);
    s.state_.triad_mps2[k] = s.triad_[k];
    s.last_f_[k] = m.a_c_mps2(k);
  }
  out.t_us = raw.t_us;
  out.valid = true;
  return drivers::Status::kOk;
}

// ---- mechanization
// -------------------------------------------------------------------------------------------

drivers::Status NavSystem::Mech::Update(const ImuSample& sample) { return s_.Mechanize(sample); }

drivers::Status NavSystem::Mechanize(const ImuSample& sample) {
  if (!Finite3(sample.specific_force_body_mps2) || !Finite3(sample.omega_body_radps)) {
    ++state_.mech_errors;
    return drivers::Status::kCorrupt;
  }
  if (!state_.aligned) {
    state_.t_us = sample.t_us;
    TryAlign(sample);
    last_mech_us_ = sample.t_us;
    have_mech_time_ = true;
    return drivers::Status::kOk;
  }
  float dt = kNominalDt_s;
  if (have_mech_time_) dt = static_cast<float>(sample.t_us - last_mech_us_) * 1e-6f;
  last_mech_us_ = sample.t_us;
  have_mech_time_ = true;
  if (!(dt > 0.0f) || dt > 0.1f) {  // a gap in the data: skip this sample, keep the solution
    ++state_.mech_errors;
    return drivers::Status::kOutOfRange;
  }
  const Vec3f w(sample.omega_body_radps[0], sample.omega_body_radps[1], sample.omega_body_radps[2]);
  const Vec3f f(sample.specific_force_body_mps2[0], sample.specific_force_body_mps2[1],
                sample.specific_force_body_mps2[2]);
  if (ins_.UpdateRates(w, f, dt) != math::StrapdownStatus::kOk) {
    ++state_.mech_errors;
    return drivers::Status::kCorrupt;
  }
  state_.t_us = sample.t_us;
  const Vec3f& v = ins_.vel_ned_mps();
  for (int k = 0; k < 3; ++k) disp_ned_m_[k] += v(k) * dt;
  if (++history_decim_ >= 4) {
    history_decim_ = 0;
    HistoryEntry& h = history_[history_head_];
    h.t_us = sample.t_us;
    for (int k = 0; k < 3; ++k) {
      h.disp_ned_m[k] = disp_ned_m_[k];
      h.vel_ned_mps[k] = v(k);
    }
    history_head_ = (history_head_ + 1) % kHistory;
    if (history_count_ < kHistory) ++history_count_;
  }
  PublishIns();
  return drivers::Status::kOk;
}

bool NavSystem::StateAt(std::uint64_t t_us, float disp_m[3], float vel_mps[3]) const {
  // Newest to oldest: find the two entries around t_us and interpolate linearly.
  const HistoryEntry* newer = nullptr;
  for (unsigned i = 0; i < history_count_; ++i) {
    const HistoryEntry& e = history_[(history_head_ + kHistory - 1 - i) % kHistory];
    if (e.t_us <= t_us) {
      if (newer == nullptr) return false;  // t_us is newer than the history (caller uses the current state)
      const float w = static_cast<float>(t_us - e.t_us) / static_cast<float>(newer->t_us - e.t_us);
      for (int k = 0; k < 3; ++k) {
        disp_m[k] = e.disp_ned_m[k] + w * (newer->disp_ned_m[k] - e.disp_ned_m[k]);
        vel_mps[k] = e.vel_ned_mps[k] + w * (newer->vel_ned_mps[k] - e.vel_ned_mps[k]);
      }
      return true;
    }
    newer = &e;
  }
  return false;
}

void NavSystem::TryAlign(const ImuSample& sample) {
  const float* f = sample.specific_force_body_mps2;
  const float* w = sample.omega_body_radps;
  const float fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  const float wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (std::fabs(fn - 9.80665f) > params_.still_accel_tol_mps2 || wn > params_.still_rate_tol_radps) {
    state_.align_samples = 0;  // moved: start the average again
    for (int k = 0; k < 3; ++k) sum_f_[k] = sum_mag_[k] = 0.0;
    mag_count_ = 0;
    return;
  }
  for (int k = 0; k < 3; ++k) sum_f_[k] += static_cast<double>(f[k]);
  ++state_.align_samples;
  const auto needed = static_cast<std::uint32_t>(params_.align_s / kNominalDt_s);
  if (state_.align_samples < needed || mag_count_ == 0) return;
  // Without a 3D fix (indoors, on the bench) the attitude aligns after a longer still period; the position
  // follows at the first fix (HandleFix). Until then the heading is magnetic (no declination without a position).
  const auto needed_no_gps = static_cast<std::uint32_t>(params_.align_without_gps_s / kNominalDt_s);
  if (!have_gps_pos_ && state_.align_samples < needed_no_gps) return;

  const double n = static_cast<double>(state_.align_samples);
  const Vec3f f_mean(static_cast<float>(sum_f_[0] / n), static_cast<float>(sum_f_[1] / n),
                     static_cast<float>(sum_f_[2] / n));
  const double nm = static_cast<double>(mag_count_);
  const Vec3f m_mean(static_cast<float>(sum_mag_[0] / nm), static_cast<float>(sum_mag_[1] / nm),
                     static_cast<float>(sum_mag_[2] / nm));
  // Coarse levelling: roll/pitch from the mean specific force (inclinometer); heading from the
  // tilt-compensated magnetometer plus the WMM declination.
  const math::RollPitch<float> rp = math::RollPitchFromGravity(f_mean);
  const float decl = have_elements_ ? elements_.decl_rad : 0.0f;
  const float heading = math::TiltCompensatedHeading(m_mean, rp.roll_rad, rp.pitch_rad) + decl;
  math::Euler<float> e;
  e.roll_rad = rp.roll_rad;
  e.pitch_rad = rp.pitch_rad;
  e.yaw_rad = WrapPi(heading);
  const math::Quat<float> q = math::QuatFromEuler(e);
  const math::Geodetic<float> pos =
      have_gps_pos_ ? math::Geodetic<float>{static_cast<float>(gps_lat_deg_ * kPiD / 180.0),
                                            static_cast<float>(gps_lon_deg_ * kPiD / 180.0), gps_h_m_}
                    : math::Geodetic<float>{params_.no_gps_lat_deg * (kPi / 180.0f), 0.0f, 0.0f};
  if (ins_.Init(pos, Vec3f::Zero(), q) != math::StrapdownStatus::kOk) {
    ++state_.mech_errors;
    return;
  }
  state_.aligned = true;
  state_.position_valid = have_gps_pos_;
  state_.t_us = sample.t_us;
  // The gyro bias learned while aligning had zero as its reference; the Earth rate is now known in body axes.
  drift_.CorrectReference(q.conjugate() * math::EarthRateNed_radps<float>(pos.lat_rad));
  filter_.Reset(4.0f, 0.01f);
  filter_started_ = false;
  yaw_err_sin_ = yaw_err_cos_ = 0.0f;
  yaw_err_count_ = 0;
  PublishIns();
}

void NavSystem::PublishIns() {
  state_.lat_rad = ins_.lat_rad();
  state_.lon_rad = ins_.lon_rad();
  state_.alt_m = ins_.alt_m();
  const Vec3f& v = ins_.vel_ned_mps();
  for (int k = 0; k < 3; ++k) state_.vel_ned_mps[k] = v(k);
  const math::Euler<float> e = math::EulerFromQuat(ins_.q_ned_from_body());
  state_.roll_rad = e.roll_rad;
  state_.pitch_rad = e.pitch_rad;
  state_.yaw_rad = e.yaw_rad;
}

// ---- GPS
// -----------------------------------------------------------------------------------------------------

drivers::Status NavSystem::Gps::Step(App& app, std::uint64_t now_us) {
  NavSystem& s = s_;
  char line[drivers::nmea::kMaxSentenceChars + 1];
  std::uint64_t t_us = 0;
  drivers::nmea::Sentence sentence;
  drivers::nmea::Fix closed;
  for (int guard = 0; guard < 16; ++guard) {  // bounded work per run (a 1 Hz cycle has 3..8 sentences)
    const std::size_t len = s.feed_.ReadNmea(now_us, line, sizeof line, t_us);
    if (len == 0) break;
    s.health_.OnNmea(t_us, len);
    PublishNmea(app, t_us, line, len);  // RECORD sees every sentence as received
    const drivers::nmea::ParseError pe = drivers::nmea::ParseSentence(line, len, sentence);
    if (pe == drivers::nmea::ParseError::kUnsupported) continue;
    if (pe != drivers::nmea::ParseError::kOk) {
      ++s.state_.gps_rejected;
      continue;
    }
    ++s.state_.gps_sentences;
    const std::uint64_t first = s.cycle_first_us_;
    const bool was_open = s.cycle_open_;
    if (!s.cycle_open_) {
      s.cycle_open_ = true;
      s.cycle_first_us_ = t_us;
    }
    if (s.assembler_.Add(sentence, closed)) {
      s.cycle_first_us_ = t_us;
      s.HandleFix(closed, was_open ? first : t_us, now_us);
    }
    s.last_sentence_us_ = t_us;
  }
  if (s.cycle_open_ && now_us - s.last_sentence_us_ >= s.params_.gps_cycle_gap_us) {
    if (s.assembler_.Flush(closed)) s.HandleFix(closed, s.cycle_first_us_, now_us);
    s.cycle_open_ = false;
  }
  return drivers::Status::kOk;
}

void NavSystem::HandleFix(const drivers::nmea::Fix& fix, std::uint64_t first_us, std::uint64_t now_us) {
  ++state_.gps_fixes;
  state_.gps_mode = static_cast<std::uint8_t>(fix.mode);
  if (fix.date.valid) {
    gps_year_ = fix.date.year;
    gps_month_ = fix.date.month;
    gps_day_ = fix.date.day;
  }
  if (fix.time.valid) gps_tod_s_ = static_cast<float>(fix.time.ms) * 1e-3f;
  // UTC of the fix epoch on the unit clock (telemetry time stamps; the epoch is the first sentence minus the
  // receiver's output lag).
  const auto lag0_us = static_cast<std::uint64_t>(params_.gps_first_sentence_lag_s * 1e6f);
  if (fix.time.valid && gps_year_ != 0 && first_us >= lag0_us) {
    state_.utc_valid = true;
    state_.utc_ref_unix_ms = math::DaysFromCivil(gps_year_, gps_month_, gps_day_) * 86400000 + fix.time.ms;
    state_.utc_ref_t_us = first_us - lag0_us;
  }
  const bool usable = fix.has_position &&
                      (fix.mode == drivers::nmea::FixMode::k2d || fix.mode == drivers::nmea::FixMode::k3d);
  if (!usable) return;
  const bool has_h = fix.has_alt;
  const float h = has_h ? fix.alt_msl_m + (fix.has_geoid_sep ? fix.geoid_sep_m : 0.0f) : gps_h_m_;
  gps_lat_deg_ = fix.lat_deg;
  gps_lon_deg_ = fix.lon_deg;
  gps_h_m_ = h;
  have_gps_pos_ = have_gps_pos_ || has_h;  // the first fix must carry a height (3D) to start the INS
  state_.gps_lat_deg = fix.lat_deg;
  state_.gps_lon_deg = fix.lon_deg;
  state_.gps_alt_m = h;
  state_.gps_speed_mps = fix.has_speed ? fix.speed_mps : 0.0f;
  state_.gps_track_deg = fix.has_track ? fix.track_deg : 0.0f;
  state_.gps_hdop = fix.has_hdop ? fix.hdop : 0.0f;
  state_.gps_sats = fix.has_sats_used ? fix.sats_used : 0;
  if (fix.has_geoid_sep) state_.gps_geoid_sep_m = fix.geoid_sep_m;
  state_.gps_fix_t_us = now_us;
  UpdateSteadiness(fix, first_us, now_us);
  if (!state_.aligned) return;
  if (!state_.position_valid) {
    // Aligned without GPS: the first 3D fix gives the position and velocity; the attitude is kept.
    if (!has_h) return;
    float vn = 0.0f, ve = 0.0f;
    const bool has_v = drivers::gps::VelocityNe(fix, vn, ve);
    const math::Geodetic<float> pos{static_cast<float>(fix.lat_deg * kPiD / 180.0),
                                    static_cast<float>(fix.lon_deg * kPiD / 180.0), h};
    if (ins_.Init(pos, Vec3f(has_v ? vn : 0.0f, has_v ? ve : 0.0f, 0.0f), ins_.q_ned_from_body()) !=
        math::StrapdownStatus::kOk) {
      ++state_.mech_errors;
      return;
    }
    state_.position_valid = true;
    for (int k = 0; k < 3; ++k) disp_ned_m_[k] = 0.0f;
    history_count_ = 0;
    filter_.Reset(4.0f, 0.01f);
    filter_started_ = false;
    PublishIns();
    return;
  }

  // INS state at the fix epoch (the fix is older than now by the receiver's output delay, the NMEA transfer
  // and the cycle-close delay): the current position minus the displacement integrated since the epoch.
  // Double here, once per fix (not per sample): lat/lon in radians need more than float's 24-bit mantissa.
  const double lag_s =
      static_cast<double>(now_us - first_us) * 1e-6 + static_cast<double>(params_.gps_first_sentence_lag_s);
  const auto lag_us = static_cast<std::uint64_t>(lag_s * 1e6);
  const Vec3f& v_now = ins_.vel_ned_mps();
  float disp_e[3], v_e[3];
  double back[3];  // displacement from the epoch to now [m]
  if (lag_us < now_us && StateAt(now_us - lag_us, disp_e, v_e)) {
    for (int k = 0; k < 3; ++k) back[k] = static_cast<double>(disp_ned_m_[k] - disp_e[k]);
  } else {
    for (int k = 0; k < 3; ++k) {
      back[k] = static_cast<double>(v_now(k)) * lag_s;
      v_e[k] = v_now(k);
    }
  }
  const double lat = static_cast<double>(ins_.lat_rad());
  const double lon = static_cast<double>(ins_.lon_rad());
  const double alt = static_cast<double>(ins_.alt_m());
  const double sl = std::sin(lat);
  const double rm = static_cast<double>(math::MeridianRadiusFromSin_m(static_cast<float>(sl))) + alt;
  const double rn =
      (static_cast<double>(math::PrimeVerticalRadiusFromSin_m(static_cast<float>(sl))) + alt) * std::cos(lat);
  const double lat_e = lat - back[0] / rm;
  const double lon_e = lon - back[1] / rn;
  const double alt_e = alt + back[2];
  double dlon = lon_e - fix.lon_deg * kPiD / 180.0;
  if (dlon > kPiD) dlon -= 2 * kPiD;
  if (dlon < -kPiD) dlon += 2 * kPiD;
  const float z_n = static_cast<float>((lat_e - fix.lat_deg * kPiD / 180.0) * rm);
  const float z_e = static_cast<float>(dlon * rn);
  const float z_d = static_cast<float>(-(alt_e - static_cast<double>(h)));
  // Rebase the displacement history (keeps the float sums small over long runs).
  const float base[3] = {disp_ned_m_[0], disp_ned_m_[1], disp_ned_m_[2]};
  for (int k = 0; k < 3; ++k) disp_ned_m_[k] = 0.0f;
  for (HistoryEntry& e : history_) {
    for (int k = 0; k < 3; ++k) e.disp_ned_m[k] -= base[k];
  }

  const float dt = filter_started_ ? static_cast<float>(now_us - last_filter_us_) * 1e-6f : 1.0f;
  last_filter_us_ = now_us;
  filter_started_ = true;
  constexpr float kQ = 0.05f;  // acceleration-error density [m^2/s^3]
  for (AxisFilter& a : filter_.axis) a.Predict(dt, kQ);
  const float sigma_h = 1.5f * (fix.has_hdop && fix.hdop > 0.5f ? fix.hdop : 1.5f);
  filter_.axis[0].Update(0, z_n, sigma_h * sigma_h);
  filter_.axis[1].Update(0, z_e, sigma_h * sigma_h);
  if (has_h) filter_.axis[2].Update(0, z_d, 4.0f * sigma_h * sigma_h);
  float vn = 0, ve = 0;
  if (drivers::gps::VelocityNe(fix, vn, ve)) {
    constexpr float kSigmaV = 0.2f;
    filter_.axis[0].Update(1, v_e[0] - vn, kSigmaV * kSigmaV);
    filter_.axis[1].Update(1, v_e[1] - ve, kSigmaV * kSigmaV);
  }
  state_.last_pos_innovation_m = std::sqrt(z_n * z_n + z_e * z_e);
  ApplyCorrection(now_us);
}

// Steady motion from the fixes: at speed, the speed and the track rate unchanged over the last two fix
// intervals. Then the samples until 1.5 s after this fix was processed (`now_us`; the next one normally comes
// 1 s later and renews it, so a steady run is not cut between fixes) take the track rate about the vertical as
// their rate reference; the drift estimator still checks that the gyros agree, window by window.
void NavSystem::UpdateSteadiness(const drivers::nmea::Fix& fix, std::uint64_t t_us, std::uint64_t now_us) {
  if (!fix.has_speed || !fix.has_track || !(fix.speed_mps >= params_.steady_min_speed_mps)) {
    steady_fixes_ = 0;
    steady_until_us_ = 0;
    return;
  }
  const float track = fix.track_deg * (kPi / 180.0f);
  const float dt = static_cast<float>(t_us - prev_fix_us_) * 1e-6f;
  if (steady_fixes_ > 0 && !(dt > 0.2f && dt < 2.5f)) steady_fixes_ = 0;
  if (steady_fixes_ == 0) {
    steady_until_us_ = 0;
  } else {
    const float turn = WrapPi(track - prev_track_rad_) / dt;
    const float accel = (fix.speed_mps - prev_speed_mps_) / dt;
    const bool steady = steady_fixes_ >= 2 &&
                        std::fabs(turn - prev_turn_radps_) < params_.steady_max_turn_change_radps &&
                        std::fabs(accel) < params_.steady_max_accel_mps2 &&
                        std::fabs(prev_accel_mps2_) < params_.steady_max_accel_mps2;
    steady_until_us_ = steady ? now_us + 1500000u : 0;
    steady_turn_radps_ = 0.5f * (turn + prev_turn_radps_);
    prev_turn_radps_ = turn;
    prev_accel_mps2_ = accel;
  }
  prev_track_rad_ = track;
  prev_speed_mps_ = fix.speed_mps;
  prev_fix_us_ = t_us;
  ++steady_fixes_;
}

void NavSystem::ApplyCorrection(std::uint64_t) {
  const double lat = static_cast<double>(ins_.lat_rad());
  const double alt = static_cast<double>(ins_.alt_m());
  const float sl = static_cast<float>(std::sin(lat));
  const double rm = static_cast<double>(math::MeridianRadiusFromSin_m(sl)) + alt;
  const double rn = (static_cast<double>(math::PrimeVerticalRadiusFromSin_m(sl)) + alt) * std::cos(lat);
  math::Geodetic<float> pos;
  pos.lat_rad = static_cast<float>(lat - static_cast<double>(filter_.axis[0].x[0]) / rm);
  pos.lon_rad = static_cast<float>(static_cast<double>(ins_.lon_rad()) -
                                   static_cast<double>(filter_.axis[1].x[0]) / rn);
  pos.h_m = static_cast<float>(alt + static_cast<double>(filter_.axis[2].x[0]));
  Vec3f v = ins_.vel_ned_mps();
  for (int k = 0; k < 3; ++k) {
    v(k) -= filter_.axis[k].x[1];
    filter_.axis[k].x[0] = filter_.axis[k].x[1] = 0.0f;
  }
  math::Quat<float> q = ins_.q_ned_from_body();
  if (yaw_err_count_ > 0) {
    // Compass heading feedback: rotate about the local vertical by a fraction of the mean heading error.
    const float err = std::atan2(yaw_err_sin_, yaw_err_cos_);
    const float dyaw = params_.yaw_gain_per_s * err;
    q = math::QuatFromRotationVector(Vec3f(0.0f, 0.0f, dyaw)) * q;
    q.normalize();
    yaw_err_sin_ = yaw_err_cos_ = 0.0f;
    yaw_err_count_ = 0;
  }
  if (ins_.Init(pos, v, q) != math::StrapdownStatus::kOk) {
    ++state_.mech_errors;
    return;
  }
  ++state_.gps_corrections;
  PublishIns();
}

// ---- magnetometer
// --------------------------------------------------------------------------------------------

float NavSystem::DecimalYear() const {
  int y = 0, m = 0, d = 0;
  float tod_s = 0.0f;
  if (gps_year_ != 0) {
    y = gps_year_;
    m = gps_month_;
    d = gps_day_;
    tod_s = gps_tod_s_;
  } else {
    const std::uint32_t start = feed_.Config().start_unix_s;
    if (start == 0) return 2026.0f;  // no date known yet: middle of the WMM2025 epoch's first years
    CivilFromDays(static_cast<std::int64_t>(start / 86400u), y, m, d);
    tod_s = static_cast<float>(start % 86400u);
  }
  const auto dy = math::DecimalYear(y, m, d);
  if (!dy.ok()) return 2026.0f;
  const float days = IsLeap(y) ? 366.0f : 365.0f;
  return static_cast<float>(*dy) + tod_s / 86400.0f / days;
}

drivers::Status NavSystem::Mag::Step(App& app, std::uint64_t now_us) {
  NavSystem& s = s_;
  // Field model at the current position: MagneticFieldCache re-evaluates WMM2025 at most once a second, or
  // after 200 m of movement.
  if (s.have_gps_pos_) {  // no field model without a position (an attitude-only unit shows magnetic heading)
    const bool ins = s.state_.aligned && s.state_.position_valid;
    const float lat = ins ? s.state_.lat_rad : static_cast<float>(s.gps_lat_deg_ * kPiD / 180.0);
    const float lon = ins ? s.state_.lon_rad : static_cast<float>(s.gps_lon_deg_ * kPiD / 180.0);
    const float h = ins ? s.state_.alt_m : s.gps_h_m_;
    const auto e = s.field_.Update(lat, lon, h, s.DecimalYear(), static_cast<float>(now_us) * 1e-6f);
    if (e.ok()) {
      s.elements_ = *e;
      s.have_elements_ = true;
      s.state_.decl_rad = e->decl_rad;
    }
    s.state_.wmm_evaluations = s.field_.evaluations();
  }
  MagFrame m;
  for (int guard = 0; guard < 8 && s.feed_.ReadMag(now_us, m); ++guard) {
    s.health_.OnMag(m);
    PublishMag(app, m.t_us, m.mag_body_nt);           // raw reading: SELF_CALIBRATE MAG and RECORD
    calibration::ApplyMag(app, m.mag_body_nt);        // stored calibration (pass-through when none)
    s.UpdateCompass(m, now_us);
  }
  return drivers::Status::kOk;
}

void NavSystem::UpdateCompass(const MagFrame& m, std::uint64_t) {
  if (!Finite3(m.mag_body_nt)) return;
  if (!state_.aligned && state_.align_samples > 0) {
    for (int k = 0; k < 3; ++k) sum_mag_[k] += static_cast<double>(m.mag_body_nt[k]);
    ++mag_count_;
  }
  if (!have_elements_) return;
  math::CompassInput<float> in;
  in.specific_force_body_mps2 = Vec3f(last_f_[0], last_f_[1], last_f_[2]);
  in.mag_body_nt = Vec3f(m.mag_body_nt[0], m.mag_body_nt[1], m.mag_body_nt[2]);
  // Once aligned, the INS attitude levels the magnetometer (it is better than an inclinometer reading, which
  // tilts with every acceleration); before that the gravity vector is used.
  in.ins_attitude_valid = state_.aligned;
  in.moving = state_.aligned;
  if (state_.aligned) in.q_ned_from_body = ins_.q_ned_from_body();
  const auto out = math::ComputeCompass(in, math::CompassReferenceFromModel(elements_));
  if (!out.ok()) {
    state_.heading_valid = false;
    return;
  }
  state_.heading_valid = true;
  state_.magnetic_heading_rad = out->magnetic_heading_rad;
  state_.true_heading_rad = out->true_heading_rad;
  state_.mag_flags = out->flags;
  state_.mag_reliable = out->heading_reliable;
  state_.mag_field_nt = out->measured_field_nt;
  if (state_.aligned && out->heading_reliable) {
    const float err = WrapPi(out->true_heading_rad - state_.yaw_rad);
    yaw_err_sin_ += std::sin(err);
    yaw_err_cos_ += std::cos(err);
    ++yaw_err_count_;
  }
}

// ---- air data
// ------------------------------------------------------------------------------------------------

drivers::Status NavSystem::Air::Step(App& app, std::uint64_t now_us) {
  NavSystem& s = s_;
  HumidityFrame hf;
  while (s.feed_.ReadHumidity(now_us, hf)) {
    if (std::isfinite(hf.air_temp_c) && std::isfinite(hf.rh_pct) && hf.rh_pct >= 0.0f &&
        hf.rh_pct <= 100.0f) {
      s.air_temp_c_ = hf.air_temp_c;
      s.state_.rh_pct = hf.rh_pct;
      s.have_humidity_ = true;
    }
  }
  float imu_t = 0.0f;
  while (s.feed_.ReadImuTemp(now_us, imu_t)) {
    if (ImuTempUsable(imu_t)) {
      s.state_.imu_temp_c = imu_t;
      s.imu_temp_c_ = imu_t;
    }
  }
  AirFrame a;
  drivers::Status status = drivers::Status::kOk;
  for (int guard = 0; guard < 8 && s.feed_.ReadAir(now_us, a); ++guard) {
    s.health_.OnAir(a);
    PublishAir(app, a.t_us, a.static_pa, a.diff_pa, a.static_temp_c);
    air::AirDataInput<float> in{};
    in.static_Pa = a.static_pa;
    in.diff_Pa = a.diff_pa;
    in.temperature_K = (s.have_humidity_ ? s.air_temp_c_ : a.static_temp_c) + 273.15f;
    in.temperature_is_total = false;
    in.has_rh = s.have_humidity_;
    in.rh_pct = s.state_.rh_pct;
    in.qnh_Pa = s.qnh_pa_;
    const auto out = air::ComputeAirData(in, air::AirDataParams<float>{});
    if (!out.ok()) {
      status = drivers::Status::kOutOfRange;
      continue;
    }
    float dt = 0.05f;
    if (s.have_air_time_ && a.t_us > s.last_air_us_) dt = static_cast<float>(a.t_us - s.last_air_us_) * 1e-6f;
    s.last_air_us_ = a.t_us;
    s.have_air_time_ = true;
    if (dt > 0.1f) s.vs_.Reset();  // a gap: restart the rate filter
    const auto vs = s.vs_.Update(a.static_pa, dt);
    if (vs.ok()) s.state_.vs_mps = vs->vertical_speed_mps;
    s.state_.air_valid = true;
    s.state_.static_pa = a.static_pa;
    s.state_.diff_pa = a.diff_pa;
    s.state_.pressure_alt_m = out->pressure_alt_m;
    s.state_.baro_alt_m = out->baro_alt_m;
    s.state_.cas_mps = out->cas_mps;
    s.state_.tas_mps = out->tas_mps;
    s.state_.mach = out->mach;
    s.state_.oat_c = out->oat_K - 273.15f;
    s.state_.airspeed_valid = out->airspeed_valid;
  }
  return status;
}

}  // namespace tn::app::nav
