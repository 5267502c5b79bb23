// tnav ins, running: the engine loop. It reads the inputs (tnav_ins_io.hpp: text sets; tnav_ins_tnr.hpp: a
// unit's recording), hands every IMU sample to the filter (math/ins/ins_filter.hpp) and the still detector,
// every auxiliary sample valid up to that IMU time to the filter, and each row to the outputs
// (tnav_ins_write.hpp). Included once, by tnav_ins.cpp (the engine is a template on precision and states).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/unit_ins_params.hpp"
#include "host_sim/tools/tnav_ins_flight.hpp"
#include "host_sim/tools/tnav_ins_input.hpp"
#include "host_sim/tools/tnav_ins_io.hpp"
#include "host_sim/tools/tnav_ins_smooth.hpp"
#include "host_sim/tools/tnav_ins_tnr.hpp"
#include "host_sim/tools/tnav_ins_write.hpp"
#include "math/air_data.hpp"
#include "math/atmosphere.hpp"
#include "math/compass.hpp"
#include "math/geodesy.hpp"
#include "math/ins/front_end.hpp"
#include "math/ins/ins_filter.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace tn::host::tools::ins_io {

namespace ins = tn::math::ins;
using tn::math::kRadPerDeg;
using tn::math::kStandardGravity_mps2;
inline constexpr double kNtPerUt = 1e3;  // a text set's magnetometer column is in uT, the filter takes nT

// The filter's time of a sample: microseconds after t0, plus 1 s (the filter's time starts above zero).
inline uint64_t Us(double t_s, double t0_s) {
  return static_cast<uint64_t>(std::llround((t_s - t0_s) * 1e6)) + 1000000u;
}

// The still hint of the text sets: math/ins/front_end.hpp's windowed StillDetector, in double.
using StillParams = ins::StillDetectorParams<double>;
using StillDetector = ins::StillDetector<double>;

// ------------------------------------------------------------------------------------------------ IMU rate
// The IMU interval of a text set. Taken from the data by default: the shortest of the first kLearn intervals
// (a 10 Hz file whose times are rounded to the microsecond has intervals of 0.099999 and 0.100001 s), and an
// interval beyond kGapFactor of it is a gap (the filter bridges it). With --imu-rate-hz the nominal interval
// is 1/rate and a gap is beyond 1.5 of it; when most of the first kLearn intervals disagree with that rate
// (half of them or more beyond 1.5/rate or below 0.5/rate), the rate is wrong for the data: an error, not
// silent gaps.
class ImuRate {
 public:
  static constexpr int kLearn = 20;
  static constexpr double kGapFactor = 2.5;
  explicit ImuRate(double rate_hz) : rate_hz_(rate_hz) {}
  /// One interval (s) between consecutive rows; an error text when --imu-rate-hz does not fit the data.
  std::string Add(double dt_s) {
    if (n_ >= kLearn) return std::string();
    ++n_;
    min_s_ = std::min(min_s_, dt_s);
    if (rate_hz_ > 0 && (dt_s > 1.5 / rate_hz_ || dt_s < 0.5 / rate_hz_)) ++off_;
    if (rate_hz_ > 0 && n_ == kLearn && 2 * off_ >= kLearn) {
      char b[220];
      std::snprintf(
          b, sizeof b,
          "--imu-rate-hz %g does not match the data: %d of its first %d intervals are outside 0.5..1.5 x "
          "1/%g s (shortest %.6f s, about %.0f Hz); leave --imu-rate-hz out to take the rate from the data",
          rate_hz_, off_, kLearn, rate_hz_, min_s_, 1.0 / min_s_);
      return b;
    }
    return std::string();
  }
  /// The nominal interval (s): 1/rate, or the data's shortest interval so far (5 ms before the first).
  double nominal_s() const { return rate_hz_ > 0 ? 1.0 / rate_hz_ : (n_ > 0 ? min_s_ : 0.005); }
  bool Gap(double dt_s) const { return dt_s > (rate_hz_ > 0 ? 1.5 : kGapFactor) * nominal_s(); }

 private:
  double rate_hz_;
  double min_s_ = 1e300;
  int n_ = 0, off_ = 0;
};

// ------------------------------------------------------------------------------------------------ run
struct RunConfig {
  Options opts;
  bool json = false;
  bool flu = false;
  double rate_hz = 0;
  double start_s = -1e300, end_s = 1e300;
  bool have_init = false;
  double init_lla[3] = {}, init_vel[3] = {}, init_att[3] = {};
  Outages outages;
  bool tnr = false;   // --imu is a tetranav recording
  bool unit = false;  // --params unit: the unit's estimator (float, UnitInsParams, its front end; .tnr only)
  bool array_aiding = false;  // --params unit: ARRAY AIDING (--array-aiding on|off; the unit's default off)
  StillParams still;
  // Flights (tnav_ins_flight.hpp): the field model of a text set's magnetometer, the GNSS latency applied,
  // and the latency scan (the pre-pass of --gnss-latency-s auto, which writes no outputs).
  MagReference mag_ref;
  GnssLatency latency;
  LatencyScan* scan = nullptr;
  bool scan_only = false;
};

// The fusion delay beyond the GNSS latency: a fix is read at the first IMU sample after its stamp, up to one
// IMU interval later (20 ms at 50 Hz).
inline constexpr double kLatencyMargin_s = 0.02;

// `--bias-hold on`: the bound of the plausible-bias hold in sigmas (docs/estimator.md "Plausible biases").
inline constexpr double kBiasHoldOnSigmas = 5.0;

// --adapt-noise on|off (the consistency monitor's noise adaptation), --noise-scale-max X and --adapt-after N
// (its bound and persistence) and --bias-hold off|on|K (the plausible-bias hold, K sigmas; on =
// kBiasHoldOnSigmas). Given flags win over the parameter set's default.
template <typename T>
bool FillConsistencyParams(const Options& o, ins::InsParams<T>* p, std::string* err) {
  if (auto it = o.find("adapt-noise"); it != o.end()) {
    if (it->second != "on" && it->second != "off") {
      *err = "--adapt-noise must be on or off, not '" + it->second + "'";
      return false;
    }
    p->adapt_noise = it->second == "on";
  }
  if (auto it = o.find("bias-hold"); it != o.end()) {
    double k = 0;
    if (it->second == "on") {
      k = kBiasHoldOnSigmas;
    } else if (it->second != "off" && (!ParseDouble(it->second, &k) || !(k > 0) || k > 1000)) {
      *err = "--bias-hold must be off, on or a bound in sigmas in (0, 1000], not '" + it->second + "'";
      return false;
    }
    p->bias_hold_sigmas = static_cast<T>(k);
  }
  double v = 0;
  if (auto it = o.find("noise-scale-max"); it != o.end()) {
    if (!ParseDouble(it->second, &v) || !(v >= 1) || v > 1e6) {
      *err = "--noise-scale-max needs a bound in [1, 1e6], not '" + it->second + "'";
      return false;
    }
    p->noise_scale_max = static_cast<T>(v);
  }
  if (auto it = o.find("adapt-after"); it != o.end()) {
    if (!ParseDouble(it->second, &v) || !(v >= 1) || v > 1e6 || v != std::floor(v)) {
      *err = "--adapt-after needs a whole number of updates in [1, 1e6], not '" + it->second + "'";
      return false;
    }
    p->adapt_after = static_cast<int>(v);
  }
  return true;
}

