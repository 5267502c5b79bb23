// Flight-log summary and import into the text set of `tnav ins` (flight_import.hpp; formats:
// docs/flight_logs.md).
#include "host_sim/flightlog/flight_import.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "host_sim/host_io.hpp"
#include "host_sim/json_text.hpp"
#include "math/civil_time.hpp"
#include "math/geodesy.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::flightlog {
namespace {

constexpr const char* kReferencePreference[] = {"XKF1", "NKF1", "EKF1"};  // newest EKF first
constexpr double kOriginSkip_s = 30.0;     // fixes this long after the first one fit the origin (EKF settled)
constexpr double kOriginMatch_s = 0.2;     // a fix pairs with the EKF row at most this far from it
constexpr double kGnssSigmaFloor_m = 0.5;  // the receiver's accuracies are floored (meta.json says so)
constexpr double kGnssSigmaFloorV_m = 1.0;
constexpr double kGnssSigmaFloor_mps = 0.1;
constexpr double kHdopSigma_m = 1.5;  // without accuracies: sigH = max(1.5, 1.5 HDop), sigD = 2 sigH
constexpr double kHdopSigma_mps = 0.3;

// Physically impossible rows: skipped, counted and reported (meta.json "skipped_rows", the tools' stderr),
// the rest of the log used. The bounds lie beyond what any sensor in these logs can report, so a real reading
// is never lost: gyros range to 2,000 deg/s, accelerometers to 16-32 g, magnetometers saturate by 8-16 G, a
// GPS receiver stops above 515 m/s (its export limit), and the Earth's field is 22-67 uT.
constexpr double kMaxRate_radps = 70.0;                      // 4,000 deg/s
constexpr double kMaxSpecificForce_mps2 = 490.0;             // 50 g
constexpr double kMinField_ut = 1.0, kMaxField_ut = 2000.0;  // 20 G
constexpr double kMaxGnssSpeed_mps = 1000.0;
constexpr double kMinAlt_m = -1000.0,
                 kMaxAlt_m = 80000.0;       // GNSS MSL and baro heights (1976 atmosphere: 86 km)
constexpr double kMaxStatic_Pa = 120000.0;  // sea-level record 108.4 kPa
constexpr double kMaxIas_mps = 300.0;       // tnav ins --airspeed's range

std::string Fmt(const char* format, double a, double b = 0.0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

double Norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/// Why an IMU rate row cannot be (empty: it can).
std::string ImpossibleImu(const ImuRecord& x) {
  if (!tn::math::AllFiniteN(x.gyro_body_radps, 3) || !tn::math::AllFiniteN(x.accel_body_mps2, 3))
    return "non-finite rate or specific force";
  if (Norm3(x.gyro_body_radps) > kMaxRate_radps)
    return Fmt("angular rate %.0f deg/s > %.0f", Norm3(x.gyro_body_radps) * tn::math::kDegPerRad,
               kMaxRate_radps * tn::math::kDegPerRad);
  if (Norm3(x.accel_body_mps2) > kMaxSpecificForce_mps2)
    return Fmt("specific force %.0f m/s^2 > %.0f", Norm3(x.accel_body_mps2), kMaxSpecificForce_mps2);
  return "";
}

std::string ImpossibleDelta(const ImuRecord& x) {
  if (!tn::math::AllFiniteN(x.dtheta_body_rad, 3) || !tn::math::AllFiniteN(x.dvel_body_mps, 3))
    return "non-finite delta angle or velocity";
  return "";
}

std::string ImpossibleGps(const GpsRecord& g) {
  if (!std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg) || !std::isfinite(g.alt_msl_m) ||
      !tn::math::AllFiniteN(g.vel_ned_mps, 3))
    return "non-finite position or velocity in a 3D fix";
  if (std::fabs(g.lat_deg) > 90.0 || std::fabs(g.lon_deg) > 180.0)
    return Fmt("latitude %.6f / longitude %.6f deg beyond +-90 / +-180", g.lat_deg, g.lon_deg);
  if (g.alt_msl_m < kMinAlt_m || g.alt_msl_m > kMaxAlt_m)
    return Fmt("height %.1f m outside [%.0f, 80000]", g.alt_msl_m, kMinAlt_m);
  if (Norm3(g.vel_ned_mps) > kMaxGnssSpeed_mps)
    return Fmt("speed %.1f m/s > %.0f", Norm3(g.vel_ned_mps), 1000);
  return "";
}

std::string ImpossibleMag(const MagRecord& m) {
  if (!tn::math::AllFiniteN(m.field_body_ut, 3)) return "non-finite field";
  const double b = Norm3(m.field_body_ut);
  if (b < kMinField_ut || b > kMaxField_ut) return Fmt("field %.2f uT outside [%.0f, 2000]", b, kMinField_ut);
  return "";
}

std::string ImpossibleBaro(const BaroRecord& b) {
  if (!std::isfinite(b.alt_m)) return "non-finite height";
  if (b.alt_m < kMinAlt_m || b.alt_m > kMaxAlt_m)
    return Fmt("height %.1f m outside [%.0f, 80000]", b.alt_m, kMinAlt_m);
  if (std::isfinite(b.pressure_pa) && !(b.pressure_pa > 0.0 && b.pressure_pa <= kMaxStatic_Pa))
    return Fmt("static pressure %.1f Pa outside (0, %.0f]", b.pressure_pa, kMaxStatic_Pa);
  return "";
}

/// A record without IAS but with a differential pressure (PX4's differential_pressure topic) is no airspeed
/// row, not an impossible one: the caller leaves it out uncounted.
std::string ImpossibleAirspeed(const AirspeedRecord& a) {
  if (!std::isfinite(a.ias_mps)) return std::isfinite(a.diff_pressure_pa) ? "" : "non-finite IAS";
  if (a.ias_mps < 0.0) return Fmt("IAS %.2f m/s < 0", a.ias_mps);
  if (a.ias_mps > kMaxIas_mps) return Fmt("IAS %.1f m/s > %.0f", a.ias_mps, kMaxIas_mps);
  return "";
}

// Metres north/east per degree at a latitude (WGS84 radii of curvature).
void MetresPerDeg(double lat_deg, double h_m, double* north, double* east) {
  const double sl = std::sin(lat_deg * tn::math::kRadPerDeg);
  *north = (tn::math::MeridianRadiusFromSin_m<double>(sl) + h_m) * tn::math::kRadPerDeg;
  *east = (tn::math::PrimeVerticalRadiusFromSin_m<double>(sl) + h_m) * tn::math::kRadPerDeg *
          std::cos(lat_deg * tn::math::kRadPerDeg);
}

std::string VehicleOf(const std::string& firmware) {
  for (const char* v : {"Copter", "Plane", "Rover", "Sub", "Tracker", "Blimp", "Heli"}) {
    if (firmware.find(v) != std::string::npos) return v;
  }
  return "";
}

// Pass 1: counts, spans, instances, parameters, texts and the fitted EKF origin.
class SummarySink : public FlightLogSink {
 public:
  explicit SummarySink(FlightSummary* s) : s_(s) {}
  void OnImu(const ImuRecord& r) override {
    (r.has_delta && !r.has_rate ? s_->imu_delta : s_->imu)[r.instance].Add(r.t_s);
  }
  void OnGps(const GpsRecord& r) override {
    s_->gps[r.instance].Add(r.t_s);
    if (r.fix_type < 3 || !std::isfinite(r.lat_deg) || !std::isfinite(r.lon_deg)) return;
    s_->gps_fix.Add(r.t_s);
    if (!std::isfinite(s_->gps_week) && std::isfinite(r.gps_week) && r.gps_week > 0)
      s_->gps_week = r.gps_week;
    // PX4 logs UTC instead: GPS time = UTC + 18 s (the leap seconds since 2017) from 1980-01-06.
    if (!std::isfinite(s_->gps_week) && std::isfinite(r.time_utc_us) && r.time_utc_us > 1e15)
      s_->gps_week = std::floor((r.time_utc_us * 1e-6 - 315964800.0 + 18.0) / 604800.0);
    if (r.instance != 0 || r.t_s < s_->gps_fix.t0_s + kOriginSkip_s) return;
    for (auto& [name, o] : origin_) {
      if (!(std::fabs(r.t_s - o.t_s) <= kOriginMatch_s) || !tn::math::AllFiniteN(o.pos_ned_m, 3) ||
          !std::isfinite(r.alt_msl_m))
        continue;
      double mn = 0, me = 0;
      MetresPerDeg(r.lat_deg, r.alt_msl_m, &mn, &me);
      o.sum_lat += r.lat_deg - o.pos_ned_m[0] / mn;
      o.sum_lon += r.lon_deg - o.pos_ned_m[1] / me;
      o.sum_alt += r.alt_msl_m + o.pos_ned_m[2];
      ++o.n;
    }
  }
  void OnMag(const MagRecord& r) override { s_->mag[r.instance].Add(r.t_s); }
  void OnBaro(const BaroRecord& r) override { s_->baro[r.instance].Add(r.t_s); }
  void OnAirspeed(const AirspeedRecord& r) override { s_->airspeed[r.instance].Add(r.t_s); }
  void OnOnboard(const OnboardRecord& r) override {
    if (r.instance != 0) return;
    if (std::strcmp(r.source, "ORGN") == 0) {
      if (!s_->origin_logged && std::isfinite(r.lat_deg) && std::isfinite(r.lon_deg)) {
        s_->origin_logged = s_->have_origin = true;
        s_->origin_lat_deg = r.lat_deg;
        s_->origin_lon_deg = r.lon_deg;
        s_->origin_alt_m = r.alt_msl_m;
      }
      return;
    }
    s_->onboard[r.source].Add(r.t_s);
    if (tn::math::AllFiniteN(r.pos_ned_m, 3)) {
      Origin& o = origin_[r.source];
      o.t_s = r.t_s;
      for (int k = 0; k < 3; ++k) o.pos_ned_m[k] = r.pos_ned_m[k];
    }
  }
  void OnParam(double, const std::string& name, double value) override {
    if (s_->params.size() < kMaxParams || s_->params.count(name)) s_->params[name] = value;
  }
  void OnInfo(const std::string& key, const std::string& value) override {
    if (key == "firmware" && s_->firmware.empty()) s_->firmware = value;
    if (key != "message") return;
    if (s_->texts.size() < FlightSummary::kMaxTexts) s_->texts.push_back(value);
    if (s_->firmware.empty() && (value.rfind("APM:", 0) == 0 || value.rfind("Ardu", 0) == 0))
      s_->firmware = value;
    if (s_->frame.empty() && value.rfind("Frame: ", 0) == 0) s_->frame = value.substr(7);
  }
  void OnMessage(const std::string& type, int instance, double t_s) override {
    if (s_->message_counts.size() < kMaxTypes || s_->message_counts.count(type)) ++s_->message_counts[type];
    if (instance > 0 && s_->message_counts.size() < kMaxTypes)
      ++s_->message_counts[type + "[" + std::to_string(instance) + "]"];
    if (std::isfinite(t_s) && t_s > 0) s_->all.Add(t_s);
  }
  void Finish() {
    if (s_->have_origin) return;
    for (const char* name : kReferencePreference) {
      const auto it = origin_.find(name);
      if (it == origin_.end() || it->second.n == 0) continue;
      const double n = static_cast<double>(it->second.n);
      s_->have_origin = true;
      s_->origin_lat_deg = it->second.sum_lat / n;
      s_->origin_lon_deg = it->second.sum_lon / n;
      s_->origin_alt_m = it->second.sum_alt / n;
      s_->origin_pairs = it->second.n;
      return;
    }
  }

