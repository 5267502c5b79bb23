#include "firmware/app/nav/nav_csv.hpp"

#include <cmath>

#include "firmware/app/nav/air_fusion.hpp"
#include "math/numeric.hpp"
#include "math/units.hpp"

namespace tn::app::nav {
namespace {

double Deg(float rad) { return DegreesOf(rad); }
double Deg(double rad) { return math::DegFromRad(rad); }

void D(TextOut& out, double v, unsigned decimals) {
  char b[32];
  const std::size_t n = FormatFixedDouble(v, decimals, b, sizeof b);
  out.Write(b, n).Char(',');
}
void F(TextOut& out, float v, unsigned decimals) { out.Fixed(v, decimals).Char(','); }
void U(TextOut& out, unsigned v) { out.Uint(v).Char(','); }

}  // namespace

double DegreesOf(float rad) { return math::DegFromRad(static_cast<double>(rad)); }

// The columns before the per-measurement ones (kMeasKindTable adds five per kind).
constexpr const char kCsvFixedColumns[] =
    "t_s,aligned,lat_deg,lon_deg,alt_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg,true_heading_deg,"
    "mag_flags,gps_fix,gps_sats,gps_corrections,tas_mps,cas_mps,pressure_alt_m,vs_mps,oat_c,"
    "omega_gyro_z_dps,omega_array_z_dps,gps_lat_deg,gps_lon_deg,pos_innovation_m,gps_rejected,"
    "sensor_faults,array_excluded,"
    // Appended for the estimator (math/ins): existing columns keep their places.
    "position_valid,position_aided,gps_fix_age_s,pos_std_n_m,pos_std_e_m,pos_std_d_m,vel_std_n_mps,"
    "vel_std_e_mps,vel_std_d_mps,yaw_std_deg,gyro_bias_x_dps,gyro_bias_y_dps,gyro_bias_z_dps,"
    "accel_bias_x_mps2,accel_bias_y_mps2,accel_bias_z_mps2,baro_bias_m,ekf_flags";
// Per measurement kind, in kMeasKindTable order: <name>_ratio, _used, _rejected, _too_late, _full, and the
// consistency monitor's _nis (windowed NIS / dim), _verdict (0 ok, 1 high, 2 low: MeasVerdict), _noise_scale
// (noise scale in force; not "_scale", which made the airspeed kind's column the air state airspeed_scale's
// name).
constexpr const char* kCsvMeasColumns[] = {"_ratio", "_used", "_rejected", "_too_late",
                                           "_full",  "_nis",  "_verdict",  "_noise_scale"};

// The air states (AIR FUSION): appended after the per-measurement columns when the airspeed update is on.
constexpr const char kCsvAirColumns[] =
    ",wind_n_mps,wind_e_mps,wind_speed_mps,wind_from_deg,wind_std_n_mps,wind_std_e_mps,airspeed_scale,"
    "airspeed_scale_std,wind_held\n";

const char* NavCsvHeader(bool with_air) {
  // Built once from the table (bounded: 22 characters per column at most).
  static char header[sizeof kCsvFixedColumns +
                     math::ins::kNumMeasKinds * (sizeof kCsvMeasColumns / sizeof kCsvMeasColumns[0]) * 24];
  if (header[0] == '\0') {
    std::size_t n = 0;
    auto put = [&](const char* s) {
      while (*s != '\0' && n + 2 < sizeof header) header[n++] = *s++;
    };
    put(kCsvFixedColumns);
    for (const math::ins::MeasKindInfo& k : math::ins::kMeasKindTable) {
      for (const char* suffix : kCsvMeasColumns) {
        put(",");
        put(k.name);
        put(suffix);
      }
    }
    header[n++] = '\n';
    header[n] = '\0';
  }
  if (!with_air) return header;
  static char air_header[sizeof header + sizeof kCsvAirColumns];
  if (air_header[0] == '\0') {
    std::size_t n = 0;
    for (const char* p = header; *p != '\n'; ++p) air_header[n++] = *p;
    for (const char* p = kCsvAirColumns; *p != '\0'; ++p) air_header[n++] = *p;
    air_header[n] = '\0';
  }
  return air_header;
}

std::size_t FormatFixedDouble(double value, unsigned decimals, char* out, std::size_t cap) {
  if (out == nullptr || cap == 0) return 0;
  const auto put = [&](const char* s) -> std::size_t {
    std::size_t n = 0;
    while (s[n] != '\0') ++n;
    if (n + 1 > cap) {
      out[0] = '\0';
      return 0;
    }
    for (std::size_t i = 0; i <= n; ++i) out[i] = s[i];
    return n;
  };
  if (std::isnan(value)) return put(std::signbit(value) ? "-nan" : "nan");
  if (std::isinf(value)) return put(value < 0 ? "-inf" : "inf");
  if (decimals > 9) decimals = 9;
  double scale = 1.0;
  for (unsigned i = 0; i < decimals; ++i) scale *= 10.0;
  const double scaled = std::rint(std::fabs(value) * scale);  // round to nearest, ties to even
  if (!(scaled < 9.2e18)) return put("ovf");
  std::uint64_t u = static_cast<std::uint64_t>(scaled);
  char digits[24];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + u % 10u);
    u /= 10u;
  } while (u != 0 || n <= decimals);  // at least one digit before the point
  char b[32];
  std::size_t len = 0;
  if (std::signbit(value)) b[len++] = '-';
  while (n > 0) {
    if (n == decimals && decimals > 0) b[len++] = '.';
    b[len++] = digits[--n];
  }
  b[len] = '\0';
  return put(b);
}

