// tnav ins on flights: the magnetic reference of a text set (the field model at the first GNSS fix and the
// flight's date: declination, dip and strength), the magnetometer's field test against it (the unit's compass
// test, shared with the recording path), and the GNSS latency estimated from the data (the GNSS velocity's
// changes against the IMU's, over a scan of lags). docs/estimator.md, "Magnetometer on flights" and "GNSS
// latency", states the rules. Host only (std::string); the engine (tnav_ins_engine.hpp) calls these.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/json_text.hpp"
#include "host_sim/tools/tnav_ins_io.hpp"
#include "math/civil_time.hpp"
#include "math/compass.hpp"
#include "math/magnetic_model.hpp"
#include "math/units.hpp"

namespace tn::host::tools::ins_io {

// ------------------------------------------------------------------------------------------------ date
/// The flight's date for the field model (UTC, day resolution: the field changes by well under 0.01 deg a
/// week) and where it came from.
struct FlightDate {
  bool known = false;
  int year = 0, month = 0, day = 0;
  std::string source;  // "--date", "meta.json date", "meta.json GPS week 1871", "reference.nav GPS week"
};

/// The first day (Sunday) of GPS week `week` (week 0 began on 1980-01-06).
inline FlightDate DateFromGpsWeek(long week, const std::string& source) {
  FlightDate d;
  if (week <= 0 || week > 20000) return d;
  tn::math::CivilFromDays(tn::math::DaysFromGpsWeek(week), d.year, d.month, d.day);
  d.known = true;
  d.source = source;
  return d;
}

/// "YYYY-MM-DD" (a real calendar day, 1900..2100). False for anything else.
inline bool ParseIsoDate(const std::string& s, FlightDate* d) {
  int y = 0, m = 0, dd = 0;
  char tail = 0;
  if (s.size() != 10 || s[4] != '-' || s[7] != '-' ||
      std::sscanf(s.c_str(), "%4d-%2d-%2d%c", &y, &m, &dd, &tail) != 3) {
    return false;
  }
  if (y < 1900 || y > 2100 || !tn::math::DecimalYear(y, m, dd).ok()) return false;
  int cy = 0, cm = 0, cd = 0;  // DecimalYear accepts 31 February: the round trip does not
  tn::math::CivilFromDays(tn::math::DaysFromCivil(y, m, dd), cy, cm, cd);
  if (cy != y || cm != m || cd != dd) return false;
  d->known = true;
  d->year = y;
  d->month = m;
  d->day = dd;
  return true;
}

/// The date a text set's meta.json gives: its "date" ("YYYY-MM-DD", as `tnav log import` writes it), else its
/// "gps_week", else the first "week N" in its text (converters that describe the time base in words).
inline FlightDate DateFromMetaText(const std::string& j) {
  FlightDate d;
  size_t p = j.find("\"date\"");
  if (p != std::string::npos) {
    const size_t q = j.find('"', j.find(':', p) + 1);
    if (q != std::string::npos && ParseIsoDate(j.substr(q + 1, 10), &d)) {
      d.source = "meta.json date";
      return d;
    }
  }
  for (const char* key : {"\"gps_week\"", "week "}) {
    p = j.find(key);
    while (p != std::string::npos) {
      size_t q = p + std::strlen(key);
      if (key[0] == '"') q = j.find(':', q) + 1;
      while (q < j.size() && j[q] == ' ') ++q;
      if (q < j.size() && j[q] >= '0' && j[q] <= '9') {
        const long w = std::strtol(j.c_str() + q, nullptr, 10);
        d = DateFromGpsWeek(w, "meta.json GPS week " + std::to_string(w));
        if (d.known) return d;
      }
      p = j.find(key, p + 1);
    }
  }
  return d;
}

/// The directory part of a path ("." for a bare name).
inline std::string DirOf(const std::string& path) {
  const size_t s = path.rfind('/');
  return s == std::string::npos ? std::string(".") : (s == 0 ? std::string("/") : path.substr(0, s));
}

/// The flight's date: `--date` when given (`given`, already checked), else the text set's meta.json beside
/// the GNSS file (its date or GPS week), else the GPS week column of the reference.nav beside it. Unknown
/// otherwise (the caller falls back to the model's epoch and says so).
inline FlightDate ResolveFlightDate(const std::string& given, const std::string& set_dir) {
  FlightDate d;
  if (!given.empty() && ParseIsoDate(given, &d)) {
    d.source = "--date";
    return d;
  }
  std::string err;
  if (std::FILE* f = tn::host::OpenInput(set_dir + "/meta.json", err)) {
    std::string text(1 << 20, '\0');  // a meta.json is kilobytes; only the first MiB is looked at
    text.resize(std::fread(&text[0], 1, text.size(), f));
    tn::host::CloseInput(f);
    d = DateFromMetaText(text);
    if (d.known) return d;
  }
  TableReader ref;
  std::vector<double> row;
  if (ref.Open(set_dir + "/reference.nav", "reference", &err, /*allow_nan=*/true) && ref.Next(&row) &&
      row.size() == 11 && row[0] >= 1 && row[0] < 20000) {
    return DateFromGpsWeek(static_cast<long>(row[0]), "reference.nav GPS week");
  }
  return FlightDate{};
}

// ------------------------------------------------------------------------------------------------ field
// model
/// The magnetic reference of a run: the field model at the first GNSS fix on the flight's date.
struct MagReference {
  bool ok = false;
  double lat_deg = 0, lon_deg = 0, h_m = 0;  // where it was evaluated (the first fix, or --init-lla-deg-m)
  double decimal_year = 0;
  FlightDate date;
  const char* model = "";          // "WMM2025" or "IGRF-14"
  double decl_rad = 0;             // declination, east positive (the model's, or --declination-deg)
  double incl_rad = 0;             // inclination (dip), down positive
  double f_nt = 0;                 // total intensity
  bool declination_given = false;  // --declination-deg replaced the model's declination
  std::string note;                // why the reference is missing or approximate ("" when fine)
};

/// The field model at (lat, lon, h) on `date`: WMM2025 (the unit's model) inside its validity 2025-2030,
/// IGRF-14 for older flights (1900-2025); an unknown date takes the WMM epoch 2025.0 and says so in note.
inline MagReference MagReferenceAt(double lat_deg, double lon_deg, double h_m, const FlightDate& date) {
  MagReference r;
  r.lat_deg = lat_deg;
  r.lon_deg = lon_deg;
  r.h_m = h_m;
  r.date = date;
  r.decimal_year = tn::math::kWmmValidFromYear;
  if (date.known) {
    const auto y = tn::math::DecimalYear(date.year, date.month, date.day);
    if (y.ok()) r.decimal_year = *y;
  } else {
    r.note =
        "flight date unknown (no --date, no date or GPS week in meta.json or reference.nav): the model at " +
        std::string("2025.0");
  }
  const bool wmm = r.decimal_year >= tn::math::kWmmValidFromYear;
  const auto el = tn::math::EvaluateMagneticModel<double>(
      wmm ? tn::math::MagneticModelId::kWmm2025 : tn::math::MagneticModelId::kIgrf14,
      lat_deg * tn::math::kRadPerDeg, lon_deg * tn::math::kRadPerDeg, h_m, r.decimal_year);
  if (!el.ok()) {
    r.note = "the field model cannot be evaluated at the first fix";
    return r;
  }
  r.model = wmm ? "WMM2025" : "IGRF-14";
  r.decl_rad = el->decl_rad;
  r.incl_rad = el->incl_rad;
  r.f_nt = el->f_nt;
  r.ok = true;
  return r;
}

/// The compass reference of a model evaluation (CompassReferenceFromModel's fields from the elements kept).
template <typename T>
tn::math::CompassReference<T> CompassReferenceOf(double decl_rad, double incl_rad, double f_nt) {
  return {static_cast<T>(decl_rad), static_cast<T>(incl_rad), static_cast<T>(f_nt),
          static_cast<T>(f_nt * std::cos(incl_rad))};
}

/// The unit's field test (math/compass.hpp: strength within 10 % and dip within 5 deg of the model, not too
/// steep, a horizontal field to steer by), with the INS attitude once aligned: true when the sample may
/// steer the heading, false when it fails the test, nullopt when the compass cannot use it at all (no field,
/// a non-finite input). mag_body_nt in nT, body FRD.
template <typename T>
std::optional<bool> CompassFieldOk(const tn::math::CompassReference<T>& ref,
                                   const tn::math::Vec3<T>& specific_force_body_mps2,
                                   const tn::math::Vec3<T>& mag_body_nt, bool aligned,
                                   const tn::math::Quat<T>& q_ned_from_body) {
  tn::math::CompassInput<T> in;
  in.specific_force_body_mps2 = specific_force_body_mps2;
  in.mag_body_nt = mag_body_nt;
  in.ins_attitude_valid = aligned;
  in.moving = aligned;
  if (aligned) in.q_ned_from_body = q_ned_from_body;
  const auto out = tn::math::ComputeCompass(in, ref);
  if (!out.ok()) return std::nullopt;
  return out->heading_reliable;
}

// ------------------------------------------------------------------------------------------------ latency
/// The GNSS latency from the data: for each pair of consecutive fixes with velocity, the change of the GNSS
/// horizontal velocity against the IMU's horizontal velocity increment (attitude-rotated, bias-corrected,
/// integrated) over the same interval shifted back by a candidate lag; the lag whose residuals are smallest
/// (sum of squares over the flight, refined by a parabola through the best grid point and its neighbours) is
/// the latency. A fix's time is late by the latency, the IMU's is not: the shift that aligns the two is the
/// latency. Bounded: a ring of the last kRing IMU samples (at least 1.6 s up to 2.5 kHz), one sum per lag.
class LatencyScan {
 public:
  static constexpr int kLags = 61;              // candidate lags 0, 0.01, ..., 0.60 s
  static constexpr double kLagStep_s = 0.01;    // grid step
  static constexpr double kMaxPairGap_s = 1.0;  // consecutive fixes further apart are not paired
  static constexpr int kMinPairs = 30;          // fewer pairs: no estimate
  static constexpr int kRing = 4096;

