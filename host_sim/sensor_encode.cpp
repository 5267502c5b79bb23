// Inverse sensor models and NMEA encoders (sensor_encode.hpp). The driver constants are the drivers' own
// (H48cParams, Lisy300Params, kGainLsbPerGauss, the SCP1000 and MPXV7002DP transfer functions): each encoder
// rounds to the code the driver would read and hands that code to the driver's conversion function.
#include "host_sim/sensor_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "drivers/h48c/h48c.hpp"
#include "drivers/hmc5883l/hmc5883l.hpp"
#include "drivers/lisy300al/lisy300al.hpp"
#include "drivers/mpxv7002dp/mpxv7002dp.hpp"
#include "drivers/scp1000/scp1000.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {

// Rounds x to an integer code in [lo, hi], counting a clip.
long ClipRound(double x, long lo, long hi, std::uint64_t& clipped) {
  const double r = std::nearbyint(x);
  if (!(r >= static_cast<double>(lo))) {
    ++clipped;
    return lo;
  }
  if (r > static_cast<double>(hi)) {
    ++clipped;
    return hi;
  }
  return static_cast<long>(r);
}

std::string Fixed(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

std::string DegMinField(double v_deg, int deg_digits, char pos, char neg) {
  const double a = std::fabs(v_deg);
  int d = static_cast<int>(a);
  double m = (a - d) * 60.0;
  if (m >= 59.999995) {
    m = 0;
    ++d;
  }
  char b[40];
  std::snprintf(b, sizeof b, "%0*d%08.5f,%c", deg_digits, d, m, v_deg >= 0 ? pos : neg);
  return b;
}

}  // namespace

std::uint8_t NmeaChecksum(const std::string& body) {
  std::uint8_t c = 0;
  for (char ch : body) c = static_cast<std::uint8_t>(c ^ static_cast<std::uint8_t>(ch));
  return c;
}

std::string NmeaSentence(const std::string& body) {
  char cs[8];
  std::snprintf(cs, sizeof cs, "*%02X", NmeaChecksum(body));
  return "$" + body + cs;
}

std::string NmeaLatField(double lat_deg) { return DegMinField(lat_deg, 2, 'N', 'S'); }
std::string NmeaLonField(double lon_deg) { return DegMinField(lon_deg, 3, 'E', 'W'); }

void NmeaUtcFields(double unix_s, std::string& hhmmss, std::string& ddmmyy) {
  const double cs_total = std::floor(unix_s * 100.0 + 0.5);  // centiseconds
  const long long whole = static_cast<long long>(cs_total / 100.0);
  const int cs = static_cast<int>(cs_total - static_cast<double>(whole) * 100.0);
  const long long sod = whole % 86400, days = whole / 86400;
  // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
  const long long z = days + 719468, era = z / 146097, doe = z - era * 146097;
  const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100), mp = (5 * doy + 2) / 153;
  const long long dd = doy - (153 * mp + 2) / 5 + 1, mm = mp < 10 ? mp + 3 : mp - 9;
  const long long yy = yoe + era * 400 + (mm <= 2 ? 1 : 0);
  char tm[32], date[48];
  std::snprintf(tm, sizeof tm, "%02lld%02lld%02lld.%02d", sod / 3600, sod / 60 % 60, sod % 60, cs);
  std::snprintf(date, sizeof date, "%02lld%02lld%02lld", dd, mm, yy % 100);
  hhmmss = tm;
  ddmmyy = date;
}

void NmeaFixSentences(const NmeaFix& fix, std::string& gga, std::string& rmc, std::string& gsa) {
  std::string tm, date;
  NmeaUtcFields(fix.unix_s, tm, date);
  const std::string lat = NmeaLatField(fix.lat_deg), lon = NmeaLonField(fix.lon_deg);
  const double speed_kn = std::hypot(fix.vel_north_mps, fix.vel_east_mps) / 0.514444;
  double track = std::atan2(fix.vel_east_mps, fix.vel_north_mps) / math::kRadPerDeg;
  if (track < 0) track += 360;
  char sats[8];
  std::snprintf(sats, sizeof sats, "%02d", std::clamp(fix.sats, 0, 99));
  gga = NmeaSentence("GPGGA," + tm + "," + lat + "," + lon + "," + std::to_string(fix.quality) + "," + sats +
                     "," + Fixed("%.1f", fix.hdop) + "," + Fixed("%.1f", fix.alt_msl_m) + ",M," +
                     Fixed("%.1f", fix.geoid_sep_m) + ",M,,");
  rmc = NmeaSentence("GPRMC," + tm + ",A," + lat + "," + lon + "," + Fixed("%.2f", speed_kn) + "," +
                     Fixed("%.1f", speed_kn > 0.05 ? track : 0.0) + "," + date + ",,,A");
  gsa = NmeaSentence("GPGSA,A,3,02,05,07,09,13,16,20,30,,,,,1.6," + Fixed("%.1f", fix.hdop) + ",1.3");
}

void Troposphere(double h_msl_m, double& p_pa, double& t_k) {
  constexpr double kR0 = 6356766.0;
  const double hg = kR0 * h_msl_m / (kR0 + h_msl_m);
  t_k = 288.15 - 0.0065 * hg;
  p_pa = 101325.0 * std::pow(t_k / 288.15, math::kStandardGravity_mps2 * 0.0289644 / (8.31432 * 0.0065));
}

double TroposphereHeight_m(double p_pa) {
  constexpr double kR0 = 6356766.0;
  const double t_k =
      288.15 * std::pow(p_pa / 101325.0, (8.31432 * 0.0065) / (math::kStandardGravity_mps2 * 0.0289644));
  const double hg = (288.15 - t_k) / 0.0065;
  return kR0 * hg / (kR0 - hg);
}