void WriteNavCsvRow(TextOut& out, double t_s, const NavState& s, bool with_air) {
  D(out, t_s, 3);
  U(out, s.aligned ? 1u : 0u);
  // No invented position: empty cells until the estimator has a position from GPS (attitude-only mode).
  const bool pos = s.aligned && s.position_valid;
  if (pos) {
    D(out, Deg(s.lat_rad), 8);
    D(out, Deg(s.lon_rad), 8);
    F(out, s.alt_hae_m, 3);
    for (int k = 0; k < 3; ++k) F(out, s.vel_ned_mps[k], 4);
  } else {
    out.Str(",,,,,,");
  }
  D(out, Deg(s.roll_rad), 4);
  D(out, Deg(s.pitch_rad), 4);
  D(out, Deg(s.yaw_rad), 4);
  D(out, s.heading_valid ? math::Wrap360Deg(DegreesOf(s.true_heading_rad)) : -1.0, 4);
  U(out, s.mag_flags);
  U(out, s.gps_mode);
  U(out, s.gps_sats);
  U(out, s.gps_corrections);
  F(out, s.tas_mps, 3);
  F(out, s.cas_mps, 3);
  F(out, s.pressure_alt_m, 3);
  F(out, s.vs_mps, 3);
  F(out, s.oat_c, 2);
  D(out, Deg(s.omega_gyro_radps[2]), 4);
  D(out, Deg(s.omega_array_radps[2]), 4);
  // The receiver's own fix and the last correction's innovation (empty until there is one).
  if (s.gps_fixes > 0) {
    D(out, s.gps_lat_deg, 8);
    D(out, s.gps_lon_deg, 8);
  } else {
    out.Str(",,");
  }
  if (s.gps_corrections > 0) {
    F(out, s.last_pos_innovation_m, 3);
  } else {
    out.Char(',');
  }
  U(out, s.gps_rejected);
  // Sensor health: "none" or "h48c2:stuck@12.345;..." and the H48C left out (-1 none).
  char faults[160];
  NavHealth::FormatCsv(s.health, faults, sizeof faults);
  out.Str(faults).Char(',').Int(static_cast<int>(s.health.array_excluded)).Char(',');
  // The estimator: validity, fix age, standard deviations, biases, flags, gate test ratios and counts.
  U(out, pos ? 1u : 0u);
  U(out, s.position_aided ? 1u : 0u);
  F(out, s.gps_fix_age_s, 3);
  for (int k = 0; k < 3; ++k) F(out, s.pos_std_ned_m[k], 3);
  for (int k = 0; k < 3; ++k) F(out, s.vel_std_ned_mps[k], 4);
  D(out, Deg(s.att_std_rad[2]), 3);
  for (int k = 0; k < 3; ++k) D(out, Deg(s.gyro_bias_radps[k]), 5);
  for (int k = 0; k < 3; ++k) F(out, s.accel_bias_mps2[k], 4);
  F(out, s.baro_bias_m, 2);
  out.Uint(s.ekf_flags);
  for (const math::ins::MeasKindInfo& k : math::ins::kMeasKindTable) {
    const math::ins::MeasStats& m = s.ekf_meas[k.kind];
    out.Char(',').Fixed(m.test_ratio, 3);
    out.Char(',').Uint(m.used).Char(',').Uint(m.rejected);
    out.Char(',').Uint(m.too_late).Char(',').Uint(m.buffer_full);
    out.Char(',').Fixed(m.nis_mean, 3).Char(',').Uint(m.verdict).Char(',').Fixed(m.noise_scale, 2);
  }
  if (with_air) {
    out.Char(',');
    F(out, s.wind_ned_mps[0], 3);
    F(out, s.wind_ned_mps[1], 3);
    F(out, WindSpeed_mps(s), 3);
    F(out, WindFromDeg(s), 2);
    F(out, s.wind_std_ned_mps[0], 3);
    F(out, s.wind_std_ned_mps[1], 3);
    F(out, s.airspeed_scale, 5);
    F(out, s.airspeed_scale_std, 5);
    out.Uint(s.wind_held ? 1u : 0u);
  }
  out.Char('\n');
}

void WriteNavCounts(TextOut& out, const NavState& s) {
  out.Str("counts: align_samples=").Uint(s.align_samples);
  out.Str(" gps_sentences=").Uint(s.gps_sentences);
  out.Str(" gps_fixes=").Uint(s.gps_fixes);
  out.Str(" gps_rejected=").Uint(s.gps_rejected);
  out.Str(" gps_corrections=").Uint(s.gps_corrections);
  out.Str(" mech_errors=").Uint(s.mech_errors);
  out.Str(" decode_errors=").Uint(s.decode_errors);
  out.Str(" wmm_evaluations=").Uint(s.wmm_evaluations);
  for (const math::ins::MeasKindInfo& k : math::ins::kMeasKindTable) {
    const math::ins::MeasStats& m = s.ekf_meas[k.kind];
    out.Str(" ").Str(k.name).Str("_used=").Uint(m.used);
    out.Str(" ").Str(k.name).Str("_rejected=").Uint(m.rejected);
    out.Str(" ").Str(k.name).Str("_too_late=").Uint(m.too_late);
    out.Str(" ").Str(k.name).Str("_full=").Uint(m.buffer_full);
  }
  out.Str(" ekf_cov_resets=").Uint(s.ekf_cov_resets);
  out.Str(" ekf_imu_gaps=").Uint(s.ekf_imu_gaps);
  out.Str(" ekf_state_resets=").Uint(s.ekf_state_resets);
}

}  // namespace tn::app::nav
