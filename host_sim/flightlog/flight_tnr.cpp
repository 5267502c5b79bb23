// Flight log -> tetranav recording (flight_tnr.hpp). What each frame holds is in docs/formats.md
// "A flight as a recording"; the sensor inverses are host_sim/sensor_encode.hpp.
#include "host_sim/flightlog/flight_tnr.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

#include "firmware/app/task_rates.hpp"
#include "host_sim/recording_io.hpp"
#include "math/units.hpp"

namespace tn::flightlog {
namespace {

namespace rec = tn::drivers::recording;

// GPS time (week, time of week) to UTC seconds since 1970: the GPS epoch 1980-01-06 is 315964800 s after the
// Unix epoch; GPS time has run 18 s ahead of UTC since 2017-01-01 (IERS Bulletin C).
constexpr double kGpsEpochUnix_s = 315964800.0;
constexpr double kGpsLeap_s = 18.0;
constexpr double kMaxImuGap_s = 0.05;
// Sea-level density for an indicated airspeed logged without its differential pressure (q = rho0 IAS^2 / 2).
constexpr double kRho0_kgpm3 = 1.225;

class TnrSink : public FlightLogSink {
 public:
  TnrSink(TnrResult* r, tn::host::RecordingWriter* w, double max_duration_s)
      : r_(r), w_(w), max_duration_s_(max_duration_s > 0 ? max_duration_s : 1e300) {}

  void OnImu(const ImuRecord& x) override {
    if (x.instance != r_->sources.imu || !ok_) return;
    double w[3], f[3];
    if (x.has_rate) {
      for (int k = 0; k < 3; ++k) w[k] = x.gyro_body_radps[k], f[k] = x.accel_body_mps2[k];
    } else if (x.has_delta && x.dt_s > 0) {
      for (int k = 0; k < 3; ++k) w[k] = x.dtheta_body_rad[k] / x.dt_s, f[k] = x.dvel_body_mps[k] / x.dt_s;
    } else {
      return;
    }
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(w[k]) || !std::isfinite(f[k])) return;
    }
    if (!have_prev_) {
      have_prev_ = true;
      r_->t0_s = x.t_s;
      Set(prev_, x.t_s, w, f);
      return;
    }
    if (!(x.t_s > prev_.t)) return;
    if (x.t_s - prev_.t > kMaxImuGap_s) {
      // A gap in the log is a gap for the unit too (an IMU dropout), not a straight line across it: the sets
      // resume at the first 200 Hz instant at or after this record, and the angular acceleration restarts.
      ++r_->imu_gaps;
      const double k = std::ceil((x.t_s - r_->t0_s) * kTnrImuRate_hz - 1e-9);
      next_k_ = std::max(next_k_, static_cast<std::uint64_t>(k));
      have_w_ = false;
    }
    // Linear interpolation between the two logged samples around each 200 Hz instant.
    for (;;) {
      const double tg = r_->t0_s + static_cast<double>(next_k_) / kTnrImuRate_hz;
      if (tg > x.t_s || tg - r_->t0_s > max_duration_s_) break;
      const double a = (tg - prev_.t) / (x.t_s - prev_.t);
      double wg[3], fg[3];
      for (int k = 0; k < 3; ++k) {
        wg[k] = prev_.w[k] + a * (w[k] - prev_.w[k]);
        fg[k] = prev_.f[k] + a * (f[k] - prev_.f[k]);
      }
      Emit(tg, wg, fg);
      ++next_k_;
    }
    Set(prev_, x.t_s, w, f);
  }

  void OnMag(const MagRecord& m) override {
    if (m.instance != r_->sources.mag || !Started(m.t_s) || !Later(&t_mag_, m.t_s)) return;
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = r_->hmc5883l.Hmc5883l(m.field_body_ut[k] * 1000.0);
    Hold(tn::host::ValuesFrame(rec::FrameType::kMag, Us(m.t_s, tn::app::kMagRate_hz), v, 3));
    ++r_->mag_frames;
  }

