// The navigation application behind the task hooks (firmware/app/hooks.hpp): one NavSystem owns the
// array decoder, the coarse alignment, the error-state GNSS/INS/magnetometer/barometer estimator
// (math/ins/ins_filter.hpp, float, delayed fusion: see ekf_ below), the compass with the WMM2025 field cache
// and the air-data computer, and installs six small hook objects into the unit's AppHooks. NavSystem is
// glue: it feeds the estimator timestamped samples and copies its output into NavState. Shared by the board,
// the QEMU image and tetranav-sim. Float, allocation-free; docs/navigation.md
// ("Application: alignment and GPS/INS correction") describes the algorithms.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "drivers/nmea/nmea.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/nav/nav_health.hpp"
#include "firmware/app/nav/sensor_feed.hpp"
#include "firmware/app/nav/unit_ins_params.hpp"
#include "firmware/app/status.hpp"
#include "math/air_data.hpp"
#include "math/array_geometry.hpp"
#include "math/compass.hpp"
#include "math/imu6.hpp"
#include "math/ins/front_end.hpp"
#include "math/ins/ins_filter.hpp"
#include "math/magnetic_model.hpp"
#include "math/strapdown.hpp"
#include "math/units.hpp"
#include "math/vertical_speed.hpp"

namespace tn::app::nav {

struct NavParams {
  float align_s = 10.0f;               ///< still time averaged for the coarse alignment [s]
  float align_without_gps_s = 30.0f;   ///< still time after which the attitude aligns without a 3D fix [s]
  float no_gps_lat_deg = 45.0f;        ///< latitude the INS uses until the first 3D fix (gravity model) [deg]
  float still_accel_tol_mps2 = 0.3f;   ///< ||f| - g| below this counts as still [m/s^2]
  float still_rate_tol_radps = 0.05f;  ///< |omega| below this counts as still [rad/s]
  float gps_first_sentence_lag_s = 0.1f;    ///< fix epoch to first sentence of the cycle (SiRF III ~0.1 s)
  std::uint32_t gps_cycle_gap_us = 150000;  ///< no sentence for this long closes the NMEA cycle
  float gps_uere_m = 1.5f;               ///< GPS horizontal sigma = this x HDOP (HDOP 1.5 when missing) [m]
  float gps_vel_std_mps = 0.2f;          ///< RMC speed/track sigma per horizontal axis [m/s]
  float gps_fix_timeout_s = 2.5f;        ///< the GPS mode shown drops to 1 (no fix) after this fix age [s]
  bool still_updates = true;             ///< zero-velocity/zero-rate updates when the stillness test holds
  float still_min_s = 1.0f;              ///< the stillness test must hold this long first [s]
  float still_max_gps_speed_mps = 0.5f;  ///< ... and the GPS ground speed (when fresh) below this [m/s]
  float still_period_s = 0.2f;           ///< one still update per this interval [s]
  float mag_period_s = 0.2f;             ///< one magnetometer heading update per this interval [s]
  float mag_hold_s = 5.0f;               ///< no heading update for this long after a disturbed field [s]
  float baro_period_s = 0.5f;            ///< one barometric height update per this interval [s]
  float airspeed_period_s = 0.2f;        ///< one true-airspeed update per this interval (AIR FUSION) [s]
  /// Array-rate aiding (ARRAY AIDING): the decode's omega omega^T goes to the estimator every this many
  /// inertial samples (1: every 200 Hz sample). 4: the 200 Hz cycle's mean cost stays within its budget on
  /// the M4F (docs/performance.md, "Array-rate aiding on the unit"); with the library's array_fuse_samples =
  /// 10, one 6-dof gyro-bias update per 0.2 s.
  std::uint8_t array_aiding_every = 4;
  /// Per-axis white noise of one H48C reading, the array-rate sample's noise scale (5 mg: the H48C at 200 Hz
  /// as the synthetic drive models it, host_sim/synth_recording.hpp) [m/s^2].
  float array_accel_noise_mps2 = 0.049f;
};

/// The unit's airspeed update (AIR FUSION, stored with the settings: firmware/app/nav/air_fusion.hpp). Off by
/// default (ground vehicles): the estimator then fuses no airspeed and its wind states stay unused.
struct AirFusionSettings {
  bool enabled = false;      ///< fuse the pitot's true airspeed (wind north/east states)
  bool learn_scale = false;  ///< learn the airspeed scale (in-flight pitot calibration)
  bool sideslip = false;     ///< fixed wing: synthetic zero-sideslip update with each airspeed sample
};

/// The front end's parameters on the unit: UnitFrontEndParams (math/ins/front_end.hpp) with NavParams' values
/// (the console and the tests set them there).
math::ins::FrontEndParams<float> UnitFrontEnd(const NavParams& p);

/// Everything the console commands and the CSV writer show. Angles in radians, positions geodetic.
struct NavState {
  // Inertial / alignment.
  bool aligned = false;         ///< attitude (and heading) initialised
  bool position_valid = false;  ///< position and velocity from a 3D GPS fix (false: attitude only)
  std::uint32_t align_samples = 0;
  std::uint64_t t_us = 0;           ///< time of the last inertial sample integrated (or averaged)
  double lat_rad = 0, lon_rad = 0;  ///< double: a float latitude quantises to 0.4 m
  float alt_hae_m = 0;              ///< height above the WGS84 ellipsoid [m]
  float vel_ned_mps[3] = {};
  float roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  float omega_gyro_radps[3] = {};    ///< LISY300 rate (used for attitude)
  float omega_array_radps[3] = {};   ///< array decoder rate (side by side)
  float alpha_array_radps2[3] = {};  ///< array angular acceleration
  float triad_mps2[3] = {};          ///< 6DOF triad specific force (body)
  std::uint32_t mech_errors = 0;
  std::uint32_t decode_errors = 0;
  // GPS.
  std::uint8_t gps_mode = 0;  ///< 0 none, 1 no fix, 2 2D, 3 3D (as gpsd)
  std::uint32_t gps_fixes = 0;
  std::uint32_t gps_sentences = 0;
  std::uint32_t gps_rejected = 0;
  std::uint32_t gps_corrections = 0;
  double gps_lat_deg = 0, gps_lon_deg = 0;
  float gps_alt_hae_m = 0;  ///< height above the WGS84 ellipsoid [m]
  float gps_speed_mps = 0, gps_track_deg = 0, gps_hdop = 0;
  std::uint8_t gps_sats = 0;
  float last_pos_innovation_m = 0;   ///< horizontal innovation of the last correction [m]
  float gps_geoid_sep_m = 0;         ///< geoid above the ellipsoid from the last GGA [m]
  std::uint64_t gps_fix_t_us = 0;    ///< unit time the last usable fix was handled (0: none yet)
  bool utc_valid = false;            ///< utc_ref_* hold a GPS time (telemetry time stamps)
  std::int64_t utc_ref_unix_ms = 0;  ///< UTC (ms since 1970-01-01) at unit time utc_ref_t_us
  std::uint64_t utc_ref_t_us = 0;
  // Magnetometer / compass.
  bool heading_valid = false;
  float magnetic_heading_rad = 0, true_heading_rad = 0, decl_rad = 0, mag_field_nt = 0;
  std::uint32_t mag_flags = 0;
  bool mag_reliable = false;
  std::uint32_t wmm_evaluations = 0;
  // Air data.
  bool air_valid = false;
  float pressure_alt_m = 0, baro_alt_m = 0, cas_mps = 0, tas_mps = 0, mach = 0, vs_mps = 0, oat_c = 0;
  bool airspeed_valid = false;
  float qnh_pa = 101325.0f;  ///< altimeter setting used for baro_alt_m [Pa]
  float rh_pct = 0, imu_temp_c = 0;
  float static_pa = 0, diff_pa = 0;  ///< last static and pitot-static differential pressure [Pa]
  // Wind and airspeed scale (the estimator's air states; zero unless air_fusion).
  bool air_fusion = false;         ///< the airspeed update is on (AIR FUSION)
  bool wind_held = false;          ///< GNSS lost: the wind is held for dead reckoning
  float wind_ned_mps[2] = {};      ///< air mass velocity north, east (the direction it blows towards) [m/s]
  float wind_std_ned_mps[2] = {};  ///< 1-sigma of wind_ned_mps [m/s]
  float airspeed_scale = 0;        ///< pitot scale k (measured TAS = k x true TAS); 1 unless learned
  float airspeed_scale_std = 0;    ///< 1-sigma of airspeed_scale
  // Estimator (math/ins/ins_filter.hpp): standard deviations of the delayed filter state, biases, gating.
  bool position_aided = false;    ///< a GPS position was fused within the estimator's gnss_timeout_s
  float gps_fix_age_s = -1.0f;    ///< age of the last usable fix at t_us (-1: none yet) [s]
  float pos_std_ned_m[3] = {};    ///< 1-sigma position [m]
  float vel_std_ned_mps[3] = {};  ///< 1-sigma velocity [m/s]
  float att_std_rad[3] = {};      ///< 1-sigma attitude error about N, E, D (D: heading) [rad]
  float gyro_bias_radps[3] = {};  ///< estimated gyro bias (removed from omega_gyro_radps) [rad/s]
  float gyro_bias_std_radps[3] = {};
  float accel_bias_mps2[3] = {};  ///< estimated accelerometer (array decode) bias [m/s^2]
  float baro_bias_m = 0;          ///< barometric height minus ellipsoidal height [m]
  std::uint32_t ekf_flags = 0;    ///< math::ins::InsFlag bits
  std::uint32_t ekf_cov_resets = 0, ekf_imu_gaps = 0;
  std::uint32_t ekf_state_resets = 0;  ///< overconfidence resets (InsFilter::state_resets, kFlagStateReset)
  /// Per measurement (math::ins::MeasKind order: gnss_pos, gnss_vel, mag, baro, still, nhc, array): last test
  /// ratio (innovation NIS / gate, > 1 rejected), accepted and rejected counts, recovery resets (EKF, the CSV
  /// and --json show every kind). The unit does not feed the non-holonomic constraint (its entry stays zero);
  /// the array entry counts the array-rate windows (ARRAY AIDING ON).
  math::ins::MeasStats ekf_meas[math::ins::kNumMeasKinds] = {};
  // Sensor health at the last inertial sample (firmware/app/nav/nav_health.hpp).
  HealthSnapshot health;
  std::uint32_t degraded_samples = 0;  ///< inertial samples decoded without one H48C
  /// Inertial samples refused because two or more H48Cs were faulty (no array solution; also counted in
  /// decode_errors).
  std::uint32_t array_unusable_samples = 0;
};

class NavSystem {
 public:
  explicit NavSystem(SensorFeed& feed, const NavParams& params = NavParams{});
  /// The estimator's IMU buffer (its fusion delay, below); tnav ins --params unit builds the same filter.
  static constexpr int kEkfBuffer = 64;

