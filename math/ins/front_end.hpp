// The estimator's front end: what decides which samples reach InsFilter and when it starts (pure library: no
// clock, no I/O, no heap; time arrives in the samples). One copy for the unit
// (firmware/app/nav/nav_system.cpp) and for `tnav ins` (host_sim/tools/tnav_ins_engine.hpp), each with a
// named parameter set (UnitFrontEndParams: the unit's LISY300/H48C; ConsumerMemsFrontEndParams: tnav ins on
// text sets), whose differences docs/estimator.md ("The front end") lists.
//
//   StaticAligner  coarse alignment at rest: the mean specific force (roll, pitch) and the mean field of the
//                  magnetometer (tilt-compensated heading plus declination) over align_s of still samples
//   StillGate      the still hint: a per-sample stillness test held for still_min_s, the GNSS ground speed
//                  (when fresh) below still_max_gps_speed_mps, then one zero-velocity/zero-rate update per
//                  still_period_s (InsFilter::AddStill gates each one like any measurement)
//   MagGate        the magnetometer's heading updates: at most one per mag_period_s, none from a field that
//                  fails the strength/dip test, nor within mag_hold_s after such a field (a disturbance's
//                  edges pass the test while still biased: a heading taken there resets the yaw to it)
//   StillDetector  the windowed still test of tnav ins on text sets and --params consumer (its own
//                  parameters, StillDetectorParams; host only: its window is 1,024 samples)
//
// The alignment in motion (heading from the GNSS track) and the filter's own gates (chi-square, the field
// test against the reference, the yaw recovery) are InsFilter's (math/ins/ins_alignment_impl.hpp,
// ins_mag_fusion_impl.hpp). Templated on the scalar: float on the unit, double in the studies.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "math/compass.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::math::ins {

/// The front end's tunables (units in the names). The defaults are the unit's; see the named sets below.
template <typename T>
struct FrontEndParams {
  T imu_dt_s = T(0.005);  // nominal IMU interval (a gap covers one of them) [s]
  T gap_s = T(0.1);       // an IMU interval beyond this is a gap: one nominal interval, then bridged [s]
  T align_s = T(10);      // still time averaged for the coarse alignment [s]
  T align_without_gps_s = T(30);     // still time after which the attitude aligns without a 3D fix [s]
  T still_accel_tol_mps2 = T(0.3);   // ||f| - g| below this counts as still [m/s^2]
  T still_rate_tol_radps = T(0.05);  // |omega| (bias-corrected for the still hint) below this: still [rad/s]
  bool still_updates = true;         // zero-velocity/zero-rate updates when the stillness test holds
  T still_min_s = T(1);              // the stillness test must hold this long first [s]
  T still_max_gps_speed_mps = T(0.5);  // ... and the GNSS ground speed (when fresh) below this [m/s]
  T still_period_s = T(0.2);           // one still update per this interval [s]
  T mag_period_s = T(0.2);             // one magnetometer heading update per this interval [s]
  T mag_hold_s = T(5);                 // no heading update for this long after a field failing the test [s]
  T baro_period_s = T(0.5);            // one barometric height per this interval [s]
};

/// The unit's set (LISY300 gyros, H48C array decode at 200 Hz, HMC magnetometer at 50 Hz, MPXA at 20 Hz).
template <typename T>
FrontEndParams<T> UnitFrontEndParams() {
  return FrontEndParams<T>{};
}

/// tnav ins on text sets (a consumer MEMS IMU at 50..400 Hz): every magnetometer and barometer sample is
/// offered to the filter (its own gates decide), and the IMU interval is the data's.
template <typename T>
FrontEndParams<T> ConsumerMemsFrontEndParams() {
  FrontEndParams<T> p;
  p.mag_period_s = T(0);
  p.baro_period_s = T(0);
  return p;
}