template <typename T>
bool FillParams(const Options& o, ins::InsParams<T>* p, std::string* err) {
  double v3[3];
  auto get3 = [&](const char* k, bool scalar_ok) -> int {
    auto it = o.find(k);
    if (it == o.end()) return 0;
    if (!ParseList(it->second, 3, v3, scalar_ok)) {
      *err = std::string("--") + k + " needs " + (scalar_ok ? "1 or " : "") + "3 comma-separated numbers";
      return -1;
    }
    return 1;
  };
  auto max3 = [&] { return std::max(v3[0], std::max(v3[1], v3[2])); };
  int r;
  if ((r = get3("arw-deg-rt-h", true)) < 0) return false;
  if (r) p->arw_rad_rt_s = static_cast<T>(ins::ArwFromDegRtH(max3()));
  if ((r = get3("vrw-mps-rt-h", true)) < 0) return false;
  if (r) p->vrw_mps_rt_s = static_cast<T>(ins::VrwFromMpsRtH(max3()));
  if ((r = get3("gyro-bias-std-deg-h", true)) < 0) return false;
  if (r) p->gyro_bias_std_radps = static_cast<T>(ins::RadpsFromDegH(max3()));
  if ((r = get3("accel-bias-std-mgal", true)) < 0) return false;
  if (r) p->accel_bias_std_mps2 = static_cast<T>(ins::Mps2FromMgal(max3()));
  if ((r = get3("bias-corr-time-s", true)) < 0) return false;
  if (r) p->gyro_bias_tau_s = p->accel_bias_tau_s = static_cast<T>(max3());
  if ((r = get3("gyro-bias-init-deg-h", false)) < 0) return false;
  if (r)
    p->init_gyro_bias_radps =
        tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>() * static_cast<T>(ins::RadpsFromDegH(1.0));
  if ((r = get3("gyro-bias-init-std-deg-h", true)) < 0) return false;
  if (r) p->init_gyro_bias_std_radps = static_cast<T>(ins::RadpsFromDegH(max3()));
  if ((r = get3("accel-bias-init-mps2", false)) < 0) return false;
  if (r) p->init_accel_bias_mps2 = tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>();
  if ((r = get3("accel-bias-init-std-mgal", true)) < 0) return false;
  if (r) p->init_accel_bias_std_mps2 = static_cast<T>(ins::Mps2FromMgal(max3()));
  if ((r = get3("lever-arm-m", false)) < 0) return false;
  if (r) p->lever_arm_body_m = tn::math::Vec3<double>(v3[0], v3[1], v3[2]).cast<T>();
  if (o.count("nhc")) p->use_nhc = true;
  if (!FillConsistencyParams(o, p, err)) return false;
  if (!(p->arw_rad_rt_s > T(0)) || !(p->vrw_mps_rt_s > T(0)) || !(p->gyro_bias_std_radps > T(0)) ||
      !(p->accel_bias_std_mps2 > T(0)) || !(p->init_gyro_bias_std_radps > T(0)) ||
      !(p->init_accel_bias_std_mps2 > T(0))) {
    *err = "noise figures must be > 0";
    return false;
  }
  return true;
}

// --scale-factors: the scale states' prior (random constants: tnav ins has no datasheet figure for their
// instability; a run of minutes cannot tell a slow drift from a constant).
template <typename T>
bool FillScaleParams(const Options& o, ins::InsScaleParams<T>* p, std::string* err) {
  p->gyro_scale_std = T(0);
  p->accel_scale_std = T(0);
  const char* keys[2] = {"gyro-scale-init-std-ppm", "accel-scale-init-std-ppm"};
  T* dst[2] = {&p->init_gyro_scale_std, &p->init_accel_scale_std};
  for (int k = 0; k < 2; ++k) {
    auto it = o.find(keys[k]);
    if (it == o.end()) continue;
    double v;
    if (!ParseDouble(it->second, &v) || !(v > 0) || v > 1e5) {
      *err = std::string("--") + keys[k] + " needs a 1-sigma in (0, 100000] ppm";
      return false;
    }
    *dst[k] = static_cast<T>(v * 1e-6);
  }
  return true;
}

// --airspeed: the true airspeed of one airspeed.txt row through the air-data library (math/air_data.hpp). The
// logged IAS is taken as CAS (the autopilot's airspeed with its stored pitot ratio; no position-error table),
// the static pressure and temperature are the standard atmosphere's at the barometric height (nothing better
// is in the text set). *tas_mps = -1: below the air-data computer's minimum impact pressure (not fused).
// Returns "" or why the row is refused.
template <typename T>
std::string TasFromIas(double ias_mps, double baro_h_m, T* tas_mps) {
  namespace air = tn::math::air;
  if (!(ias_mps >= 0.0) || ias_mps > 300.0) return "airspeed IAS outside [0, 300] m/s";
  const auto atm = tn::math::atmosphere::StandardAtmosphere<double>(baro_h_m);
  if (!atm.ok())
    return "barometric height outside the standard atmosphere for the airspeed's static pressure";
  air::AirDataInput<double> in{};
  in.static_Pa = atm.value().pressure_Pa;
  in.diff_Pa = air::QcFromCas_Pa<double>(ias_mps);
  in.temperature_K = atm.value().temperature_K;
  const auto out = air::ComputeAirData<double>(in, air::AirDataParams<double>{});
  if (!out.ok()) return std::string("airspeed row: ") + air::AirDataErrorMessage(out.error());
  *tas_mps = out.value().airspeed_valid ? static_cast<T>(out.value().tas_mps) : T(-1);
  return "";
}

/// One run of `tnav ins`: the filter, the still detector, the counters and the outputs.
template <typename T, int S = ins::kNumStates, int N = ins::kImuBufferSize>
class InsEngine {
 public:
  static constexpr bool kScale = S == ins::kNumStatesScale;
  static constexpr bool kAir = S == ins::kNumStatesAir;  // wind and airspeed scale states
  /// The wind and scale outputs (.nav.err columns, JSON "air"): with --airspeed. The unit's build (--params
  /// unit) has the air states always, as NavSystem's filter does, and outputs them only when it fuses one.
  bool AirOutputs() const { return kAir && cfg_.opts.count("airspeed") != 0; }
  using Filter = ins::InsFilter<T, N, S>;

  explicit InsEngine(const RunConfig& cfg)
      : cfg_(cfg),
        still_(cfg.still),
        pos_fixed_(cfg.have_init),
        unit_fe_(UnitFrontEndFor()),
        aligner_(unit_fe_),
        still_gate_(unit_fe_),
        mag_gate_(unit_fe_) {}

  /// The whole run: exit status 0, 1 (bad input, failed write) or 2 (bad arguments); errors on stderr.
  int Run();

