// Error-state GNSS/INS filter (see math/ins/ins_filter.hpp for the model and the conventions).
#include "math/ins/ins_filter.hpp"

#include <cmath>

namespace tn::math::ins {
namespace {

template <typename T>
bool Finite3(const Vec3<T>& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

template <typename T>
T Seconds(uint64_t later_us, uint64_t earlier_us) {
  const int64_t d = static_cast<int64_t>(later_us - earlier_us);
  return static_cast<T>(static_cast<double>(d) * 1e-6);
}

template <typename T>
T WrapPi(T a) {
  while (a > T(kPi)) a -= T(2 * kPi);
  while (a <= T(-kPi)) a += T(2 * kPi);
  return a;
}

// Driving-noise PSD of a first-order Gauss-Markov bias with steady-state std sigma and correlation time tau:
// q = 2 sigma^2 / tau. tau <= 0 selects a random walk of sigma per sqrt(hour).
template <typename T>
T BiasPsd(T sigma, T tau) {
  return tau > T(0) ? T(2) * sigma * sigma / tau : sigma * sigma / T(3600);
}

// Caps of the variances the health check enforces (units of each state squared).
template <typename T, int S = kNumStates>
T MaxVariance(int i) {
  if constexpr (S > kNumStates) {
    if (i >= kNumStates) return T(1e-2);  // scale factors: 10 %
  }
  if (i < kVel) return T(1e14);
  if (i < kAtt) return T(1e6);
  if (i < kGyroBias) return T(10);
  if (i < kAccelBias) return T(1);
  if (i < kBaroBias) return T(100);
  return T(1e8);
}

// The output history keeps latitude and longitude as a float pair value = hi - lo (the compensated sum of
// math/strapdown): its correction over the buffered states is then four float operations per angle instead
// of software double arithmetic on the M4F. In double, lo stays (nearly) zero.
template <typename T>
void SplitCompensated(double v, T* hi, T* lo) {
  *hi = static_cast<T>(v);
  *lo = static_cast<T>(static_cast<double>(*hi) - v);
}

template <typename T>
void AddCompensated(T* hi, T* lo, T delta) {
  const T y = delta - *lo;
  const T t = *hi + y;
  *lo = (t - *hi) - y;
  *hi = t;
}

}  // namespace

template <typename T, int N, int S>
InsFilter<T, N, S>::InsFilter(const InsParams<T>& params) : params_(params) {}

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetCovariance() {
  const InsParams<T>& p = params_;
  P_.setZero();
  for (int i = 0; i < 3; ++i) {
    P_(kPos + i, kPos + i) = p.init_pos_std_m * p.init_pos_std_m;
    P_(kVel + i, kVel + i) = p.init_vel_std_mps * p.init_vel_std_mps;
    P_(kAtt + i, kAtt + i) = (i < 2 ? p.init_tilt_std_rad * p.init_tilt_std_rad : p.init_yaw_std_rad * p.init_yaw_std_rad);
    P_(kGyroBias + i, kGyroBias + i) = p.init_gyro_bias_std_radps * p.init_gyro_bias_std_radps;
    P_(kAccelBias + i, kAccelBias + i) = p.init_accel_bias_std_mps2 * p.init_accel_bias_std_mps2;
  }
  P_(kBaroBias, kBaroBias) = p.init_baro_bias_std_m * p.init_baro_bias_std_m;
  if constexpr (kWithScale) ResetScaleCovariance();
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::Initialize(uint64_t t_us, const Geodetic<double>& pos, const Vec3<T>& vel_ned_mps,
                                   const Quat<T>& q_ned_from_body, bool position_known) {
  Geodetic<T> g;
  g.lat_rad = static_cast<T>(pos.lat_rad);
  g.lon_rad = static_cast<T>(pos.lon_rad);
  g.h_m = static_cast<T>(pos.h_m);
  if (!std::isfinite(pos.lat_rad) || !std::isfinite(pos.lon_rad) || !std::isfinite(pos.h_m)) {
    return InsStatus::kNonFinite;
  }
  Strapdown<T> nav;
  const StrapdownStatus s = nav.Init(g, vel_ned_mps, q_ned_from_body);
  if (s == StrapdownStatus::kNonFinite) return InsStatus::kNonFinite;
  if (s != StrapdownStatus::kOk) return InsStatus::kOutOfRange;
  // The float Init rounds the latitude to ~0.5 m: put the double residual back through the compensated sum.
  const double sl = std::sin(pos.lat_rad);
  const double rm = static_cast<double>(MeridianRadiusFromSin_m<double>(sl)) + pos.h_m;
  const double rn = static_cast<double>(PrimeVerticalRadiusFromSin_m<double>(sl)) + pos.h_m;
  const Vec3<T> dpos(static_cast<T>((pos.lat_rad - nav.lat_rad_precise()) * rm),
                     static_cast<T>(std::remainder(pos.lon_rad - nav.lon_rad_precise(), 2 * kPi) * rn *
                                    std::cos(pos.lat_rad)),
                     T(0));
  (void)nav.ApplyCorrection(dpos, Vec3<T>::Zero(), Vec3<T>::Zero());
  nav_ = nav;
  pos_known_ = position_known;
  last_gnss_fused_us_ = t_us;
  filter_t_us_ = t_us;
  last_imu_t_us_ = t_us;
  have_imu_ = true;
  FinishAlign(q_ned_from_body, params_.init_tilt_std_rad, params_.init_yaw_std_rad);
  return InsStatus::kOk;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FinishAlign(const Quat<T>& q, T tilt_std, T yaw_std) {
  (void)q;
  bg_ = params_.init_gyro_bias_radps;
  ba_ = params_.init_accel_bias_mps2;
  bbaro_ = T(0);
  baro_init_ = false;
  if constexpr (kWithScale) {
    this->scale_g = this->scale_params.init_gyro_scale;
    this->scale_a = this->scale_params.init_accel_scale;
    this->cov_rate_dt.setZero();
    this->cov_f_body_dt.setZero();
  }
  ResetCovariance();
  P_(kAtt, kAtt) = P_(kAtt + 1, kAtt + 1) = tilt_std * tilt_std;
  P_(kAtt + 2, kAtt + 2) = yaw_std * yaw_std;
  aligned_ = true;
  flags_ |= kFlagAligned;
  // The smoother's chain starts here: a node of its own, not linked to anything before, emitted by the next
  // filter step (after the callers' last changes to P: TryAlign's position variance).
  TapEmit(filter_t_us_);
  TapCut();
  out_ = nav_;
  imu_count_ = 0;
  hist_count_ = 0;
  hist_head_ = 0;
  arr_acc_.n = 0;
  arr_ready_count_ = 0;
  gnss_stage_ = 0;
  still_stage_ = 0;
  if (params_.fusion_delay_s > T(0)) PushOutputState(filter_t_us_);
}

// Appends the output predictor's state at t_us to its history (the oldest entry goes when full).
template <typename T, int N, int S>
void InsFilter<T, N, S>::PushOutputState(uint64_t t_us) {
  if (hist_count_ == N) {
    hist_head_ = (hist_head_ + 1) % N;
    --hist_count_;
  }
  OutHist& h = out_hist_[(hist_head_ + hist_count_) % N];
  ++hist_count_;
  h.t_us = t_us;
  SplitCompensated<T>(out_.lat_rad_precise(), &h.lat_hi, &h.lat_lo);
  SplitCompensated<T>(out_.lon_rad_precise(), &h.lon_hi, &h.lon_lo);
  h.h_m = out_.alt_m();
  h.vel_ned_mps = out_.vel_ned_mps();
  h.q = out_.q_ned_from_body();
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddImu(const ImuSample<T>& s) {
  if (!Finite3<T>(s.dtheta_body_rad) || !Finite3<T>(s.dv_body_mps) || !std::isfinite(s.dt_s)) {
    ++imu_rejected_;
    return InsStatus::kNonFinite;
  }
  if (!(s.dt_s > T(0)) || s.dt_s > T(1)) return InsStatus::kBadTime;
  if (s.dtheta_body_rad.cwiseAbs().maxCoeff() > T(kMaxImuRate_radps) * s.dt_s ||
      s.dv_body_mps.cwiseAbs().maxCoeff() > T(kMaxImuSpecificForce_mps2) * s.dt_s) {
    ++imu_rejected_;
    return InsStatus::kOutOfRange;
  }
  if (have_imu_ && s.t_us <= last_imu_t_us_) return InsStatus::kBadTime;
  have_imu_ = true;
  last_imu_t_us_ = s.t_us;
  slot_free_ = true;
  if (!aligned_) {
    TryAlign(s);
    return InsStatus::kOk;
  }
  if (!(params_.fusion_delay_s > T(0))) {
    FilterStep(s);
    return InsStatus::kOk;
  }
  // Delayed filter: buffer the sample, advance the output predictor to now, run the filter on what is due.
  const bool spread = params_.spread_gnss_update;
  int steps = 0;
  if (imu_count_ == N) {
    const ImuSample<T> oldest = imu_buf_[imu_head_];
    imu_head_ = (imu_head_ + 1) % N;
    --imu_count_;
    FilterStep(oldest);
    SyncStep(spread);
    ++steps;
  }
  imu_buf_[(imu_head_ + imu_count_) % N] = s;
  ++imu_count_;
  UpdateOutput(s);
  const uint64_t delay_us = static_cast<uint64_t>(static_cast<double>(params_.fusion_delay_s) * 1e6);
  // At most kMaxFilterStepsPerImu filter steps per sample: after an IMU gap every buffered sample is due at
  // once, and stepping them all in one call (tens of covariance predictions) would stall a 200 Hz loop; the
  // filter catches up over the next samples instead (the buffer drains by one sample per call).
  while (imu_count_ > 0 && imu_buf_[imu_head_].t_us + delay_us <= s.t_us && steps < kMaxFilterStepsPerImu) {
    if (spread && steps > 0 && (!slot_free_ || step_fused_)) break;  // one heavy step per sample
    ++steps;
    const ImuSample<T> due = imu_buf_[imu_head_];
    imu_head_ = (imu_head_ + 1) % N;
    --imu_count_;
    FilterStep(due);
    SyncStep(spread);
  }
  return InsStatus::kOk;
}

// After a delayed filter step: the output predictor's correction, at once or (spread) in a free work slot of
// a step that is the call's first. Only the first step of an AddImu call may use the slot.
template <typename T, int N, int S>
void InsFilter<T, N, S>::SyncStep(bool spread) {
  if (!spread) {
    SyncOutputToFilter(true);
    return;
  }
  const bool correct = sync_pending_ && SlotAvailable();
  if (correct) slot_free_ = false;
  SyncOutputToFilter(correct);
  slot_free_ = false;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::UpdateOutput(const ImuSample<T>& s) {
  const Vec3<T> dth = s.dtheta_body_rad - bg_ * s.dt_s;
  const Vec3<T> dv = s.dv_body_mps - ba_ * s.dt_s;
  const T gap = Seconds<T>(s.t_us, hist_count_ > 0 ? out_hist_[(hist_head_ + hist_count_ - 1) % N].t_us
                                                   : s.t_us) - s.dt_s;
  if (gap > params_.gap_threshold_s && gap < T(1)) {
    (void)out_.UpdateIncrements(last_rate_radps_ * gap, last_accel_mps2_ * gap, gap);
  }
  (void)out_.UpdateIncrements(Scaled<0>(dth), Scaled<1>(dv), s.dt_s);
  PushOutputState(s.t_us);
}

template <typename T, int N, int S>
Vec3<T> InsFilter<T, N, S>::NedDelta(double lat_a, double lon_a, T h_a, double lat_b, double lon_b, T h_b) const {
  // Small differences only (fixes against the estimate): flat-Earth with the radii at a. The angle differences
  // are formed in double (a float latitude quantises to 0.5 m); the radii and cos(lat) in T: their relative
  // rounding in float (6e-8) is micrometres on the metres these differences are, and on the M4F a double
  // sin/cos/sqrt is software (thousands of instructions each). In double this is the same computation as ever.
  const T lat = static_cast<T>(lat_a);
  const T sl = std::sin(lat);
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h_a;
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h_a;
  double dlon = lon_b - lon_a;
  if (dlon > kPi) {
    dlon -= 2 * kPi;
  } else if (dlon < -kPi) {
    dlon += 2 * kPi;
  }
  return Vec3<T>(static_cast<T>(lat_b - lat_a) * rm, static_cast<T>(dlon) * (rn * std::cos(lat)), -(h_b - h_a));
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::SyncOutputToFilter(bool correct) {
  // Drop output states older than the filter time; the one at the filter time gives the correction.
  while (hist_count_ > 0 && out_hist_[hist_head_].t_us < filter_t_us_) {
    hist_head_ = (hist_head_ + 1) % N;
    --hist_count_;
  }
  if (hist_count_ == 0 || out_hist_[hist_head_].t_us != filter_t_us_) {
    out_ = nav_;  // lost track (should not happen): restart the predictor from the filter
    hist_count_ = 0;
    sync_pending_ = false;
    return;
  }
  // Nothing was injected into the filter's state since the last correction: the filter and the predictor
  // integrated the same samples with the same biases, so there is nothing to correct (and the N-entry loop
  // below, the dominant cost on a Cortex-M4 in float, is skipped).
  if (!sync_pending_ || !correct) return;
  sync_pending_ = false;
  const OutHist& ref = out_hist_[hist_head_];
  const double ref_lat_rad = HistLat(ref), ref_lon_rad = HistLon(ref);
  const Vec3<T> dp = NedDelta(ref_lat_rad, ref_lon_rad, ref.h_m, nav_.lat_rad_precise(), nav_.lon_rad_precise(),
                              nav_.alt_m());
  const Vec3<T> dv = nav_.vel_ned_mps() - ref.vel_ned_mps;
  const Vec3<T> dth = RotationVectorFromQuat<T>(nav_.q_ned_from_body() * ref.q.normalized().conjugate());
  const T lead = Seconds<T>(last_imu_t_us_, filter_t_us_);
  (void)out_.ApplyCorrection(dp + dv * lead, dv, dth);
  const Quat<T> qc = QuatFromRotationVector<T>(dth);
  // The buffered states span fusion_delay_s (metres of travel): the radii at the reference serve them all
  // (in T, as in NedDelta).
  const T ref_lat = static_cast<T>(ref_lat_rad);
  const T sl = std::sin(ref_lat);
  const T rm = MeridianRadiusFromSin_m<T>(sl) + ref.h_m;
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + ref.h_m;
  const T inv_rm = T(1) / rm;
  const T inv_rn_cos = T(1) / (rn * std::cos(ref_lat));
  for (int k = 0; k < hist_count_; ++k) {
    OutHist& h = out_hist_[(hist_head_ + k) % N];
    // Entries are at most N samples after the filter time: a 32-bit microsecond difference.
    const T ahead_s = static_cast<T>(static_cast<int32_t>(h.t_us - filter_t_us_)) * T(1e-6);
    const Vec3<T> dpk = dp + dv * ahead_s;
    AddCompensated<T>(&h.lat_hi, &h.lat_lo, dpk.x() * inv_rm);
    AddCompensated<T>(&h.lon_hi, &h.lon_lo, dpk.y() * inv_rn_cos);
    h.h_m -= dpk.z();
    h.vel_ned_mps += dv;
    h.q = qc * h.q;  // qc is a unit rotation: no renormalisation per entry (the reference is, when used)
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FilterStep(const ImuSample<T>& s) {
  TapEmit(filter_t_us_);  // a node changed outside a step (a sample fused on arrival) ends at its own time
  const T interval = Seconds<T>(s.t_us, filter_t_us_);
  const T gap = interval - s.dt_s;
  if (gap > params_.gap_threshold_s) {
    // Samples were lost: hold the last rates over the gap (in steps the mechanization accepts) and inflate the
    // attitude and velocity uncertainty by what the unseen motion could have done.
    ++imu_gaps_;
    flags_ |= kFlagImuGap;
    sync_pending_ = true;  // the predictor bridged the gap with its own last rates
    T left = gap;
    while (left > T(0)) {
      const T h = left > T(0.5) ? T(0.5) : left;
      Predict(Scaled<0, true>(last_rate_radps_) * h + bg_ * h, Scaled<1, true>(last_accel_mps2_) * h + ba_ * h, h,
              params_.gap_rate_psd * h, params_.gap_accel_psd * h);
      left -= h;
    }
  }
  step_fused_ = false;
  Predict(s.dtheta_body_rad, s.dv_body_mps, s.dt_s, T(0), T(0));
  filter_t_us_ = s.t_us;
  FuseDue(s.t_us + static_cast<uint64_t>(static_cast<double>(s.dt_s) * 0.5e6));
  // Spread: an update fused in its due step (magnetometer, barometer, array window) takes the step's work
  // slot, so that no staged update or output correction joins it; except in the step that bridged a gap,
  // whose staged GNSS velocity innovation (formed on the bridged state) must be fused before the inflated gap
  // uncertainty is propagated further (the dropout test's heading: 2.19 deg, 3.08 deg when it waited).
  if (step_fused_ && !(gap > params_.gap_threshold_s) &&
      (params_.spread_gnss_update || params_.spread_still_update)) {
    slot_free_ = false;
  }
  if (gnss_stage_ != 0 && SlotAvailable()) {
    slot_free_ = false;
    RunGnssStage();
  }
  if (still_stage_ != 0 && SlotAvailable()) {
    slot_free_ = false;
    RunStillStage();
  }
  if (params_.use_nhc) {
    const uint64_t period_us = 100000;
    if (s.t_us / period_us != (s.t_us - static_cast<uint64_t>(static_cast<double>(s.dt_s) * 1e6)) / period_us) {
      FuseNhc();
    }
  }
  TapEmit(filter_t_us_);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::Predict(const Vec3<T>& dtheta, const Vec3<T>& dv, T dt, T extra_att_var, T extra_vel_var) {
  const Vec3<T> dth = dtheta - bg_ * dt;
  const Vec3<T> dvc = dv - ba_ * dt;
  last_gyro_radps_ = dtheta / dt;
  last_dt_s_ = dt;
  last_rate_radps_ = Scaled<0>(dth) / dt;
  last_accel_mps2_ = Scaled<1>(dvc) / dt;
  if constexpr (kWithScale) AccumulateScaleInputs(last_rate_radps_, last_accel_mps2_, dt);
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> f_ned = c * last_accel_mps2_;
  last_f_ned_mps2_ = f_ned;
  const T lat = nav_.lat_rad();
  const T h = nav_.alt_m();
  const Vec3<T> v = nav_.vel_ned_mps();
  if (nav_.UpdateIncrements(Scaled<0>(dth), Scaled<1>(dvc), dt) != StrapdownStatus::kOk) {
    flags_ |= kFlagMechanizationFault;
  }
  // Covariance prediction every cov_predict_every-th step over the steps' summed interval, with their mean
  // specific force (the error dynamics change little in 10 ms; the mechanization above runs every step).
  if (params_.cov_predict_every > 1) {
    cov_dt_ += dt;
    cov_f_dt_ += f_ned * dt;
    cov_extra_att_ += extra_att_var;
    cov_extra_vel_ += extra_vel_var;
    if (++cov_count_ < params_.cov_predict_every) return;
    PredictCovariance(cov_dt_, cov_f_dt_ / cov_dt_, c, lat, h, v, cov_extra_att_, cov_extra_vel_);
    cov_count_ = 0;
    cov_dt_ = T(0);
    cov_f_dt_.setZero();
    cov_extra_att_ = cov_extra_vel_ = T(0);
    return;
  }
  PredictCovariance(dt, f_ned, c, lat, h, v, extra_att_var, extra_vel_var);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::PredictCovariance(T dt, const Vec3<T>& f_ned, const Mat3<T>& c, T lat, T h, const Vec3<T>& v,
                                        T extra_att_var, T extra_vel_var) {
  // --- Error dynamics F (block-sparse), P += dt (F P + P F^T) + Q dt.
  const T sl = std::sin(lat), cl = std::cos(lat);
  const T rn = PrimeVerticalRadiusFromSin_m<T>(sl) + h;
  const T rm = MeridianRadiusFromSin_m<T>(sl) + h;
  const Vec3<T> w_ie = EarthRateNed_radps<T>(sl, cl);
  const Vec3<T> w_en = TransportRateNed_radps<T>(sl, cl, rn, rm, v);
  Mat3<T> dwen_dv = Mat3<T>::Zero();  // d(w_en)/d(v)
  dwen_dv(0, 1) = T(1) / rn;
  dwen_dv(1, 0) = T(-1) / rm;
  dwen_dv(2, 1) = -(sl / cl) / rn;
  const Mat3<T> f_vv = -Skew<T>(T(2) * w_ie + w_en) + Skew<T>(v) * dwen_dv;
  const Mat3<T> f_va = -Skew<T>(f_ned);
  const Mat3<T> f_aa = -Skew<T>(w_ie + w_en);
  const T g_over_r = T(2) * T(kStandardGravity_mps2) / rm;  // d(g_down)/d(dp_down): the vertical channel's instability

  const T kg = params_.gyro_bias_tau_s > T(0) ? T(-1) / params_.gyro_bias_tau_s : T(0);
  const T ka = params_.accel_bias_tau_s > T(0) ? T(-1) / params_.accel_bias_tau_s : T(0);
  // F X for the block-sparse F (rows: position, velocity, attitude, biases).
  auto apply_f = [&](const StateMat<T, S>& x, StateMat<T, S>* fx) {
    fx->template block<3, S>(kPos, 0) = x.template block<3, S>(kVel, 0);
    fx->template block<3, S>(kVel, 0).noalias() =
        f_vv * x.template block<3, S>(kVel, 0) + f_va * x.template block<3, S>(kAtt, 0) -
        c * x.template block<3, S>(kAccelBias, 0);
    fx->row(kVel + 2) += g_over_r * x.row(kPos + 2);
    fx->template block<3, S>(kAtt, 0).noalias() =
        f_aa * x.template block<3, S>(kAtt, 0) - dwen_dv * x.template block<3, S>(kVel, 0) -
        c * x.template block<3, S>(kGyroBias, 0);
    fx->template block<3, S>(kGyroBias, 0) = kg * x.template block<3, S>(kGyroBias, 0);
    fx->template block<3, S>(kAccelBias, 0) = ka * x.template block<3, S>(kAccelBias, 0);
    fx->row(kBaroBias).setZero();
  };
  // Phi P Phi^T with Phi = I + F dt, expanded: P + dt (F P + (F P)^T) + dt^2 F (F P)^T. The dt^2 term is kept:
  // without it a nearly singular P (a tightly known initial state) turns indefinite within seconds.
  StateMat<T, S> fp, fpf;
  apply_f(P_, &fp);
  if constexpr (kWithScale) ApplyScaleF(P_, c, dt, &fp);  // the scale states' terms of F (not in the lambda:
  apply_f(fp.transpose(), &fpf);                           // its captures would change the 16-state code)
  if constexpr (kWithScale) ApplyScaleF(fp.transpose(), c, dt, &fpf);
  // Upper triangle only, mirrored: P stays exactly symmetric at half the cost of an average.
  for (int j = 0; j < S; ++j) {
    for (int i = 0; i <= j; ++i) {
      const T pij = P_(i, j) + dt * (fp(i, j) + fp(j, i)) + (dt * dt) * fpf(i, j);
      P_(i, j) = pij;
      P_(j, i) = pij;
    }
  }
  if constexpr (kWithTap) {
    // Smoother: phi <- (I + F dt) phi, the same F as P's prediction above.
    if (this->smoother_tap != nullptr && this->smoother_tap->chained) {
      StateMat<T, S>& phi = this->smoother_tap->node.phi;
      apply_f(phi, &fp);
      if constexpr (kWithScale) ApplyScaleF(phi, c, dt, &fp);
      phi += dt * fp;
    }
  }

  const T q_att = params_.arw_rad_rt_s * params_.arw_rad_rt_s * dt + extra_att_var;
  const T q_vel = params_.vrw_mps_rt_s * params_.vrw_mps_rt_s * dt + extra_vel_var;
  const T q_bg = BiasPsd<T>(params_.gyro_bias_std_radps, params_.gyro_bias_tau_s) * dt;
  const T q_ba = BiasPsd<T>(params_.accel_bias_std_mps2, params_.accel_bias_tau_s) * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kVel + i, kVel + i) += q_vel;
    P_(kAtt + i, kAtt + i) += q_att;
    P_(kGyroBias + i, kGyroBias + i) += q_bg;
    P_(kAccelBias + i, kAccelBias + i) += q_ba;
  }
  P_(kBaroBias, kBaroBias) += params_.baro_bias_rw_m_rt_s * params_.baro_bias_rw_m_rt_s * dt;
  if constexpr (kWithScale) AddScaleProcessNoise(dt);
  // The diagonal is checked every step, the correlations every 16th (and after every update).
  HealthCheck((++predict_count_ & 15u) == 0);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::TapEmitNode(uint64_t t_us) {
  static_assert(W, "smoother tap: double only");
  SmootherTap<T, S>* tap = this->smoother_tap;
  tap->node.t_us = t_us;
  tap->node.linked = tap->chained && !tap->cut;
  tap->node.p_post = P_;
  if (tap->sink != nullptr) tap->sink(tap->ctx, tap->node);
  ++tap->nodes;
  tap->node.phi.setIdentity();
  tap->node.dx.setZero();
  tap->open = false;
  tap->cut = false;
  tap->chained = true;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::HealthCheck(bool full) {
  bool bad = false;
  for (int i = 0; i < S; ++i) {
    const T d = P_(i, i);
    if (!std::isfinite(d) || !(d > T(0))) {
      bad = true;
      break;
    }
    if (d > MaxVariance<T, S>(i)) {
      TapCut();
      // Scale the row and column so correlations are kept and the variance is capped.
      const T s = std::sqrt(MaxVariance<T, S>(i) / d);
      P_.row(i) *= s;
      P_.col(i) *= s;
    }
  }
  if (!bad && full) {
    // Correlations beyond +-1 (float rounding after many updates) are pulled back; a non-finite entry resets.
    for (int i = 0; i < S && !bad; ++i) {
      for (int j = i + 1; j < S; ++j) {
        const T pij = P_(i, j);
        if (!std::isfinite(pij)) {
          bad = true;
          break;
        }
        // |pij| > sqrt(Pii Pjj) tested squared: the sqrt (most of this loop's cost on the M4F, which runs it
        // after every update) only for an entry that is pulled back.
        const T pii_pjj = P_(i, i) * P_(j, j);
        if (pij * pij > pii_pjj && std::fabs(pij) > std::sqrt(pii_pjj)) {
          const T lim = std::sqrt(pii_pjj);
          const T c = pij > T(0) ? lim * T(0.999) : -lim * T(0.999);
          P_(i, j) = P_(j, i) = c;
        }
      }
    }
  }
  if (bad) {
    TapCut();
    ResetCovariance();
    ++cov_resets_;
    flags_ |= kFlagCovarianceReset;
  }
}

// One scalar update z = H x + v, var(v) = r, with H sparse (row.n entries). With h = P H^T, s = H h + r and
// K = h / s, the Joseph form (I - K H) P (I - K H)^T + K r K^T expands, for ANY gain K, to
//   P' = P - K h^T - h K^T + s K K^T = P + K u^T + u K^T,   u = (s / 2) K - h,
// a symmetric rank-two update: one triangle (136 entries, two multiply-adds each) is computed and mirrored,
// O(n^2) instead of the dense 16x16 products (about 8,000 -> 1,500 instructions per scalar on the M4F). It is
// still the Joseph form, not P - K h^T: a rounding error dK in the float gain only adds dK s dK^T (second
// order, positive semi-definite) where the short form would take it to first order, and P stays exactly
// symmetric. The per-entry rounding left (a few ulp of each entry) is what the health check after every
// update guards against (non-positive or non-finite variances reset P, correlations beyond +-1 are clamped).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseScalarJoseph(const Row& row, T r, T innov_eff, StateVec<T, S>* dx) {
  TapOpen();
  StateVec<T, S> h = StateVec<T, S>::Zero();  // P H^T
  for (int k = 0; k < row.n; ++k) h += P_.col(row.idx[k]) * row.val[k];
  T s = r;
  for (int k = 0; k < row.n; ++k) s += row.val[k] * h(row.idx[k]);
  if (!(s > T(0)) || !std::isfinite(s)) return;
  const StateVec<T, S> k_gain = h / s;
  *dx += k_gain * innov_eff;
  const StateVec<T, S> u = (T(0.5) * s) * k_gain - h;
  for (int j = 0; j < S; ++j) {
    const T kj = k_gain(j);
    const T uj = u(j);
    for (int i = 0; i <= j; ++i) {
      const T pij = P_(i, j) + (k_gain(i) * uj + u(i) * kj);
      P_(i, j) = pij;
      P_(j, i) = pij;
    }
  }
}

template <typename T, int N, int S>
bool InsFilter<T, N, S>::FuseVector(int m, const Row* rows, const T* innov, const T* r, T chi2_gate, MeasKind kind,
                              StateVec<T, S>* dx_out) {
  MeasStats& st = stats_[kind];
  // Innovation covariance S = H P H^T + R, padded to 3x3 with identity (same NIS).
  Mat3<T> s_mat = Mat3<T>::Identity();
  Vec3<T> nu = Vec3<T>::Zero();
  for (int i = 0; i < m; ++i) {
    nu(i) = innov[i];
    for (int j = 0; j < m; ++j) {
      T sij = (i == j) ? r[i] : T(0);
      for (int a = 0; a < rows[i].n; ++a) {
        for (int b = 0; b < rows[j].n; ++b) sij += rows[i].val[a] * P_(rows[i].idx[a], rows[j].idx[b]) * rows[j].val[b];
      }
      s_mat(i, j) = sij;
    }
  }
  const Eigen::LDLT<Mat3<T>> ldlt(s_mat);
  T nis = (ldlt.info() == Eigen::Success) ? nu.dot(ldlt.solve(nu)) : T(1e30);
  if (!std::isfinite(nis) || nis < T(0)) nis = T(1e30);
  const T ratio = nis / chi2_gate;
  st.test_ratio = static_cast<float>(ratio);
  if (!(ratio <= T(1))) {
    ++st.rejected;
    ++st.consecutive_rejected;
    return false;
  }
  ++st.used;
  st.consecutive_rejected = 0;
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  for (int i = 0; i < m; ++i) {
    T hdx = T(0);
    for (int a = 0; a < rows[i].n; ++a) hdx += rows[i].val[a] * dx(rows[i].idx[a]);
    FuseScalarJoseph(rows[i], r[i], innov[i] - hdx, &dx);
  }
  HealthCheck(true);
  if (dx_out != nullptr) *dx_out = dx;
  return true;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::Inject(const StateVec<T, S>& dx) {
  if constexpr (kWithTap) {
    if (this->smoother_tap != nullptr) {
      TapOpen();
      this->smoother_tap->node.dx += dx;
    }
  }
  sync_pending_ = true;
  step_fused_ = true;
  if (gnss_stage_ == 1) gnss_stage_dv_ += dx.template segment<3>(kVel);
  if (still_stage_ == 1) still_stage_v_ += dx.template segment<3>(kVel);
  if (nav_.ApplyCorrection(dx.template segment<3>(kPos), dx.template segment<3>(kVel),
                           dx.template segment<3>(kAtt)) != StrapdownStatus::kOk) {
    flags_ |= kFlagMechanizationFault;
    return;
  }
  bg_ += dx.template segment<3>(kGyroBias);
  ba_ += dx.template segment<3>(kAccelBias);
  bbaro_ += dx(kBaroBias);
  if constexpr (kWithScale) InjectScale(dx);
}

// Removes from buf every sample valid up to t_end_us, in order of arrival, handing each to fuse.
template <typename S, typename F>
void DrainDue(S* buf, int* count, uint64_t t_end_us, F&& fuse) {
  int keep = 0;
  for (int i = 0; i < *count; ++i) {
    if (buf[i].t_us <= t_end_us) {
      fuse(buf[i]);
    } else {
      buf[keep++] = buf[i];
    }
  }
  *count = keep;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseDue(uint64_t t_end_us) {
  DrainDue(gnss_buf_, &gnss_count_, t_end_us, [this](const GnssSample<T>& g) { FuseGnss(g); });
  DrainDue(mag_buf_, &mag_count_, t_end_us, [this](const MagSample<T>& m) { FuseMag(m); });
  DrainDue(baro_buf_, &baro_count_, t_end_us, [this](const BaroSample<T>& b) { FuseBaro(b); });
  bool still = false;
  DrainDue(still_buf_, &still_count_, t_end_us, [&still](const StillSample&) { still = true; });
  if (still) FuseStill();
  while (arr_ready_count_ > 0 && arr_ready_[0].t_last_us <= t_end_us) {
    const ArrayWindow w = arr_ready_[0];
    for (int i = 1; i < arr_ready_count_; ++i) arr_ready_[i - 1] = arr_ready_[i];
    --arr_ready_count_;
    FuseArrayWindow(w);
  }
}

// Queues a delayed sample (the oldest pending one is dropped when full) and fuses it at once when the filter
// has already reached its time of validity.
template <typename T, int N, int S>
template <typename Sample>
InsStatus InsFilter<T, N, S>::Queue(Sample* buf, int* count, const Sample& sample) {
  if (sample.t_us + 200000u < filter_t_us_) return InsStatus::kTooLate;
  InsStatus st = InsStatus::kOk;
  if (*count == kMeasBufferSize) {
    for (int i = 1; i < kMeasBufferSize; ++i) buf[i - 1] = buf[i];
    --*count;
    st = InsStatus::kBufferFull;
  }
  buf[(*count)++] = sample;
  if (sample.t_us <= filter_t_us_) {
    FuseDue(filter_t_us_);
    if (params_.fusion_delay_s > T(0)) SyncOutputToFilter();
  }
  return st;
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddGnss(const GnssSample<T>& s) {
  if (!std::isfinite(s.lat_rad) || !std::isfinite(s.lon_rad) || !std::isfinite(s.h_m) ||
      !Finite3<T>(s.pos_std_ned_m) || (s.has_vel && (!Finite3<T>(s.vel_ned_mps) || !Finite3<T>(s.vel_std_ned_mps)))) {
    return InsStatus::kNonFinite;
  }
  if (std::fabs(s.lat_rad) > kMaxLatitude_rad || !(s.pos_std_ned_m.minCoeff() > T(0)) ||
      (s.has_vel && !(s.vel_std_ned_mps.minCoeff() > T(0)))) {
    return InsStatus::kOutOfRange;
  }
  last_gnss_ = s;
  have_gnss_ = true;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(gnss_buf_, &gnss_count_, s);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddMag(const MagSample<T>& s) {
  if (!Finite3<T>(s.mag_body)) return InsStatus::kNonFinite;
  if (!(s.mag_body.norm() > T(0))) return InsStatus::kOutOfRange;
  last_mag_ = s.mag_body;
  have_mag_ = true;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(mag_buf_, &mag_count_, s);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddBaro(const BaroSample<T>& s) {
  if (!std::isfinite(s.height_m)) return InsStatus::kNonFinite;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(baro_buf_, &baro_count_, s);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddStill(uint64_t t_us) {
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(still_buf_, &still_count_, StillSample{t_us});
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddArrayRate(const ArrayRateSample<T>& s) {
  if (!s.omega_outer_radps2.allFinite() || !std::isfinite(s.w_std_radps2)) return InsStatus::kNonFinite;
  if (!(s.w_std_radps2 > T(0)) || !(s.omega_outer_radps2.cwiseAbs().maxCoeff() <= T(1e4))) {
    return InsStatus::kOutOfRange;
  }
  if (!aligned_) return InsStatus::kNotAligned;
  if (s.t_us > last_imu_t_us_) return InsStatus::kBadTime;
  // The raw gyro rate of the IMU interval covering the sample: a pending (delayed) IMU sample, or the last
  // filtered step. Raw rates do not depend on the bias estimate, so the window's sums can be formed now.
  Vec3<T> g;
  T dt;
  if (s.t_us <= filter_t_us_) {
    // In T (float on target: no software double in the array-sample path); the difference is a few intervals.
    if (static_cast<T>(filter_t_us_ - s.t_us) >= last_dt_s_ * T(1e6)) return InsStatus::kTooLate;
    g = last_gyro_radps_;
    dt = last_dt_s_;
  } else {
    int k = 0;
    while (k < imu_count_ && imu_buf_[(imu_head_ + k) % N].t_us < s.t_us) ++k;
    if (k == imu_count_) return InsStatus::kBadTime;  // not reachable while s.t_us <= last_imu_t_us_
    const ImuSample<T>& imu = imu_buf_[(imu_head_ + k) % N];
    g = imu.dtheta_body_rad / imu.dt_s;
    dt = imu.dt_s;
  }
  ArrayWindow& w = arr_acc_;
  if (w.n > 0 && (Seconds<T>(s.t_us, w.t_first_us) > T(1) || Seconds<T>(w.t_first_us, s.t_us) > T(1))) w.n = 0;
  if (w.n == 0) w = ArrayWindow{};
  if (w.n == 0 || s.t_us < w.t_first_us) w.t_first_us = s.t_us;
  if (s.t_us > w.t_last_us) w.t_last_us = s.t_us;
  const Mat3<T> m = T(0.5) * (s.omega_outer_radps2 + s.omega_outer_radps2.transpose());
  w.ws_sum += m - m.trace() * Mat3<T>::Identity();
  w.g_sum += g;
  w.gg_sum.noalias() += g * g.transpose();
  w.var_sum += s.w_std_radps2 * s.w_std_radps2;
  w.dt_sum += dt;
  if (++w.n < (params_.array_fuse_samples > 0 ? params_.array_fuse_samples : 1)) return InsStatus::kOk;
  InsStatus st = InsStatus::kOk;
  if (arr_ready_count_ == kMeasBufferSize) {
    for (int i = 1; i < kMeasBufferSize; ++i) arr_ready_[i - 1] = arr_ready_[i];
    --arr_ready_count_;
    st = InsStatus::kBufferFull;
  }
  arr_ready_[arr_ready_count_++] = w;
  w.n = 0;
  if (arr_ready_[0].t_last_us <= filter_t_us_) {
    FuseDue(filter_t_us_);
    if (params_.fusion_delay_s > T(0)) SyncOutputToFilter();
  }
  return st;
}

// Accelerometer-array rate aiding. The array measures the symmetric part of W = [alpha]x + [omega]x^2,
// Ws = omega omega^T - |omega|^2 I (= M - trace(M) I for the decoder's M = omega omega^T), linearly in its
// readings. The model is omega = g - b with g the raw gyro rate of the IMU interval covering the sample and b
// the gyro bias, so Ws depends on b quadratically and on the sign of omega not at all. Over a window of n
// samples the mean prediction is exact in b: mean((g - b)(g - b)^T) = mean(g g^T) - mean(g) b^T - b mean(g)^T
// + b b^T (minus the gyro white-noise variance on the diagonal), so the window is fused once, with
// d(mean Ws)/d(dbg) from w_m = mean(g) - b:  diagonal k: +2 w_m,i (i != k);  off-diagonal jk: -w_m,k at i = j,
// -w_m,j at i = k. Noise of the means: var(W)/n on the diagonal, var(W)/(2n) off it, plus the gyro noise
// through H. One 6-dof chi-square gate (gate_chi2_6).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseArrayWindow(const ArrayWindow& w) {
  const T n = static_cast<T>(w.n);
  const Vec3<T> gm = w.g_sum / n;
  const Vec3<T> wm = gm - bg_;
  const T var_g = params_.arw_rad_rt_s * params_.arw_rad_rt_s * n / w.dt_sum;
  const Mat3<T> q = w.gg_sum / n - gm * bg_.transpose() - bg_ * gm.transpose() + bg_ * bg_.transpose() -
                    var_g * Mat3<T>::Identity();
  const Mat3<T> ws_pred = q - q.trace() * Mat3<T>::Identity();
  const Mat3<T> ws_meas = w.ws_sum / n;
  const T var_w = w.var_sum / n;
  static constexpr int kJ[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int kK[6] = {0, 1, 2, 1, 2, 2};
  Eigen::Matrix<T, 6, 3> h = Eigen::Matrix<T, 6, 3>::Zero();
  Eigen::Matrix<T, 6, 1> nu, r;
  for (int i = 0; i < 6; ++i) {
    const int j = kJ[i], k = kK[i];
    nu(i) = ws_meas(j, k) - ws_pred(j, k);
    if (j == k) {
      for (int c = 0; c < 3; ++c) h(i, c) = (c == k) ? T(0) : T(2) * wm(c);
      r(i) = var_w / n;
    } else {
      h(i, j) = -wm(k);
      h(i, k) = -wm(j);
      r(i) = var_w / (T(2) * n);
    }
    r(i) += var_g * h.row(i).squaredNorm() / n;
  }
  const Mat3<T> pbb = P_.template block<3, 3>(kGyroBias, kGyroBias);
  Eigen::Matrix<T, 6, 6> s_mat = h * pbb * h.transpose();
  s_mat.diagonal() += r;
  const Eigen::LDLT<Eigen::Matrix<T, 6, 6>> ldlt(s_mat);
  T nis = (ldlt.info() == Eigen::Success) ? nu.dot(ldlt.solve(nu)) : T(1e30);
  if (!std::isfinite(nis) || nis < T(0)) nis = T(1e30);
  MeasStats& st = stats_[kMeasArray];
  const T ratio = nis / params_.gate_chi2_6;
  st.test_ratio = static_cast<float>(ratio);
  if (!(ratio <= T(1))) {
    ++st.rejected;
    ++st.consecutive_rejected;
    flags_ |= kFlagArrayRejected;
    return;
  }
  ++st.used;
  st.consecutive_rejected = 0;
  flags_ &= ~static_cast<uint32_t>(kFlagArrayRejected);
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  for (int i = 0; i < 6; ++i) {
    Row row;
    row.n = 3;
    for (int c = 0; c < 3; ++c) {
      row.idx[c] = kGyroBias + c;
      row.val[c] = h(i, c);
    }
    FuseScalarJoseph(row, r(i), nu(i) - h.row(i).dot(dx.template segment<3>(kGyroBias)), &dx);
  }
  HealthCheck(true);
  Inject(dx);
}

// Recovery rule: a run of rejected samples whose innovations agree with each other within tol (the sensor, not
// one bad sample, says the estimate is elsewhere, e.g. after a tunnel) resets the 3-state block at `first` to
// the measurement, with the measurement's variance and no correlations. Returns true when it reset.
template <typename T, int N, int S>
bool InsFilter<T, N, S>::RecoverAfterRejections(int first, const Vec3<T>& nu, const T* r, T tol, Vec3<T>* last_nu,
                                             MeasStats* st) {
  if (st->consecutive_rejected > 1 && (nu - *last_nu).norm() > tol) st->consecutive_rejected = 1;
  *last_nu = nu;
  if (st->consecutive_rejected < static_cast<uint32_t>(params_.reset_after_rejections)) return false;
  StateVec<T, S> dx_reset = StateVec<T, S>::Zero();
  dx_reset.template segment<3>(first) = nu;
  TapCut();
  Inject(dx_reset);
  ResetBlock3(first, r);
  ++st->resets;
  st->consecutive_rejected = 0;
  return true;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::ResetBlock3(int first, const T* var) {
  P_.template block<3, S>(first, 0).setZero();
  P_.template block<S, 3>(0, first).setZero();
  for (int i = 0; i < 3; ++i) P_(first + i, first + i) = var[i];
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::TakeFirstFix(const GnssSample<T>& g) {
  const Vec3<T> lever_ned = nav_.q_ned_from_body().toRotationMatrix() * params_.lever_arm_body_m;
  StateVec<T, S> dx = StateVec<T, S>::Zero();
  dx.template segment<3>(kPos) =
      NedDelta(nav_.lat_rad_precise(), nav_.lon_rad_precise(), nav_.alt_m(), g.lat_rad, g.lon_rad, g.h_m) - lever_ned;
  if (g.has_vel) dx.template segment<3>(kVel) = GnssVelInnovation(g);
  TapCut();
  Inject(dx);
  const Vec3<T> var_p = g.pos_std_ned_m.cwiseProduct(g.pos_std_ned_m);
  ResetBlock3(kPos, var_p.data());
  if (g.has_vel) {
    const Vec3<T> var_v = g.vel_std_ned_mps.cwiseProduct(g.vel_std_ned_mps);
    ResetBlock3(kVel, var_v.data());
  }
  pos_known_ = true;
  last_gnss_fused_us_ = g.t_us;
  ++stats_[kMeasGnssPos].used;
  if (g.has_vel) ++stats_[kMeasGnssVel].used;
}

template <typename T, int N, int S>
Vec3<T> InsFilter<T, N, S>::GnssVelInnovation(const GnssSample<T>& g) const {
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> v_ant = nav_.vel_ned_mps() + c * last_rate_radps_.cross(params_.lever_arm_body_m);
  return g.vel_ned_mps - v_ant;
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnss(const GnssSample<T>& g) {
  if (!pos_known_) {
    TakeFirstFix(g);
    return;
  }
  if (!params_.spread_gnss_update) {
    // Velocity first (it carries the attitude information in motion), then the position.
    if (g.has_vel) FuseGnssVel(g, GnssVelInnovation(g));
    FuseGnssPos(g, T(0));
    return;
  }
  // Spread: stage the fix; RunGnssStage fuses it over the next work slots. A fix that finds the previous one
  // still staged (fixes closer than a few filter steps) finishes that one first.
  while (gnss_stage_ != 0) RunGnssStage();
  gnss_stage_fix_.t_us = g.t_us;
  gnss_stage_fix_.lat_rad = g.lat_rad;
  gnss_stage_fix_.lon_rad = g.lon_rad;
  gnss_stage_fix_.h_m = g.h_m;
  gnss_stage_fix_.pos_std_ned_m = g.pos_std_ned_m;
  gnss_stage_fix_.vel_std_ned_mps = g.vel_std_ned_mps;
  if (g.has_vel) {
    gnss_stage_vel_nu_ = GnssVelInnovation(g);
    gnss_stage_dv_.setZero();
    gnss_stage_ = 1;
  } else {
    gnss_stage_ = 2;
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::RunGnssStage() {
  if (gnss_stage_ == 1) {
    gnss_stage_ = 0;  // before fusing: Inject must not count this update's own correction
    FuseGnssVel(StagedFix(), gnss_stage_vel_nu_ - gnss_stage_dv_);
    gnss_stage_ = 2;
  } else if (gnss_stage_ == 2) {
    gnss_stage_ = 0;
    FuseGnssPos(StagedFix(), Seconds<T>(filter_t_us_, gnss_stage_fix_.t_us));
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::DirectRows3(int first, const Vec3<T>& nu, const Vec3<T>& var, Row* rows, T* innov,
                                     T* r) {
  for (int i = 0; i < 3; ++i) {
    rows[i].n = 1;
    rows[i].idx[0] = first + i;
    rows[i].val[0] = T(1);
    innov[i] = nu(i);
    r[i] = var(i);
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnssVel(const GnssSample<T>& g, const Vec3<T>& nu) {
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kVel, nu, g.vel_std_ned_mps.cwiseProduct(g.vel_std_ned_mps), rows, innov, r);
  StateVec<T, S> dx;
  MeasStats& st = stats_[kMeasGnssVel];
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasGnssVel, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagGnssVelRejected);
  } else {
    flags_ |= kFlagGnssVelRejected;
    const T tol = params_.reset_consistency_m * T(0.1) + T(3) * g.vel_std_ned_mps.norm();
    (void)RecoverAfterRejections(kVel, nu, r, tol, &rej_vel_innov_, &st);
  }
}

// Position of the antenna at the fix's time of validity; elapsed_s > 0: the filter state is that much later
// and is moved back by its velocity (spread updates).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseGnssPos(const GnssSample<T>& g, T elapsed_s) {
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> lever_ned = c * params_.lever_arm_body_m;
  const Vec3<T> nu = NedDelta(nav_.lat_rad_precise(), nav_.lon_rad_precise(), nav_.alt_m(), g.lat_rad, g.lon_rad,
                              g.h_m) - lever_ned + nav_.vel_ned_mps() * elapsed_s;
  const Mat3<T> h_att = -Skew<T>(lever_ned);  // d(C l) = phi x (C l)
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kPos, nu, g.pos_std_ned_m.cwiseProduct(g.pos_std_ned_m), rows, innov, r);
  for (int i = 0; i < 3; ++i) {
    rows[i].n = 4;
    for (int j = 0; j < 3; ++j) {
      rows[i].idx[1 + j] = kAtt + j;
      rows[i].val[1 + j] = h_att(i, j);
    }
  }
  StateVec<T, S> dx;
  MeasStats& st = stats_[kMeasGnssPos];
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasGnssPos, &dx)) {
    Inject(dx);
    last_gnss_fused_us_ = g.t_us;
    pos_known_ = true;
    flags_ &= ~static_cast<uint32_t>(kFlagGnssPosRejected);
    return;
  }
  flags_ |= kFlagGnssPosRejected;
  const T tol = params_.reset_consistency_m + T(3) * g.pos_std_ned_m.norm();
  if (RecoverAfterRejections(kPos, nu, r, tol, &rej_pos_innov_, &st)) {
    last_gnss_fused_us_ = g.t_us;
    pos_known_ = true;
    flags_ |= kFlagGnssPosReset;
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseMag(const MagSample<T>& m) {
  MeasStats& st = stats_[kMeasMag];
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> m_ned = c * m.mag_body;
  const T strength = m.mag_body.norm();
  const T horiz = std::sqrt(m_ned.x() * m_ned.x() + m_ned.y() * m_ned.y());
  const T dip = std::atan2(m_ned.z(), horiz);
  if (!(mag_ref_strength_ > T(0))) mag_ref_strength_ = params_.mag_ref_strength > T(0) ? params_.mag_ref_strength : strength;
  if (!mag_ref_dip_known_) {
    mag_ref_dip_rad_ = dip;
    mag_ref_dip_known_ = true;
  }
  // A magnet or steel nearby changes the field's strength and dip: such a sample never reaches the attitude.
  if (std::fabs(strength / mag_ref_strength_ - T(1)) > params_.mag_strength_tol ||
      std::fabs(dip - mag_ref_dip_rad_) > params_.mag_dip_tol_rad || horiz < T(0.05) * strength) {
    flags_ |= kFlagMagDisturbed;
    ++st.rejected;
    st.test_ratio = 99.0f;
    return;
  }
  flags_ &= ~static_cast<uint32_t>(kFlagMagDisturbed);
  // Heading measurement (not the 3-axis field): the magnetometer then cannot tilt the attitude, needs no
  // field model or body-bias states, and one scalar gate covers it (docs/estimator.md).
  const T nu = WrapPi<T>(params_.mag_declination_rad - std::atan2(m_ned.y(), m_ned.x()));
  const T d = c(0, 0) * c(0, 0) + c(1, 0) * c(1, 0);
  if (d < T(1e-3)) return;
  Row row;
  row.n = 3;
  row.idx[0] = kAtt;
  row.val[0] = -c(2, 0) * c(0, 0) / d;
  row.idx[1] = kAtt + 1;
  row.val[1] = -c(2, 0) * c(1, 0) / d;
  row.idx[2] = kAtt + 2;
  row.val[2] = T(1);
  const T r = params_.mag_heading_std_rad * params_.mag_heading_std_rad;
  // Innovation monitor: heading innovations that keep one sign (their 40-sample low-pass beyond 0.6 sigma, 3.7 sigma of that low-pass for white innovations) mean the
  // z-gyro bias moves faster than its process noise allows (a temperature ramp): reopen its variance by 20%
  // per sample until the innovations are white again.
  T s_yaw = r;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) s_yaw += row.val[a] * P_(row.idx[a], row.idx[b]) * row.val[b];
  }
  yaw_innov_lp_ += T(0.05) * (nu / std::sqrt(s_yaw) - yaw_innov_lp_);
  if (std::fabs(yaw_innov_lp_) > T(0.6)) {
    const int bz = kGyroBias + 2;
    const T k = std::sqrt(T(1.2));
    // Smoother: P -> K P K (K = I with k at bz) is the transition x -> K x, not added noise: it joins phi
    // (so that P_prior = phi P_post phi^T + Q still holds), or the node's update block if one is open.
    if constexpr (kWithTap) {
      if (this->smoother_tap != nullptr && !this->smoother_tap->open && this->smoother_tap->chained) {
        this->smoother_tap->node.phi.row(bz) *= k;
      }
    }
    P_.row(bz) *= k;
    P_.col(bz) *= k;
  }
  StateVec<T, S> dx;
  if (FuseVector(1, &row, &nu, &r, params_.gate_chi2_1, kMeasMag, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagMagRejected);
    return;
  }
  flags_ |= kFlagMagRejected;
  // Recovery: the undisturbed compass consistently disagrees (the heading ran away, e.g. an unmodelled gyro
  // bias ramp): take its heading and reopen the yaw and z-gyro-bias uncertainty.
  if (st.consecutive_rejected > 1 && std::fabs(WrapPi<T>(nu - rej_yaw_innov_)) > T(5) * params_.mag_heading_std_rad) {
    st.consecutive_rejected = 1;
  }
  rej_yaw_innov_ = nu;
  if (st.consecutive_rejected >= static_cast<uint32_t>(params_.reset_after_rejections)) {
    StateVec<T, S> dx_reset = StateVec<T, S>::Zero();
    dx_reset(kAtt + 2) = nu;
    TapCut();
    Inject(dx_reset);
    P_.row(kAtt + 2).setZero();
    P_.col(kAtt + 2).setZero();
    P_(kAtt + 2, kAtt + 2) = r;
    const int bz = kGyroBias + 2;
    const T vb = params_.init_gyro_bias_std_radps * params_.init_gyro_bias_std_radps;
    if (P_(bz, bz) < vb) {
      const T s = std::sqrt(vb / P_(bz, bz));
      P_.row(bz) *= s;
      P_.col(bz) *= s;
    }
    ++st.resets;
    st.consecutive_rejected = 0;
    flags_ |= kFlagYawReset;
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseBaro(const BaroSample<T>& b) {
  if (!baro_init_) {
    bbaro_ = b.height_m - nav_.alt_m();
    baro_init_ = true;
    return;
  }
  MeasStats& st = stats_[kMeasBaro];
  const T nu = b.height_m - (nav_.alt_m() + bbaro_);
  Row row;
  row.n = 2;
  row.idx[0] = kPos + 2;
  row.val[0] = T(-1);
  row.idx[1] = kBaroBias;
  row.val[1] = T(1);
  const T r = params_.baro_std_m * params_.baro_std_m;
  StateVec<T, S> dx;
  if (FuseVector(1, &row, &nu, &r, params_.gate_chi2_1, kMeasBaro, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagBaroRejected);
    return;
  }
  flags_ |= kFlagBaroRejected;
  if (st.consecutive_rejected >= static_cast<uint32_t>(params_.reset_after_rejections)) {
    bbaro_ += nu;  // the barometer's datum moved (weather, a door): re-reference it
    ++st.resets;
    st.consecutive_rejected = 0;
  }
}

// The still hint at the step it is due: both updates there, or (spread) what they need of that step staged:
// the velocity (plus what other updates inject before the zero-velocity one is fused) and the raw gyro rate of
// that IMU interval, so that the updates in later work slots still measure the unit at the hint's time (a
// later interval is not covered by the hint, and is another noise sample: the zero-rate update of one 5 ms
// interval carries the gyro's white noise, which would then differ from the unspread filter's).
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseStill() {
  if (!params_.spread_still_update) {
    if (FuseZeroVelocity(nav_.vel_ned_mps())) FuseZeroRate(last_rate_radps_);
    return;
  }
  still_stage_v_ = nav_.vel_ned_mps();
  still_stage_gyro_ = last_gyro_radps_;
  still_stage_ = 1;  // a pending hint is replaced by this newer one
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::RunStillStage() {
  if (still_stage_ == 1) {
    still_stage_ = 0;  // before fusing: Inject must not count this update's own correction
    if (FuseZeroVelocity(still_stage_v_)) still_stage_ = 2;
  } else if (still_stage_ == 2) {
    still_stage_ = 0;
    FuseZeroRate(still_stage_gyro_ - bg_);  // the bias as corrected since (the unspread step's rate)
  }
}

template <typename T, int N, int S>
bool InsFilter<T, N, S>::FuseZeroVelocity(const Vec3<T>& v_ned_mps) {
  Row rows[3];
  T innov[3], r[3];
  DirectRows3(kVel, -v_ned_mps, Vec3<T>::Constant(params_.zupt_std_mps * params_.zupt_std_mps), rows, innov, r);
  StateVec<T, S> dx;
  if (!FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasStill, &dx)) {
    flags_ |= kFlagStillRejected;
    return false;
  }
  flags_ &= ~static_cast<uint32_t>(kFlagStillRejected);
  Inject(dx);
  return true;
}

// Zero angular rate: the measured (bias-corrected) rate is the Earth's rate seen in the body frame, so the
// remainder is gyro bias error.
template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseZeroRate(const Vec3<T>& rate_body_radps) {
  Row rows[3];
  T innov[3], r[3];
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Vec3<T> w_ie_body = c.transpose() * EarthRateNed_radps<T>(nav_.lat_rad());
  const Vec3<T> nu_w = rate_body_radps - w_ie_body;
  DirectRows3(kGyroBias, nu_w, Vec3<T>::Constant(params_.zaru_std_radps * params_.zaru_std_radps), rows, innov,
              r);
  StateVec<T, S> dx;
  if (FuseVector(3, rows, innov, r, params_.gate_chi2_3, kMeasStill, &dx)) Inject(dx);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseNhc() {
  const Vec3<T> v = nav_.vel_ned_mps();
  if (v.norm() < params_.nhc_min_speed_mps) return;
  const Mat3<T> c = nav_.q_ned_from_body().toRotationMatrix();
  const Mat3<T> ct = c.transpose();
  const Vec3<T> v_body = ct * v;
  const Mat3<T> h_att = ct * Skew<T>(v);  // d(v_body)/d(phi)
  Row rows[2];
  T innov[2], r[2];
  for (int k = 0; k < 2; ++k) {
    const int i = k + 1;  // body y and z
    rows[k].n = 6;
    for (int j = 0; j < 3; ++j) {
      rows[k].idx[j] = kVel + j;
      rows[k].val[j] = ct(i, j);
      rows[k].idx[3 + j] = kAtt + j;
      rows[k].val[3 + j] = h_att(i, j);
    }
    innov[k] = -v_body(i);
    r[k] = params_.nhc_std_mps * params_.nhc_std_mps;
  }
  StateVec<T, S> dx;
  if (FuseVector(2, rows, innov, r, params_.gate_chi2_2, kMeasNhc, &dx)) {
    Inject(dx);
    flags_ &= ~static_cast<uint32_t>(kFlagNhcRejected);
  } else {
    flags_ |= kFlagNhcRejected;
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::TryAlign(const ImuSample<T>& s) {
  const Vec3<T> f = s.dv_body_mps / s.dt_s;
  align_f_sum_ += f * s.dt_s;
  align_w_sum_ += s.dtheta_body_rad;
  align_f2_sum_ += f.squaredNorm() * s.dt_s;
  align_time_ += s.dt_s;
  if (align_time_ < params_.align_time_s) return;
  const Vec3<T> f_mean = align_f_sum_ / align_time_;
  const T f_var = align_f2_sum_ / align_time_ - f_mean.squaredNorm();
  const bool level_ok = f_mean.norm() > T(8) && f_mean.norm() < T(11.6);
  const bool still = f_var < T(0.04);
  const T speed = have_gnss_ && last_gnss_.has_vel ? last_gnss_.vel_ned_mps.template head<2>().norm() : T(0);
  const bool moving = have_gnss_ && last_gnss_.has_vel && speed > params_.motion_align_speed_mps;
  align_f_sum_.setZero();
  align_w_sum_.setZero();
  align_f2_sum_ = T(0);
  align_time_ = T(0);
  if (!level_ok) return;
  // Levelling: the mean specific force is -g in the body frame (f = (0, 0, -g) level).
  Euler<T> e;
  e.roll_rad = std::atan2(-f_mean.y(), -f_mean.z());
  e.pitch_rad = std::atan2(f_mean.x(), std::sqrt(f_mean.y() * f_mean.y() + f_mean.z() * f_mean.z()));
  T tilt_std = still ? params_.init_tilt_std_rad : T(3) * params_.init_tilt_std_rad;
  T yaw_std;
  if (moving) {
    // In-motion: a vehicle moves forward, so the GNSS track is the heading to within its noise and the
    // crab angle; the filter's fine alignment takes over from there.
    e.yaw_rad = std::atan2(last_gnss_.vel_ned_mps.y(), last_gnss_.vel_ned_mps.x());
    yaw_std = T(0.1) + last_gnss_.vel_std_ned_mps.norm() / speed;
  } else if (still && have_mag_) {
    e.yaw_rad = T(0);
    const Vec3<T> m_lev = DcmFromEuler<T>(e) * last_mag_;
    e.yaw_rad = WrapPi<T>(params_.mag_declination_rad - std::atan2(m_lev.y(), m_lev.x()));
    yaw_std = params_.mag_heading_std_rad * T(2);
    mag_ref_strength_ = params_.mag_ref_strength > T(0) ? params_.mag_ref_strength : last_mag_.norm();
    mag_ref_dip_rad_ = std::atan2(m_lev.z(), std::sqrt(m_lev.x() * m_lev.x() + m_lev.y() * m_lev.y()));
    mag_ref_dip_known_ = true;
  } else {
    return;  // no heading source yet: keep levelling
  }
  Geodetic<T> pos;
  Vec3<T> vel = Vec3<T>::Zero();
  if (have_gnss_) {
    pos.lat_rad = static_cast<T>(last_gnss_.lat_rad);
    pos.lon_rad = static_cast<T>(last_gnss_.lon_rad);
    pos.h_m = last_gnss_.h_m;
    if (last_gnss_.has_vel) vel = last_gnss_.vel_ned_mps;
  }
  const Quat<T> q = QuatFromEuler<T>(e);
  if (nav_.Init(pos, vel, q) != StrapdownStatus::kOk) return;
  if (have_gnss_) {
    const Vec3<T> dpos = NedDelta(nav_.lat_rad_precise(), nav_.lon_rad_precise(), nav_.alt_m(), last_gnss_.lat_rad,
                                  last_gnss_.lon_rad, nav_.alt_m());
    (void)nav_.ApplyCorrection(dpos, Vec3<T>::Zero(), Vec3<T>::Zero());
    pos_known_ = true;
    last_gnss_fused_us_ = s.t_us;
  }
  filter_t_us_ = s.t_us;
  FinishAlign(q, tilt_std, yaw_std);
  if (have_gnss_) {
    const T sp = last_gnss_.pos_std_ned_m.norm();
    for (int i = 0; i < 3; ++i) P_(kPos + i, kPos + i) = sp * sp;
  } else {
    for (int i = 0; i < 3; ++i) P_(kPos + i, kPos + i) = T(1e12);
  }
}

// ---- Scale-factor states (S = kNumStatesScale only: member templates, never instantiated with 16 states).
// Model: omega_meas = (I + diag(kg)) omega + bg, f_meas = (I + diag(ka)) f + ba, corrected as the biases are,
// omega = (omega_meas - bg) / (1 + kg) per axis (the same for f). With k_true = k_est + dk the corrected rate
// and specific force err by diag(omega) dkg and diag(f) dka (first order), which enter the error dynamics
// beside the biases' -C dbg and -C dba (the same sign convention, docs/estimator.md):
//   phi' += -C diag(omega_body) dkg      dv' += -C diag(f_body) dka      dk' = -dk / tau + w

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::ResetScaleCovariance() {
  static_assert(W, "scale states only");
  const InsScaleParams<T>& sp = this->scale_params;
  for (int i = 0; i < 3; ++i) {
    P_(kGyroScale + i, kGyroScale + i) = sp.init_gyro_scale_std * sp.init_gyro_scale_std;
    P_(kAccelScale + i, kAccelScale + i) = sp.init_accel_scale_std * sp.init_accel_scale_std;
  }
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::AccumulateScaleInputs(const Vec3<T>& rate_body, const Vec3<T>& f_body, T dt) {
  static_assert(W, "scale states only");
  this->cov_rate_dt += rate_body * dt;
  this->cov_f_body_dt += f_body * dt;
}

// The scale rows and columns of F X (see PredictCovariance), with the mean body rate and specific force of the
// steps this prediction covers (dt: their summed interval).
template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::ApplyScaleF(const StateMat<T, S>& x, const Mat3<T>& c, T dt, StateMat<T, S>* fx) const {
  static_assert(W, "scale states only");
  const Mat3<T> c_rate = c * (this->cov_rate_dt / dt).asDiagonal();
  const Mat3<T> c_f = c * (this->cov_f_body_dt / dt).asDiagonal();
  fx->template block<3, S>(kVel, 0).noalias() -= c_f * x.template block<3, S>(kAccelScale, 0);
  fx->template block<3, S>(kAtt, 0).noalias() -= c_rate * x.template block<3, S>(kGyroScale, 0);
  const InsScaleParams<T>& sp = this->scale_params;
  const T beta_g = sp.gyro_scale_tau_s > T(0) ? T(-1) / sp.gyro_scale_tau_s : T(0);
  const T beta_a = sp.accel_scale_tau_s > T(0) ? T(-1) / sp.accel_scale_tau_s : T(0);
  fx->template block<3, S>(kGyroScale, 0) = beta_g * x.template block<3, S>(kGyroScale, 0);
  fx->template block<3, S>(kAccelScale, 0) = beta_a * x.template block<3, S>(kAccelScale, 0);
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::AddScaleProcessNoise(T dt) {
  static_assert(W, "scale states only");
  const InsScaleParams<T>& sp = this->scale_params;
  const T q_kg = BiasPsd<T>(sp.gyro_scale_std, sp.gyro_scale_tau_s) * dt;
  const T q_ka = BiasPsd<T>(sp.accel_scale_std, sp.accel_scale_tau_s) * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kGyroScale + i, kGyroScale + i) += q_kg;
    P_(kAccelScale + i, kAccelScale + i) += q_ka;
  }
  this->cov_rate_dt.setZero();  // consumed by this prediction
  this->cov_f_body_dt.setZero();
}

template <typename T, int N, int S>
template <bool W>
void InsFilter<T, N, S>::InjectScale(const StateVec<T, S>& dx) {
  static_assert(W, "scale states only");
  this->scale_g += dx.template segment<3>(kGyroScale);
  this->scale_a += dx.template segment<3>(kAccelScale);
}

template <typename T, int N, int S>
InsOutput<T> InsFilter<T, N, S>::Output() const {
  InsOutput<T> o;
  const Strapdown<T>& n = (params_.fusion_delay_s > T(0)) ? out_ : nav_;
  o.t_us = (params_.fusion_delay_s > T(0)) ? last_imu_t_us_ : filter_t_us_;
  o.lat_rad = n.lat_rad_precise();
  o.lon_rad = n.lon_rad_precise();
  o.h_m = n.alt_m();
  o.vel_ned_mps = n.vel_ned_mps();
  o.q_ned_from_body = n.q_ned_from_body();
  o.euler = EulerFromQuat<T>(o.q_ned_from_body);
  o.gyro_bias_radps = bg_;
  o.accel_bias_mps2 = ba_;
  o.baro_bias_m = bbaro_;
  for (int i = 0; i < 3; ++i) {
    o.pos_std_ned_m(i) = std::sqrt(P_(kPos + i, kPos + i));
    o.vel_std_ned_mps(i) = std::sqrt(P_(kVel + i, kVel + i));
    o.att_std_rad(i) = std::sqrt(P_(kAtt + i, kAtt + i));
    o.gyro_bias_std_radps(i) = std::sqrt(P_(kGyroBias + i, kGyroBias + i));
    o.accel_bias_std_mps2(i) = std::sqrt(P_(kAccelBias + i, kAccelBias + i));
  }
  o.baro_bias_std_m = std::sqrt(P_(kBaroBias, kBaroBias));
  o.flags = flags_;
  if (aligned_ && pos_known_ && Seconds<T>(filter_t_us_, last_gnss_fused_us_) < params_.gnss_timeout_s) {
    o.flags |= kFlagPositionValid;
  }
  return o;
}

#if !defined(TN_INS_FILTER_SCALE_TU) && !defined(TN_INS_FILTER_DOUBLE_TU)
template class InsFilter<float>;
template class InsFilter<float, 64>;  // the unit (nav_system.hpp; its 0.31 s delay: unit_ins_params.hpp)
template class InsFilter<float, 1>;  // no fusion delay: the smallest footprint (bench image, tests)
#elif defined(TN_INS_FILTER_DOUBLE_TU)
// The 16-state double filter (tnav ins, tests), with its smoother tap (ins_filter_double.cpp): apart, so that
// the float code is compiled as without the tap (GCC's inliner budgets are per translation unit).
template class InsFilter<double>;
#else
// The scale-factor filters (ins_filter_scale.cpp): in a translation unit of their own, so that the unit's
// 16-state code is compiled exactly as without them (GCC's inliner budgets are per translation unit).
template class InsFilter<double, kImuBufferSize, kNumStatesScale>;  // + scale factors (tnav ins, tests)
template class InsFilter<float, kImuBufferSize, kNumStatesScale>;
#endif

}  // namespace tn::math::ins