  /// One IMU interval ending at t_s: its horizontal NED velocity increment (m/s; C_ned_from_body (dv - b
  /// dt)).
  void AddImu(double t_s, double dv_n_mps, double dv_e_mps) {
    if (n_ring_ > 0 && !(t_s > ring_[Index(n_ring_ - 1)].t)) return;
    Cum c{t_s, last_.n + dv_n_mps, last_.e + dv_e_mps};
    if (n_ring_ == 0) c = Cum{t_s, 0.0, 0.0};
    ring_[Index(n_ring_)] = c;
    if (n_ring_ < kRing) {
      ++n_ring_;
    } else {
      head_ = (head_ + 1) % kRing;
    }
    last_ = c;
    // A fix is read before the IMU sample that passes its stamp: its pair is evaluated once the ring has it.
    if (have_pending_ && t_s >= pending_.t) Evaluate();
  }

  /// One GNSS fix with velocity, at the time it is stamped with (t_s) (m/s, NED).
  void AddFix(double t_s, double vn_mps, double ve_mps) {
    if (have_pending_) Evaluate();
    pending_ = Fix{t_s, vn_mps, ve_mps};
    have_pending_ = true;
  }

  long pairs() const { return pairs_; }
  /// The latency (s), or false with fewer than kMinPairs pairs. *at_edge: the smallest residual is at the
  /// end of the grid (0.60 s: the true lag may be larger; 0: the stamps may be early). rms_*: the RMS
  /// residual of the velocity change at the estimate and with no lag (m/s).
  bool Estimate(double* lag_s, bool* at_edge, double* rms_at_lag_mps, double* rms_at_zero_mps) const {
    if (pairs_ < kMinPairs) return false;
    int best = 0;
    for (int k = 1; k < kLags; ++k) {
      if (sse_[k] < sse_[best]) best = k;
    }
    double lag = best * kLagStep_s;
    *at_edge = best == 0 || best == kLags - 1;
    if (!*at_edge) {
      const double a = sse_[best - 1], b = sse_[best], c = sse_[best + 1];
      const double den = a - 2 * b + c;
      if (den > 0) lag += 0.5 * kLagStep_s * (a - c) / den;
    }
    *lag_s = lag;
    const double n = static_cast<double>(pairs_);
    *rms_at_lag_mps = std::sqrt(sse_[best] / n);
    *rms_at_zero_mps = std::sqrt(sse_[0] / n);
    return true;
  }