 private:
  int Fail(const std::string& m) {
    std::fprintf(stderr, "tnav ins: error: %s\n", m.c_str());
    return 1;
  }
  // The unit's front-end set as NavSystem fills it (NavParams' values); in float, the unit's precision.
  static ins::FrontEndParams<T> UnitFrontEndFor() {
    if constexpr (std::is_same<T, float>::value) {
      return tn::app::nav::UnitFrontEnd(tn::app::nav::NavParams{});
    } else {
      return ins::UnitFrontEndParams<T>();
    }
  }
  // A recording's fix as the filter's sample, at t_us.
  static ins::GnssSample<T> GnssFromEvent(const tn::host::TnrEvent& ev, uint64_t t_us) {
    ins::GnssSample<T> g;
    g.t_us = t_us;
    g.lat_rad = ev.lat_deg * kRadPerDeg;
    g.lon_rad = ev.lon_deg * kRadPerDeg;
    g.h_m = static_cast<T>(ev.h_m);
    g.pos_std_ned_m = tn::math::Vec3<double>(ev.pos_std_m[0], ev.pos_std_m[1], ev.pos_std_m[2]).cast<T>();
    g.has_vel = ev.has_vel;
    g.vel_ned_mps = tn::math::Vec3<double>(ev.vel_ned_mps[0], ev.vel_ned_mps[1], ev.vel_ned_mps[2]).cast<T>();
    g.vel_std_ned_mps =
        tn::math::Vec3<double>(ev.vel_std_mps[0], ev.vel_std_mps[1], ev.vel_std_mps[2]).cast<T>();
    return g;
  }
  int Setup();
  int OpenAux();
  std::string ProcessImu(double t, tn::math::Vec3<double> dth, tn::math::Vec3<double> dv, double dt,
                         double progress);
  void FillRow(InsRow* r, double t);
  // One barometric height to the filter, counted as fed (the filter counts what it refuses).
  void FeedBaro(uint64_t t_us, T height_m) {
    ins::BaroSample<T> b;
    b.t_us = t_us;
    b.height_m = height_m;
    (void)filter_->AddBaro(b);
    ++baro_fed_;
  }
  std::string FeedAux(double t);
  int RunText();
  int RunTnr();
  std::string TnrImu(const tn::host::TnrEvent& ev, double t);
  std::string UnitImu(const tn::host::TnrEvent& ev);
  void UnitGnss(const tn::host::TnrEvent& ev);
  void UnitArrayRate(const tn::host::TnrEvent& ev);
  void UnitMag(const tn::host::TnrEvent& ev);
  bool TextMagAccepted(const ins::MagSample<T>& m);
  void UnitBaro(const tn::host::TnrEvent& ev);
  int Finish();
  void PrintJson(double cpu_s, double wall_s);

  const RunConfig& cfg_;
  ins::InsParams<T> params_;
  ins::InsScaleParams<T> scale_params_;
  ins::InsAirParams<T> air_params_;
  TableReader imu_;
  tn::host::TnrInsSource tnr_;
  std::unique_ptr<Filter> filter_;
  AuxStream gnss_, mag_, baro_, airspeed_;
  InsOutputFiles out_;
  ImuRate rate_{cfg_.rate_hz};
  InsSmoothing<S> smoothing_;
  StillDetector still_;
  bool smooth_ = false, tty_ = false, pos_source_ = false;
  double t0_s_ = 0;
  bool inited_ = false, overlap_ = false, pos_fixed_ = false;
  long samples_ = 0, written_ = 0;
  uint32_t gnss_fed_ = 0, gnss_dropped_outage_ = 0, mag_fed_ = 0, baro_fed_ = 0, still_fed_ = 0;
  uint32_t airspeed_fed_ = 0, airspeed_skipped_ = 0;
  double last_baro_h_m_ = 0.0;  // --airspeed: the static pressure's height (sea level until a baro row)
  int last_pct_ = -1;
  // A recording on the consumer path: the last IMU time and regular interval (TnrImu).
  bool tnr_have_imu_ = false;
  double tnr_t_prev_imu_s_ = 0.0, tnr_last_regular_dt_s_ = 0.005;
  // --params unit: NavSystem's glue around the same front end (math/ins/front_end.hpp).
  ins::FrontEndParams<T> unit_fe_;
  ins::StaticAligner<T> aligner_;
  ins::StillGate<T> still_gate_;
  ins::MagGate<T> mag_gate_;
  bool have_gps_pos_ = false, have_unit_imu_ = false;
  int array_decimation_ = 0;  // NavSystem::FeedArrayRate's count
  double gps_lat_deg_ = 0, gps_lon_deg_ = 0;
  T gps_h_m_ = 0, gps_speed_mps_ = 0;
  uint64_t gps_arrival_us_ = 0, last_unit_imu_us_ = 0, last_baro_us_ = 0;
  tn::math::Vec3<T> last_f_ = tn::math::Vec3<T>(T(0), T(0), -static_cast<T>(kStandardGravity_mps2));
  // Text sets with a field model (cfg_.mag_ref): the consumer front end's MagGate behind the unit's field
  // test.
  ins::FrontEndParams<T> text_fe_ = ins::ConsumerMemsFrontEndParams<T>();
  ins::MagGate<T> text_mag_gate_{text_fe_};
  bool mag_ref_set_ = false;
};

// The parameters from the options, the IMU input, the filter, the auxiliary inputs and the outputs.
template <typename T, int S, int N>
int InsEngine<T, S, N>::Setup() {
  const Options& o = cfg_.opts;
  std::string err;
  if (cfg_.unit) params_ = tn::app::nav::UnitInsParams<T>();  // the unit's tuning; flags given still win
  if (!FillParams<T>(o, &params_, &err)) return ArgError(err);
  if (!FillScaleParams<T>(o, &scale_params_, &err)) return ArgError(err);
  // A late GNSS stamp: the filter runs that far behind now and fuses each fix at its time of validity.
  if (cfg_.latency.applied_s > 0) {
    params_.fusion_delay_s =
        std::max(params_.fusion_delay_s, static_cast<T>(cfg_.latency.applied_s + kLatencyMargin_s));
  }
  // A text set's magnetometer reads magnetic north: the field model's declination at the first fix.
  if (!cfg_.tnr && (cfg_.mag_ref.ok || cfg_.mag_ref.declination_given))
    params_.mag_declination_rad = static_cast<T>(cfg_.mag_ref.decl_rad);
  if (o.count("mag-heading-std-deg")) {
    double v = 0;
    if (!ParseDouble(o.at("mag-heading-std-deg"), &v) || !(v > 0) || v > 90)
      return ArgError("--mag-heading-std-deg needs a 1-sigma in (0, 90] deg");
    params_.mag_heading_std_rad = static_cast<T>(v * kRadPerDeg);
  }
  if (cfg_.have_init) {
    // A reference start: the initial state is known to about its rounding.
    params_.init_pos_std_m = T(0.1);
    params_.init_vel_std_mps = T(0.05);
    params_.init_tilt_std_rad = static_cast<T>(0.5 * kRadPerDeg);
    params_.init_yaw_std_rad = static_cast<T>(1.0 * kRadPerDeg);
  }
  if (cfg_.tnr) {
    std::string terr;
    tnr_.SetUnitMode(cfg_.unit);
    if (!tnr_.Open(o.at("imu"), terr)) return Fail(terr);
    // The recording's own magnetometer reads magnetic north: the WMM2025 declination at its first fix.
    if (tnr_.has_declination()) params_.mag_declination_rad = static_cast<T>(tnr_.declination_rad());
  } else if (std::string ierr; !imu_.Open(o.at("imu"), "IMU", &ierr)) {
    return Fail(ierr);
  }
  air_params_.use_scale = o.count("airspeed-scale-state") != 0;
  air_params_.use_sideslip = o.count("sideslip") != 0;
  if constexpr (kAir) {
    filter_.reset(new Filter(params_, air_params_));
  } else {
    filter_.reset(new Filter(params_, scale_params_));
  }
  if (const int rc = OpenAux(); rc != 0) return rc;
  if (std::string oerr; !cfg_.scan_only && !out_.Open(o.at("out"), kScale, AirOutputs(), &oerr)) {
    return Fail(oerr);  // a place that cannot be written, as a failed write (README's exit codes)
  }
  tty_ = isatty(2) != 0 && !cfg_.json && !cfg_.scan_only;
  pos_source_ = gnss_.open || cfg_.have_init || (cfg_.tnr && tnr_.has_gps());
  // --smooth (double only, checked by RunIns): the filter's nodes and rows go to scratch files first.
  smooth_ = o.count("smooth") != 0 && !cfg_.scan_only;
  if (smooth_) {
    if constexpr (std::is_same<T, double>::value) {
      std::string serr;
      if (!smoothing_.Open(&serr)) return Fail(serr);
      filter_->SetSmootherTap(smoothing_.tap());
    }
  }
  return 0;
}

