// NavSystem: the hook implementations (see nav_system.hpp and docs/navigation.md).
#include "firmware/app/nav/nav_system.hpp"

#include <cmath>

#include "drivers/gps/gps.hpp"
#include "firmware/app/nav/air_fusion.hpp"
#include "firmware/app/nav/array_aiding.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/app/unit_context.hpp"
#include "math/civil_time.hpp"
#include "math/geodesy.hpp"
#include "math/numeric.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::app::nav {
namespace {

using Vec3f = math::Vec3<float>;

using math::CivilFromDays;

bool IsLeap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

}  // namespace

math::ins::FrontEndParams<float> UnitFrontEnd(const NavParams& p) {
  math::ins::FrontEndParams<float> f = math::ins::UnitFrontEndParams<float>();
  f.imu_dt_s = kImuDt_s;
  f.align_s = p.align_s;
  f.align_without_gps_s = p.align_without_gps_s;
  f.still_accel_tol_mps2 = p.still_accel_tol_mps2;
  f.still_rate_tol_radps = p.still_rate_tol_radps;
  f.still_updates = p.still_updates;
  f.still_min_s = p.still_min_s;
  f.still_max_gps_speed_mps = p.still_max_gps_speed_mps;
  f.still_period_s = p.still_period_s;
  f.mag_period_s = p.mag_period_s;
  f.mag_hold_s = p.mag_hold_s;
  f.baro_period_s = p.baro_period_s;
  return f;
}

NavSystem::NavSystem(SensorFeed& feed, const NavParams& params)
    : feed_(feed),
      params_(params),
      fe_(UnitFrontEnd(params)),
      aligner_(fe_),
      still_gate_(fe_),
      mag_gate_(fe_) {}

Status NavSystem::SetQnh(float qnh_pa) {
  if (!(qnh_pa >= kMinQnh_Pa && qnh_pa <= kMaxQnh_Pa)) return Status::kInvalidArgument;
  qnh_pa_ = qnh_pa;
  state_.qnh_pa = qnh_pa;
  return Status::kOk;
}

void NavSystem::SetAirFusion(const AirFusionSettings& s) {
  const bool changed = s.enabled != air_fusion_.enabled || s.learn_scale != air_fusion_.learn_scale ||
                       s.sideslip != air_fusion_.sideslip;
  air_fusion_ = s;
  state_.air_fusion = s.enabled;
  if (!changed) return;  // off and never switched: the filter is untouched
  math::ins::InsAirParams<float> air;
  air.use_scale = s.learn_scale;
  air.use_sideslip = s.sideslip;
  ekf_.SetAirParams(air);
  last_airspeed_us_ = 0;
}

Status NavSystem::Install(UnitContext& unit) {
  const FeedConfig cfg = feed_.Config();
  if (!(cfg.array_cube_side_m > 0.0f) || !std::isfinite(cfg.array_cube_side_m)) {
    return Status::kInvalidArgument;
  }
  const auto positions = math::CubeArrayPositions<float>(cfg.array_cube_side_m);
  // Mountings (FeedConfig::array_axes): the decoder keeps them; aligned sensors keep the rotation-free path.
  math::AccelArrayDecoder<float, 4>::Rotations mount;
  bool rotated = false;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!math::RotationFromSignedAxes(cfg.array_axes[i], &mount[i])) return Status::kInvalidArgument;
    rotated = rotated || !mount[i].isIdentity(0.0f);
  }
  auto array = math::AccelArrayDecoder<float, 4>::Create(positions, rotated ? &mount : nullptr);
  if (!array.ok()) return Status::kInvalidArgument;
  array_w_std_radps2_ = ArrayRateStd_radps2(array->P(), params_.array_accel_noise_mps2);
  // LISY300 sensitive axes along body x, y, z (docs/wiring.md); a calibration record may replace them.
  const std::array<Vec3f, 3> axes = {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1)};
  auto gyros = math::Imu6<float>::Create(axes);
  if (!gyros.ok()) return Status::kInvalidArgument;
  gyros_ = *gyros;
  gyro_array_ = math::GyroArrayImu<float, 4>(gyros_, *array);
  AppHooks& h = unit.hooks;
  h.imu_source = &imu_;
  h.array_decoder = &decoder_;
  h.mechanizer = &mech_;
  h.magnetometer = &mag_;
  h.gps = &gps_;
  h.air_data = &air_;
  h.nav_aligned = &state_.aligned;
  unit.nav = this;  // the commands and the telemetry reach it through the unit's services
  installed_ = true;
  SetAirFusion(LoadAirFusion(unit));      // the stored AIR FUSION setting (off when none is stored)
  SetArrayAiding(LoadArrayAiding(unit));  // the stored ARRAY AIDING setting (off when none is stored)
  return Status::kOk;
}