 private:
  static constexpr std::size_t kMaxParams =
      4096;  // ArduPilot has ~1,500; the bound keeps a damaged log small
  static constexpr std::size_t kMaxTypes = 1024;
  struct Origin {
    double t_s = -1e300;
    double pos_ned_m[3] = {kAbsent, kAbsent, kAbsent};
    double sum_lat = 0, sum_lon = 0, sum_alt = 0;
    std::uint64_t n = 0;
  };
  FlightSummary* s_;
  std::map<std::string, Origin> origin_;  // by source message (at most the three EKF1 kinds)
};

int ChooseInstance(const std::map<int, StreamStats>& m, int wanted) {
  if (wanted >= 0) return m.count(wanted) ? wanted : -2;
  return m.empty() ? -1 : m.begin()->first;
}

std::string Instances(const std::map<int, StreamStats>& m) {
  std::string s;
  for (const auto& kv : m) s += (s.empty() ? "" : " ") + std::to_string(kv.first);
  return s.empty() ? "none" : s;
}

// Pass 2: the text set.
// One text row built with std::to_chars: the characters of printf's "%.Nf" and "%.Ne" (the standard defines
// to_chars with a precision as printf in the C locale), without glibc printf's exact-decimal cost, which was
// a sixth of `tnav ins --log`. Cells are separated by one blank; Write() ends the row.
class RowText {
 public:
  RowText& Fixed(double v, int decimals) { return Put(v, std::chars_format::fixed, decimals); }
  RowText& Sci(double v, int digits) { return Put(v, std::chars_format::scientific, digits); }
  RowText& Int(int v) {
    Blank();
    n_ = static_cast<std::size_t>(std::to_chars(buf_ + n_, buf_ + kCap, v).ptr - buf_);
    return *this;
  }
  RowText& Text(const char* t) {
    Blank();
    const std::size_t len = std::min(std::strlen(t), kCap - n_);
    std::memcpy(buf_ + n_, t, len);
    n_ += len;
    return *this;
  }
  void Write(std::FILE* f) {
    buf_[n_++] = '\n';
    std::fwrite(buf_, 1, n_, f);
    n_ = 0;
  }