void TetrahedronPositions(double s, double r[4][3]) {
  const double v[4][3] = {{-0.5 * s, -0.5 * s, 0.5 * s},
                          {0.5 * s, 0.5 * s, 0.5 * s},
                          {0.5 * s, -0.5 * s, -0.5 * s},
                          {-0.5 * s, 0.5 * s, -0.5 * s}};
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) r[i][k] = v[i][k];
  }
}

void ArraySpecificForce(const double f[3], const double w[3], const double al[3], const double r[4][3],
                        double out[12]) {
  const auto cross = [](const double a[3], const double b[3], double c[3]) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
  };
  for (int i = 0; i < 4; ++i) {
    double ar[3], wr[3], wwr[3];
    cross(al, r[i], ar);
    cross(w, r[i], wr);
    cross(w, wr, wwr);
    for (int k = 0; k < 3; ++k) out[3 * i + k] = f[k] + ar[k] + wwr[k];
  }
}

double SensorQuantiser::H48c(double accel_mps2) {
  ++values;
  const drivers::H48cParams p;
  const double per_code =
      static_cast<double>(p.supply_v / p.sensitivity_v_per_g) * math::kStandardGravity_mps2 / 4095.0;
  const long vref = p.vref_nominal_code, sat = p.saturation_code;
  const long code =
      ClipRound(static_cast<double>(vref) + accel_mps2 / per_code, vref - sat, vref + sat, clipped);
  return drivers::H48cAccelMps2(static_cast<std::uint16_t>(code), p.vref_nominal_code, p);
}

double SensorQuantiser::Lisy300(double rate_radps) {
  ++values;
  const drivers::Lisy300Params p;
  const double codes_per_dps =
      static_cast<double>(p.sensitivity_v_per_dps) * 1024.0 / static_cast<double>(p.supply_v);
  const double fs_codes = std::floor(static_cast<double>(p.full_scale_dps) * codes_per_dps);
  const double zero = static_cast<double>(p.zero_rate_code);
  const long code =
      ClipRound(zero + rate_radps / math::kRadPerDeg * codes_per_dps, static_cast<long>(zero - fs_codes),
                static_cast<long>(zero + fs_codes), clipped);
  return drivers::Lisy300RateRadps(static_cast<std::uint16_t>(code), p);
}

double SensorQuantiser::Hmc5883l(double field_nt) {
  ++values;
  constexpr std::uint8_t kGain = drivers::Hmc5883lParams{}.gain;
  const double lsb_per_nt = static_cast<double>(drivers::hmc5883l::kGainLsbPerGauss[kGain]) * 1e-5;
  const long counts = ClipRound(field_nt * lsb_per_nt, -2047, 2047, clipped);
  return drivers::Hmc5883lFieldNt(static_cast<std::int16_t>(counts), kGain);
}

double SensorQuantiser::Scp1000Pressure(double p_pa) {
  ++values;
  const long raw = ClipRound(p_pa / 0.25, 30000 * 4, 120000 * 4, clipped);
  return drivers::Scp1000PressurePa(static_cast<std::uint8_t>((raw >> 16) & 0x07),
                                    static_cast<std::uint16_t>(raw & 0xFFFF));
}

double SensorQuantiser::Scp1000Temperature(double t_c) {
  ++values;
  const long raw = ClipRound(t_c * 20.0, -20 * 20, 70 * 20, clipped);
  return drivers::Scp1000TemperatureC(static_cast<std::uint16_t>(raw & 0x3FFF));
}

double SensorQuantiser::Mpxv7002(double diff_pa) {
  ++values;
  const drivers::Mpxv7002Params p;
  // VS = 5.0 V through the divider: the code the driver measures on its supply channel.
  const double supply =
      std::nearbyint(5.0 * static_cast<double>(p.divider) / static_cast<double>(p.adc_vref_v) * 4096.0);
  const double fs_kpa = static_cast<double>(p.full_scale_pa) / 1000.0;
  const long lo = std::lround(supply * (0.5 - 0.2 * fs_kpa)), hi = std::lround(supply * (0.5 + 0.2 * fs_kpa));
  const long out = ClipRound(supply * (0.5 + 0.2 * diff_pa / 1000.0), lo, hi, clipped);
  return drivers::Mpxv7002DifferentialPa(static_cast<std::uint16_t>(out), static_cast<std::uint16_t>(supply));
}

drivers::recording::Frame ValuesFrame(drivers::recording::FrameType type, std::uint64_t t_us, const double* v,
                                      int n) {
  drivers::recording::Frame f;
  f.type = type;
  f.t_us = t_us;
  f.value_count = static_cast<std::uint8_t>(n);
  for (int i = 0; i < n; ++i) f.values[i] = static_cast<float>(v[i]);
  return f;
}

drivers::recording::Frame TextFrame(std::uint64_t t_us, const std::string& s) {
  drivers::recording::Frame f;
  f.type = drivers::recording::FrameType::kGpsNmea;
  f.t_us = t_us;
  f.text_len = static_cast<std::uint8_t>(std::min<std::size_t>(s.size(), drivers::recording::kMaxPayload));
  std::copy(s.begin(), s.begin() + f.text_len, f.text);
  return f;
}

void PushValues(Recording& rec, drivers::recording::FrameType type, std::uint64_t t_us, const double* v,
                int n) {
  rec.frames.push_back(ValuesFrame(type, t_us, v, n));
}

void PushText(Recording& rec, std::uint64_t t_us, const std::string& s) {
  rec.frames.push_back(TextFrame(t_us, s));
}

}  // namespace tn::host