// ---- acquisition
// ---------------------------------------------------------------------------------------------

Status NavSystem::Imu::Read(std::uint64_t t_us, ImuRaw& out) {
  InertialFrame f;
  if (!s_.feed_.ReadInertial(t_us, f)) return Status::kUnavailable;
  s_.health_.OnInertial(f);  // sensor health (nav_health.cpp)
  if (!f.has_array || !f.has_gyro) return Status::kUnavailable;
  out.t_us = f.t_us;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) out.accel_sensor_mps2[i][k] = f.array_mps2[i][k];
  }
  for (int k = 0; k < 3; ++k) out.gyro_axis_radps[k] = f.gyro_radps[k];  // raw readings; Imu6 maps them
  out.imu_temp_c = s_.imu_temp_c_;                                       // NaN until the first DS1620 reading
  if (f.has_triad) {
    for (int k = 0; k < 3; ++k) s_.triad_[k] = f.triad_mps2[k];
  }
  out.valid = true;
  return Status::kOk;
}

// ---- array decoder + gyros
// -----------------------------------------------------------------------------------

Status NavSystem::Decoder::Decode(const ImuRaw& raw, ImuSample& out) {
  NavSystem& s = s_;
  float dt = kImuDt_s;
  if (s.have_decode_time_ && raw.t_us > s.last_decode_us_) {
    dt = static_cast<float>(raw.t_us - s.last_decode_us_) * 1e-6f;
  }
  std::array<Vec3f, 4> arr;
  for (int i = 0; i < 4; ++i) {
    arr[static_cast<std::size_t>(i)] =
        Vec3f(raw.accel_sensor_mps2[i][0], raw.accel_sensor_mps2[i][1], raw.accel_sensor_mps2[i][2]);
  }
  const Vec3f g(raw.gyro_axis_radps[0], raw.gyro_axis_radps[1], raw.gyro_axis_radps[2]);
  out.has_omega_outer = false;
  const int excluded = s.DegradedArray(raw.t_us);
  if (excluded == kArrayUnusable) {
    // Two or more H48Cs faulty: no array solution, so no specific force; the sample is refused (the
    // mechanization bridges the gap as an IMU dropout).
    ++s.state_.decode_errors;
    ++s.state_.array_unusable_samples;
    return Status::kInvalidArgument;
  }
  if (excluded >= 0) {
    // The degraded decoder (nav_health.cpp) takes readings in array axes; the full one turns them itself.
    const math::AccelArrayDecoder<float, 4>& dec = s.gyro_array_.array();
    if (dec.has_rotations()) {
      for (std::size_t i = 0; i < 4; ++i) arr[i] = dec.rotations()[i] * arr[i];
    }
    return s.DecodeDegraded(raw, arr, g, out);
  }
  const auto r = s.gyro_array_.Update(arr, g, dt);
  if (!r.ok()) {
    ++s.state_.decode_errors;
    return Status::kInvalidArgument;
  }
  s.last_decode_us_ = raw.t_us;
  s.have_decode_time_ = true;
  const math::GyroArraySample<float>& m = *r;
  // The rate products need no sign (the decoder's sign state does not gate them); they need all four
  // H48Cs (the degraded decode has none) and gyros the health monitor trusts (the update pairs them).
  out.has_omega_outer = !Faulty(static_cast<drivers::SensorState>(s.state_.health.state[kGyros]));
  static constexpr int kJ[6] = {0, 1, 2, 0, 0, 1}, kK[6] = {0, 1, 2, 1, 2, 2};
  for (int i = 0; i < 6; ++i) out.omega_outer_radps2[i] = m.omega_outer_radps2(kJ[i], kK[i]);
  // The gyro bias is the estimator's state: the mechanization takes raw rates; the state shows them
  // corrected.
  const Vec3f w_gyro = m.omega_gyro_radps;
  for (int k = 0; k < 3; ++k) {
    out.specific_force_body_mps2[k] = m.a_c_mps2(k);
    out.omega_body_radps[k] = w_gyro(k);
    s.state_.omega_gyro_radps[k] = w_gyro(k) - s.state_.gyro_bias_radps[k];
    s.state_.omega_array_radps[k] = m.omega_array_radps(k);
    s.state_.alpha_array_radps2[k] = m.alpha_array_radps2(k);
    s.state_.triad_mps2[k] = s.triad_[k];
    s.last_f_[k] = m.a_c_mps2(k);
  }
  out.t_us = raw.t_us;
  out.valid = true;
  return Status::kOk;
}