template <typename T, int S, int N>
int InsEngine<T, S, N>::OpenAux() {
  gnss_.cols_a = 7;
  gnss_.cols_b = 13;
  mag_.cols_a = mag_.cols_b = 4;
  baro_.cols_a = baro_.cols_b = 2;
  airspeed_.cols_a = airspeed_.cols_b = 3;
  struct Src {
    AuxStream* s;
    const char* flag;
  } srcs[] = {{&gnss_, "gnss"}, {&mag_, "mag"}, {&baro_, "baro"}, {&airspeed_, "airspeed"}};
  for (Src& s : srcs) {
    auto it = cfg_.opts.find(s.flag);
    if (it == cfg_.opts.end()) continue;
    if (std::string oerr; !s.s->reader.Open(it->second, s.flag, &oerr)) return Fail(oerr);
    s.s->open = true;
    if (!s.s->Advance()) return Fail(s.s->reader.error());
  }
  return 0;
}

// One IMU sample (increments over the interval ending at t, body FRD): the initial state (the first sample
// with --init-*) or a filter step, the still detector, then the output rows. Returns an error or "".
template <typename T, int S, int N>
std::string InsEngine<T, S, N>::ProcessImu(double t, tn::math::Vec3<double> dth, tn::math::Vec3<double> dv,
                                           double dt, double progress) {
  Filter& filter = *filter_;
  if (cfg_.flu) {
    dth = tn::math::Vec3<double>(dth.x(), -dth.y(), -dth.z());
    dv = tn::math::Vec3<double>(dv.x(), -dv.y(), -dv.z());
  }
  if (cfg_.have_init && !inited_) {
    tn::math::Geodetic<double> p{cfg_.init_lla[0] * kRadPerDeg, cfg_.init_lla[1] * kRadPerDeg,
                                 cfg_.init_lla[2]};
    tn::math::Euler<T> e;
    e.roll_rad = static_cast<T>(cfg_.init_att[0] * kRadPerDeg);
    e.pitch_rad = static_cast<T>(cfg_.init_att[1] * kRadPerDeg);
    e.yaw_rad = static_cast<T>(cfg_.init_att[2] * kRadPerDeg);
    const ins::InsStatus st = filter.Initialize(
        Us(t, t0_s_), p,
        tn::math::Vec3<double>(cfg_.init_vel[0], cfg_.init_vel[1], cfg_.init_vel[2]).cast<T>(),
        tn::math::QuatFromEuler<T>(e));
    if (st != ins::InsStatus::kOk)
      return "--init-* state rejected by the filter (latitude or height out of range)";
    inited_ = true;
    // The row at the initial time is the initial state itself.
  } else {
    ins::ImuSample<T> s;
    s.t_us = Us(t, t0_s_);
    s.dtheta_body_rad = dth.cast<T>();
    s.dv_body_mps = dv.cast<T>();
    s.dt_s = static_cast<T>(dt);
    const ins::InsStatus st = filter.AddImu(s);
    // A non-finite or implausible increment (1e308 rad) is dropped and counted (filter.imu_rejected()).
    if (st == ins::InsStatus::kNonFinite || st == ins::InsStatus::kOutOfRange) return "";
    if (st != ins::InsStatus::kOk) return "IMU sample rejected (interval outside (0, 1] s)";
    last_f_ = (dv / dt).template cast<T>();
    if (filter.aligned()) {
      const ins::InsOutput<T> x = filter.Output();
      if (cfg_.scan != nullptr) {
        const tn::math::Vec3<double> dv_ned =
            x.q_ned_from_body.template cast<double>() * (dv - x.accel_bias_mps2.template cast<double>() * dt);
        cfg_.scan->AddImu(t, dv_ned.x(), dv_ned.y());
      }
      if (still_.Add(dth / dt - x.gyro_bias_radps.template cast<double>(),
                     dv / dt - x.accel_bias_mps2.template cast<double>(), dt,
                     x.vel_ned_mps.template cast<double>().norm()) &&
          filter.AddStill(s.t_us) == ins::InsStatus::kOk) {
        ++still_fed_;
      }
    }
  }
  ++samples_;
  if (cfg_.scan_only) {
    ++written_;  // the latency scan's pass writes nothing: no row to fill
    return std::string();
  }
  InsRow r;
  FillRow(&r, t);
  if (smooth_) {
    if (!smoothing_.AddRow(r)) return smoothing_.error();
  } else {
    out_.WriteRow(r);
  }
  ++written_;
  if (tty_ && (samples_ & 1023) == 0) {
    const int pct = static_cast<int>(100.0 * progress);
    if (pct != last_pct_) {
      last_pct_ = pct;
      std::fprintf(stderr, "\rtnav ins: [%-50.*s] %3d%%", pct / 2,
                   "##################################################", pct);
    }
  }
  return std::string();
}

