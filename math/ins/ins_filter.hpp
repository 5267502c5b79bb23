// Error-state GNSS/INS/magnetometer/barometer Kalman filter (pure library: no clock, no I/O, no heap).
//
// Nominal state: the WGS84 NED strapdown mechanization of math/strapdown (position lat/lon/h, NED velocity,
// q_ned_from_body), plus gyro bias, accelerometer bias and barometer bias estimates. The filter estimates the
// 16-element error state
//   dx = [ dp_ned_m(3)  dv_ned_mps(3)  phi_ned_rad(3)  dbg_radps(3)  dba_mps2(3)  dbaro_m(1) ]
// with the conventions (docs/estimator.md):
//   p_true - p_est = dp (north, east, down metres)     v_true = v_est + dv
//   C_true = (I + [phi x]) C_est  (q_true = exp(phi) q_est, a small rotation in NED)
//   b_true = b_est + db  (gyro: omega_meas = omega_true + bg; accel: f_meas = f_true + ba; baro: h_baro = h +
//   b)
// Error dynamics (Titterton & Weston ch. 12, psi-angle form, the same terms as math/strapdown's
// mechanization):
//   dp'   = dv
//   dv'   = phi x f_ned - C dba - (2 w_ie + w_en) x dv + v x (dw_en/dv) dv + (2 g / R) dp_down e_down
//   phi'  = -(w_ie + w_en) x phi - (dw_en/dv) dv - C dbg
//   db'   = -db / tau + w       (first-order Gauss-Markov; tau <= 0 gives a random walk)
// Optionally (S = kNumStatesScale, a compile-time choice) 6 more: per-axis gyro and accelerometer scale
// factors
//   dx += [ dkg(3)  dka(3) ]    omega_meas = (I + diag(kg)) omega_true + bg, f_meas = (I + diag(ka)) f_true +
//   ba phi' += -C diag(omega_b) dkg    dv' += -C diag(f_b) dka    dk' = -dk / tau + w   (InsScaleParams)
// Or (S = kNumStatesAir, ins_airspeed_fusion_impl.hpp) 3 more for fixed-wing air data: the horizontal wind
// and the pitot's scale (TAS_meas = k |v_ned - w|), with true airspeed and an optional synthetic sideslip as
// measurements (InsAirParams, AddAirspeed; docs/estimator.md, "Airspeed and wind")
//   dx += [ dw_n  dw_e  dk ]    dw' = w (random walk, frozen while GNSS is lost)    dk' = w
// discretised per IMU step as P += dt (F P + P F^T) + Q dt with F exploited block-sparse.
// Measurements (each one chi-square gated on its innovation, with counters and fault flags): GNSS position
// with lever arm, GNSS velocity, magnetometer heading, barometric height (with the bias state), zero velocity
// and zero angular rate when still, optional non-holonomic constraint, and (only when called) the gyro-free
// accelerometer array's omega omega^T products against the gyro rate minus bias (AddArrayRate). They are
// fused with sequential scalar updates in Joseph form (see FuseScalarJoseph in ins_update_impl.hpp: the
// congruence (I-KH)P(I-KH)^T + K R K^T keeps P symmetric positive semi-definite even with a rounded gain,
// which matters in float; a factored UD form would cost about twice the code for no measured gain at 16
// states), and a health check after every step resets the covariance (flag kCovarianceReset) instead of
// letting NaN through.
//
// Delayed measurements: IMU samples go into a bounded buffer and the filter runs `fusion_delay_s` behind the
// newest IMU sample, so a GNSS fix that arrives up to that late is fused at its time of validity. A second
// strapdown (the output predictor, PX4 EKF2's idea) integrates every IMU sample at "now" and is pulled onto
// the delayed filter's state through a buffer of its own past states, so the output is always current.
//
// Templated on the scalar: float on target, double in host tools (instantiated for both in
// ins_filter_{float,double,scale}.cpp; docs/architecture.md maps which file does which job).
// Positions that enter as latitude/longitude are double even in float: a float latitude quantises to 0.5 m.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "math/geodesy.hpp"
#include "math/ins/ins_consistency.hpp"
#include "math/ins/ins_smoother.hpp"
#include "math/ins/output_predictor.hpp"
#include "math/ins/time_ring.hpp"
#include "math/rotation.hpp"
#include "math/strapdown.hpp"
#include "math/units.hpp"