 private:
  static constexpr std::size_t kCap = 1400;  // 13 cells of up to 100 characters, and the line end
  void Blank() {
    if (n_ > 0) buf_[n_++] = ' ';
  }
  RowText& Put(double v, std::chars_format fmt, int precision) {
    Blank();
    const std::to_chars_result r = std::to_chars(buf_ + n_, buf_ + kCap - 1, v, fmt, precision);
    if (r.ec == std::errc()) {
      n_ = static_cast<std::size_t>(r.ptr - buf_);
    } else {  // a cell longer than 100 characters (|v| > 1e90 in fixed): printf's own digits, cut
      const int k =
          std::snprintf(buf_ + n_, 100, fmt == std::chars_format::fixed ? "%.*f" : "%.*e", precision, v);
      n_ += static_cast<std::size_t>(std::min(k, 99));
    }
    return *this;
  }
  char buf_[kCap + 1];
  std::size_t n_ = 0;
};

class ImportSink : public FlightLogSink {
 public:
  ImportSink(ImportResult* r, std::FILE* imu, std::FILE* gnss, std::FILE* mag, std::FILE* baro,
             std::FILE* air, std::FILE* ref)
      : r_(r), imu_(imu), gnss_(gnss), mag_(mag), baro_(baro), air_(air), ref_(ref) {
    const FlightSummary& s = r->summary;
    week_ =
        std::isfinite(s.gps_week) && s.gps_week > 0 && s.gps_week < 1e6 ? static_cast<int>(s.gps_week) : 0;
  }