 private:
  struct Fix {
    double t = 0, vn = 0, ve = 0;  // stamp (s), horizontal velocity (m/s)
  };
  // The pair (previous fix, pending fix): its residual at every candidate lag.
  void Evaluate() {
    have_pending_ = false;
    const Fix f = pending_;
    if (have_prev_ && f.t > prev_.t && f.t - prev_.t <= kMaxPairGap_s) {
      const double obs_n = f.vn - prev_.vn, obs_e = f.ve - prev_.ve;
      double pred[kLags][2];
      bool ok = true;
      // The lags go up, so the times go down: each bracket search starts where the previous one ended.
      int hint_a = n_ring_ - 1, hint_b = n_ring_ - 1;
      for (int k = 0; k < kLags && ok; ++k) {
        const double lag = k * kLagStep_s;
        double a_n = 0, a_e = 0, b_n = 0, b_e = 0;
        ok = At(prev_.t - lag, &hint_a, &a_n, &a_e) && At(f.t - lag, &hint_b, &b_n, &b_e);
        pred[k][0] = b_n - a_n;
        pred[k][1] = b_e - a_e;
      }
      if (ok) {
        for (int k = 0; k < kLags; ++k) {
          const double rn = obs_n - pred[k][0], re = obs_e - pred[k][1];
          sse_[k] += rn * rn + re * re;
        }
        ++pairs_;
      }
    }
    have_prev_ = true;
    prev_ = f;
  }
  struct Cum {
    double t = 0, n = 0, e = 0;  // time (s) and the cumulative horizontal increments from the first (m/s)
  };
  int Index(int i) const { return (head_ + i) % kRing; }
  // The cumulative increment at t (linear between samples); false outside the ring. *hi: an index at or
  // above the bracket's upper end (n_ring_ - 1 at the first call), lowered to it: the bracket is the one a
  // bisection finds (the last sample at or before t, below the newest, and the next), walked down to from
  // the previous, later time in a few steps instead of a search over the whole ring.
  bool At(double t, int* hi, double* n, double* e) const {
    if (n_ring_ < 2 || t < ring_[Index(0)].t || t > ring_[Index(n_ring_ - 1)].t) return false;
    int lo = std::min(*hi, n_ring_ - 1) - 1;
    if (lo < 0) lo = 0;
    while (lo > 0 && ring_[Index(lo)].t > t) --lo;
    *hi = lo + 1;
    const Cum& a = ring_[Index(lo)];
    const Cum& b = ring_[Index(lo + 1)];
    const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
    *n = a.n + w * (b.n - a.n);
    *e = a.e + w * (b.e - a.e);
    return true;
  }