// ---- mechanization
// -------------------------------------------------------------------------------------------

Status NavSystem::Mech::Update(const ImuSample& sample) { return s_.Mechanize(sample); }

Status NavSystem::Mechanize(const ImuSample& sample) {
  if (!math::AllFiniteN(sample.specific_force_body_mps2, 3) ||
      !math::AllFiniteN(sample.omega_body_radps, 3)) {
    ++state_.mech_errors;
    return Status::kInvalidArgument;
  }
  if (!state_.aligned) {
    state_.t_us = sample.t_us;
    TryAlign(sample);
    last_mech_us_ = sample.t_us;
    have_mech_time_ = true;
    return Status::kOk;
  }
  float dt = kImuDt_s;
  if (have_mech_time_) dt = static_cast<float>(sample.t_us - last_mech_us_) * 1e-6f;
  if (!(dt > 0.0f)) {  // repeated or reversed time: refused, nothing changes
    ++state_.mech_errors;
    return Status::kOutOfRange;
  }
  last_mech_us_ = sample.t_us;
  have_mech_time_ = true;
  Status status = Status::kOk;
  if (dt > 0.1f) {
    // A gap in the data (an IMU dropout): this sample covers one nominal interval; the estimator bridges the
    // rest with the last rates and inflates its attitude and velocity uncertainty (kFlagImuGap).
    ++state_.mech_errors;
    dt = kImuDt_s;
    status = Status::kOutOfRange;
  }
  math::ins::ImuSample<float> in;
  in.t_us = sample.t_us;
  in.dt_s = dt;
  for (int k = 0; k < 3; ++k) {
    in.dtheta_body_rad(k) = sample.omega_body_radps[k] * dt;
    in.dv_body_mps(k) = sample.specific_force_body_mps2[k] * dt;
  }
  if (ekf_.AddImu(in) != math::ins::InsStatus::kOk) {
    ++state_.mech_errors;
    return Status::kInvalidArgument;
  }
  state_.t_us = sample.t_us;
  FeedArrayRate(sample);
  UpdateStill(sample);
  PublishIns();
  return status;
}

// ARRAY AIDING: the decode of this inertial sample (Decoder::Decode) to the estimator, after its IMU sample
// (AddArrayRate pairs it with the gyro rate of that interval), every array_aiding_every-th sample.
void NavSystem::FeedArrayRate(const ImuSample& sample) {
  if (!array_aiding_ || !sample.has_omega_outer) return;
  if (++array_decimation_ < params_.array_aiding_every) return;
  array_decimation_ = 0;
  math::ins::ArrayRateSample<float> a;
  a.t_us = sample.t_us;
  const float* m = sample.omega_outer_radps2;
  a.omega_outer_radps2 << m[0], m[3], m[4], m[3], m[1], m[5], m[4], m[5], m[2];
  a.w_std_radps2 = array_w_std_radps2_;
  (void)ekf_.AddArrayRate(a);  // too late / buffer full: counted by the filter (MeasStats)
}

void NavSystem::SetArrayAiding(bool on) {
  array_aiding_ = on;
  array_decimation_ = 0;
}