  /// Builds the decoder from the feed's configuration, installs the hooks and sets unit.nav (the unit's
  /// Services::nav).
  /// Returns kInvalidArgument when the array or gyro geometry is rejected (the App then keeps its defaults).
  Status Install(UnitContext& unit);

  const NavState& state() const { return state_; }
  const SensorFeed& feed() const { return feed_; }
  /// Sensor health now (STATUS): every monitored sensor's condition and since when.
  HealthSnapshot Health(std::uint64_t now_us) const { return health_.Snapshot(now_us); }
  bool installed() const { return installed_; }

  /// Altimeter setting for the barometric altitude (AIR QNH): kInvalidArgument outside 870-1085 hPa (the
  /// recorded sea-level extremes), nothing changed then. Default 1013.25 hPa; not stored across resets.
  Status SetQnh(float qnh_pa);
  /// The airspeed update (AIR FUSION; not stored here: air_fusion.hpp's StoreAirFusion stores it). A change
  /// restarts the wind and scale states from their initial values; the navigation states are untouched.
  void SetAirFusion(const AirFusionSettings& s);
  const AirFusionSettings& air_fusion() const { return air_fusion_; }
  /// The array-rate aiding (ARRAY AIDING; stored by array_aiding.hpp's StoreArrayAiding): on, every
  /// params.array_aiding_every-th fully decoded inertial sample (all four H48Cs usable, the gyros healthy)
  /// gives the estimator the array's omega omega^T (InsFilter::AddArrayRate: the gyro bias). Off: none; the
  /// estimator's array window being filled is left to expire (1 s).
  void SetArrayAiding(bool on);
  bool array_aiding() const { return array_aiding_; }
  static constexpr float kMinQnh_Pa = 87000.0f;
  static constexpr float kMaxQnh_Pa = 108500.0f;