/// The per-sample stillness test: |f| within still_accel_tol_mps2 of g and |omega| below
/// still_rate_tol_radps.
template <typename T>
bool StillSample(const FrontEndParams<T>& p, const Vec3<T>& f_body_mps2, const Vec3<T>& omega_body_radps) {
  return std::fabs(f_body_mps2.norm() - static_cast<T>(kStandardGravity_mps2)) < p.still_accel_tol_mps2 &&
         omega_body_radps.squaredNorm() < p.still_rate_tol_radps * p.still_rate_tol_radps;
}

/// Coarse alignment at rest. Sums in double: 2,000 float additions of ~10 m/s^2 would lose the mean's last
/// digits (the levelling error is then the sum's rounding, not the sensor's noise).
template <typename T>
class StaticAligner {
 public:
  /// p is held by reference (one copy on the unit for the three objects): it must outlive this.
  explicit StaticAligner(const FrontEndParams<T>& p) : p_(p) {}

  /// One IMU sample (raw rates: the biases are not known before alignment). A moving sample restarts the
  /// mean.
  void AddImu(const Vec3<T>& f_body_mps2, const Vec3<T>& omega_body_radps) {
    if (!StillSample(p_, f_body_mps2, omega_body_radps)) {
      Restart();
      return;
    }
    for (int k = 0; k < 3; ++k) sum_f_[k] += static_cast<double>(f_body_mps2(k));
    ++samples_;
  }
  /// One magnetometer sample (body FRD [nT]): counted while a still period is being averaged.
  void AddMag(const Vec3<T>& mag_body_nt) {
    if (samples_ == 0) return;
    for (int k = 0; k < 3; ++k) sum_mag_[k] += static_cast<double>(mag_body_nt(k));
    ++mag_count_;
  }
  /// True when align_s of still samples with a magnetometer reading are averaged (align_without_gps_s
  /// without a position: the heading is then magnetic until the first fix).
  bool Ready(bool have_position) const {
    if (mag_count_ == 0 || samples_ < Needed(p_.align_s)) return false;
    return have_position || samples_ >= Needed(p_.align_without_gps_s);
  }
  /// The attitude from the means: roll/pitch from the specific force, heading from the tilt-compensated field
  /// plus decl_rad. Only after Ready().
  Euler<T> Attitude(T decl_rad) const {
    const double n = static_cast<double>(samples_);
    const Vec3<T> f_mean(static_cast<T>(sum_f_[0] / n), static_cast<T>(sum_f_[1] / n),
                         static_cast<T>(sum_f_[2] / n));
    const double nm = static_cast<double>(mag_count_);
    const Vec3<T> m_mean(static_cast<T>(sum_mag_[0] / nm), static_cast<T>(sum_mag_[1] / nm),
                         static_cast<T>(sum_mag_[2] / nm));
    const RollPitch<T> rp = RollPitchFromGravity(f_mean);
    Euler<T> e;
    e.roll_rad = rp.roll_rad;
    e.pitch_rad = rp.pitch_rad;
    e.yaw_rad = std::remainder(TiltCompensatedHeading(m_mean, rp.roll_rad, rp.pitch_rad) + decl_rad,
                               T(2) * static_cast<T>(kPi));
    return e;
  }
  uint32_t samples() const { return samples_; }

 private:
  uint32_t Needed(T s) const { return static_cast<uint32_t>(s / p_.imu_dt_s); }
  void Restart() {
    samples_ = 0;
    mag_count_ = 0;
    for (int k = 0; k < 3; ++k) sum_f_[k] = sum_mag_[k] = 0.0;
  }
  const FrontEndParams<T>& p_;
  double sum_f_[3] = {0, 0, 0}, sum_mag_[3] = {0, 0, 0};
  uint32_t samples_ = 0, mag_count_ = 0;
};