  void OnGps(const GpsRecord& g) override {
    if (g.instance != r_->sources.gps || g.fix_type < 3 || !std::isfinite(g.lat_deg) ||
        !std::isfinite(g.lon_deg) || !std::isfinite(g.alt_msl_m) || !Started(g.t_s) ||
        !Later(&t_gps_, g.t_s)) {
      return;
    }
    tn::host::NmeaFix fix;
    if (std::isfinite(g.gps_week) && std::isfinite(g.gps_tow_s)) {
      fix.unix_s = kGpsEpochUnix_s + g.gps_week * 604800.0 + g.gps_tow_s - kGpsLeap_s;
    } else if (std::isfinite(g.time_utc_us)) {
      fix.unix_s = g.time_utc_us * 1e-6;
    } else {
      return;
    }
    fix.lat_deg = g.lat_deg;
    fix.lon_deg = g.lon_deg;
    fix.alt_msl_m = g.alt_msl_m;
    fix.geoid_sep_m = std::isfinite(g.alt_ellipsoid_m) ? g.alt_ellipsoid_m - g.alt_msl_m : 0.0;
    fix.vel_north_mps = std::isfinite(g.vel_ned_mps[0]) ? g.vel_ned_mps[0] : 0.0;
    fix.vel_east_mps = std::isfinite(g.vel_ned_mps[1]) ? g.vel_ned_mps[1] : 0.0;
    // ArduPilot's status numbering to GGA quality: 4 DGPS -> 2, 5 RTK float -> 5, 6 RTK fixed -> 4.
    fix.quality = g.fix_type == 4 ? 2 : g.fix_type == 5 ? 5 : g.fix_type == 6 ? 4 : 1;
    fix.sats = g.num_sats;
    fix.hdop = std::isfinite(g.hdop) ? g.hdop : 1.0;
    std::string gga, rmc, gsa;
    tn::host::NmeaFixSentences(fix, gga, rmc, gsa);
    const std::uint64_t t_us = Us(g.t_s, tn::app::kGpsRate_hz);
    Hold(tn::host::TextFrame(t_us, gga));
    Hold(tn::host::TextFrame(t_us, rmc));
    Hold(tn::host::TextFrame(t_us, gsa));
    ++r_->gps_fixes;
  }

  void OnAirspeed(const AirspeedRecord& a) override {
    if (a.instance != 0) return;
    if (std::isfinite(a.diff_pressure_pa)) {
      diff_pa_ = a.diff_pressure_pa;
    } else if (std::isfinite(a.ias_mps)) {
      diff_pa_ = 0.5 * kRho0_kgpm3 * a.ias_mps * a.ias_mps;
    }
  }

  void OnBaro(const BaroRecord& b) override {
    if (b.instance != r_->sources.baro || !Started(b.t_s) || !Later(&t_baro_, b.t_s)) return;
    double p_pa = b.pressure_pa, t_k = 0;
    if (!std::isfinite(p_pa)) {
      if (!std::isfinite(b.alt_m)) return;
      tn::host::Troposphere(b.alt_m, p_pa, t_k);
    } else {
      t_k = 288.15 - 0.0065 * tn::host::TroposphereHeight_m(p_pa);
    }
    const double t_c = std::isfinite(b.temperature_c) ? b.temperature_c : t_k - 273.15;
    const double v[3] = {r_->scp1000.Scp1000Pressure(p_pa), r_->mpxv7002.Mpxv7002(diff_pa_),
                         r_->scp1000.Scp1000Temperature(t_c)};
    Hold(tn::host::ValuesFrame(rec::FrameType::kAir, Us(b.t_s, tn::app::kAirRate_hz), v, 3));
    ++r_->air_frames;
  }