namespace tn::math::ins {

inline constexpr int kNumStates = 16;
inline constexpr int kNumStatesScale = 22;  // + gyro and accelerometer scale factors (InsFilter's S)
inline constexpr int kNumStatesAir = 19;    // + wind north, east and the airspeed scale (InsFilter's S)
inline constexpr int kImuBufferSize = 42;  // default IMU samples held for the fusion delay (210 ms at 200 Hz)
inline constexpr int kMeasBufferSize = 4;  // pending delayed samples per sensor
inline constexpr uint64_t kLateHorizon_us = 200000;  // a delayed sample older than this before the filter
                                                     // time is refused (kTooLate)
inline constexpr int kMaxFilterStepsPerImu = 2;      // delayed filter steps per AddImu call (bounded work)
// Plausibility bounds of one IMU sample (AddImu rejects and counts a sample beyond them): an angular rate of
// 200 rad/s (11,500 deg/s, beyond any MEMS or FOG gyro's range; the LISY300AL reads +-300 deg/s) and a
// specific force of 1e4 m/s^2 (about 1,000 g, beyond navigation accelerometers' +-200 g at most).
inline constexpr double kMaxImuRate_radps = 200.0;
inline constexpr double kMaxImuSpecificForce_mps2 = 1.0e4;

enum StateIndex : int {
  kPos = 0,
  kVel = 3,
  kAtt = 6,
  kGyroBias = 9,
  kAccelBias = 12,
  kBaroBias = 15,
  kGyroScale = 16,
  kAccelScale = 19,  // only with S = kNumStatesScale
  kWindN = 16,
  kWindE = 17,
  kAirspeedScale = 18  // only with S = kNumStatesAir
};

template <typename T, int S = kNumStates>
using StateVec = Eigen::Matrix<T, S, 1>;
template <typename T, int S = kNumStates>
using StateMat = Eigen::Matrix<T, S, S>;

enum class [[nodiscard]] InsStatus : uint8_t{
    kOk,
    kNotAligned,  // a measurement or step before the filter has an attitude
    kNonFinite,   // NaN or infinite input
    kBadTime,     // timestamp not after the previous one, or dt_s outside (0, 1] s
    kTooLate,     // delayed sample too old to fuse (see Add*): refused, counted in its kind's
                  // MeasStats::too_late
    kBufferFull,  // more pending samples than kMeasBufferSize: the new one queued, the oldest dropped,
                  // counted in its kind's MeasStats::buffer_full
    kOutOfRange,  // value outside its physical range (sigma <= 0, latitude beyond 89.9 deg, ...)
};

/// Fault and status flags (bit mask in InsOutput::flags).
enum InsFlag : uint32_t {
  kFlagAligned = 1u << 0,          // attitude known
  kFlagPositionValid = 1u << 1,    // position from GNSS (or --init) and not older than gnss_timeout_s
  kFlagGnssPosRejected = 1u << 2,  // the last GNSS position failed its gate
  kFlagGnssVelRejected = 1u << 3,
  kFlagMagRejected = 1u << 4,   // failed the gate
  kFlagMagDisturbed = 1u << 5,  // field strength or dip off the reference: not used
  kFlagBaroRejected = 1u << 6,
  kFlagStillRejected = 1u << 7,  // zero-velocity/zero-rate update refused (the unit is not still)
  kFlagNhcRejected = 1u << 8,
  kFlagCovarianceReset = 1u << 9,  // the health check reset P (sticky)
  kFlagImuGap = 1u << 10,          // an IMU gap was bridged (sticky)
  kFlagGnssPosReset = 1u << 11,    // position re-acquired by the recovery rule (sticky)
  kFlagYawReset = 1u << 12,        // heading re-acquired by the recovery rule (sticky)
  kFlagMechanizationFault = 1u << 13,
  kFlagArrayRejected = 1u << 14,     // the last accelerometer-array rate update failed its gate
  kFlagAirspeedRejected = 1u << 15,  // the last true-airspeed update failed its gate (S = kNumStatesAir)
  kFlagSideslipRejected = 1u << 16,  // the last synthetic-sideslip update failed its gate
  kFlagInconsistent = 1u << 17,      // some kind's windowed NIS is above its band (MeasStats::verdict)
  kFlagNoiseAdapted = 1u << 18,      // some kind's noise scale in force is above 1 (MeasStats::noise_scale)
  kFlagBiasHeld = 1u << 19,          // a bias estimate is held at its plausible bound (bias_holds())
  kFlagStateReset = 1u << 20,        // overconfidence: position and velocity reset to GNSS and baro (sticky)
};

/// Every tunable, with its unit. Defaults: a consumer MEMS IMU (docs/estimator.md, "Tuning").
template <typename T>
struct InsParams {
  // IMU noise (datasheet figures, converted by the helpers below).
  T arw_rad_rt_s = T(0.3 * kPi / 180.0 / 60.0);   // angle random walk, rad/sqrt(s)
  T vrw_mps_rt_s = T(0.1 / 60.0);                 // velocity random walk, m/s/sqrt(s)
  T gyro_bias_std_radps = T(0.05 * kPi / 180.0);  // bias instability (180 deg/h)
  T accel_bias_std_mps2 = T(0.5e-3 * kStandardGravity_mps2);
  T gyro_bias_tau_s = T(100);  // Gauss-Markov correlation time; <= 0: random walk
  T accel_bias_tau_s = T(300);
  T baro_bias_rw_m_rt_s = T(0.02);  // barometer bias random walk
  // Initial uncertainties (Initialize / alignment).
  T init_pos_std_m = T(5);
  T init_vel_std_mps = T(0.5);
  T init_tilt_std_rad = T(2.0 * kPi / 180.0);
  T init_yaw_std_rad = T(10.0 * kPi / 180.0);
  T init_gyro_bias_std_radps = T(0.5 * kPi / 180.0);
  T init_accel_bias_std_mps2 = T(0.1);
  T init_baro_bias_std_m = T(20);
  Vec3<T> init_gyro_bias_radps = Vec3<T>::Zero();
  Vec3<T> init_accel_bias_mps2 = Vec3<T>::Zero();
  // GNSS.
  Vec3<T> lever_arm_body_m = Vec3<T>::Zero();  // IMU to antenna, body FRD
  T gnss_timeout_s = T(5);                     // position_valid drops when no fix was fused for this long
  int reset_after_rejections = 5;  // recovery: this many consecutive, mutually consistent rejected fixes ...
  T reset_consistency_m = T(20);   // ... whose innovations agree within this (plus 3 sigma), reset position
  // Overconfidence (ins_recovery_impl.hpp): GNSS position and barometer, two independent sources, each
  // rejected this many times in a row at once mean a wrong state, not wrong sources: position reset to the
  // fix, the velocity variance inflated (to recover_vel_std_mps plus the innovations' drift rate), counted in
  // state_resets() (kFlagStateReset). 0: off.
  int common_cause_rejections = 3;
  T recover_vel_std_mps = T(1);
  // Gates: chi-square thresholds on the normalised innovation squared (nu^T S^-1 nu) of each measurement.
  T gate_chi2_1 = T(25);  // 1 dof (5 sigma)
  T gate_chi2_2 = T(30);  // 2 dof
  T gate_chi2_3 = T(35);  // 3 dof
  // Consistency (ins_consistency.hpp): the windowed NIS of each kind over this many updates against its
  // chi-square band; adapt_noise: an overconfident source's noise is scaled
  // (innovation-based, 1..noise_scale_max).
  int nis_window = 100;
  bool adapt_noise = true;
  T noise_scale_max = T(30);  // a sigma inflated at most 5.5 times
  int adapt_after = 300;      // updates in a row judged high before the scale may rise (persistence)
  // Time-correlated errors: the innovations' lag-one correlation is counted up to this (<= 0: off).
  T adapt_rho_max = T(0.95);
  // Plausible biases: a gyro or accelerometer bias estimate further than bias_hold_sigmas * sqrt(init_std^2 +
  // std^2) from its initial value, or a barometer bias further than bias_hold_sigmas *
  // sqrt(init_baro_bias_std^2
  // + baro_bias_rw^2 t) from its reference, is held at that bound (flag kFlagBiasHeld; <= 0: no bound).
  T bias_hold_sigmas =
      T(0);  // off by default (docs/estimator.md "Plausible biases": it hurt the shared flights)
  // How a component beyond its bound is held: true, the estimate is projected onto the bound along its
  // covariance (every correlated state moves with it, P kept: Simon 2010); false, it is set to the bound and
  // its covariance row and column decoupled.
  bool bias_hold_project = true;
  // Magnetometer heading.
  T mag_heading_std_rad = T(3.0 * kPi / 180.0);
  T mag_declination_rad = T(0);
  T mag_ref_strength_nt = T(0);  // expected |B| [nT]; 0: learned at alignment
  T mag_strength_tol = T(0.15);  // relative
  T mag_dip_tol_rad = T(8.0 * kPi / 180.0);
  // Barometer.
  T baro_std_m = T(1.0);
  // Still (zero velocity / zero rate) and non-holonomic constraint.
  T zupt_std_mps = T(0.02);
  T zaru_std_radps = T(0.002);
  bool use_nhc = false;
  T nhc_std_mps = T(0.3);
  T nhc_min_speed_mps = T(2);
  // Alignment.
  T align_time_s = T(2);            // static levelling window
  T motion_align_speed_mps = T(3);  // in-motion alignment: yaw from GNSS track above this speed
  // Delayed fusion and IMU gaps.
  T fusion_delay_s = T(0);          // <= kImuBufferSize IMU intervals; 0.2 s covers a 200 ms GNSS latency
  T gap_threshold_s = T(0.05);      // an IMU interval longer than this is a gap: bridged, P inflated
  T gap_rate_psd_rad2ps = T(0.05);  // attitude process noise (rad^2/s) per second of gap
  T gap_accel_psd_m2ps3 = T(1.0);   // velocity process noise (m^2/s^3) per second of gap
  // Accelerometer-array rate aiding (AddArrayRate; used only when called). The array samples are averaged
  // over this many samples (exactly, see FuseArrayWindow) before one 6-dof update of the gyro bias.
  int array_fuse_samples = 10;  // 20 Hz updates from a 200 Hz array
  T gate_chi2_6 = T(40);        // 6 dof (tail 3e-6, about 4.7 sigma)
  // Cost: the covariance prediction runs every this many IMU steps over their summed interval (1: every step;
  // the unit uses 2 at 200 Hz, firmware/app/nav/nav_system.cpp). The mechanization runs every step.
  int cov_predict_every = 1;
  // Cost: spread a GNSS fix over filter steps so that no 200 Hz step carries all of it (the unit sets it).
  // The velocity update (its innovation taken when the fix is due, less what other updates injected since),
  // the position update (innovation re-formed from the current state moved back to the fix's time of
  // validity by the velocity: 0.5 a dt^2, micrometres, is what this neglects) and the output predictor's
  // correction each take one "work slot": a filter step without a covariance prediction (when
  // cov_predict_every > 1) that is the first filter step of its AddImu call; a step that used the slot or
  // fused anything ends that call's catch-up. false: the whole fix and the correction in the step it is due.
  bool spread_gnss_update = false;
  // Cost: a still hint's zero-velocity and zero-rate updates (AddStill) in two work slots (as above), both on
  // the velocity and gyro rate of the step the hint is due (staged), the zero-rate one only after the
  // zero-velocity one was accepted. false: both in the step the hint is due. With either spread flag, a step
  // in which a due update (magnetometer, barometer) was fused has no work slot, unless it
  // bridged an IMU gap (its staged GNSS innovation is fused there: docs/performance.md, "200 Hz cycle in
  // motion"). With either flag, a due array window (AddArrayRate) waits for a free work slot too.
  bool spread_still_update = false;
};

/// The optional scale-factor states of InsFilter<T, N, kNumStatesScale> (docs/estimator.md, "Scale factors").
/// Sensor model: omega_meas = (I + diag(kg)) omega_true + bg, f_meas = (I + diag(ka)) f_true + ba (kg, ka
/// dimensionless, 1e-6 = 1 ppm). Each scale factor is a first-order Gauss-Markov process (std, tau > 0), a
/// random walk of std per sqrt(hour) (tau <= 0) or a random constant (std = 0). These parameters are kept out
/// of InsParams so that the unit's 16-state filter, which holds its InsParams, does not grow by a byte.
template <typename T>
struct InsScaleParams {
  T gyro_scale_std = T(1000e-6);  // instability: steady-state std (or random walk per sqrt(h))
  T accel_scale_std = T(1000e-6);
  T gyro_scale_tau_s = T(3600);  // correlation time; <= 0: random walk
  T accel_scale_tau_s = T(3600);
  T init_gyro_scale_std = T(5000e-6);  // initial uncertainty (Initialize / alignment)
  T init_accel_scale_std = T(5000e-6);
  Vec3<T> init_gyro_scale = Vec3<T>::Zero();
  Vec3<T> init_accel_scale = Vec3<T>::Zero();
};

/// Estimated scale factors and their 1-sigma (InsFilter::ScaleOutput; zero without scale states).
template <typename T>
struct InsScaleOutput {
  Vec3<T> gyro_scale = Vec3<T>::Zero();
  Vec3<T> accel_scale = Vec3<T>::Zero();
  Vec3<T> gyro_scale_std = Vec3<T>::Zero();
  Vec3<T> accel_scale_std = Vec3<T>::Zero();
};

/// The scale-factor part of InsFilter's state: empty (no storage, by the empty-base optimisation) with 16
/// states, the estimates, their parameters and what the covariance prediction needs with 22.
template <typename T, bool kWithScale>
struct InsScaleStore {};
template <typename T>
struct InsScaleStore<T, true> {
  InsScaleParams<T> scale_params;
  Vec3<T> scale_g = Vec3<T>::Zero(), scale_a = Vec3<T>::Zero();  // estimated gyro and accelerometer scale
  // Corrected body rate and specific force times dt, summed over the steps of the next covariance prediction.
  Vec3<T> cov_dtheta_body_rad = Vec3<T>::Zero(), cov_dv_body_mps = Vec3<T>::Zero();
};

/// The optional air-data states of InsFilter<T, N, kNumStatesAir> (docs/estimator.md, "Airspeed and wind"):
/// the horizontal wind w = (north, east) [m/s] the air mass moves with (towards, as a velocity) and the
/// pitot's scale k, with TAS_meas = k |v_ned - (w_n, w_e, 0)|. Defaults: PX4 EKF2's (EKF2_WIND_NSD,
/// EKF2_EAS_NOISE, EKF2_BETA_NOISE, EKF2_ARSP_THR). Kept out of InsParams like InsScaleParams (the 16-state
/// unit is unchanged).
template <typename T>
struct InsAirParams {
  T wind_psd_mps2_rt_hz = T(0.05);  // wind random walk, m/s^2/sqrt(Hz) (EKF2_WIND_NSD)
  T init_wind_std_mps = T(5);       // initial wind uncertainty per axis (no wind known: a 10 kt breeze)
  Vec3<T> init_wind_ned_mps = Vec3<T>::Zero();  // initial wind (z ignored)
  // GNSS lost (no fix fused for this long): the wind is held, its process noise is zero (dead reckoning on
  // airspeed and the held wind, as EKF3 and EKF2 do); it resumes with the next fused fix.
  T wind_hold_after_s = T(1);
  T tas_std_mps = T(1.4);       // default airspeed noise (a sample's own std when > 0) (EKF2_EAS_NOISE)
  T min_tas_mps = T(5);         // below this measured TAS (on the ground, taxiing) nothing is fused
  bool use_scale = false;       // learn the airspeed scale k (in-flight pitot calibration)
  T init_scale = T(1);          // k at the start (e.g. a stored ratio), and its fixed value without use_scale
  T init_scale_std = T(0.1);    // initial uncertainty of k (10 %)
  T scale_rw_rt_s = T(1e-4);    // random walk of k per sqrt(s) (0.6 % per sqrt(h))
  bool use_sideslip = false;    // fixed-wing: zero lateral airspeed in body axes with every airspeed sample
  T sideslip_std_rad = T(0.3);  // sideslip angle noise (EKF2_BETA_NOISE); the row's std is this times TAS
};

/// One true-airspeed sample (from math/air_data.hpp's ComputeAirData: TAS from impact pressure, static
/// pressure, temperature and humidity) at its time of validity.
template <typename T>
struct AirspeedSample {
  uint64_t t_us = 0;
  T tas_mps = T(0);      // measured true airspeed (the pitot's, k times the true one)
  T tas_std_mps = T(0);  // 1-sigma; <= 0: InsAirParams::tas_std_mps
};

/// Estimated wind and airspeed scale with their 1-sigma (InsFilter::AirOutput; zero without air states).
template <typename T>
struct InsAirOutput {
  T wind_n_mps = T(0), wind_e_mps = T(0);
  T wind_n_std_mps = T(0), wind_e_std_mps = T(0);
  T airspeed_scale = T(0), airspeed_scale_std = T(0);
  bool wind_held = false;         // GNSS lost: the wind is held (no process noise)
  uint32_t airspeed_invalid = 0;  // AddAirspeed samples refused as NaN, infinite or negative (never fused)
};

/// The air-data part of InsFilter's state: empty with 16 or 22 states.
template <typename T, bool kWithAir>
struct InsAirStore {};
template <typename T>
struct InsAirStore<T, true> {
  InsAirParams<T> air_params;
  Vec3<T> wind_ned_mps = Vec3<T>::Zero();  // z always 0
  T airspeed_k = T(1);
  uint32_t airspeed_invalid = 0;
  TimeRing<AirspeedSample<T>, kMeasBufferSize> air_buf;
};

/// The smoother tap of InsFilter (ins_smoother.hpp): a pointer in the double instantiations (host
/// post-processing), nothing in float ones (the unit's filter does not grow by a byte).
template <typename T, int S, bool kWithTap>
struct InsTapStore {};
template <typename T, int S>
struct InsTapStore<T, S, true> {
  SmootherTap<T, S>* smoother_tap = nullptr;
};

/// Converts datasheet figures: ARW deg/sqrt(h) -> rad/sqrt(s), VRW m/s/sqrt(h) -> m/s/sqrt(s), deg/h ->
/// rad/s, mGal -> m/s^2.
inline constexpr double ArwFromDegRtH(double deg_rt_h) { return deg_rt_h * kPi / 180.0 / 60.0; }
inline constexpr double VrwFromMpsRtH(double mps_rt_h) { return mps_rt_h / 60.0; }
inline constexpr double RadpsFromDegH(double deg_h) { return deg_h * kPi / 180.0 / 3600.0; }
inline constexpr double Mps2FromMgal(double mgal) { return mgal * 1e-5; }

/// One IMU interval: increments over (t_us - dt_s, t_us], body FRD.
template <typename T>
struct ImuSample {
  uint64_t t_us = 0;  // end of the interval
  Vec3<T> dtheta_body_rad = Vec3<T>::Zero();
  Vec3<T> dv_body_mps = Vec3<T>::Zero();
  T dt_s = T(0);  // interval the increments cover, (0, 1] s
};

/// GNSS fix at its time of validity (the antenna position). Velocity optional.
template <typename T>
struct GnssSample {
  uint64_t t_us = 0;                // time of validity (arrival time minus latency)
  double lat_rad = 0, lon_rad = 0;  // geodetic, double (see header comment)
  T h_m = T(0);                     // ellipsoidal height
  Vec3<T> pos_std_ned_m = Vec3<T>::Constant(T(5));
  bool has_vel = false;
  Vec3<T> vel_ned_mps = Vec3<T>::Zero();
  Vec3<T> vel_std_ned_mps = Vec3<T>::Constant(T(0.2));
};

/// One sample of the gyro-free accelerometer array (math/accel_array.hpp) at its time of validity, as an
/// aiding source for the gyro bias: the decoder's M = omega omega^T estimate
/// (AccelArrayMotion::omega_outer_radps2, its diagonal unclamped) and the 1-sigma of one entry of W = A P,
/// sigma_accel * sqrt((P^T P)_kk) (0.49 rad/s^2 for 5 mg per axis on the 100 mm cube, where P^T P = 100 I).
/// The filter uses the symmetric part Ws = M - trace(M) I, whose six entries are independent for such a
/// layout, against (omega_gyro - bias): no sign ambiguity, noise linear in the readings (docs/estimator.md).
template <typename T>
struct ArrayRateSample {
  uint64_t t_us = 0;
  Mat3<T> omega_outer_radps2 = Mat3<T>::Zero();
  T w_std_radps2 = T(0.49);
};

template <typename T>
struct MagSample {
  uint64_t t_us = 0;
  Vec3<T> mag_body_nt = Vec3<T>::Zero();  // calibrated flux density, body FRD [nT]
};

template <typename T>
struct BaroSample {
  uint64_t t_us = 0;
  T height_m = T(0);  // barometric height (any datum: the bias state absorbs the offset)
};

/// Per-measurement statistics: the last test ratio (NIS / gate, > 1 means rejected) and counters.
struct MeasStats {
  float test_ratio = 0.0f;
  uint32_t used = 0;
  uint32_t rejected = 0;
  uint32_t consecutive_rejected = 0;
  uint32_t resets = 0;
  // 16-bit and saturating at 65,535: the unit keeps two copies of the seven kinds' stats in its short RAM
  // (CCM).
  uint16_t too_late = 0;     // samples refused by Add* as kTooLate (never fused)
  uint16_t buffer_full = 0;  // Add* calls that returned kBufferFull (a pending sample was dropped)
  // Consistency monitor (ins_consistency.hpp): windowed NIS / dim (1: consistent), the windowed
  // innovation-based estimate of the noise scale, the noise scale in force (variance multiplier on the stated
  // noise) and the band verdict (MeasVerdict). (Few bytes: the unit holds these in its CCM twice, in the
  // filter and in NavState.)
  float nis_mean = 1.0f;
  float scale_est = 1.0f;
  float noise_scale = 1.0f;
  uint8_t verdict = 0;
  uint16_t high_run = 0;  // updates in a row judged high (saturating; in the struct's padding)
};

/// Adds one to a 16-bit counter, holding at its maximum.
inline void CountSaturating(uint16_t* c) {
  if (*c != UINT16_MAX) ++*c;
}

enum MeasKind : int {
  kMeasGnssPos = 0,
  kMeasGnssVel,
  kMeasMag,
  kMeasBaro,
  kMeasStill,
  kMeasNhc,
  kMeasArray,
  kMeasAirspeed,
  kMeasSideslip,
  kNumMeasKinds
};

/// What describes one measurement kind. The console's EKF, the navigation CSV and `tnav ins --json` loop
/// over kMeasKindTable, so a new kind is one MeasKind value and one row here.
struct MeasKindInfo {
  MeasKind kind;
  const char* name;      // the stem of its console words, CSV columns and JSON keys
  int dim;               // dimension of one update (its chi-square gate's degrees of freedom)
  uint32_t reject_flag;  // InsFlag set while its last update was rejected (0: none)
  bool queued;           // its samples wait in a delay ring: too_late and buffer_full can count
};

/// One row per MeasKind, in MeasKind order. A GNSS fix's too_late and buffer_full count under gnss_pos (one
/// queue holds the fix with its velocity); the still hint's two updates (zero velocity, zero rate) both
/// count under still; the NHC is applied by the filter itself (never queued).
inline constexpr MeasKindInfo kMeasKindTable[kNumMeasKinds] = {
    {kMeasGnssPos, "gnss_pos", 3, kFlagGnssPosRejected, true},
    {kMeasGnssVel, "gnss_vel", 3, kFlagGnssVelRejected, false},
    {kMeasMag, "mag", 1, kFlagMagRejected, true},
    {kMeasBaro, "baro", 1, kFlagBaroRejected, true},
    {kMeasStill, "still", 3, kFlagStillRejected, true},
    {kMeasNhc, "nhc", 2, kFlagNhcRejected, false},
    {kMeasArray, "array", 6, kFlagArrayRejected, true},
    {kMeasAirspeed, "airspeed", 1, kFlagAirspeedRejected, true},
    {kMeasSideslip, "sideslip", 1, kFlagSideslipRejected, false},  // with each airspeed sample (never queued)
};
constexpr bool MeasKindTableInOrder() {
  for (int k = 0; k < kNumMeasKinds; ++k) {
    if (kMeasKindTable[k].kind != static_cast<MeasKind>(k)) return false;
  }
  return true;
}
static_assert(MeasKindTableInOrder(), "kMeasKindTable: one row per MeasKind, in MeasKind order");

/// The estimate at the newest IMU time ("now").
template <typename T>
struct InsOutput {
  uint64_t t_us = 0;
  double lat_rad = 0, lon_rad = 0;
  T h_m = T(0);
  Vec3<T> vel_ned_mps = Vec3<T>::Zero();
  Quat<T> q_ned_from_body = Quat<T>::Identity();
  Euler<T> euler;
  Vec3<T> gyro_bias_radps = Vec3<T>::Zero();
  Vec3<T> accel_bias_mps2 = Vec3<T>::Zero();
  T baro_bias_m = T(0);
  Vec3<T> pos_std_ned_m = Vec3<T>::Zero();  // 1-sigma of the delayed filter state
  Vec3<T> vel_std_ned_mps = Vec3<T>::Zero();
  Vec3<T> att_std_rad = Vec3<T>::Zero();  // of phi (NED x, y, z: z is the yaw uncertainty)
  Vec3<T> gyro_bias_std_radps = Vec3<T>::Zero();
  Vec3<T> accel_bias_std_mps2 = Vec3<T>::Zero();
  T baro_bias_std_m = T(0);
  uint32_t flags = 0;  // InsFlag bits
};

/// N: capacity of the delay buffers in IMU samples (fusion_delay_s must fit: N * IMU interval).
/// S: number of error states, kNumStates (16) or kNumStatesScale (22: + gyro and accelerometer scale factors,
/// kGyroScale and kAccelScale; a compile-time choice, so the 16-state build has exactly its own cost and
/// size).
template <typename T, int N = kImuBufferSize, int S = kNumStates>
class InsFilter : private InsScaleStore<T, S == kNumStatesScale>,
                  private InsAirStore<T, S == kNumStatesAir>,
                  private InsTapStore<T, S, std::is_same<T, double>::value> {
  static_assert(S == kNumStates || S == kNumStatesScale || S == kNumStatesAir,
                "InsFilter: S is kNumStates, kNumStatesScale or kNumStatesAir");

 public:
  static constexpr bool kWithScale = S == kNumStatesScale;
  static constexpr bool kWithAir = S == kNumStatesAir;
  static constexpr bool kWithTap = std::is_same<T, double>::value;  // SetSmootherTap (double only)
  explicit InsFilter(const InsParams<T>& params = InsParams<T>{});
  /// With scale states: their parameters too (without, `scale` is ignored). The scale-only members are member
  /// templates: the 16-state instantiations do not contain them (the unit's image is unchanged by this
  /// option).
  template <bool W = kWithScale>
  InsFilter(const InsParams<T>& params, const InsScaleParams<T>& scale) : params_(params) {
    if constexpr (W) {
      this->scale_params = scale;
    } else {
      (void)scale;
    }
  }

  /// With air-data states: their parameters (member template: absent from the other instantiations).
  template <bool W = kWithAir, typename = std::enable_if_t<W>>
  InsFilter(const InsParams<T>& params, const InsAirParams<T>& air) : params_(params) {
    this->air_params = air;
  }
  /// With air-data states: replaces their parameters at run time (the unit's AIR FUSION setting). The air
  /// states start again from the new initial wind and scale with their initial uncertainty, decoupled from
  /// the others (their rows and columns of P cleared); the other states and their covariance are untouched.
  template <bool W = kWithAir, typename = std::enable_if_t<W>>
  void SetAirParams(const InsAirParams<T>& air);

  /// Starts from a known state (e.g. a reference): position of the IMU, NED velocity, attitude. Uses the
  /// params' initial uncertainties and biases. position_known false: `pos` is a placeholder (an attitude-only
  /// start: its latitude serves gravity and the Earth rate); the position is not valid, and the first GNSS
  /// fix is then taken as the position and velocity (no gate) while the attitude, the biases and their
  /// covariance are kept. Errors: kNonFinite, kOutOfRange (Strapdown::Init's ranges).
  InsStatus Initialize(uint64_t t_us, const Geodetic<double>& pos, const Vec3<T>& vel_ned_mps,
                       const Quat<T>& q_ned_from_body, bool position_known = true);

  /// Adds one IMU sample. Before initialisation it feeds the alignment (static levelling over align_time_s,
  /// heading from the magnetometer, else from the GNSS track once moving). Errors: kNonFinite, kOutOfRange
  /// (an increment beyond kMaxImuRate_radps or kMaxImuSpecificForce_mps2 times dt_s), kBadTime; on error
  /// nothing changes but imu_rejected(), which counts the kNonFinite and kOutOfRange samples.
  InsStatus AddImu(const ImuSample<T>& s);
  /// Queues a GNSS fix for fusion at its time of validity. Errors: kNonFinite, kOutOfRange (sigma <= 0 or
  /// latitude beyond 89.9 deg), kNotAligned, kTooLate (more than 0.2 s before the delayed filter's time:
  /// refused), kBufferFull (queued, the oldest pending fix was dropped); kTooLate and kBufferFull are counted
  /// in stats(kMeasGnssPos).too_late / buffer_full.
  InsStatus AddGnss(const GnssSample<T>& s);
  /// Queues a magnetometer sample (heading update) like AddGnss. Errors: kNonFinite, kOutOfRange (zero
  /// field), kNotAligned, kTooLate, kBufferFull (as AddGnss, counted in stats(kMeasMag)).
  InsStatus AddMag(const MagSample<T>& s);
  /// Queues a barometric height like AddGnss. Errors: kNonFinite, kNotAligned, kTooLate, kBufferFull (as
  /// AddGnss, counted in stats(kMeasBaro)).
  InsStatus AddBaro(const BaroSample<T>& s);
  /// The unit is known to be still at t_us (e.g. a detector or "parked" input): zero-velocity and
  /// zero-angular-rate updates at that time, gated like every other measurement. Errors: kNotAligned,
  /// kTooLate, kBufferFull (as AddGnss, counted in stats(kMeasStill)).
  InsStatus AddStill(uint64_t t_us);
  /// An accelerometer-array sample (see ArrayRateSample), paired with the raw gyro rate of the IMU interval
  /// covering its time of validity (add that IMU sample first: the pending delay buffer or the last filtered
  /// step). Every params.array_fuse_samples samples form a window that is fused, as one gated 6-dof update of
  /// the gyro bias, when the filter reaches the window's last sample (MeasKind kMeasArray, flag
  /// kFlagArrayRejected). Errors (nothing changes): kNotAligned, kNonFinite, kOutOfRange (w_std <= 0, an
  /// entry beyond 1e4 (rad/s)^2), kBadTime (after the newest IMU sample), kTooLate (before the last filtered
  /// IMU interval); kBufferFull: more than kMeasBufferSize closed windows wait, the oldest was dropped. Both
  /// are counted in stats(kMeasArray).too_late / buffer_full.
  InsStatus AddArrayRate(const ArrayRateSample<T>& s);
  /// Queues a true-airspeed sample like AddGnss (S = kNumStatesAir only), fused at its time of validity as
  /// TAS = k |v_ned - w| (MeasKind kMeasAirspeed) and, with InsAirParams::use_sideslip, zero lateral airspeed
  /// (kMeasSideslip); nothing below InsAirParams::min_tas_mps. Errors: kNonFinite or kOutOfRange (negative
  /// TAS or std): refused, nothing changes but AirOutput().airspeed_invalid; kNotAligned, kTooLate,
  /// kBufferFull (as AddGnss, counted in stats(kMeasAirspeed)).
  template <bool W = kWithAir, typename = std::enable_if_t<W>>
  InsStatus AddAirspeed(const AirspeedSample<T>& s);

  /// Magnetic reference for the heading update, e.g. from a field model at the current position (the unit
  /// evaluates WMM2025): declination [rad], expected strength [nT] (<= 0 keeps the learned one)
  /// and dip [rad]. Errors: kNonFinite (nothing changed).
  InsStatus SetMagReference(T declination_rad, T strength_nt, T dip_rad) {
    if (!std::isfinite(declination_rad) || !std::isfinite(strength_nt) || !std::isfinite(dip_rad)) {
      return InsStatus::kNonFinite;
    }
    params_.mag_declination_rad = declination_rad;
    if (strength_nt > T(0)) {
      params_.mag_ref_strength_nt = strength_nt;
      mag_ref_strength_nt_ = strength_nt;
    }
    mag_ref_dip_rad_ = dip_rad;
    mag_ref_dip_known_ = true;
    return InsStatus::kOk;
  }

  /// Attaches (or, with nullptr, detaches) a smoother tap: from then on every filter step that changed the
  /// state by a measurement, and the start (alignment or Initialize), hands a SmootherNode to tap->sink
  /// (ins_smoother.hpp). Attach before the first sample. Double instantiations only; the estimates are the
  /// same with and without a tap (it only copies and multiplies matrices beside the filter).
  template <bool W = kWithTap>
  void SetSmootherTap(SmootherTap<T, S>* tap) {
    static_assert(W, "SetSmootherTap: double instantiations only");
    this->smoother_tap = tap;
  }

  bool aligned() const { return aligned_; }
  /// The position came from a GNSS fix or from Initialize with position_known (not a placeholder).
  bool position_known() const { return pos_known_; }
  InsOutput<T> Output() const;
  /// Statistics of kind k (all zero for a kind this instantiation never fuses: airspeed, sideslip without S =
  /// kNumStatesAir).
  const MeasStats& stats(MeasKind k) const {
    static constexpr MeasStats kNone{};
    return k < kNumOwnKinds ? stats_[k] : kNone;
  }
  /// The estimated scale factors and their 1-sigma (all zero without scale states).
  template <bool W = kWithScale>
  InsScaleOutput<T> ScaleOutput() const {
    InsScaleOutput<T> o;
    if constexpr (W) {
      o.gyro_scale = this->scale_g;
      o.accel_scale = this->scale_a;
      for (int i = 0; i < 3; ++i) {
        o.gyro_scale_std(i) = std::sqrt(P_(kGyroScale + i, kGyroScale + i));
        o.accel_scale_std(i) = std::sqrt(P_(kAccelScale + i, kAccelScale + i));
      }
    }
    return o;
  }
  /// The estimated wind and airspeed scale (S = kNumStatesAir only).
  template <bool W = kWithAir, typename = std::enable_if_t<W>>
  InsAirOutput<T> AirOutput() const;
  const StateMat<T, S>& covariance() const { return P_; }
  /// flags_ with the consistency monitor's kFlagInconsistent and kFlagNoiseAdapted (from stats()).
  uint32_t flags() const {
    uint32_t f = flags_;
    for (const MeasStats& st : stats_) {
      if (st.verdict == kVerdictHigh) f |= kFlagInconsistent;
      if (st.noise_scale > 1.0f) f |= kFlagNoiseAdapted;
    }
    return f;
  }
  /// Bias components newly held at their plausible bound (InsParams::bias_hold_sigmas), counted.
  uint32_t bias_holds() const { return bias_holds_; }
  uint32_t covariance_resets() const { return cov_resets_; }
  /// Resets by the overconfidence rule (InsParams::common_cause_rejections, kFlagStateReset).
  uint32_t state_resets() const { return state_resets_; }
  /// An interval of `duration_s` whose specific force was wrong by up to `accel_err_mps2` per axis (a stuck
  /// accelerometer found only after it had been integrated): the velocity variance grows by (err dt)^2 and
  /// the position variance by (err dt^2 / 2)^2, so the next GNSS and baro updates are weighed against an
  /// honest uncertainty. kNotAligned before alignment, kOutOfRange for a negative or non-finite argument.
  InsStatus AddUnmodelledAccel(T accel_err_mps2, T duration_s);
  uint32_t imu_gaps() const { return imu_gaps_; }
  /// IMU samples AddImu refused as non-finite or implausible (kNonFinite, kOutOfRange).
  uint32_t imu_rejected() const { return imu_rejected_; }
  uint64_t filter_time_us() const { return filter_t_us_; }
  const InsParams<T>& params() const { return params_; }

 private:
  struct Row {  // one sparse measurement row: H, innovation, variance
    int n = 0;
    int idx[8] = {};
    T val[8] = {};
  };
  struct StillSample {
    uint64_t t_us = 0;
  };
  // Queues a delayed sample in its ring (the oldest pending one is dropped when full) and fuses it at once
  // when the filter has already reached its time of validity.
  // kTooLate and kBufferFull are counted in stats_[kind].
  template <typename Ring, typename Sample>
  InsStatus Queue(Ring* ring, const Sample& sample, MeasKind kind);
  void ResetCovariance();
  void FilterStep(const ImuSample<T>& s);
  void Predict(const Vec3<T>& dtheta, const Vec3<T>& dv, T dt, T extra_att_var, T extra_vel_var);
  void PredictCovariance(T dt, const Vec3<T>& f_ned, const Mat3<T>& c, T lat, T h, const Vec3<T>& v,
                         T extra_att_var, T extra_vel_var);
  // array_windows false: the closed array windows wait (FuseArrayInSlot).
  void FuseDue(uint64_t t_end_us, bool array_windows = true);
  // Spread (spread_gnss_update or spread_still_update): the first array window due by t_end_us, in a free
  // work slot (its 6-dof update is as heavy as a GNSS stage: docs/performance.md, "Array-rate aiding on the
  // unit").
  void FuseArrayInSlot(uint64_t t_end_us);
  // Gates and fuses an m-dimensional measurement (m <= 3) with diagonal noise r. Returns true if accepted.
  // Three rows that each measure one state of a 3-state block directly (H = I from `first`), with their
  // innovations and variances: the rows GNSS velocity, GNSS position (plus its lever-arm columns), zero
  // velocity and zero rate share.
  static void DirectRows3(int first, const Vec3<T>& nu, const Vec3<T>& var, Row* rows, T* innov, T* r);
  // no_gain_mask: bit i set = state i gets no gain from this update (a "consider" state of the Schmidt-Kalman
  // filter: its covariance with the others still follows the Joseph form, which holds for any gain).
  bool FuseVector(int m, const Row* rows, const T* innov, const T* r, T chi2_gate, MeasKind kind,
                  StateVec<T, S>* dx_out, uint32_t no_gain_mask = 0);
  void FuseScalarJoseph(const Row& row, T r, T innov_eff, StateVec<T, S>* dx, uint32_t no_gain_mask = 0);
  // The consistency monitor and noise adaptation of one update (ins_consistency.hpp).
  // z: the innovation over its stated sigma (m <= 3 components; null: no correlation tracked).
  void MonitorUpdate(MeasStats* st, int m, T nis, T gate, T innov_sq, T tr_hph, T tr_r,
                     const float* z = nullptr);
  // Holds bias estimates at their plausible bounds (InsParams::bias_hold_sigmas); after every injection.
  void HoldBiases();
  void Inject(const StateVec<T, S>& dx);
  // Scale-factor states: member templates called only under `if constexpr (kWithScale)`, so that the 16-state
  // instantiations contain none of them (ins_scale_states_impl.hpp).
  // The scale correction of bias-corrected increments (or rates), v / (1 + k) per axis, and its inverse (gap
  // bridging); without scale states the argument itself (a reference: the 16-state code is unchanged).
  // Which: 0 gyro, 1 accelerometer; Inverse: times (1 + k) (gap bridging) instead of divided by it.
  template <int Which, bool Inverse = false, bool W = kWithScale>
  std::conditional_t<W, Vec3<T>, const Vec3<T>&> Scaled(const Vec3<T>& v) const {
    if constexpr (W) {
      const Vec3<T> one_k = Vec3<T>::Ones() + (Which == 0 ? this->scale_g : this->scale_a);
      if constexpr (Inverse) {
        return v.cwiseProduct(one_k);
      } else {
        return v.cwiseQuotient(one_k);
      }
    } else {
      return v;
    }
  }
  template <bool W = kWithScale>
  void ResetScaleCovariance();
  template <bool W = kWithScale>
  void AccumulateScaleInputs(const Vec3<T>& rate_body, const Vec3<T>& f_body, T dt);
  template <bool W = kWithScale>
  void ApplyScaleF(const StateMat<T, S>& x, const Mat3<T>& c, T dt, StateMat<T, S>* fx) const;
  template <bool W = kWithScale>
  void AddScaleProcessNoise(T dt);
  template <bool W = kWithScale>
  void InjectScale(const StateVec<T, S>& dx);
  // Air-data states: member templates called only under `if constexpr (kWithAir)`
  // (ins_airspeed_fusion_impl.hpp).
  template <bool W = kWithAir>
  void ResetAirCovariance();
  template <bool W = kWithAir>
  void StartAir();
  template <bool W = kWithAir>
  void AddAirProcessNoise(T dt);
  template <bool W = kWithAir>
  void InjectAir(const StateVec<T, S>& dx);
  template <bool W = kWithAir>
  void FuseDueAir(uint64_t t_end_us);
  template <bool W = kWithAir>
  void FuseAirspeed(const AirspeedSample<T>& a);
  template <bool W = kWithAir>
  void FuseSideslip(T tas_mps);
  template <bool W = kWithAir>
  void FuseGatedScalar(const Row& row, T nu, T r, MeasKind kind);  // gate, inject, the kind's reject flag
  void HealthCheck(bool full);
  // Smoother tap (double only; no-ops otherwise): take P before the first change of this step's node, mark
  // a cut in the chain, add an injected correction, emit the node, accumulate phi by (I + F dt).
  // (ins_smoother_tap_impl.hpp)
  inline void TapOpen();
  inline void TapCut();
  inline void TapEmit(uint64_t t_us);
  template <bool W = kWithTap>
  void TapEmitNode(uint64_t t_us);  // never instantiated in float (the unit's image is unchanged)
  bool RecoverAfterRejections(int first, const Vec3<T>& nu, const T* r, T tol, Vec3<T>* last_nu,
                              MeasStats* st);
  // The overconfidence rule (ins_recovery_impl.hpp): true while the other source of the pair (GNSS
  // position, barometer) is in a run of at least `count` rejections, its last one within 2 s of t_us.
  bool RejectingToo(MeasKind other, uint64_t t_us, uint32_t count) const;
  // Notes a rejected GNSS position (nu) or baro (nu in z) innovation for the run's drift rate.
  void NoteRejection(MeasKind kind, uint64_t t_us, const Vec3<T>& nu);
  // Position to the fix (innovation nu, variance r), velocity variance inflated; counted.
  void ResetOverconfident(uint64_t t_us, const Vec3<T>& nu, const T* r);
  // The last GNSS height (within 2 s of t_us) against a rejected barometer innovation nu: +1 it agrees with
  // the barometer (its innovation closer to nu than to 0: the state moved), -1 with the state (the datum
  // moved), 0 no recent GNSS height.
  int GnssHeightVote(uint64_t t_us, T nu) const;
  // Height to the barometer (innovation nu), vertical velocity variance inflated; counted.
  void ResetHeightToBaro(T nu);
  // The velocity variance of axis i raised to recover_vel_std_mps^2 + drift^2 (no correlations after).
  T RecoveredVelVar(int i, T drift_mps) const;
  void CountStateReset();
  // The 3-state block at `first` set to `var` with no correlations (after a reset of those states).
  void ResetBlock3(int first, const T* var);
  // No position yet (an attitude-only start): the fix is taken as the position (and its velocity).
  void TakeFirstFix(const GnssSample<T>& g);
  void FuseGnss(const GnssSample<T>& g);
  void FuseGnssVel(const GnssSample<T>& g, const Vec3<T>& nu);
  void FuseGnssPos(const GnssSample<T>& g, T elapsed_s);
  Vec3<T> GnssVelInnovation(const GnssSample<T>& g) const;
  void RunGnssStage();
  bool SlotAvailable() const { return slot_free_ && !(params_.cov_predict_every > 1 && cov_count_ == 0); }
  void FuseMag(const MagSample<T>& m);
  void FuseBaro(const BaroSample<T>& b);
  void FuseStill();
  void RunStillStage();
  bool FuseZeroVelocity(const Vec3<T>& v_ned_mps);  // true: accepted
  void FuseZeroRate(const Vec3<T>& rate_body_radps);
  void FuseNhc();
  struct ArrayWindow {  // sums over one window of array samples (all independent of the bias estimate)
    Vec3<T> g_sum = Vec3<T>::Zero();   // raw gyro rate g
    Mat3<T> gg_sum = Mat3<T>::Zero();  // g g^T
    Mat3<T> ws_sum = Mat3<T>::Zero();  // measured symmetric part Ws
    T var_sum = T(0);                  // W entry variance
    T dt_sum = T(0);                   // IMU intervals (gyro white-noise variance)
    int n = 0;
    uint64_t t_first_us = 0, t_last_us = 0;
  };
  void FuseArrayWindow(const ArrayWindow& w);
  void TryAlign(const ImuSample<T>& s);
  void FinishAlign(const Quat<T>& q, T tilt_std, T yaw_std);
  // The output predictor's glue: advance it by an IMU sample, pull it onto the filter (SyncStep: at once or
  // in a work slot).
  void UpdateOutput(const ImuSample<T>& s);
  void SyncOutputToFilter(bool correct = true);
  void SyncStep(bool spread);

  InsParams<T> params_;
  Strapdown<T> nav_;                 // the delayed filter's nominal state
  OutputPredictor<T, N> predictor_;  // the output at "now" (output_predictor.hpp)
  Vec3<T> gyro_bias_radps_ = Vec3<T>::Zero(), accel_bias_mps2_ = Vec3<T>::Zero();
  T baro_bias_m_ = T(0);
  T baro_ref_m_ = T(0);  // the barometer bias's reference (first sample or re-reference) and its time
  uint64_t baro_ref_t_us_ = 0;
  uint8_t bias_held_ = 0;  // bit i: bias state kGyroBias + i is held at its bound
  bool in_hold_ = false;   // HoldBiases is injecting its own projection
  uint32_t bias_holds_ = 0;
  StateMat<T, S> P_ = StateMat<T, S>::Zero();
  bool aligned_ = false;
  bool pos_known_ = false;
  bool baro_init_ = false;
  uint32_t flags_ = 0;
  uint32_t cov_resets_ = 0;
  uint32_t state_resets_ = 0;
  uint32_t imu_gaps_ = 0;
  uint32_t imu_rejected_ = 0;
  uint32_t predict_count_ = 0;
  uint64_t filter_t_us_ = 0;    // time of the delayed filter state
  uint64_t last_imu_t_us_ = 0;  // newest IMU sample
  bool have_imu_ = false;
  bool sync_pending_ = false;  // the filter state changed by more than the common IMU integration
  int cov_count_ = 0;          // steps accumulated for the next covariance prediction
  T cov_dt_s_ = T(0), cov_extra_att_var_rad2_ = T(0), cov_extra_vel_var_m2ps2_ = T(0);
  Vec3<T> cov_f_dt_ned_mps_ = Vec3<T>::Zero();
  uint64_t last_gnss_fused_us_ = 0;
  Vec3<T> last_rate_radps_ = Vec3<T>::Zero();  // of the last filtered IMU step (ZARU, gaps)
  Vec3<T> last_accel_mps2_ = Vec3<T>::Zero();
  Vec3<T> last_f_ned_mps2_ = Vec3<T>::Zero();
  Vec3<T> last_gyro_radps_ = Vec3<T>::Zero();  // raw gyro rate (bias not removed) of the last step
  T last_dt_s_ = T(0.005);
  // Recovery rule state.
  Vec3<T> rej_pos_innov_ned_m_ = Vec3<T>::Zero();
  Vec3<T> rej_vel_innov_ned_mps_ = Vec3<T>::Zero();
  T rej_yaw_innov_rad_ = T(0);
  struct RejectionRun {  // the current run of rejections of GNSS position or baro (overconfidence rule)
    uint64_t first_us = 0, last_us = 0;
    Vec3<T> first_nu = Vec3<T>::Zero(), last_nu = Vec3<T>::Zero();
  };
  RejectionRun run_gnss_, run_baro_;
  T gnss_up_nu_m_ = T(0);       // the last GNSS height innovation (up)
  uint64_t gnss_up_nu_us_ = 0;  // its fix
  T yaw_innov_lp_ = T(0);       // low-pass of the normalised heading innovation (bias monitor)
  // Alignment accumulators.
  Vec3<T> align_f_sum_body_mps2_ = Vec3<T>::Zero();
  Vec3<T> align_w_sum_body_radps_ = Vec3<T>::Zero();
  T align_time_s_ = T(0);
  T align_f2_sum_m2ps4_ = T(0);
  bool have_mag_ = false;
  Vec3<T> last_mag_body_nt_ = Vec3<T>::Zero();
  bool have_gnss_ = false;
  GnssSample<T> last_gnss_;
  T mag_ref_strength_nt_ = T(0);
  T mag_ref_dip_rad_ = T(0);
  bool mag_ref_dip_known_ = false;
  // Delay buffers (one ring template for every delayed source, oldest first).
  TimeRing<ImuSample<T>, N> imu_buf_;                  // IMU samples not yet filtered (the fusion delay)
  TimeRing<GnssSample<T>, kMeasBufferSize> gnss_buf_;  // pending samples, each fused at its time of validity
  TimeRing<MagSample<T>, kMeasBufferSize> mag_buf_;
  TimeRing<BaroSample<T>, kMeasBufferSize> baro_buf_;
  TimeRing<StillSample, kMeasBufferSize> still_buf_;
  ArrayWindow arr_acc_;                               // the window being filled
  TimeRing<ArrayWindow, kMeasBufferSize> arr_ready_;  // closed windows waiting for the filter to reach them
  // The kinds this instantiation can fuse have statistics (the unit's 16-state filter holds none for the air
  // data).
  static constexpr int kNumOwnKinds = kWithAir ? kNumMeasKinds : kMeasAirspeed;
  MeasStats stats_[kNumOwnKinds];
  InnovCorrelation innov_corr_[kNumOwnKinds];  // the consistency monitor's lag-one correlation per kind
  // Spread GNSS fix (params_.spread_gnss_update): 0 none, 1 velocity then position pending, 2 position
  // pending.
  int gnss_stage_ = 0;
  struct StagedGnss {  // what the two stages use of the fix (the RAM is short on the board: CCM)
    uint64_t t_us = 0;
    double lat_rad = 0, lon_rad = 0;
    T h_m = T(0);
    Vec3<T> pos_std_ned_m = Vec3<T>::Zero();
    Vec3<T> vel_std_ned_mps = Vec3<T>::Zero();
  };
  StagedGnss gnss_stage_fix_;
  GnssSample<T> StagedFix() const {
    GnssSample<T> g;
    g.t_us = gnss_stage_fix_.t_us;
    g.lat_rad = gnss_stage_fix_.lat_rad;
    g.lon_rad = gnss_stage_fix_.lon_rad;
    g.h_m = gnss_stage_fix_.h_m;
    g.pos_std_ned_m = gnss_stage_fix_.pos_std_ned_m;
    g.vel_std_ned_mps = gnss_stage_fix_.vel_std_ned_mps;
    return g;
  }
  Vec3<T> gnss_stage_vel_nu_ned_mps_ = Vec3<T>::Zero();  // velocity innovation when the fix was due
  Vec3<T> gnss_stage_dv_ned_mps_ = Vec3<T>::Zero();      // velocity injected by other updates since then
  bool slot_free_ = true;                                // the work slot of the current AddImu call is unused
  bool step_fused_ = false;                              // the current filter step injected an update
  // Spread still hint (params_.spread_still_update): 0 none, 1 zero velocity pending, 2 zero rate pending;
  // the velocity at the hint's step (plus what was injected since) and that step's raw gyro rate.
  uint8_t still_stage_ = 0;
  Vec3<T> still_stage_vel_ned_mps_ = Vec3<T>::Zero();
  Vec3<T> still_stage_gyro_radps_ = Vec3<T>::Zero();
};

extern template class InsFilter<float>;
extern template class InsFilter<double>;
extern template class InsFilter<float, 64>;
extern template class InsFilter<float, 1>;
extern template class InsFilter<double, kImuBufferSize, kNumStatesScale>;  // tnav ins --scale-factors, tests
extern template class InsFilter<float, kImuBufferSize, kNumStatesScale>;
extern template class InsFilter<double, kImuBufferSize, kNumStatesAir>;  // tnav ins --airspeed, tests

}  // namespace tn::math::ins