  void OnImu(const ImuRecord& x) override {
    if (x.instance != r_->imu) return;
    if (r_->imu_from_deltas) {
      if (!x.has_delta || x.has_rate) return;
      if (Skip("imu", x.t_s, ImpossibleDelta(x)) || !Increasing(&t_imu_, x.t_s)) return;
      Row(imu_, x.t_s, x.dtheta_body_rad, x.dvel_body_mps);
      ++r_->imu_rows;
      return;
    }
    if (!x.has_rate || Skip("imu", x.t_s, ImpossibleImu(x))) return;
    if (!started_imu_) {
      first_imu_ = x;  // its interval is the next one's: held until that sample arrives
      started_imu_ = have_first_imu_ = true;
      t_imu_ = x.t_s;
      return;
    }
    if (!(x.t_s > t_imu_)) {
      ++r_->dropped_rows;
      return;
    }
    if (have_first_imu_) {
      WriteRate(first_imu_, x.t_s - first_imu_.t_s);
      have_first_imu_ = false;
    }
    WriteRate(x, x.t_s - t_imu_);
    t_imu_ = x.t_s;
  }

  void OnGps(const GpsRecord& g) override {
    if (g.instance != r_->gps || g.fix_type < 3 || Skip("gnss", g.t_s, ImpossibleGps(g))) return;
    if (!Increasing(&t_gps_, g.t_s)) return;
    double sh, sv, ss;
    if (std::isfinite(g.hacc_m) && std::isfinite(g.vacc_m) && std::isfinite(g.sacc_mps)) {
      sh = std::max(g.hacc_m, kGnssSigmaFloor_m);
      sv = std::max(g.vacc_m, kGnssSigmaFloorV_m);
      ss = std::max(g.sacc_mps, kGnssSigmaFloor_mps);
      ++gnss_with_acc_;
    } else {
      sh = std::max(kHdopSigma_m, kHdopSigma_m * (std::isfinite(g.hdop) ? g.hdop : 1.0));
      sv = 2.0 * sh;
      ss = kHdopSigma_mps;
    }
    row_.Fixed(g.t_s, 4).Fixed(g.lat_deg, 9).Fixed(g.lon_deg, 9).Fixed(g.alt_msl_m, 3);
    row_.Fixed(sh, 3).Fixed(sh, 3).Fixed(sv, 3);
    row_.Fixed(g.vel_ned_mps[0], 3).Fixed(g.vel_ned_mps[1], 3).Fixed(g.vel_ned_mps[2], 3);
    row_.Fixed(ss, 3).Fixed(ss, 3).Fixed(ss, 3).Write(gnss_);
    ++r_->gnss_rows;
  }
  void OnMag(const MagRecord& m) override {
    if (m.instance != r_->mag || Skip("mag", m.t_s, ImpossibleMag(m)) || !Increasing(&t_mag_, m.t_s)) return;
    row_.Fixed(m.t_s, 4).Fixed(m.field_body_ut[0], 3).Fixed(m.field_body_ut[1], 3);
    row_.Fixed(m.field_body_ut[2], 3).Write(mag_);
    ++r_->mag_rows;
  }
  void OnBaro(const BaroRecord& b) override {
    if (b.instance != r_->baro || Skip("baro", b.t_s, ImpossibleBaro(b)) || !Increasing(&t_baro_, b.t_s))
      return;
    row_.Fixed(b.t_s, 4).Fixed(b.alt_m, 3).Write(baro_);
    ++r_->baro_rows;
  }
  void OnAirspeed(const AirspeedRecord& a) override {
    if (a.instance != 0 || Skip("airspeed", a.t_s, ImpossibleAirspeed(a)) || !std::isfinite(a.ias_mps) ||
        !Increasing(&t_air_, a.t_s)) {
      return;
    }
    std::fprintf(air_, "%.4f %.3f %.4f\n", a.t_s, a.ias_mps,
                 std::isfinite(a.diff_pressure_pa) ? a.diff_pressure_pa : 0.0);
    ++r_->airspeed_rows;
  }
  void OnOnboard(const OnboardRecord& o) override {
    if (o.instance != 0 || r_->reference_source != o.source || !Increasing(&t_ref_, o.t_s)) return;
    const FlightSummary& s = r_->summary;
    double lat = kAbsent, lon = kAbsent, h = kAbsent;
    if (std::isfinite(o.lat_deg)) {
      lat = o.lat_deg;
      lon = o.lon_deg;
      h = o.alt_msl_m;
    } else if (s.have_origin && tn::math::AllFiniteN(o.pos_ned_m, 3)) {
      double mn = 0, me = 0;
      MetresPerDeg(s.origin_lat_deg, s.origin_alt_m, &mn, &me);
      lat = s.origin_lat_deg + o.pos_ned_m[0] / mn;
      lon = s.origin_lon_deg + o.pos_ned_m[1] / me;
      h = s.origin_alt_m - o.pos_ned_m[2];
    }
    row_.Int(week_).Fixed(o.t_s, 4);
    Cell(lat, 9);
    Cell(lon, 9);
    Cell(h, 3);
    for (int k = 0; k < 3; ++k) Cell(o.vel_ned_mps[k], 4);
    Cell(o.roll_rad * tn::math::kDegPerRad, 4);
    Cell(o.pitch_rad * tn::math::kDegPerRad, 4);
    Cell(tn::math::Wrap180Deg(o.yaw_rad * tn::math::kDegPerRad), 4);
    row_.Write(ref_);
    ++r_->reference_rows;
  }