// The filter's output now as an output row.
template <typename T, int S, int N>
void InsEngine<T, S, N>::FillRow(InsRow* row, double t) {
  const Filter& filter = *filter_;
  const ins::InsOutput<T> x = filter.Output();
  InsRow& r = *row;
  r.t_s = t;
  r.t_us = Us(t, t0_s_);
  r.aligned = filter.aligned();
  if (!r.aligned) return;
  // Position once a position source was fused (a recording's GPS may start late or be out; no invented
  // latitude before its first fix).
  if (x.flags & ins::kFlagPositionValid) pos_fixed_ = true;
  r.pos_ok = pos_source_ && pos_fixed_;
  r.lat_rad = x.lat_rad;
  r.lon_rad = x.lon_rad;
  r.h_m = static_cast<double>(x.h_m);
  r.q_wxyz[0] = static_cast<double>(x.q_ned_from_body.w());
  r.q_wxyz[1] = static_cast<double>(x.q_ned_from_body.x());
  r.q_wxyz[2] = static_cast<double>(x.q_ned_from_body.y());
  r.q_wxyz[3] = static_cast<double>(x.q_ned_from_body.z());
  r.euler_rad[0] = static_cast<double>(x.euler.roll_rad);
  r.euler_rad[1] = static_cast<double>(x.euler.pitch_rad);
  r.euler_rad[2] = static_cast<double>(x.euler.yaw_rad);
  for (int k = 0; k < 3; ++k) {
    r.vel_ned_mps[k] = static_cast<double>(x.vel_ned_mps(k));
    r.pos_std_m[k] = static_cast<double>(x.pos_std_ned_m(k));
    r.vel_std_mps[k] = static_cast<double>(x.vel_std_ned_mps(k));
    r.att_std_rad[k] = static_cast<double>(x.att_std_rad(k));
    r.gyro_bias_radps[k] = static_cast<double>(x.gyro_bias_radps(k));
    r.accel_bias_mps2[k] = static_cast<double>(x.accel_bias_mps2(k));
  }
  r.baro_bias_m = static_cast<double>(x.baro_bias_m);
  if constexpr (kScale) {
    const ins::InsScaleOutput<T> so = filter.ScaleOutput();
    for (int k = 0; k < 3; ++k) {
      r.gyro_scale[k] = static_cast<double>(so.gyro_scale(k));
      r.accel_scale[k] = static_cast<double>(so.accel_scale(k));
    }
  }
  if constexpr (kAir) {
    const ins::InsAirOutput<T> ao = filter.AirOutput();
    r.wind_ne_mps[0] = static_cast<double>(ao.wind_n_mps);
    r.wind_ne_mps[1] = static_cast<double>(ao.wind_e_mps);
    r.airspeed_scale = static_cast<double>(ao.airspeed_scale);
  }
}

// Feeds every auxiliary text sample valid up to the IMU time t. Returns an error or "".
template <typename T, int S, int N>
std::string InsEngine<T, S, N>::FeedAux(double t) {
  Filter& filter = *filter_;
  for (AuxStream* ap : {&gnss_, &mag_, &baro_, &airspeed_}) {
    AuxStream& a = *ap;
    while (a.open && a.have && a.row[0] <= t) {
      const std::vector<double>& r = a.row;
      if (r[0] >= cfg_.start_s) {
        overlap_ = true;
        if (&a == &gnss_) {
          if (cfg_.outages.Inside(r[0])) {
            ++gnss_dropped_outage_;
          } else {
            ins::GnssSample<T> g;
            g.t_us = Us(std::max(r[0] - cfg_.latency.applied_s, t0_s_), t0_s_);  // its time of validity
            g.lat_rad = r[1] * kRadPerDeg;
            g.lon_rad = r[2] * kRadPerDeg;
            g.h_m = static_cast<T>(r[3]);
            g.pos_std_ned_m = tn::math::Vec3<double>(r[4], r[5], r[6]).cast<T>();
            if (r.size() == 13) {
              g.has_vel = true;
              g.vel_ned_mps = tn::math::Vec3<double>(r[7], r[8], r[9]).cast<T>();
              g.vel_std_ned_mps = tn::math::Vec3<double>(r[10], r[11], r[12]).cast<T>();
            }
            const ins::InsStatus st = filter.AddGnss(g);
            if (st == ins::InsStatus::kOutOfRange || st == ins::InsStatus::kNonFinite) {
              a.reader.set_error("GNSS row out of range (|lat| > 89.9 deg or a sigma <= 0)");
              return a.reader.error();
            }
            ++gnss_fed_;
            if (cfg_.scan != nullptr && r.size() == 13) cfg_.scan->AddFix(r[0], r[7], r[8]);
          }
        } else if (&a == &mag_) {
          ins::MagSample<T> m;
          m.t_us = Us(r[0], t0_s_);
          tn::math::Vec3<double> mb(r[1], r[2], r[3]);
          if (cfg_.flu) mb = tn::math::Vec3<double>(mb.x(), -mb.y(), -mb.z());
          m.mag_body_nt = (mb * kNtPerUt).cast<T>();
          if (TextMagAccepted(m)) {
            (void)filter.AddMag(m);
            ++mag_fed_;
          }
        } else if (&a == &baro_) {
          FeedBaro(Us(r[0], t0_s_), static_cast<T>(r[1]));
          last_baro_h_m_ = r[1];
        } else if constexpr (kAir) {
          ins::AirspeedSample<T> as;
          as.t_us = Us(r[0], t0_s_);
          if (const std::string e = TasFromIas(r[1], last_baro_h_m_, &as.tas_mps); !e.empty()) {
            a.reader.set_error(e);
            return a.reader.error();
          }
          if (as.tas_mps >= T(0)) {
            (void)filter.AddAirspeed(as);  // refused samples are counted by the filter
            ++airspeed_fed_;
          } else {
            ++airspeed_skipped_;  // below the air-data computer's minimum impact pressure
          }
        }
      }
      if (!a.Advance()) return a.reader.error();
    }
  }
  return std::string();
}

// The text sets: one IMU row at a time, the auxiliary rows up to its time first.
template <typename T, int S, int N>
int InsEngine<T, S, N>::RunText() {
  std::vector<double> row;
  double t_prev_s = -1e300;
  bool first = true;
  while (imu_.Next(&row)) {
    if (row.size() != 7) {
      imu_.set_error("expected 7 columns (t dthx dthy dthz dvx dvy dvz), got " + std::to_string(row.size()));
      return Fail(imu_.error());
    }
    const double t = row[0];
    if (!(t > t_prev_s))
      return Fail(imu_.Where() + (t == t_prev_s ? "repeated time" : "time goes backwards"));
    // The filter bridges a gap in 0.5 s predictions: a step of years would run practically forever.
    if (const std::string e = first ? std::string() : input::CheckImuStep(t_prev_s, t); !e.empty()) {
      return Fail(imu_.Where() + e);
    }
    double dt = t - t_prev_s;
    if (first) {
      t0_s_ = t;
      dt = cfg_.rate_hz > 0 ? 1.0 / cfg_.rate_hz : 0.005;
    } else if (const std::string e = rate_.Add(dt); !e.empty()) {
      std::fprintf(stderr, "tnav ins: error: %s%s\n", imu_.Where().c_str(), e.c_str());
      return 2;
    } else if (rate_.Gap(dt)) {
      dt =
          rate_.nominal_s();  // a gap: the increments cover one nominal interval, the filter bridges the rest
    }
    first = false;
    t_prev_s = t;
    if (t < cfg_.start_s) continue;
    if (t > cfg_.end_s) break;
    if (const std::string e = FeedAux(t); !e.empty()) return Fail(e);
    const std::string e = ProcessImu(t, tn::math::Vec3<double>(row[1], row[2], row[3]),
                                     tn::math::Vec3<double>(row[4], row[5], row[6]), dt, imu_.progress());
    if (!e.empty()) return Fail(e.rfind("IMU", 0) == 0 ? imu_.Where() + e : e);
  }
  if (!imu_.error().empty()) return Fail(imu_.error());
  return 0;
}