 private:
  class Imu final : public ImuSource {
   public:
    explicit Imu(NavSystem& s) : s_(s) {}
    Status Read(std::uint64_t t_us, ImuRaw& out) override;

   private:
    NavSystem& s_;
  };
  class Decoder final : public ArrayDecoder {
   public:
    explicit Decoder(NavSystem& s) : s_(s) {}
    Status Decode(const ImuRaw& raw, ImuSample& out) override;

   private:
    NavSystem& s_;
  };
  class Mech final : public Mechanizer {
   public:
    explicit Mech(NavSystem& s) : s_(s) {}
    Status Update(const ImuSample& sample) override;

   private:
    NavSystem& s_;
  };
  class Mag final : public PeriodicHook {
   public:
    explicit Mag(NavSystem& s) : s_(s) {}
    Status Step(UnitContext& unit, std::uint64_t now_us) override;

   private:
    NavSystem& s_;
  };
  class Gps final : public PeriodicHook {
   public:
    explicit Gps(NavSystem& s) : s_(s) {}
    Status Step(UnitContext& unit, std::uint64_t now_us) override;

   private:
    NavSystem& s_;
  };
  class Air final : public PeriodicHook {
   public:
    explicit Air(NavSystem& s) : s_(s) {}
    Status Step(UnitContext& unit, std::uint64_t now_us) override;

   private:
    NavSystem& s_;
  };