  std::uint64_t gnss_with_acc() const { return gnss_with_acc_; }

 private:
  /// True (the row counted in skipped[source]) when `why` says the row is impossible.
  bool Skip(const char* source, double t_s, const std::string& why) {
    if (why.empty()) return false;
    r_->skipped[source].Add(t_s, why);
    return true;
  }
  bool Increasing(double* last, double t) {
    if (std::isfinite(t) && t > *last) {
      *last = t;
      return true;
    }
    ++r_->dropped_rows;
    return false;
  }
  void Cell(double v, int decimals) {
    if (std::isfinite(v)) {
      row_.Fixed(v, decimals);
    } else {
      row_.Text("nan");
    }
  }
  void Row(std::FILE* f, double t, const double* a, const double* b) {
    row_.Fixed(t, 4).Sci(a[0], 9).Sci(a[1], 9).Sci(a[2], 9).Sci(b[0], 9).Sci(b[1], 9).Sci(b[2], 9).Write(f);
  }
  // Rates and specific force sampled at t, held over the interval ending at t (the logs lose what happened
  // between samples: coning and sculling).
  void WriteRate(const ImuRecord& x, double dt) {
    double da[3], dv[3];
    for (int k = 0; k < 3; ++k) {
      da[k] = x.gyro_body_radps[k] * dt;
      dv[k] = x.accel_body_mps2[k] * dt;
    }
    if (!tn::math::AllFiniteN(da, 3) || !tn::math::AllFiniteN(dv, 3)) {  // a finite rate over a huge interval
      Skip("imu", x.t_s, "non-finite increment");
      return;
    }
    Row(imu_, x.t_s, da, dv);
    ++r_->imu_rows;
  }