// The unit's recording: IMU, GPS, magnetometer and barometer from one file (tnav_ins_tnr.hpp), in the
// consumer path (Tnr*) or, with --params unit, through the unit's glue (firmware/app/nav/nav_system.cpp,
// Unit*) around the same front end, filter and parameters, in the unit's precision, so that the tool and
// `tetranav-sim --replay` agree.
template <typename T, int S, int N>
int InsEngine<T, S, N>::RunTnr() {
  const std::string& path = cfg_.opts.at("imu");
  tn::host::TnrEvent ev;
  std::string terr;
  t0_s_ = 0.0;
  while (tnr_.Next(&ev, &terr)) {
    const double t = static_cast<double>(ev.t_us) * 1e-6;
    if (t < cfg_.start_s) continue;
    if (t > cfg_.end_s) break;
    overlap_ = true;
    if (ev.kind == tn::host::TnrEvent::kImu) {
      if (const std::string e = cfg_.unit ? UnitImu(ev) : TnrImu(ev, t); !e.empty())
        return Fail(path + ": " + e);
    } else if (ev.kind == tn::host::TnrEvent::kGnss) {
      if (cfg_.outages.Inside(t)) {
        ++gnss_dropped_outage_;
      } else if (cfg_.unit) {
        UnitGnss(ev);
      } else if (filter_->AddGnss(GnssFromEvent(ev, Us(t, t0_s_))) != ins::InsStatus::kNonFinite) {
        ++gnss_fed_;
      }
    } else if (ev.kind == tn::host::TnrEvent::kMag) {
      if (cfg_.unit) {
        UnitMag(ev);
      } else {
        ins::MagSample<T> m;
        m.t_us = Us(t, t0_s_);
        m.mag_body_nt = tn::math::Vec3<float>(ev.mag_nt[0], ev.mag_nt[1], ev.mag_nt[2]).cast<T>();
        (void)filter_->AddMag(m);
        ++mag_fed_;
      }
    } else if (cfg_.unit) {
      UnitBaro(ev);
    } else {
      FeedBaro(Us(t, t0_s_), static_cast<T>(ev.baro_h_m));
    }
  }
  if (!terr.empty()) return Fail(terr);
  return 0;
}

// The consumer path's IMU step from a recording: its time checked as for a text file (a frame whose time is
// far out would make the filter bridge it forever); a dropout (an interval beyond 0.1 s, the unit's rule)
// has its increments scaled to one nominal interval (the last regular one) and the filter bridges the rest,
// as NavSystem does.
template <typename T, int S, int N>
std::string InsEngine<T, S, N>::TnrImu(const tn::host::TnrEvent& ev, double t) {
  if (const std::string e = tnr_have_imu_ ? input::CheckImuStep(tnr_t_prev_imu_s_, t) : std::string();
      !e.empty()) {
    return e;
  }
  tnr_t_prev_imu_s_ = t;
  tnr_have_imu_ = true;
  double dt = ev.dt_s, scale = 1.0;
  if (dt > 0.1) {
    scale = tnr_last_regular_dt_s_ / dt;
    dt = tnr_last_regular_dt_s_;
  } else {
    tnr_last_regular_dt_s_ = dt;
  }
  return ProcessImu(t, tn::math::Vec3<double>(ev.dtheta_rad[0], ev.dtheta_rad[1], ev.dtheta_rad[2]) * scale,
                    tn::math::Vec3<double>(ev.dv_mps[0], ev.dv_mps[1], ev.dv_mps[2]) * scale, dt,
                    tnr_.progress());
}

// NavSystem::Air: the pressure altitude at most once per baro_period_s, once aligned.
template <typename T, int S, int N>
void InsEngine<T, S, N>::UnitBaro(const tn::host::TnrEvent& ev) {
  const auto period_us = static_cast<uint64_t>(unit_fe_.baro_period_s * T(1e6));
  const auto h = tn::math::atmosphere::PressureAltitude_m<T>(static_cast<T>(ev.static_pa));
  if (!h.ok() || !filter_->aligned() || (last_baro_us_ != 0 && ev.t_us < last_baro_us_ + period_us)) return;
  last_baro_us_ = ev.t_us;
  FeedBaro(ev.t_us, *h);
}

// NavSystem::Mechanize: the alignment before, the filter step and the still hint after. An interval beyond
// gap_s (an IMU dropout) covers one nominal interval; the filter bridges the rest (kFlagImuGap).
template <typename T, int S, int N>
std::string InsEngine<T, S, N>::UnitImu(const tn::host::TnrEvent& ev) {
  Filter& filter = *filter_;
  const tn::math::Vec3<T> f(ev.f_body_mps2[0], ev.f_body_mps2[1], ev.f_body_mps2[2]);
  const tn::math::Vec3<T> w(ev.omega_body_radps[0], ev.omega_body_radps[1], ev.omega_body_radps[2]);
  T dt = unit_fe_.imu_dt_s;
  if (have_unit_imu_) {
    if (ev.t_us <= last_unit_imu_us_) return "IMU time not increasing";
    dt = static_cast<T>(ev.t_us - last_unit_imu_us_) * T(1e-6);
  }
  last_unit_imu_us_ = ev.t_us;
  have_unit_imu_ = true;
  last_f_ = f;
  if (ev.unmodelled_accel_mps2 > 0.0f) {  // NavSystem::DecodeDegraded: a newly named stuck H48C
    (void)filter.AddUnmodelledAccel(static_cast<T>(ev.unmodelled_accel_mps2),
                                    static_cast<T>(ev.unmodelled_s));
  }
  if (dt > unit_fe_.gap_s) dt = unit_fe_.imu_dt_s;
  if (!filter.aligned()) {
    aligner_.AddImu(f, w);
    if (aligner_.Ready(have_gps_pos_)) {
      const T decl = tnr_.has_declination() ? static_cast<T>(tnr_.declination_rad()) : T(0);
      const tn::math::Quat<T> q = tn::math::QuatFromEuler<T>(aligner_.Attitude(decl));
      tn::math::Geodetic<double> pos{gps_lat_deg_ * kRadPerDeg, gps_lon_deg_ * kRadPerDeg,
                                     static_cast<double>(gps_h_m_)};
      if (!have_gps_pos_)
        pos = tn::math::Geodetic<double>{45.0 * kRadPerDeg, 0.0, 0.0};  // NavParams::no_gps_lat_deg
      if (filter.Initialize(ev.t_us, pos, tn::math::Vec3<T>::Zero(), q, have_gps_pos_) ==
              ins::InsStatus::kOk &&
          tnr_.has_declination()) {
        (void)filter.SetMagReference(static_cast<T>(tnr_.declination_rad()), static_cast<T>(tnr_.field_nt()),
                                     static_cast<T>(tnr_.incl_rad()));
      }
    }
  } else {
    ins::ImuSample<T> s;
    s.t_us = ev.t_us;
    s.dt_s = dt;
    s.dtheta_body_rad = w * dt;
    s.dv_body_mps = f * dt;
    if (filter.AddImu(s) != ins::InsStatus::kOk) return std::string();  // counted (imu_rejected)
    UnitArrayRate(ev);
    const ins::InsOutput<T> x = filter.Output();
    const double age_s = static_cast<double>(ev.t_us - std::min(ev.t_us, gps_arrival_us_)) * 1e-6;
    const bool fresh = gps_arrival_us_ != 0 && age_s < 2.5;  // NavParams::gps_fix_timeout_s
    if (still_gate_.Update(ev.t_us, f, w - x.gyro_bias_radps, fresh, gps_speed_mps_) &&
        filter.AddStill(ev.t_us) == ins::InsStatus::kOk) {
      ++still_fed_;
    }
  }
  ++samples_;
  InsRow r;
  FillRow(&r, static_cast<double>(ev.t_us) * 1e-6);
  out_.WriteRow(r);
  ++written_;
  return std::string();
}