/// The still hint (see the file comment).
template <typename T>
class StillGate {
 public:
  /// p is held by reference (one copy on the unit for the three objects): it must outlive this.
  explicit StillGate(const FrontEndParams<T>& p) : p_(p) {}
  /// One IMU sample with bias-corrected rates; gnss_fresh/gnss_speed_mps: the latest fix, if recent. True
  /// when a still update is due at t_us.
  bool Update(uint64_t t_us, const Vec3<T>& f_body_mps2, const Vec3<T>& omega_corrected_radps,
              bool gnss_fresh, T gnss_speed_mps) {
    still_samples_ = StillSample(p_, f_body_mps2, omega_corrected_radps) ? still_samples_ + 1 : 0;
    if (!p_.still_updates) return false;
    if (gnss_fresh && !(gnss_speed_mps < p_.still_max_gps_speed_mps)) return false;
    if (static_cast<T>(still_samples_) * p_.imu_dt_s < p_.still_min_s) return false;
    const auto period_us = static_cast<uint64_t>(p_.still_period_s * T(1e6));
    if (last_us_ != 0 && t_us < last_us_ + period_us) return false;
    last_us_ = t_us;
    return true;
  }

 private:
  const FrontEndParams<T>& p_;
  uint32_t still_samples_ = 0;
  uint64_t last_us_ = 0;
};

/// Which magnetometer samples become heading updates (see the file comment).
template <typename T>
class MagGate {
 public:
  /// p is held by reference (one copy on the unit for the three objects): it must outlive this.
  explicit MagGate(const FrontEndParams<T>& p) : p_(p) {}
  /// field_ok: the sample passed the strength/dip test (math/compass's heading_reliable on the unit,
  /// FieldOk in tnav ins). True when it is to be handed to the filter.
  bool Accept(uint64_t t_us, bool field_ok) {
    const auto hold_us = static_cast<uint64_t>(p_.mag_hold_s * T(1e6));
    if (!field_ok) {
      held_until_us_ = t_us + hold_us;
      ++held_;
      return false;
    }
    if (t_us < held_until_us_) {
      ++held_;
      return false;
    }
    const auto period_us = static_cast<uint64_t>(p_.mag_period_s * T(1e6));
    if (last_us_ != 0 && t_us < last_us_ + period_us) return false;
    last_us_ = t_us;
    return true;
  }
  /// Samples refused by the test or inside a hold.
  uint32_t held() const { return held_; }

 private:
  const FrontEndParams<T>& p_;
  uint64_t last_us_ = 0, held_until_us_ = 0;
  uint32_t held_ = 0;
};

// Still detector on the IMU stream (bias-corrected rates and specific force) for the filter's zero-velocity
// and zero-rate updates (AddStill). Over a sliding window ending at each sample: the specific force's
// magnitude within accel_tol of g, its per-axis standard deviation below accel_std, the mean rate below
// rate_tol and the rate's per-axis standard deviation below rate_std, and the filter's own speed below
// max_speed: a vehicle cruising on a smooth road looks still to the IMU alone, and in a GNSS outage the
// filter's velocity variance has grown enough for the gate to accept a false zero-velocity update (on the
// NaveGo set's outages the IMU-only rule stopped the car: 334 m instead of 74 m with ARW 4 deg/sqrt(h)).
// While still, every `every`-th sample is handed to the filter, which gates it like any other measurement.
// Bounded: the window is at most kMaxWindow samples.
template <typename T>
struct StillDetectorParams {
  bool enabled = true;
  T window_s = T(0.5);
  T accel_tol_mps2 = T(0.3);  // ||f| - g|, as the unit's NavParams::still_accel_tol_mps2
  T accel_std_mps2 = T(0.2);
  T rate_tol_radps = T(0.05);  // |mean omega|, as NavParams::still_rate_tol_radps
  T rate_std_radps = T(0.02);
  T max_speed_mps = T(0.5);  // NaveGo's zupt_th
  T accel_change_mps2 =
      T(0.02);  // short mean of the specific force off its value when the still period began
  T short_s = T(0.1);
  int every = 10;
};