  Status Mechanize(const ImuSample& sample);
  // Degraded array mode (nav_health.cpp): refreshes state_.health; the H48C to leave out (0..3), -1 when all
  // four are usable, kArrayUnusable when more than one is faulty.
  int DegradedArray(std::uint64_t t_us);
  Status DecodeDegraded(const ImuRaw& raw, const std::array<math::Vec3<float>, 4>& arr,
                        const math::Vec3<float>& gyro_readings, ImuSample& out);
  NavHealth health_{};
  std::int8_t inflated_for_ = -1;  ///< the H48C whose integrated stuck interval was last added to P (-1 none)
  // Array-rate aiding: the decode's products travel in the ImuSample to the mechanization (FeedArrayRate).
  bool array_aiding_ = false;
  std::uint8_t array_decimation_ = 0;
  float array_w_std_radps2_ = 0.0f;  ///< the array-rate sample's noise scale (Install) [rad/s^2]
  void FeedArrayRate(const ImuSample& sample);
  void TryAlign(const ImuSample& sample);
  void HandleFix(const drivers::nmea::Fix& fix, std::uint64_t first_us, std::uint64_t now_us);
  void UpdateCompass(const MagSample& m, std::uint64_t now_us);
  void UpdateStill(const ImuSample& sample);
  void AlignFromMeans(const ImuSample& sample);
  void PublishIns();
  float DecimalYear() const;

  SensorFeed& feed_;
  NavParams params_;
  NavState state_;
  bool installed_ = false;

  Imu imu_{*this};
  Decoder decoder_{*this};
  Mech mech_{*this};
  Mag mag_{*this};
  Gps gps_{*this};
  Air air_{*this};

  math::GyroArrayImu<float, 4> gyro_array_{};
  math::Imu6<float> gyros_{};
  std::uint64_t last_decode_us_ = 0;
  bool have_decode_time_ = false;
  float triad_[3] = {};
  /// Last decoded specific force, body FRD [m/s^2] (compass levelling; level at rest before the first
  /// sample).
  float last_f_[3] = {0.0f, 0.0f, -math::kStandardGravityF_mps2};

  // The estimator: always the air-data build (math::ins::kNumStatesAir: 16 navigation states + wind north,
  // east and the airspeed scale), so that AIR FUSION needs no second filter in flash or RAM; without airspeed
  // samples its navigation states evolve bit for bit as the 16-state build's (docs/estimator.md, "The unit's
  // airspeed update"). Delayed fusion: a fix reaches HandleFix up to 0.3 s after its time of validity (0.1 s
  // receiver lag + the cycle-close gap of 150 ms + the 20 Hz GPS task's 50 ms), so the filter runs
  // fusion_delay_s behind the newest IMU sample: 0.31 s, set (and explained) in UnitInsParams
  // (unit_ins_params.hpp), through kEkfBuffer = 64 buffered samples (320 ms at 200 Hz).
  math::ins::InsFilter<float, kEkfBuffer, math::ins::kNumStatesAir> ekf_{UnitInsParams<float>(),
                                                                         math::ins::InsAirParams<float>{}};
  AirFusionSettings air_fusion_{};
  std::uint64_t last_airspeed_us_ = 0;
  math::ins::InsOutput<float> out_{};
  std::uint64_t last_mech_us_ = 0;
  bool have_mech_time_ = false;
  std::uint64_t last_baro_us_ = 0;
  std::uint8_t last_fix_mode_ = 0;
  // The estimator's front end (math/ins/front_end.hpp): alignment, still hint, magnetometer gate, with the
  // unit's set (UnitFrontEnd: NavParams' values).
  math::ins::FrontEndParams<float> fe_;
  math::ins::StaticAligner<float> aligner_;
  math::ins::StillGate<float> still_gate_;
  math::ins::MagGate<float> mag_gate_;

  // GPS.
  drivers::nmea::FixAssembler assembler_{};
  bool cycle_open_ = false;
  std::uint64_t cycle_first_us_ = 0;
  std::uint64_t last_sentence_us_ = 0;
  bool have_gps_pos_ = false;
  double gps_lat_deg_ = 0, gps_lon_deg_ = 0;
  float gps_h_m_ = 0;
  std::uint16_t gps_year_ = 0;
  std::uint8_t gps_month_ = 0, gps_day_ = 0;
  float gps_tod_s_ = 0;

  // Compass.
  math::MagneticFieldCache<float> field_{};
  math::MagneticElements<float> elements_{};
  bool have_elements_ = false;

  // Air data.
  math::air::VerticalSpeedFilter<float> vs_{};
  std::uint64_t last_air_us_ = 0;
  bool have_air_time_ = false;
  bool have_humidity_ = false;
  float air_temp_c_ = 15.0f;
  float qnh_pa_ = 101325.0f;
  float imu_temp_c_ = std::numeric_limits<float>::quiet_NaN();  ///< latest DS1620 plate temperature [C]
};

}  // namespace tn::app::nav