// NavSystem::FeedArrayRate: ARRAY AIDING, every NavParams::array_aiding_every-th full decode after its IMU
// sample.
template <typename T, int S, int N>
void InsEngine<T, S, N>::UnitArrayRate(const tn::host::TnrEvent& ev) {
  if (!cfg_.array_aiding || !ev.has_array_rate) return;
  const int every = tn::app::nav::NavParams{}.array_aiding_every;
  if (++array_decimation_ < (every > 1 ? every : 1)) return;
  array_decimation_ = 0;
  ins::ArrayRateSample<T> a;
  a.t_us = ev.t_us;
  for (int i = 0; i < 9; ++i) a.omega_outer_radps2(i / 3, i % 3) = static_cast<T>(ev.omega_outer_radps2[i]);
  a.w_std_radps2 = static_cast<T>(ev.array_w_std_radps2);
  (void)filter_->AddArrayRate(a);  // too late / buffer full: counted by the filter
}

// NavSystem::HandleFix: the position for the alignment; once aligned, the fix at its time of validity.
template <typename T, int S, int N>
void InsEngine<T, S, N>::UnitGnss(const tn::host::TnrEvent& ev) {
  gps_lat_deg_ = ev.lat_deg;
  gps_lon_deg_ = ev.lon_deg;
  gps_h_m_ = static_cast<T>(ev.h_m);
  have_gps_pos_ = true;
  gps_arrival_us_ = ev.arrival_us;
  gps_speed_mps_ = static_cast<T>(ev.speed_mps);
  if (!filter_->aligned()) return;
  if (filter_->AddGnss(GnssFromEvent(ev, ev.t_us)) != ins::InsStatus::kNonFinite) ++gnss_fed_;
}

// NavSystem::UpdateCompass: the alignment's mean field; once aligned, a heading update through the MagGate
// when math/compass finds the field reliable against the WMM2025 field at the first fix.
template <typename T, int S, int N>
void InsEngine<T, S, N>::UnitMag(const tn::host::TnrEvent& ev) {
  Filter& filter = *filter_;
  const tn::math::Vec3<T> m(ev.mag_nt[0], ev.mag_nt[1], ev.mag_nt[2]);
  if (!filter.aligned()) aligner_.AddMag(m);
  if (!tnr_.has_declination()) return;
  const tn::math::CompassReference<T> ref =
      CompassReferenceOf<T>(tnr_.declination_rad(), tnr_.incl_rad(), tnr_.field_nt());
  const std::optional<bool> field_ok =
      CompassFieldOk<T>(ref, last_f_, m, filter.aligned(),
                        filter.aligned() ? filter.Output().q_ned_from_body : tn::math::Quat<T>::Identity());
  if (!field_ok || !filter.aligned() || !mag_gate_.Accept(ev.t_us, *field_ok)) return;
  ins::MagSample<T> ms;
  ms.t_us = ev.t_us;
  ms.mag_body_nt = m;
  (void)filter.AddMag(ms);
  ++mag_fed_;
}

// A text set's magnetometer sample with a field model (cfg_.mag_ref): before alignment every sample (the
// alignment's heading); once aligned, the model's reference in the filter and the unit's field test (strength
// and dip against the model, math/compass) behind the MagGate's hold, as on the unit. True: to the filter.
template <typename T, int S, int N>
bool InsEngine<T, S, N>::TextMagAccepted(const ins::MagSample<T>& m) {
  Filter& filter = *filter_;
  const MagReference& mr = cfg_.mag_ref;
  if (!mr.ok || !filter.aligned()) return true;
  if (!mag_ref_set_) {
    // The text sets' field is read in uT and fed in nT (kNtPerUt), as the model's.
    (void)filter.SetMagReference(static_cast<T>(mr.decl_rad), static_cast<T>(mr.f_nt),
                                 static_cast<T>(mr.incl_rad));
    mag_ref_set_ = true;
  }
  const std::optional<bool> field_ok =
      CompassFieldOk<T>(CompassReferenceOf<T>(mr.decl_rad, mr.incl_rad, mr.f_nt), last_f_, m.mag_body_nt,
                        true, filter.Output().q_ned_from_body);
  return field_ok && text_mag_gate_.Accept(m.t_us, *field_ok);
}

// After the inputs: the smoothed rows, the checks on the whole run, the outputs into place.
template <typename T, int S, int N>
int InsEngine<T, S, N>::Finish() {
  if (tty_) std::fprintf(stderr, "\r%80s\r", "");
  if (smooth_ && !smoothing_.Finish([this](const InsRow& r) { out_.WriteRow(r); }))
    return Fail(smoothing_.error());
  if (samples_ == 0) return Fail(cfg_.opts.at("imu") + ": no IMU samples in the selected time range");
  if ((gnss_.open || mag_.open || baro_.open || airspeed_.open) && !overlap_) {
    return Fail("the GNSS/mag/baro/airspeed files do not overlap the IMU file in time");
  }
  if (cfg_.scan_only) return 0;
  if (std::string oerr; !out_.Commit(&oerr)) return Fail(oerr);
  if (filter_->imu_rejected() > 0 && !cfg_.json) {
    std::fprintf(
        stderr,
        "tnav ins: warning: %u IMU samples rejected (non-finite, or beyond %.0f rad/s or %.0f m/s^2)\n",
        filter_->imu_rejected(), ins::kMaxImuRate_radps, ins::kMaxImuSpecificForce_mps2);
  }
  return 0;
}

template <typename T, int S, int N>
int InsEngine<T, S, N>::Run() {
  if (const int rc = Setup(); rc != 0) return rc;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  if (const int rc = cfg_.tnr ? RunTnr() : RunText(); rc != 0) return rc;
  if (const int rc = Finish(); rc != 0) return rc;
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (cfg_.json && !cfg_.scan_only) PrintJson(cpu_s, wall_s);
  if (!cfg_.json && !cfg_.scan_only) PrintFlightNotes(cfg_.mag_ref, mag_.open && !cfg_.tnr, cfg_.latency);
  return 0;
}