// The still hint (math/ins/front_end.hpp StillGate) with the bias-corrected rates and the latest fix.
void NavSystem::UpdateStill(const ImuSample& sample) {
  const float* f = sample.specific_force_body_mps2;
  const Vec3f w(sample.omega_body_radps[0] - state_.gyro_bias_radps[0],
                sample.omega_body_radps[1] - state_.gyro_bias_radps[1],
                sample.omega_body_radps[2] - state_.gyro_bias_radps[2]);
  const bool gps_fresh = state_.gps_fix_age_s >= 0.0f && state_.gps_fix_age_s < params_.gps_fix_timeout_s;
  if (still_gate_.Update(sample.t_us, Vec3f(f[0], f[1], f[2]), w, gps_fresh, state_.gps_speed_mps)) {
    (void)ekf_.AddStill(sample.t_us);  // too late / buffer full: counted by the filter (MeasStats)
  }
}

// Coarse alignment at rest (math/ins/front_end.hpp StaticAligner); the filter starts from its attitude.
void NavSystem::TryAlign(const ImuSample& sample) {
  const float* f = sample.specific_force_body_mps2;
  const float* w = sample.omega_body_radps;
  aligner_.AddImu(Vec3f(f[0], f[1], f[2]), Vec3f(w[0], w[1], w[2]));
  state_.align_samples = aligner_.samples();
  // Without a 3D fix (indoors, on the bench) the attitude aligns after a longer still period; the position
  // follows at the first fix (HandleFix). Until then the heading is magnetic (no declination without a
  // position).
  if (aligner_.Ready(have_gps_pos_)) AlignFromMeans(sample);
}

void NavSystem::AlignFromMeans(const ImuSample& sample) {
  const math::Quat<float> q =
      math::QuatFromEuler(aligner_.Attitude(have_elements_ ? elements_.decl_rad : 0.0f));
  math::Geodetic<double> pos;
  if (have_gps_pos_) {
    pos = math::Geodetic<double>{gps_lat_deg_ * math::kPi / 180.0, gps_lon_deg_ * math::kPi / 180.0,
                                 static_cast<double>(gps_h_m_)};
  } else {
    // Attitude only: the estimator needs a latitude for gravity and the Earth rate; nothing shows it
    // (position_valid false: empty in the CSV, "position unknown" in POS).
    pos = math::Geodetic<double>{static_cast<double>(params_.no_gps_lat_deg) * math::kPi / 180.0, 0.0, 0.0};
  }
  if (ekf_.Initialize(sample.t_us, pos, Vec3f::Zero(), q, have_gps_pos_) != math::ins::InsStatus::kOk) {
    ++state_.mech_errors;
    return;
  }
  state_.aligned = true;
  state_.t_us = sample.t_us;
  if (have_elements_) {
    (void)ekf_.SetMagReference(elements_.decl_rad, elements_.f_nt, elements_.incl_rad);
  }
  PublishIns();
}