  ImportResult* r_;
  std::FILE *imu_, *gnss_, *mag_, *baro_, *air_, *ref_;
  RowText row_;  // the row being written (one at a time)
  int week_ = 0;
  bool have_first_imu_ = false, started_imu_ = false;
  ImuRecord first_imu_;
  double t_imu_ = -1e300, t_gps_ = -1e300, t_mag_ = -1e300, t_baro_ = -1e300, t_air_ = -1e300,
         t_ref_ = -1e300;
  std::uint64_t gnss_with_acc_ = 0;
};

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// meta.json, part by part: where the data came from and the time base, the flight's date.
std::string MetaSource(const std::string& path, const FlightSummary& s) {
  std::string j;
  j += " \"source\": {\"file\": " + tn::host::JsonString(path) +
       ", \"format\": " + tn::host::JsonString(FormatName(s.report.format)) +
       ", \"firmware\": " + tn::host::JsonString(s.firmware) +
       ", \"vehicle\": " + tn::host::JsonString(s.vehicle) + ", \"frame\": " + tn::host::JsonString(s.frame) +
       "},\n";
  j += " \"time_base\": \"t = log time, s since boot (TimeUS/1e6, or TimeMS/1e3 in older logs; GPS: its "
       "boot-time "
       "field T or TimeUS)\",\n";
  // The flight's date for the field model (`tnav ins --mag`): the first day of the first fix's GPS week.
  if (std::isfinite(s.gps_week) && s.gps_week > 0 && s.gps_week < 20000) {
    int y = 0, mo = 0, d = 0;
    tn::math::CivilFromDays(tn::math::DaysFromGpsWeek(static_cast<std::int64_t>(s.gps_week)), y, mo, d);
    char b[160];
    std::snprintf(
        b, sizeof b,
        " \"gps_week\": %.0f, \"date\": \"%04d-%02d-%02d\", \"date_rule\": \"the first day of the first "
        "fix's GPS week\",\n",
        s.gps_week, y, mo, d);
    j += b;
  }
  return j;
}

// The IMU and GNSS files: columns, instance, rows, what they were made from.
std::string MetaImuGnss(const ImportResult& r, std::uint64_t gnss_with_acc) {
  const FlightSummary& s = r.summary;
  const auto stat = [](const std::map<int, StreamStats>& m, int inst) {
    const auto it = m.find(inst);
    return it == m.end() ? StreamStats{} : it->second;
  };
  const StreamStats imu = stat(r.imu_from_deltas ? s.imu_delta : s.imu, r.imu);
  std::string j;
  j += " \"imu\": {\"file\": \"imu.txt\", \"columns\": \"t dthx dthy dthz dvx dvy dvz (s, rad, m/s)\", "
       "\"instance\": " +
       std::to_string(r.imu) + ", \"rows\": " + std::to_string(r.imu_rows) +
       ", \"rate_hz\": " + Num(imu.Rate_hz()) +
       ", \"frame\": \"body FRD as logged (ArduPilot rotates by AHRS_ORIENTATION before logging)\", " +
       (r.imu_from_deltas ? "\"from\": \"IMT DelAX..Z (rad), DelVX..Z (m/s): the logged increments\""
                          : "\"from\": \"IMU GyrX..Z (rad/s), AccX..Z (m/s^2)\", \"conversion\": \"increment "
                            "= value at t[k] x "
                            "(t[k] - t[k-1]); the first row x (t[1] - t[0])\"") +
       "},\n";
  j += " \"gnss\": {\"file\": \"gnss.txt\", \"columns\": \"t lat lon h sigN sigE sigD vN vE vD sigvN sigvE "
       "sigvD "
       "(s, deg, deg, m, m, m/s)\", \"instance\": " +
       std::to_string(r.gps) + ", \"rows\": " + std::to_string(r.gnss_rows) +
       ", \"from\": \"GPS Status >= 3: Lat, Lng, Alt (MSL); vN = Spd cos(GCrs), vE = Spd sin(GCrs), vD = VZ "
       "(down-positive)\", \"sigma\": \"with accuracies (GPA HAcc/VAcc/SAcc or UBX3 hAcc/vAcc/sAcc, the "
       "record "
       "nearest in time): sigN = sigE = max(HAcc, 0.5) m, sigD = max(VAcc, 1.0) m, sig v = max(SAcc, 0.1) "
       "m/s; "
       "without: sigN = sigE = max(1.5, 1.5 HDop) m, sigD = 2 sigN, sig v = 0.3 m/s\", "
       "\"rows_with_accuracies\": " +
       std::to_string(gnss_with_acc) +
       ",\n  \"time\": \"log time: the time the fix was logged, which is later "
       "than its epoch (about 0.2-0.3 s in ArduPilot logs); no latency is removed here (gnss_time_shift "
       "0)\"},\n";
  j += " \"gnss_time_shift\": {\"lag_s\": 0, \"rule\": \"gnss.txt t = logged time (not shifted)\"},\n";
  return j;
}

// The magnetometer, baro and airspeed files.
std::string MetaOtherSensors(const ImportResult& r) {
  std::string j;
  j +=
      " \"mag\": {\"file\": \"mag.txt\", \"columns\": \"t mx my mz (uT, body FRD)\", \"instance\": " +
      std::to_string(r.mag) + ", \"rows\": " + std::to_string(r.mag_rows) +
      ", \"from\": \"MAG MagX..Z as logged (offsets applied onboard); milligauss x 0.1, or Gauss x 100 where "
      "FMTU says Gauss\"},\n";
  j += " \"baro\": {\"file\": \"baro.txt\", \"columns\": \"t height_m\", \"instance\": " +
       std::to_string(r.baro) + ", \"rows\": " + std::to_string(r.baro_rows) +
       ", \"from\": \"BARO Alt: height relative to the ground calibration at boot, m\"},\n";
  j += " \"airspeed\": {\"file\": \"airspeed.txt\", \"columns\": \"t ias_mps diff_pressure_pa\", "
       "\"instance\": 0, "
       "\"rows\": " +
       std::to_string(r.airspeed_rows) + ", \"from\": \"ARSP Airspeed, DiffPress as logged\"},\n";
  return j;
}

// The onboard solution (reference.nav) and its origin.
std::string MetaReference(const ImportResult& r) {
  const FlightSummary& s = r.summary;
  std::string j;
  j += " \"reference\": {\"file\": \"reference.nav\", \"columns\": \"week t lat lon h vN vE vD roll pitch "
       "yaw (deg, "
       "m, m/s, deg; nan = absent)\", \"source\": " +
       tn::host::JsonString(r.reference_source) + ", \"rows\": " + std::to_string(r.reference_rows) +
       ", \"origin\": ";
  if (!s.have_origin) {
    j += "null";
  } else {
    j +=
        "{\"lat_deg\": " + Num(s.origin_lat_deg) + ", \"lon_deg\": " + Num(s.origin_lon_deg) +
        ", \"alt_m\": " + Num(s.origin_alt_m) + ", \"from\": " +
        (s.origin_logged
             ? std::string("\"ORGN (the EKF origin as logged)\"")
             : "\"fitted: mean of GNSS fix - EKF position (PN PE PD) over " + std::to_string(s.origin_pairs) +
                   " fixes from 30 s after the first fix, each paired with the EKF row within 0.2 s\"") +
        "}";
  }
  j += ", \"yaw\": \"wrapped to [-180, 180) deg\"},\n";
  return j;
}

std::string MetaJson(const std::string& path, const ImportResult& r, std::uint64_t gnss_with_acc) {
  const FlightSummary& s = r.summary;
  std::string j = "{\n";
  j += MetaSource(path, s);
  j += MetaImuGnss(r, gnss_with_acc);
  j += MetaOtherSensors(r);
  j += MetaReference(r);
  j += " \"dropped_rows\": " + std::to_string(r.dropped_rows) + ",\n";
  j += " \"skipped_rows\": {";
  for (const auto& [source, k] : r.skipped) {
    j += std::string(source == r.skipped.begin()->first ? "" : ", ") + tn::host::JsonString(source) +
         ": {\"rows\": " + std::to_string(k.n) + ", \"first_t_s\": " + Num(k.first_t_s) +
         ", \"first_reason\": " + tn::host::JsonString(k.first_reason) + "}";
  }
  j += "},\n \"skipped_rule\": \"physically impossible rows (NaN, negative IAS or pressure, |lat| > 90, rate "
       "> "
       "4000 deg/s, specific force > 50 g, field outside 1..2000 uT, GNSS speed > 1000 m/s, height outside "
       "-1000..80000 m) are left out; the rest of the log is used\",\n";
  j += " \"params\": {";
  bool first = true;
  for (const auto& [name, v] : s.params) {
    j += std::string(first ? "" : ", ") + tn::host::JsonString(name) + ": " + Num(v);
    first = false;
  }
  j += "}\n}\n";
  return j;
}

}  // namespace