  /// Writes what is still held at the end of the log, up to the last set: the recording ends with its last
  /// 200 Hz set (what follows it would be read by one replay and not by another).
  void Flush() {
    Release(last_set_us_ + 1);
    held_.clear();
  }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }

 private:
  struct Sample {
    double t = 0, w[3] = {0, 0, 0}, f[3] = {0, 0, 0};
  };
  static void Set(Sample& s, double t, const double* w, const double* f) {
    s.t = t;
    for (int k = 0; k < 3; ++k) s.w[k] = w[k], s.f[k] = f[k];
  }
  bool Started(double t_s) const {
    return have_prev_ && t_s >= r_->t0_s && t_s - r_->t0_s <= max_duration_s_;
  }
  static bool Later(double* last, double t) {
    if (!(t > *last)) return false;
    *last = t;
    return true;
  }
  // A sensor record's time on the recording: the first release, at or after its log time, of the unit's task
  // that reads that sensor (task_rates.hpp: magnetometer 50 Hz, air data 25 Hz, GPS 20 Hz). A stamp between
  // two releases would be taken by a task that runs on time and missed by one that starts a few milliseconds
  // late (behind the 200 Hz chain on the board), so host and target replays would part; on a release both
  // take it.
  std::uint64_t Us(double t_s, std::uint32_t task_rate_hz) const {
    const std::uint64_t period_us = 1000000u / task_rate_hz;
    // A record logged after IMU samples younger than it (ArduPilot stamps GPS with its own boot-time field)
    // goes after the sets already written: the target's feed reads frames in file order, so an older frame
    // behind younger sets would reach it later than the host's look-ahead reader delivers it.
    const auto us = std::max(static_cast<std::uint64_t>(std::llround((t_s - r_->t0_s) * 1e6)), last_set_us_);
    return (us + period_us - 1) / period_us * period_us;
  }
  void Write(const rec::Frame& f) {
    if (ok_ && !w_->Write(f, error_)) ok_ = false;
  }
  // The other sensors' frames wait until the 200 Hz sets before them are written (the sets lag the log by one
  // logged IMU interval, as they are interpolated): the file is then in time order, as the unit writes it and
  // as the target's replay feed, which serves frames in file order, needs it. Bounded: a backlog beyond
  // kMaxHeld (an IMU silent for minutes) is written as it is.
  void Hold(const rec::Frame& f) {
    // In time order (the task grids differ, so a later record can have an earlier stamp); equal stamps keep
    // their arrival order (a fix's GGA, RMC, GSA).
    const auto at = std::upper_bound(held_.begin(), held_.end(), f.t_us,
                                     [](std::uint64_t t, const rec::Frame& h) { return t < h.t_us; });
    held_.insert(at, f);
    if (held_.size() > kMaxHeld) Release(~std::uint64_t{0}, 1);
  }
  // Frames stamped exactly at a set's instant follow the set (as in the synthetic recording).
  void Release(std::uint64_t before_us, std::size_t at_most = ~std::size_t{0}) {
    while (!held_.empty() && held_.front().t_us < before_us && at_most-- > 0) {
      Write(held_.front());
      held_.pop_front();
    }
  }
  static constexpr std::size_t kMaxHeld = 4096;

  // One 200 Hz set: the array at its tetrahedron positions, the three gyros, the triad.
  void Emit(double tg, const double w[3], const double f[3]) {
    constexpr double kDt = 1.0 / kTnrImuRate_hz;
    // Angular acceleration: the backward difference of the interpolated rate through a first-order low-pass
    // (cut-off kTnrAlphaCutoff_hz): the difference alone amplifies the logged gyro noise by 1/dt.
    const double beta = 1.0 - std::exp(-kTwoPiCutoffDt());
    if (have_w_) {
      for (int k = 0; k < 3; ++k) alpha_[k] += beta * ((w[k] - w_last_[k]) / kDt - alpha_[k]);
    }
    for (int k = 0; k < 3; ++k) w_last_[k] = w[k];
    have_w_ = true;
    double r_body_m[4][3], arr[12];
    tn::host::TetrahedronPositions(kTnrCubeSide_m, r_body_m);
    tn::host::ArraySpecificForce(f, w, alpha_, r_body_m, arr);
    for (double& a : arr) a = r_->h48c.H48c(a);
    double gy[3], tri[3];
    for (int k = 0; k < 3; ++k) {
      gy[k] = r_->lisy300.Lisy300(w[k]);
      tri[k] = r_->h48c.H48c(f[k]);
    }
    const std::uint64_t t_us = static_cast<std::uint64_t>(next_k_) * 1000000u / kTnrImuRate_hz;
    Release(t_us);
    last_set_us_ = t_us;
    Write(tn::host::ValuesFrame(rec::FrameType::kAccelArray, t_us, arr, 12));
    Write(tn::host::ValuesFrame(rec::FrameType::kGyro, t_us, gy, 3));
    Write(tn::host::ValuesFrame(rec::FrameType::kAccelTriad, t_us, tri, 3));
    ++r_->imu_samples;
    r_->t1_s = tg;
  }
  static double kTwoPiCutoffDt() { return tn::math::kTwoPi * kTnrAlphaCutoff_hz / kTnrImuRate_hz; }

  TnrResult* r_;
  tn::host::RecordingWriter* w_;
  double max_duration_s_;
  bool ok_ = true;
  std::string error_;
  bool have_prev_ = false, have_w_ = false;
  Sample prev_;
  std::uint64_t next_k_ = 0;
  double w_last_[3] = {0, 0, 0}, alpha_[3] = {0, 0, 0};
  double t_mag_ = -1e300, t_gps_ = -1e300, t_baro_ = -1e300;
  double diff_pa_ = 0;
  std::deque<rec::Frame> held_;
  std::uint64_t last_set_us_ = 0;
};

}  // namespace