void NavSystem::PublishIns() {
  out_ = ekf_.Output();
  const math::ins::InsOutput<float>& o = out_;
  state_.lat_rad = o.lat_rad;
  state_.lon_rad = o.lon_rad;
  state_.alt_hae_m = o.h_m;
  for (int k = 0; k < 3; ++k) {
    state_.vel_ned_mps[k] = o.vel_ned_mps(k);
    state_.pos_std_ned_m[k] = o.pos_std_ned_m(k);
    state_.vel_std_ned_mps[k] = o.vel_std_ned_mps(k);
    state_.att_std_rad[k] = o.att_std_rad(k);
    state_.gyro_bias_radps[k] = o.gyro_bias_radps(k);
    state_.gyro_bias_std_radps[k] = o.gyro_bias_std_radps(k);
    state_.accel_bias_mps2[k] = o.accel_bias_mps2(k);
  }
  state_.baro_bias_m = o.baro_bias_m;
  state_.roll_rad = o.euler.roll_rad;
  state_.pitch_rad = o.euler.pitch_rad;
  state_.yaw_rad = o.euler.yaw_rad;
  state_.ekf_flags = o.flags;
  state_.ekf_cov_resets = ekf_.covariance_resets();
  state_.ekf_state_resets = ekf_.state_resets();
  state_.ekf_imu_gaps = ekf_.imu_gaps();
  for (int k = 0; k < math::ins::kNumMeasKinds; ++k) {
    state_.ekf_meas[k] = ekf_.stats(static_cast<math::ins::MeasKind>(k));
  }
  if (air_fusion_.enabled) {
    const math::ins::InsAirOutput<float> a = ekf_.AirOutput();
    state_.wind_ned_mps[0] = a.wind_n_mps;
    state_.wind_ned_mps[1] = a.wind_e_mps;
    state_.wind_std_ned_mps[0] = a.wind_n_std_mps;
    state_.wind_std_ned_mps[1] = a.wind_e_std_mps;
    state_.airspeed_scale = a.airspeed_scale;
    state_.airspeed_scale_std = a.airspeed_scale_std;
    state_.wind_held = a.wind_held;
  }
  state_.position_valid = ekf_.position_known();
  state_.position_aided = (o.flags & math::ins::kFlagPositionValid) != 0;
  state_.gps_corrections = state_.ekf_meas[math::ins::kMeasGnssPos].used;
  // Fix age and the GPS mode shown: a fix older than gps_fix_timeout_s is no fix (no stale "fix 3").
  if (state_.gps_fix_t_us != 0 && state_.t_us >= state_.gps_fix_t_us) {
    state_.gps_fix_age_s = static_cast<float>(state_.t_us - state_.gps_fix_t_us) * 1e-6f;
  } else if (state_.gps_fix_t_us != 0) {
    state_.gps_fix_age_s = 0.0f;
  }
  const bool stale = state_.gps_fix_t_us != 0 && state_.gps_fix_age_s > params_.gps_fix_timeout_s;
  state_.gps_mode = stale && last_fix_mode_ > 1 ? 1 : last_fix_mode_;
}

// ---- GPS
// -----------------------------------------------------------------------------------------------------