  std::vector<Cum> ring_ = std::vector<Cum>(kRing);
  int head_ = 0, n_ring_ = 0;
  Cum last_;
  double sse_[kLags] = {};
  long pairs_ = 0;
  bool have_prev_ = false, have_pending_ = false;
  Fix prev_, pending_;
};

/// The GNSS latency of a run: how it was chosen and what the scan found.
struct GnssLatency {
  double applied_s = 0;         // subtracted from every GNSS time (the fix's time of validity)
  const char* source = "none";  // "none", "given" (--gnss-latency-s S) or "estimated" (--gnss-latency-s auto)
  bool estimated = false;       // the scan gave an estimate
  double estimate_s = 0;
  bool at_edge = false;
  long pairs = 0;
  double rms_at_estimate_mps = 0, rms_at_zero_mps = 0;
  std::string log_field;  // the log's own latency parameter, e.g. "EKF_POS_DELAY 200 ms" ("" when none)
};

// ------------------------------------------------------------------------------------------------ report
/// The `--json` keys of the magnetic reference (when a text set's magnetometer is used) and the GNSS latency.
inline std::string FlightJson(const MagReference& mr, bool text_mag, uint32_t field_held,
                              const GnssLatency& l) {
  std::string j;
  char b[640];
  if (text_mag) {
    char date[16] = "null";
    if (mr.date.known)
      std::snprintf(date, sizeof date, "\"%04d-%02d-%02d\"", mr.date.year, mr.date.month, mr.date.day);
    std::snprintf(
        b, sizeof b,
        ",\n \"mag_model\": {\"ok\": %s, \"model\": \"%s\", \"date\": %s, \"date_source\": %s,"
        " \"decimal_year\": %.3f, \"lat_deg\": %.6f, \"lon_deg\": %.6f, \"declination_deg\": %.3f,"
        " \"inclination_deg\": %.3f, \"field_nt\": %.1f, \"declination_given\": %s, \"field_held\": %u}",
        mr.ok ? "true" : "false", mr.model, date,
        tn::host::JsonString(mr.date.known ? mr.date.source : "none").c_str(), mr.decimal_year, mr.lat_deg,
        mr.lon_deg, mr.decl_rad / tn::math::kRadPerDeg, mr.incl_rad / tn::math::kRadPerDeg, mr.f_nt,
        mr.declination_given ? "true" : "false", field_held);
    j += b;
  }
  char est[32] = "null";
  if (l.estimated) std::snprintf(est, sizeof est, "%.3f", l.estimate_s);
  std::snprintf(b, sizeof b,
                ",\n \"gnss_latency\": {\"applied_s\": %.3f, \"source\": \"%s\", \"estimate_s\": %s,"
                " \"at_edge\": %s, \"pairs\": %ld, \"rms_at_estimate_mps\": %.4f, \"rms_at_zero_mps\": %.4f,"
                " \"log_field\": %s}",
                l.applied_s, l.source, est, l.at_edge ? "true" : "false", l.pairs, l.rms_at_estimate_mps,
                l.rms_at_zero_mps, l.log_field.empty() ? "null" : tn::host::JsonString(l.log_field).c_str());
  j += b;
  return j;
}

/// The same on stderr after a run without --json: one line each, only for what the run used.
inline void PrintFlightNotes(const MagReference& mr, bool text_mag, const GnssLatency& l) {
  if (text_mag && mr.ok) {
    std::fprintf(
        stderr,
        "tnav ins: magnetometer reference %s at %.5f,%.5f on %04d-%02d-%02d (%s): declination %.2f deg%s, "
        "dip %.2f deg, %.0f nT\n",
        mr.model, mr.lat_deg, mr.lon_deg, mr.date.year, mr.date.month, mr.date.day,
        mr.date.known ? mr.date.source.c_str() : "date unknown: the model's epoch",
        mr.decl_rad / tn::math::kRadPerDeg, mr.declination_given ? " (--declination-deg)" : "",
        mr.incl_rad / tn::math::kRadPerDeg, mr.f_nt);
  } else if (text_mag) {
    std::fprintf(stderr, "tnav ins: warning: no magnetometer reference (%s): declination %.2f deg\n",
                 mr.note.c_str(), mr.decl_rad / tn::math::kRadPerDeg);
  }
  if (l.estimated || l.applied_s > 0) {
    std::fprintf(stderr, "tnav ins: GNSS latency %.3f s applied (%s", l.applied_s, l.source);
    if (l.estimated) {
      std::fprintf(stderr,
                   ": %.3f s from %ld fix pairs, velocity-change residual %.3f m/s, %.3f m/s without%s",
                   l.estimate_s, l.pairs, l.rms_at_estimate_mps, l.rms_at_zero_mps,
                   l.at_edge ? "; at the end of the 0..0.6 s scan" : "");
    }
    if (!l.log_field.empty()) std::fprintf(stderr, "; the log's own field: %s", l.log_field.c_str());
    std::fprintf(stderr, ")\n");
  }
}

}  // namespace tn::host::tools::ins_io