bool ExportFlightTnr(const std::string& path, const std::string& out_tnr, const ImportOptions& opts,
                     double max_duration_s, TnrResult* result, std::string* err) {
  *result = TnrResult{};
  if (!ChooseImportSources(path, opts, &result->sources, err)) return false;
  const ImportResult& src = result->sources;
  const FlightSummary& s = src.summary;
  if (s.imu.find(src.imu) == s.imu.end() && s.imu_delta.find(src.imu) == s.imu_delta.end()) {
    *err = "'" + path + "': IMU instance " + std::to_string(src.imu) + " has no rate or increment records";
    return false;
  }
  const auto rate = [](const std::map<int, StreamStats>& m, int inst) {
    const auto it = m.find(inst);
    return it == m.end() ? 0 : static_cast<int>(std::lround(it->second.Rate_hz()));
  };
  rec::FileHeader h;
  h.sensor_set = rec::kSensorAccelArray | rec::kSensorGyro | rec::kSensorAccelTriad;
  if (src.mag >= 0) h.sensor_set |= rec::kSensorMag;
  if (src.gps >= 0) h.sensor_set |= rec::kSensorGps;
  if (src.baro >= 0) h.sensor_set |= rec::kSensorAir;
  h.array_sensor_count = 4;
  h.array_cube_side_m = static_cast<float>(kTnrCubeSide_m);
  h.accel_rate_hz = kTnrImuRate_hz;
  h.gyro_rate_hz = kTnrImuRate_hz;
  h.mag_rate_hz = static_cast<std::uint16_t>(rate(s.mag, src.mag));
  h.air_rate_hz = static_cast<std::uint16_t>(rate(s.baro, src.baro));
  // Three sentences of about 70 bytes per fix at up to 10 Hz need more than 4800 baud.
  h.gps_baud = 38400;
  std::snprintf(h.description, sizeof h.description, "flight log");
  // start_unix_s stays 0 (unknown): the header precedes the frames, and the UTC time and date reach the unit
  // in the RMC sentences, as from its receiver.
  tn::host::RecordingWriter w;
  std::string e;
  if (!w.Open(out_tnr, h, e)) {
    *err = e;
    return false;
  }
  TnrSink sink(result, &w, max_duration_s);
  ReadReport second;
  if (!ReadFlightLog(path, sink, second)) {
    *err = second.first_error;
    return false;
  }
  sink.Flush();
  if (!sink.ok()) {
    *err = sink.error();
    return false;
  }
  if (result->imu_samples == 0) {
    *err = "'" + path + "': no IMU sample of instance " + std::to_string(src.imu) + " could be encoded";
    return false;
  }
  if (!w.Commit(e)) {
    *err = e;
    return false;
  }
  return true;
}

}  // namespace tn::flightlog