Status NavSystem::Gps::Step(UnitContext& unit, std::uint64_t now_us) {
  NavSystem& s = s_;
  char line[drivers::nmea::kMaxSentenceChars + 1];
  std::uint64_t t_us = 0;
  drivers::nmea::Sentence sentence;
  drivers::nmea::Fix closed;
  for (int guard = 0; guard < 16; ++guard) {  // bounded work per run (a 1 Hz cycle has 3..8 sentences)
    const std::size_t len = s.feed_.ReadNmea(now_us, line, sizeof line, t_us);
    if (len == 0) break;
    s.health_.OnNmea(t_us, len);
    unit.front_end.Nmea(unit, t_us, line, len);  // RECORD sees every sentence as received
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
  return Status::kOk;
}

void NavSystem::HandleFix(const drivers::nmea::Fix& fix, std::uint64_t first_us, std::uint64_t now_us) {
  ++state_.gps_fixes;
  last_fix_mode_ = static_cast<std::uint8_t>(fix.mode);
  state_.gps_mode = last_fix_mode_;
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
  state_.gps_alt_hae_m = h;
  state_.gps_speed_mps = fix.has_speed ? fix.speed_mps : 0.0f;
  state_.gps_track_deg = fix.has_track ? fix.track_deg : 0.0f;
  state_.gps_hdop = fix.has_hdop ? fix.hdop : 0.0f;
  state_.gps_sats = fix.has_sats_used ? fix.sats_used : 0;
  if (fix.has_geoid_sep) state_.gps_geoid_sep_m = fix.geoid_sep_m;
  state_.gps_fix_t_us = now_us;
  if (!state_.aligned) return;
  // The fix's time of validity on the unit clock: the first sentence of its cycle minus the receiver's output
  // lag. The estimator fuses it there (its filter runs fusion_delay_s behind the newest IMU sample).
  const std::uint64_t tov_us = first_us >= lag0_us ? first_us - lag0_us : 0;
  math::ins::GnssSample<float> g;
  g.t_us = tov_us;
  g.lat_rad = fix.lat_deg * math::kPi / 180.0;
  g.lon_rad = fix.lon_deg * math::kPi / 180.0;
  const float sigma_h = params_.gps_uere_m * (fix.has_hdop && fix.hdop > 0.5f ? fix.hdop : 1.5f);
  // A 2D fix carries no height: the current estimate with a sigma that makes the update leave it alone.
  g.h_m = has_h ? h : out_.h_m;
  g.pos_std_ned_m = Vec3f(sigma_h, sigma_h, has_h ? 2.0f * sigma_h : 1000.0f);
  float vn = 0.0f, ve = 0.0f;
  g.has_vel = drivers::gps::VelocityNe(fix, vn, ve);
  if (g.has_vel) {
    // RMC speed/track: no vertical component (NMEA has none), so a loose vertical sigma.
    g.vel_ned_mps = Vec3f(vn, ve, 0.0f);
    g.vel_std_ned_mps = Vec3f(params_.gps_vel_std_mps, params_.gps_vel_std_mps, 10.0f);
  }
  // Aligned without GPS: the estimator takes the first fix, at its time of validity, as its position and
  // velocity, keeping the attitude and the sensor biases learned so far (math/ins: Initialize's
  // position_known). It must be a 3D fix: a 2D one has no height to start from.
  if (!ekf_.position_known() && !has_h) return;
  // Horizontal innovation shown in POS: the fix against the output position carried back to the fix epoch
  // with the current velocity (the estimator's own gate test ratio is in EKF); none against a placeholder.
  // Double on purpose, once per fix: a float latitude resolves only about 0.5 m at the Earth's radius.
  if (ekf_.position_known()) {
    const double sl = std::sin(out_.lat_rad);
    const double rm =
        static_cast<double>(math::MeridianRadiusFromSin_m<double>(sl)) + static_cast<double>(out_.h_m);
    const double rn =
        static_cast<double>(math::PrimeVerticalRadiusFromSin_m<double>(sl)) + static_cast<double>(out_.h_m);
    const double back_s = static_cast<double>(state_.t_us > tov_us ? state_.t_us - tov_us : 0) * 1e-6;
    const double dn = (g.lat_rad - out_.lat_rad) * rm + static_cast<double>(out_.vel_ned_mps(0)) * back_s;
    const double de =
        std::remainder(g.lon_rad - out_.lon_rad, 2.0 * math::kPi) * rn * std::cos(out_.lat_rad) +
        static_cast<double>(out_.vel_ned_mps(1)) * back_s;
    state_.last_pos_innovation_m = static_cast<float>(std::sqrt(dn * dn + de * de));
  }
  // The status needs no handling here: the filter counts kTooLate and kBufferFull per kind (MeasStats), and
  // ekf_meas shows them.
  (void)ekf_.AddGnss(g);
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

Status NavSystem::Mag::Step(UnitContext& unit, std::uint64_t now_us) {
  NavSystem& s = s_;
  // Field model at the current position: MagneticFieldCache re-evaluates WMM2025 at most once a second, or
  // after 200 m of movement.
  if (s.have_gps_pos_) {  // no field model without a position (an attitude-only unit shows magnetic heading)
    const bool ins = s.state_.aligned && s.state_.position_valid;
    const float lat =
        ins ? static_cast<float>(s.state_.lat_rad) : static_cast<float>(s.gps_lat_deg_ * math::kPi / 180.0);
    const float lon =
        ins ? static_cast<float>(s.state_.lon_rad) : static_cast<float>(s.gps_lon_deg_ * math::kPi / 180.0);
    const float h = ins ? s.state_.alt_hae_m : s.gps_h_m_;
    const auto e = s.field_.Update(lat, lon, h, s.DecimalYear(), static_cast<float>(now_us) * 1e-6f);
    if (e.ok()) {
      s.elements_ = *e;
      s.have_elements_ = true;
      s.state_.decl_rad = e->decl_rad;
    }
    s.state_.wmm_evaluations = s.field_.evaluations();
  }
  MagFrame raw;
  for (int guard = 0; guard < 8 && s.feed_.ReadMag(now_us, raw); ++guard) {
    s.health_.OnMag(raw);
    // The front end: the raw reading to SELF_CALIBRATE MAG and RECORD, then the stored calibration.
    s.UpdateCompass(unit.front_end.Mag(unit, raw), now_us);
  }
  return Status::kOk;
}

void NavSystem::UpdateCompass(const MagSample& m, std::uint64_t) {
  if (!math::AllFiniteN(m.mag_body_nt, 3)) return;
  if (!state_.aligned) aligner_.AddMag(Vec3f(m.mag_body_nt[0], m.mag_body_nt[1], m.mag_body_nt[2]));
  if (!have_elements_) return;
  math::CompassInput<float> in;
  in.specific_force_body_mps2 = Vec3f(last_f_[0], last_f_[1], last_f_[2]);
  in.mag_body_nt = Vec3f(m.mag_body_nt[0], m.mag_body_nt[1], m.mag_body_nt[2]);
  // Once aligned, the INS attitude levels the magnetometer (it is better than an inclinometer reading, which
  // tilts with every acceleration); before that the gravity vector is used.
  in.ins_attitude_valid = state_.aligned;
  in.moving = state_.aligned;
  if (state_.aligned) in.q_ned_from_body = out_.q_ned_from_body;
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
  // The estimator's heading update (math/ins/front_end.hpp MagGate): a reliable compass reading
  // (math/compass's field and dip checks; the estimator checks strength and dip against the WMM reference
  // again), none within mag_hold_s of an unreliable one, at most one per mag_period_s.
  if (state_.aligned && mag_gate_.Accept(m.t_us, out->heading_reliable)) {
    (void)ekf_.SetMagReference(elements_.decl_rad, elements_.f_nt, elements_.incl_rad);
    math::ins::MagSample<float> ms;
    ms.t_us = m.t_us;
    ms.mag_body_nt = in.mag_body_nt;
    (void)ekf_.AddMag(ms);  // too late / buffer full: counted by the filter (MeasStats)
  }
}

// ---- air data
// ------------------------------------------------------------------------------------------------

Status NavSystem::Air::Step(UnitContext& unit, std::uint64_t now_us) {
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
  Status status = Status::kOk;
  for (int guard = 0; guard < 8 && s.feed_.ReadAir(now_us, a); ++guard) {
    s.health_.OnAir(a);
    unit.front_end.Air(unit, a);
    math::air::AirDataInput<float> in{};
    in.static_Pa = a.static_pa;
    in.diff_Pa = a.diff_pa;
    in.temperature_K = (s.have_humidity_ ? s.air_temp_c_ : a.static_temp_c) + 273.15f;
    in.temperature_is_total = false;
    in.has_rh = s.have_humidity_;
    in.rh_pct = s.state_.rh_pct;
    in.qnh_Pa = s.qnh_pa_;
    const auto out = math::air::ComputeAirData(in, math::air::AirDataParams<float>{});
    if (!out.ok()) {
      status = Status::kOutOfRange;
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
    // Barometric height for the estimator's vertical channel (pressure altitude: independent of AIR QNH; the
    // estimator's bias state takes the datum), at most one per baro_period_s.
    const auto period_us = static_cast<std::uint64_t>(s.params_.baro_period_s * 1e6f);
    if (s.state_.aligned && (s.last_baro_us_ == 0 || a.t_us >= s.last_baro_us_ + period_us)) {
      s.last_baro_us_ = a.t_us;
      math::ins::BaroSample<float> b;
      b.t_us = a.t_us;
      b.height_m = out->pressure_alt_m;
      (void)s.ekf_.AddBaro(b);  // too late / buffer full: counted by the filter (MeasStats)
    }
    // True airspeed (AIR FUSION): the air-data library's TAS (pressure, temperature, humidity when known),
    // at most one per airspeed_period_s, once the estimator has a position and velocity from a fix (aligned
    // without GPS its velocity is a placeholder: airspeed against it would only make up a wind); the
    // estimator refuses it below its minimum airspeed (on the ground).
    const auto aspd_period_us = static_cast<std::uint64_t>(s.params_.airspeed_period_s * 1e6f);
    if (s.air_fusion_.enabled && s.state_.aligned && s.ekf_.position_known() && out->airspeed_valid &&
        (s.last_airspeed_us_ == 0 || a.t_us >= s.last_airspeed_us_ + aspd_period_us)) {
      s.last_airspeed_us_ = a.t_us;
      math::ins::AirspeedSample<float> as;
      as.t_us = a.t_us;
      as.tas_mps = out->tas_mps;
      (void)s.ekf_.AddAirspeed(as);  // too late / buffer full / below the minimum: counted by the filter
    }
  }
  return status;
}

}  // namespace tn::app::nav
