// `tnav ins --imu FILE.tnr`: the unit's own recordings (docs/formats.md) as input to the estimator.
//
// The recording is streamed with host_sim's RecordingReader (one 64 KiB buffer). Each accelerometer-array
// frame is paired with the latest gyro frame at or before it (as app::nav::RecordingFeed does) and decoded
// by the unit's math::GyroArrayImu<double, 4> (array inscribed in the header's cube, LISY300 axes along body
// x, y, z as NavSystem::Install sets them): the specific force at the array centroid and the gyro rate, in
// body FRD. Point samples become increments over the interval ending at each sample by the trapezoid rule.
// The values are used as recorded: a recording made with a calibration applied says so in calibration_id,
// a raw one (0) is raw SI. GPS: the NMEA sentences through drivers/nmea (ParseSentence, FixAssembler: one
// fix per reporting cycle, closed by the next cycle or a 150 ms silence, NavSystem's rule); the time of
// validity is the UTC of the fix when the header knows the start time, else the first sentence of the cycle
// minus the receiver's 0.1 s output lag (NavParams::gps_first_sentence_lag_s). Sigmas as the unit: 1.5 m x
// HDOP horizontal, twice that vertical; RMC speed/track as horizontal velocity (0.2 m/s). Magnetometer in nT
// (body, as recorded); static pressure -> pressure altitude (the filter's baro bias absorbs the datum).
//
// Events come out in time of validity: the source reads kLookaheadUs ahead of the IMU sample it releases,
// so a GPS fix whose sentences arrive up to that late is delivered before the IMU sample following its epoch.
// Memory: the look-ahead window (bounded by kMaxPending events; a recording that needs more is refused).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace tn::host {

struct TnrEvent {
  enum Kind { kImu, kGnss, kMag, kBaro } kind = kImu;
  std::uint64_t t_us = 0;                               // time of validity, recording clock
  double dtheta_rad[3] = {}, dv_mps[3] = {}, dt_s = 0;  // kImu: increments over (t - dt, t], body FRD
  double lat_deg = 0, lon_deg = 0, h_m = 0;             // kGnss: antenna, ellipsoidal height
  double pos_std_m[3] = {};
  bool has_vel = false;
  double vel_ned_mps[3] = {}, vel_std_mps[3] = {};
  double baro_h_m = 0;  // kBaro, pressure altitude
  // The unit's view (SetUnitMode): what NavSystem sees of the same frames, in its precision.
  float f_body_mps2[3] = {}, omega_body_radps[3] = {};  // kImu: the float decode's point samples at t
  float mag_nt[3] = {};                                 // kMag, body [nT] (both views)
  float static_pa = 0;                                  // kBaro
  std::uint64_t arrival_us = 0;                         // kGnss: when the fix's cycle closed
  float speed_mps = 0;                                  // kGnss: RMC ground speed (0 without one)
  // kImu, unit view: an H48C the unit's health monitor has just named faulty, integrated wrong by up to
  // unmodelled_accel_mps2 for unmodelled_s before (InsFilter::AddUnmodelledAccel); 0: none.
  float unmodelled_accel_mps2 = 0, unmodelled_s = 0;
  // kImu, unit view: the full decode's omega omega^T (row-major, (rad/s)^2) and its noise scale, for the
  // array-rate aiding (NavSystem::FeedArrayRate); false after a degraded decode or with faulty gyros.
  bool has_array_rate = false;
  float omega_outer_radps2[9] = {};
  float array_w_std_radps2 = 0;
};

struct TnrStats {
  std::uint64_t imu = 0, gnss = 0, mag = 0, baro = 0;
  std::uint64_t nmea_bad = 0;        // sentences drivers/nmea refused (checksum, fields)
  std::uint64_t no_fix_cycles = 0;   // cycles without a usable 2D/3D position
  std::uint64_t decode_errors = 0;   // array samples the decoder refused
  std::uint32_t damaged_frames = 0;  // skipped by the tolerant reader (CRC, length, truncation)
};

class TnrInsSource {
 public:
  static constexpr std::uint64_t kLookaheadUs = 600000;
  static constexpr std::size_t kMaxPending = 20000;

  TnrInsSource();
  ~TnrInsSource();
  /// Opens and checks the recording: readable, a valid header, a 4-sensor array with a cube side and gyros
  /// (what the navigation needs). Makes one streaming pass for the first usable fix (position and date),
  /// where the WMM2025 declination is evaluated. False with `error` (names the file).
  bool Open(const std::string& path, std::string& error);
  /// Before Open: the unit's view of the recording (NavSystem's rules): the float decode (kImu point samples
  /// in f_body_mps2/omega_body_radps), the fix's time of validity as the first sentence of its cycle minus
  /// the receiver's lag (not its UTC), the vertical velocity sigma 10 m/s, the raw field in nT and the static
  /// pressure. The WMM2025 field at the first fix also gives its strength and dip (field_nt, incl_rad).
  void SetUnitMode(bool unit) { unit_ = unit; }
  double field_nt() const { return field_nt_; }
  double incl_rad() const { return incl_rad_; }
  /// The next event in time order; false at the end (error empty) or on a read error / a recording that
  /// breaks the rules (error names the file and the frame's byte offset).
  bool Next(TnrEvent* e, std::string* error);
  bool has_declination() const { return has_decl_; }
  /// The header says the recording holds GPS sentences.
  bool has_gps() const { return has_gps_; }
  double declination_rad() const { return decl_rad_; }
  const TnrStats& stats() const { return stats_; }
  double progress() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool has_decl_ = false;
  bool has_gps_ = false;
  bool unit_ = false;
  double decl_rad_ = 0, field_nt_ = 0, incl_rad_ = 0;
  TnrStats stats_;
};

/// True when `path` names a tetranav recording (ends in .tnr, or starts with the recording's magic).
bool IsTnrFile(const std::string& path);

}  // namespace tn::host
