// The filter's step loop: construction, Initialize, AddImu (the IMU delay buffer and the work-slot
// catch-up), the delayed filter step, the queues of the delayed sources (Add*, FuseDue), the state injection,
// the output predictor's glue and Output.
// Part of InsFilter (contract: math/ins/ins_filter.hpp); instantiated in ins_filter_{float,double,scale}.cpp
// through ins_filter_impl.hpp.
#pragma once

#include "math/ins/ins_filter.hpp"

namespace tn::math::ins {

template <typename T, int N, int S>
InsFilter<T, N, S>::InsFilter(const InsParams<T>& params) : params_(params) {}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::Initialize(uint64_t t_us, const Geodetic<double>& pos,
                                         const Vec3<T>& vel_ned_mps, const Quat<T>& q_ned_from_body,
                                         bool position_known) {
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
InsStatus InsFilter<T, N, S>::AddImu(const ImuSample<T>& s) {
  if (!tn::math::AllFinite(s.dtheta_body_rad) || !tn::math::AllFinite(s.dv_body_mps) ||
      !std::isfinite(s.dt_s)) {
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
  if (imu_buf_.full()) {
    const ImuSample<T> oldest = imu_buf_.front();
    imu_buf_.PopFront();
    FilterStep(oldest);
    SyncStep(spread);
    ++steps;
  }
  (void)imu_buf_.PushDropOldest(s);  // not full: the oldest sample was stepped above
  UpdateOutput(s);
  const uint64_t delay_us = static_cast<uint64_t>(static_cast<double>(params_.fusion_delay_s) * 1e6);
  // At most kMaxFilterStepsPerImu filter steps per sample: after an IMU gap every buffered sample is due at
  // once, and stepping them all in one call (tens of covariance predictions) would stall a 200 Hz loop; the
  // filter catches up over the next samples instead (the buffer drains by one sample per call).
  while (!imu_buf_.empty() && imu_buf_.front().t_us + delay_us <= s.t_us && steps < kMaxFilterStepsPerImu) {
    if (spread && steps > 0 && (!slot_free_ || step_fused_)) break;  // one heavy step per sample
    ++steps;
    const ImuSample<T> due = imu_buf_.front();
    imu_buf_.PopFront();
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
  const Vec3<T> dth = s.dtheta_body_rad - gyro_bias_radps_ * s.dt_s;
  const Vec3<T> dv = s.dv_body_mps - accel_bias_mps2_ * s.dt_s;
  predictor_.Advance(s.t_us, s.dt_s, Scaled<0>(dth), Scaled<1>(dv), last_rate_radps_, last_accel_mps2_,
                     params_.gap_threshold_s);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::SyncOutputToFilter(bool correct) {
  predictor_.Sync(filter_t_us_, nav_, last_imu_t_us_, correct, &sync_pending_);
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FilterStep(const ImuSample<T>& s) {
  TapEmit(filter_t_us_);  // a node changed outside a step (a sample fused on arrival) ends at its own time
  const T interval = detail::Seconds<T>(s.t_us, filter_t_us_);
  const T gap = interval - s.dt_s;
  if (gap > params_.gap_threshold_s) {
    // Samples were lost: hold the last rates over the gap (in steps the mechanization accepts) and inflate
    // the attitude and velocity uncertainty by what the unseen motion could have done.
    ++imu_gaps_;
    flags_ |= kFlagImuGap;
    sync_pending_ = true;  // the predictor bridged the gap with its own last rates
    T left = gap;
    while (left > T(0)) {
      const T h = left > T(0.5) ? T(0.5) : left;
      Predict(Scaled<0, true>(last_rate_radps_) * h + gyro_bias_radps_ * h,
              Scaled<1, true>(last_accel_mps2_) * h + accel_bias_mps2_ * h, h,
              params_.gap_rate_psd_rad2ps * h, params_.gap_accel_psd_m2ps3 * h);
      left -= h;
    }
  }
  step_fused_ = false;
  Predict(s.dtheta_body_rad, s.dv_body_mps, s.dt_s, T(0), T(0));
  filter_t_us_ = s.t_us;
  const bool spread = params_.spread_gnss_update || params_.spread_still_update;
  const uint64_t due_us = s.t_us + static_cast<uint64_t>(static_cast<double>(s.dt_s) * 0.5e6);
  FuseDue(due_us, !spread);
  // Spread: an update fused in its due step (magnetometer, barometer) takes the step's work
  // slot, so that no staged update or output correction joins it; except in the step that bridged a gap,
  // whose staged GNSS velocity innovation (formed on the bridged state) must be fused before the inflated gap
  // uncertainty is propagated further (the dropout test's heading: 2.19 deg, 3.08 deg when it waited).
  if (step_fused_ && !(gap > params_.gap_threshold_s) && spread) slot_free_ = false;
  if (gnss_stage_ != 0 && SlotAvailable()) {
    slot_free_ = false;
    RunGnssStage();
  }
  if (still_stage_ != 0 && SlotAvailable()) {
    slot_free_ = false;
    RunStillStage();
  }
  if (spread) FuseArrayInSlot(due_us);
  if (params_.use_nhc) {
    const uint64_t period_us = 100000;
    if (s.t_us / period_us !=
        (s.t_us - static_cast<uint64_t>(static_cast<double>(s.dt_s) * 1e6)) / period_us) {
      FuseNhc();
    }
  }
  TapEmit(filter_t_us_);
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
  if (gnss_stage_ == 1) gnss_stage_dv_ned_mps_ += dx.template segment<3>(kVel);
  if (still_stage_ == 1) still_stage_vel_ned_mps_ += dx.template segment<3>(kVel);
  if (nav_.ApplyCorrection(dx.template segment<3>(kPos), dx.template segment<3>(kVel),
                           dx.template segment<3>(kAtt)) != StrapdownStatus::kOk) {
    flags_ |= kFlagMechanizationFault;
    return;
  }
  gyro_bias_radps_ += dx.template segment<3>(kGyroBias);
  accel_bias_mps2_ += dx.template segment<3>(kAccelBias);
  baro_bias_m_ += dx(kBaroBias);
  if constexpr (kWithScale) InjectScale(dx);
  if constexpr (kWithAir) InjectAir(dx);
  HoldBiases();
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseDue(uint64_t t_end_us, bool array_windows) {
  gnss_buf_.DrainDue(t_end_us, [this](const GnssSample<T>& g) { FuseGnss(g); });
  mag_buf_.DrainDue(t_end_us, [this](const MagSample<T>& m) { FuseMag(m); });
  baro_buf_.DrainDue(t_end_us, [this](const BaroSample<T>& b) { FuseBaro(b); });
  bool still = false;
  still_buf_.DrainDue(t_end_us, [&still](const StillSample&) { still = true; });
  if (still) FuseStill();
  if constexpr (kWithAir) FuseDueAir(t_end_us);
  // Closed array windows are fused in order up to the first one not yet due.
  while (array_windows && !arr_ready_.empty() && arr_ready_.front().t_last_us <= t_end_us) {
    const ArrayWindow w = arr_ready_.front();
    arr_ready_.PopFront();
    FuseArrayWindow(w);
  }
}

template <typename T, int N, int S>
void InsFilter<T, N, S>::FuseArrayInSlot(uint64_t t_end_us) {
  if (arr_ready_.empty() || arr_ready_.front().t_last_us > t_end_us || !SlotAvailable()) return;
  slot_free_ = false;
  const ArrayWindow w = arr_ready_.front();
  arr_ready_.PopFront();
  FuseArrayWindow(w);
}

// Queues a delayed sample (the oldest pending one is dropped when full) and fuses it at once when the filter
// has already reached its time of validity.
template <typename T, int N, int S>
template <typename Ring, typename Sample>
InsStatus InsFilter<T, N, S>::Queue(Ring* ring, const Sample& sample, MeasKind kind) {
  // The horizon: 0.2 s before the delayed filter's time.
  const uint64_t min_t_us = filter_t_us_ > kLateHorizon_us ? filter_t_us_ - kLateHorizon_us : 0u;
  const TimeRingPush pushed = ring->Push(sample, min_t_us);
  if (pushed == TimeRingPush::kTooLate) {
    CountSaturating(&stats_[kind].too_late);
    return InsStatus::kTooLate;
  }
  InsStatus st = InsStatus::kOk;
  if (pushed == TimeRingPush::kQueuedDroppedOldest) {
    CountSaturating(&stats_[kind].buffer_full);
    st = InsStatus::kBufferFull;
  }
  if (sample.t_us <= filter_t_us_) {
    FuseDue(filter_t_us_);
    if (params_.fusion_delay_s > T(0)) SyncOutputToFilter();
  }
  return st;
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddGnss(const GnssSample<T>& s) {
  if (!std::isfinite(s.lat_rad) || !std::isfinite(s.lon_rad) || !std::isfinite(s.h_m) ||
      !tn::math::AllFinite(s.pos_std_ned_m) ||
      (s.has_vel && (!tn::math::AllFinite(s.vel_ned_mps) || !tn::math::AllFinite(s.vel_std_ned_mps)))) {
    return InsStatus::kNonFinite;
  }
  if (std::fabs(s.lat_rad) > kMaxLatitude_rad || !(s.pos_std_ned_m.minCoeff() > T(0)) ||
      (s.has_vel && !(s.vel_std_ned_mps.minCoeff() > T(0)))) {
    return InsStatus::kOutOfRange;
  }
  last_gnss_ = s;
  have_gnss_ = true;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(&gnss_buf_, s, kMeasGnssPos);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddMag(const MagSample<T>& s) {
  if (!tn::math::AllFinite(s.mag_body_nt)) return InsStatus::kNonFinite;
  if (!(s.mag_body_nt.norm() > T(0))) return InsStatus::kOutOfRange;
  last_mag_body_nt_ = s.mag_body_nt;
  have_mag_ = true;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(&mag_buf_, s, kMeasMag);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddBaro(const BaroSample<T>& s) {
  if (!std::isfinite(s.height_m)) return InsStatus::kNonFinite;
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(&baro_buf_, s, kMeasBaro);
}

template <typename T, int N, int S>
InsStatus InsFilter<T, N, S>::AddStill(uint64_t t_us) {
  if (!aligned_) return InsStatus::kNotAligned;
  return Queue(&still_buf_, StillSample{t_us}, kMeasStill);
}

template <typename T, int N, int S>
InsOutput<T> InsFilter<T, N, S>::Output() const {
  InsOutput<T> o;
  const Strapdown<T>& n = (params_.fusion_delay_s > T(0)) ? predictor_.nav() : nav_;
  o.t_us = (params_.fusion_delay_s > T(0)) ? last_imu_t_us_ : filter_t_us_;
  o.lat_rad = n.lat_rad_precise();
  o.lon_rad = n.lon_rad_precise();
  o.h_m = n.alt_m();
  o.vel_ned_mps = n.vel_ned_mps();
  o.q_ned_from_body = n.q_ned_from_body();
  o.euler = EulerFromQuat<T>(o.q_ned_from_body);
  o.gyro_bias_radps = gyro_bias_radps_;
  o.accel_bias_mps2 = accel_bias_mps2_;
  o.baro_bias_m = baro_bias_m_;
  for (int i = 0; i < 3; ++i) {
    o.pos_std_ned_m(i) = std::sqrt(P_(kPos + i, kPos + i));
    o.vel_std_ned_mps(i) = std::sqrt(P_(kVel + i, kVel + i));
    o.att_std_rad(i) = std::sqrt(P_(kAtt + i, kAtt + i));
    o.gyro_bias_std_radps(i) = std::sqrt(P_(kGyroBias + i, kGyroBias + i));
    o.accel_bias_std_mps2(i) = std::sqrt(P_(kAccelBias + i, kAccelBias + i));
  }
  o.baro_bias_std_m = std::sqrt(P_(kBaroBias, kBaroBias));
  o.flags = flags();
  if (aligned_ && pos_known_ &&
      detail::Seconds<T>(filter_t_us_, last_gnss_fused_us_) < params_.gnss_timeout_s) {
    o.flags |= kFlagPositionValid;
  }
  return o;
}

}  // namespace tn::math::ins