// The `--json` summary on stdout.
template <typename T, int S, int N>
void InsEngine<T, S, N>::PrintJson(double cpu_s, double wall_s) {
  const Filter& filter = *filter_;
  const ins::MeasStats& gp = filter.stats(ins::kMeasGnssPos);
  const ins::MeasStats& gv = filter.stats(ins::kMeasGnssVel);
  const ins::MeasStats& mm = filter.stats(ins::kMeasMag);
  const ins::MeasStats& bb = filter.stats(ins::kMeasBaro);
  const ins::MeasStats& nh = filter.stats(ins::kMeasNhc);
  std::string smooth_json;  // --smooth: the nodes of the backward pass and the cuts in their chain
  if (smooth_) {
    smooth_json = ",\n \"smoother\": {\"nodes\": " + std::to_string(smoothing_.nodes()) +
                  ", \"cuts\": " + std::to_string(smoothing_.cuts()) + "}";
  }
  // Every measurement kind of the filter's table (math::ins::kMeasKindTable): a new kind shows here at once.
  std::string meas_json = ",\n \"meas\": {";
  for (const ins::MeasKindInfo& k : ins::kMeasKindTable) {
    const ins::MeasStats& m = filter.stats(k.kind);
    char b[400];
    std::snprintf(b, sizeof b,
                  "%s\"%s\": {\"dim\": %d, \"ratio\": %.3f, \"used\": %u, \"rejected\": %u, \"resets\": %u,"
                  " \"too_late\": %u, \"buffer_full\": %u, \"nis\": %.3f, \"verdict\": \"%s\","
                  " \"noise_scale\": %.3f}",
                  k.kind == 0 ? "" : ", ", k.name, k.dim, static_cast<double>(m.test_ratio), m.used,
                  m.rejected, m.resets, m.too_late, m.buffer_full, static_cast<double>(m.nis_mean),
                  ins::MeasVerdictName(m.verdict), static_cast<double>(m.noise_scale));
    meas_json += b;
  }
  meas_json += "}";
  std::string scale_json;  // --scale-factors: the final estimates and their 1-sigma
  if constexpr (kScale) {
    const ins::InsScaleOutput<T> so = filter.ScaleOutput();
    char b[320];
    auto d = [](T v) { return static_cast<double>(v) * 1e6; };
    std::snprintf(b, sizeof b,
                  ",\n \"scale_ppm\": {\"gyro\": [%.1f, %.1f, %.1f], \"gyro_std\": [%.1f, %.1f, %.1f],"
                  " \"accel\": [%.1f, %.1f, %.1f], \"accel_std\": [%.1f, %.1f, %.1f]}",
                  d(so.gyro_scale(0)), d(so.gyro_scale(1)), d(so.gyro_scale(2)), d(so.gyro_scale_std(0)),
                  d(so.gyro_scale_std(1)), d(so.gyro_scale_std(2)), d(so.accel_scale(0)),
                  d(so.accel_scale(1)), d(so.accel_scale(2)), d(so.accel_scale_std(0)),
                  d(so.accel_scale_std(1)), d(so.accel_scale_std(2)));
    scale_json = b;
  }
  std::string air_json;  // --airspeed: the final wind and scale with their 1-sigma
  if constexpr (kAir) {
    const ins::InsAirOutput<T> ao = filter.AirOutput();
    char b[400];
    std::snprintf(
        b, sizeof b,
        ",\n \"air\": {\"fed\": %u, \"below_min_qc\": %u, \"invalid\": %u, \"wind_n_mps\": %.3f,"
        " \"wind_e_mps\": %.3f, \"wind_n_std_mps\": %.3f, \"wind_e_std_mps\": %.3f,"
        " \"airspeed_scale\": %.5f, \"airspeed_scale_std\": %.5f, \"scale_state\": %s, \"sideslip\": %s}",
        airspeed_fed_, airspeed_skipped_, ao.airspeed_invalid, static_cast<double>(ao.wind_n_mps),
        static_cast<double>(ao.wind_e_mps), static_cast<double>(ao.wind_n_std_mps),
        static_cast<double>(ao.wind_e_std_mps), static_cast<double>(ao.airspeed_scale),
        static_cast<double>(ao.airspeed_scale_std), air_params_.use_scale ? "true" : "false",
        air_params_.use_sideslip ? "true" : "false");
    if (AirOutputs()) air_json = b;
  }
  const std::string flight_json =
      FlightJson(cfg_.mag_ref, mag_.open && !cfg_.tnr, text_mag_gate_.held(), cfg_.latency);
  std::printf(
      "{\"samples\": %ld, \"rows\": %ld, \"precision\": \"%s\", \"error_states\": %d, \"aligned\": %s,\n"
      " \"gnss\": {\"fed\": %u, \"outage_dropped\": %u, \"pos_used\": %u, \"pos_rejected\": %u, "
      "\"pos_resets\": %u,"
      " \"vel_used\": %u, \"vel_rejected\": %u},\n"
      " \"mag\": {\"fed\": %u, \"used\": %u, \"rejected\": %u, \"yaw_resets\": %u},\n"
      " \"baro\": {\"fed\": %u, \"used\": %u, \"rejected\": %u},\n"
      " \"nhc\": {\"used\": %u, \"rejected\": %u},\n"
      " \"still\": {\"fed\": %u, \"used\": %u, \"rejected\": %u},\n"
      " \"imu_gaps\": %u, \"imu_rejected\": %u, \"covariance_resets\": %u, \"state_resets\": %u,"
      " \"bias_holds\": %u, \"cpu_s\": "
      "%.3f, \"wall_s\": %.3f%s%s%s%s%s}\n",
      samples_, written_, sizeof(T) == 4 ? "float" : "double", S, filter.aligned() ? "true" : "false",
      gnss_fed_, gnss_dropped_outage_, gp.used, gp.rejected, gp.resets, gv.used, gv.rejected, mag_fed_,
      mm.used, mm.rejected, mm.resets, baro_fed_, bb.used, bb.rejected, nh.used, nh.rejected, still_fed_,
      filter.stats(ins::kMeasStill).used, filter.stats(ins::kMeasStill).rejected, filter.imu_gaps(),
      filter.imu_rejected(), filter.covariance_resets(), filter.state_resets(), filter.bias_holds(), cpu_s,
      wall_s, meas_json.c_str(), scale_json.c_str(), air_json.c_str(), smooth_json.c_str(),
      flight_json.c_str());
}

template <typename T, int S = ins::kNumStates, int N = ins::kImuBufferSize>
int Run(const RunConfig& cfg) {
  // On the heap: the filter and the still detector's window are tens of kilobytes.
  std::unique_ptr<InsEngine<T, S, N>> engine(new InsEngine<T, S, N>(cfg));
  return engine->Run();
}

}  // namespace tn::host::tools::ins_io
