#include "firmware/app/nav/stationary_feed.hpp"

#include <cmath>
#include <cstring>
#include <initializer_list>

#include "firmware/app/task_rates.hpp"

namespace tn::app::nav {
namespace {

constexpr float kEarthRate_radps = 7.292115e-5f;

// Sample periods: the inertial and magnetometer streams give one sample per run of their tasks
// (task_rates.hpp); the air data sensor samples at 20 Hz, humidity and the IMU plate temperature once a
// second.
constexpr std::uint64_t kMagPeriod_us = 1000000u / kMagRate_hz;
constexpr std::uint64_t kAirPeriod_us = 50000;

// Appends `s` to out[n..cap); returns the new length.
std::size_t Append(char* out, std::size_t n, std::size_t cap, const char* s) {
  while (*s != '\0' && n < cap) out[n++] = *s++;
  return n;
}

// Appends each of `parts` in turn.
std::size_t AppendAll(char* out, std::size_t n, std::size_t cap, std::initializer_list<const char*> parts) {
  for (const char* s : parts) n = Append(out, n, cap, s);
  return n;
}

std::size_t AppendTime(char* out, std::size_t n, std::size_t cap, std::uint32_t unix_s) {
  const std::uint32_t sod = unix_s % 86400u;
  const std::uint32_t parts[3] = {sod / 3600u, sod / 60u % 60u, sod % 60u};
  for (std::uint32_t v : parts) {
    if (n + 2 > cap) return n;
    out[n++] = static_cast<char>('0' + v / 10u);
    out[n++] = static_cast<char>('0' + v % 10u);
  }
  return Append(out, n, cap, ".00");
}

// "$" body "*HH" from the body in out[1..n).
std::size_t Finish(char* out, std::size_t n, std::size_t cap) {
  std::uint8_t c = 0;
  for (std::size_t i = 1; i < n; ++i) c = static_cast<std::uint8_t>(c ^ static_cast<std::uint8_t>(out[i]));
  static constexpr char kHex[] = "0123456789ABCDEF";
  if (n + 3 > cap) return 0;
  out[n++] = '*';
  out[n++] = kHex[c >> 4];
  out[n++] = kHex[c & 15u];
  return n;
}

}  // namespace

StationaryFeed::StationaryFeed(const StationaryFeedParams& p) : p_(p) {
  earth_rate_body_radps_[0] = kEarthRate_radps * std::cos(p_.lat_rad);
  earth_rate_body_radps_[2] = -kEarthRate_radps * std::sin(p_.lat_rad);
}

FeedConfig StationaryFeed::Config() const {
  FeedConfig c;
  c.array_cube_side_m = 0.1f;
  c.start_unix_s = p_.start_unix_s;
  return c;
}

bool StationaryFeed::Due(std::uint64_t now_us, std::uint64_t& next_us, std::uint64_t period_us,
                         std::uint64_t& t_us) {
  if (now_us < next_us) return false;
  t_us = now_us;
  next_us = (now_us / period_us + 1) * period_us;
  return true;
}

bool StationaryFeed::ReadInertial(std::uint64_t now_us, InertialFrame& out) {
  std::uint64_t t = 0;
  if (!Due(now_us, next_inertial_us_, kImuPeriod_us, t)) return false;
  out = InertialFrame{};
  out.t_us = t;
  out.has_array = out.has_gyro = out.has_triad = true;
  for (auto& a : out.array_mps2) {
    a[0] = a[1] = 0.0f;
    a[2] = -p_.gravity_mps2;
  }
  out.triad_mps2[2] = -p_.gravity_mps2;
  for (int k = 0; k < 3; ++k) out.gyro_radps[k] = earth_rate_body_radps_[k] + p_.gyro_bias_radps[k];
  return true;
}

bool StationaryFeed::ReadMag(std::uint64_t now_us, MagFrame& out) {
  std::uint64_t t = 0;
  if (!Due(now_us, next_mag_us_, kMagPeriod_us, t)) return false;
  out.t_us = t;
  for (int k = 0; k < 3; ++k) out.mag_sensor_nt[k] = p_.mag_body_nt[k];
  return true;
}

std::size_t StationaryFeed::ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) {
  const std::uint64_t due =
      static_cast<std::uint64_t>(gps_second_) * 1000000u + 100000u + gps_index_ * 20000u;
  if (now_us < due || cap < 8) return 0;
  if (static_cast<float>(now_us) * 1e-6f < p_.gps_start_s) {  // silent: skip this second's sentences
    ++gps_second_;
    gps_index_ = 0;
    return 0;
  }
  char utc[10];  // hhmmss.00
  utc[AppendTime(utc, 0, sizeof utc - 1, p_.start_unix_s + gps_second_)] = '\0';
  std::size_t n = Append(line, 0, cap, "$");
  if (gps_index_ == 0) {
    n = AppendAll(line, n, cap,
                  {"GPGGA,", utc, ",", p_.lat_field, ",", p_.lon_field, ",1,08,0.9,", p_.alt_fields, ",,"});
  } else if (gps_index_ == 1) {
    n = AppendAll(line, n, cap,
                  {"GPRMC,", utc, ",A,", p_.lat_field, ",", p_.lon_field, ",0.00,0.0,010626,,,A"});
  } else {
    n = Append(line, n, cap, "GPGSA,A,3,02,05,07,09,13,16,20,30,,,,,1.6,0.9,1.3");
  }
  t_us = due;
  if (++gps_index_ == 3) {
    gps_index_ = 0;
    ++gps_second_;
  }
  return Finish(line, n, cap);
}

bool StationaryFeed::ReadAir(std::uint64_t now_us, AirFrame& out) {
  std::uint64_t t = 0;
  if (!Due(now_us, next_air_us_, kAirPeriod_us, t)) return false;
  out.t_us = t;
  out.static_pa = p_.static_pa;
  out.diff_pa = 0.0f;
  out.static_temp_c = p_.air_temp_c;
  return true;
}

bool StationaryFeed::ReadHumidity(std::uint64_t now_us, HumidityFrame& out) {
  std::uint64_t t = 0;
  if (!Due(now_us, next_hum_us_, 1000000, t)) return false;
  out.t_us = t;
  out.air_temp_c = p_.air_temp_c;
  out.rh_pct = 45.0f;
  return true;
}

bool StationaryFeed::ReadImuTemp(std::uint64_t now_us, float& temp_c) {
  std::uint64_t t = 0;
  if (!Due(now_us, next_temp_us_, 1000000, t)) return false;
  temp_c = 30.0f;
  return true;
}

}  // namespace tn::app::nav