void SkippedRows::Add(double t_s, const std::string& why) {
  if (n++ == 0) {
    first_t_s = t_s;
    first_reason = why;
  }
}

std::string SkippedRowsSummary(const ImportResult& r) {
  std::uint64_t total = 0;
  std::string parts;
  for (const auto& [source, k] : r.skipped) {
    total += k.n;
    char b[64];
    std::snprintf(b, sizeof b, "%s %llu (first at t = %.3f s: ", source.c_str(),
                  static_cast<unsigned long long>(k.n), k.first_t_s);
    parts += (parts.empty() ? "" : ", ") + std::string(b) + k.first_reason + ")";
  }
  if (total == 0) return "";
  return "skipped " + std::to_string(total) + " physically impossible row" + (total == 1 ? "" : "s") + ": " +
         parts;
}

void StreamStats::Add(double t_s) {
  ++n;
  if (!std::isfinite(t_s)) return;
  if (!std::isfinite(t0_s) || t_s < t0_s) t0_s = t_s;
  if (!std::isfinite(t1_s) || t_s > t1_s) t1_s = t_s;
}

double StreamStats::Rate_hz() const {
  if (n < 2 || !(t1_s > t0_s)) return 0.0;
  return static_cast<double>(n - 1) / (t1_s - t0_s);
}

bool SummariseFlightLog(const std::string& path, FlightSummary* s) {
  *s = FlightSummary{};
  SummarySink sink(s);
  ReadReport report;
  const bool ok = ReadFlightLog(path, sink, report);
  sink.Finish();
  s->report = report;
  s->vehicle = VehicleOf(s->firmware);
  return ok;
}

std::vector<std::string> ImportOutputs(const std::string& outdir) {
  std::vector<std::string> out;
  for (const char* f :
       {"imu.txt", "gnss.txt", "mag.txt", "baro.txt", "airspeed.txt", "reference.nav", "meta.json"}) {
    out.push_back(outdir + "/" + f);
  }
  return out;
}