template <typename T>
class StillDetector {
 public:
  static constexpr int kMaxWindow = 1024;
  explicit StillDetector(const StillDetectorParams<T>& p) : p_(p) {}
  // Returns true when this sample should be handed to the filter as still.
  bool Add(const Vec3<T>& w, const Vec3<T>& f, T dt, T speed) {
    if (!p_.enabled) return false;
    const int want = std::max(2, std::min(kMaxWindow, static_cast<int>(std::lround(p_.window_s / dt))));
    if (window_ == 0 ||
        std::abs(want - window_) * 5 > window_) {  // first sample or the rate changed by > 20 %
      // (jitter of a real recording's intervals keeps the window)
      window_ = want;
      n_ = head_ = 0;
      sw_.setZero();
      sw2_.setZero();
      sf_.setZero();
      sf2_.setZero();
    }
    if (n_ == window_) {
      const Sample& old = ring_[head_];
      sw_ -= old.w;
      sw2_ -= old.w.cwiseProduct(old.w);
      sf_ -= old.f;
      sf2_ -= old.f.cwiseProduct(old.f);
      head_ = (head_ + 1) % window_;
      --n_;
    }
    ring_[(head_ + n_) % window_] = Sample{w, f};
    ++n_;
    sw_ += w;
    sw2_ += w.cwiseProduct(w);
    sf_ += f;
    sf2_ += f.cwiseProduct(f);
    if (n_ < window_) return false;
    const T n = static_cast<T>(n_);
    const Vec3<T> mw = sw_ / n, mf = sf_ / n;
    const Vec3<T> vw = (sw2_ / n - mw.cwiseProduct(mw)).cwiseMax(T(0));
    const Vec3<T> vf = (sf2_ / n - mf.cwiseProduct(mf)).cwiseMax(T(0));
    bool still = std::fabs(mf.norm() - static_cast<T>(kStandardGravity_mps2)) < p_.accel_tol_mps2 &&
                 vf.maxCoeff() < p_.accel_std_mps2 * p_.accel_std_mps2 && mw.norm() < p_.rate_tol_radps &&
                 vw.maxCoeff() < p_.rate_std_radps * p_.rate_std_radps && speed < p_.max_speed_mps;
    // A smooth start from rest keeps |f| and the variances small for a second or more (a 0.5 s mean lags the
    // onset): the mean specific force of the last short_s must also agree with the window's mean (at the
    // start of a still period) and then stay where that was, within accel_change or 4 sigma of its noise.
    if (still) {
      const int ns = std::max(1, std::min(n_, static_cast<int>(std::lround(p_.short_s / dt))));
      Vec3<T> fs = Vec3<T>::Zero();
      for (int k = n_ - ns; k < n_; ++k) fs += ring_[(head_ + k) % window_].f;
      fs /= static_cast<T>(ns);
      const T tol = std::max(p_.accel_change_mps2, T(4) * std::sqrt(vf.maxCoeff() / static_cast<T>(ns)));
      if ((fs - (in_still_ ? f_ref_ : mf)).norm() > tol) still = false;
    }
    if (!still) {
      in_still_ = false;
      count_ = 0;
      return false;
    }
    if (!in_still_) f_ref_ = mf;
    in_still_ = true;
    return (count_++ % p_.every) == 0;
  }

 private:
  struct Sample {
    Vec3<T> w, f;
  };
  StillDetectorParams<T> p_;
  Sample ring_[kMaxWindow];
  int window_ = 0, n_ = 0, head_ = 0, count_ = 0;
  bool in_still_ = false;
  Vec3<T> f_ref_ = Vec3<T>::Zero();
  Vec3<T> sw_ = Vec3<T>::Zero(), sw2_ = Vec3<T>::Zero();
  Vec3<T> sf_ = Vec3<T>::Zero(), sf2_ = Vec3<T>::Zero();
};

}  // namespace tn::math::ins