bool ChooseImportSources(const std::string& path, const ImportOptions& opts, ImportResult* result,
                         std::string* err) {
  *result = ImportResult{};
  FlightSummary& s = result->summary;
  if (!SummariseFlightLog(path, &s)) {
    *err = s.report.first_error;
    return false;
  }
  const bool deltas = !s.imu_delta.empty();
  const auto& imu_streams = deltas ? s.imu_delta : s.imu;
  result->imu_from_deltas = deltas;
  result->imu = ChooseInstance(imu_streams, opts.imu);
  result->mag = ChooseInstance(s.mag, opts.mag);
  result->baro = ChooseInstance(s.baro, opts.baro);
  result->gps = ChooseInstance(s.gps, -1);
  if (result->imu == -1) {
    *err = "'" + path + "' holds no IMU records (no IMU or IMT message in its " +
           std::to_string(s.report.bytes) + " bytes): nothing to navigate with";
    return false;
  }
  if (result->imu == -2) {
    *err = "--imu " + std::to_string(opts.imu) + ": the log has IMU instances " + Instances(imu_streams);
    return false;
  }
  if (result->mag == -2) {
    *err = "--mag " + std::to_string(opts.mag) + ": the log has magnetometer instances " + Instances(s.mag);
    return false;
  }
  if (result->baro == -2) {
    *err = "--baro " + std::to_string(opts.baro) + ": the log has barometer instances " + Instances(s.baro);
    return false;
  }
  for (const char* name : kReferencePreference) {
    if (s.onboard.count(name)) {
      result->reference_source = name;
      break;
    }
  }
  // Attitude alone when no EKF solution is logged: ArduPilot's ATT, PX4's vehicle_attitude.
  for (const char* name : {"ATT", "vehicle_attitude"}) {
    if (result->reference_source.empty() && s.onboard.count(name)) result->reference_source = name;
  }
  return true;
}

namespace {

// The output directory: made if missing; an existing non-directory is refused.
bool MakeOutputDirectory(const std::string& outdir, std::string* err) {
  struct stat st {};
  if (::stat(outdir.c_str(), &st) != 0) {
    if (errno != ENOENT || ::mkdir(outdir.c_str(), 0755) != 0) {
      *err = "cannot create the directory '" + outdir + "': " + std::strerror(errno);
      return false;
    }
  } else if (!S_ISDIR(st.st_mode)) {
    *err = "'" + outdir + "' is not a directory";
    return false;
  }
  return true;
}

// The comment line naming the columns at the top of each text file.
void WriteColumnLines(tn::host::OutputFile (&files)[7], const std::string& reference_source) {
  std::fputs("# t dthx dthy dthz dvx dvy dvz  (s, rad, m/s; FRD; increment over the interval ending at t)\n",
             files[0].get());
  std::fputs("# t lat lon h sigN sigE sigD vN vE vD sigvN sigvE sigvD  (s, deg, deg, m, m, m/s; log time)\n",
             files[1].get());
  std::fputs("# t mx my mz (uT, body FRD; MAG as logged)\n", files[2].get());
  std::fputs("# t height_m (BARO.Alt: altitude relative to the ground calibration at boot, m)\n",
             files[3].get());
  std::fputs("# t ias_mps diff_pressure_pa (ARSP.Airspeed, ARSP.DiffPress as logged)\n", files[4].get());
  std::fprintf(
      files[5].get(),
      "# week t lat lon h vN vE vD roll pitch yaw  (deg, m, m/s, deg; NaN = absent) | %s (onboard)\n",
      reference_source.empty() ? "none" : reference_source.c_str());
}

}  // namespace

bool ImportFlightLog(const std::string& path, const std::string& outdir, const ImportOptions& opts,
                     ImportResult* result, std::string* err) {
  if (!ChooseImportSources(path, opts, result, err)) return false;
  if (!MakeOutputDirectory(outdir, err)) return false;
  const std::vector<std::string> names = ImportOutputs(outdir);
  tn::host::OutputFile files[7];
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!files[k].Open(names[k], *err)) return false;
  }
  WriteColumnLines(files, result->reference_source);
  ImportSink sink(result, files[0].get(), files[1].get(), files[2].get(), files[3].get(), files[4].get(),
                  files[5].get());
  ReadReport second;
  if (!ReadFlightLog(path, sink, second)) {
    *err = second.first_error;
    return false;
  }
  if (result->imu_rows == 0) {
    *err = "'" + path + "': no IMU row could be written (IMU instance " + std::to_string(result->imu) + ")";
    return false;
  }
  const std::string meta = MetaJson(path, *result, sink.gnss_with_acc());
  std::fputs(meta.c_str(), files[6].get());
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!files[k].Commit(*err)) return false;
  }
  return true;
}

}  // namespace tn::flightlog
