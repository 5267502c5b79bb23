#include "host_sim/replay_feed.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tn::host {
namespace {
constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;
double Deg(float rad) { return static_cast<double>(rad) * kRad2Deg; }
double Heading360(float rad) {
  double d = Deg(rad);
  while (d < 0) d += 360.0;
  while (d >= 360.0) d -= 360.0;
  return d;
}
}  // namespace

bool ReplayFeed::Load(const Recording& rec, std::string& error) {
  *this = ReplayFeed{};
  using recording::FrameType;
  for (const recording::Frame& f : rec.frames) {
    switch (f.type) {
      case FrameType::kAccelArray:
        array_.frames.push_back(f);
        break;
      case FrameType::kGyro:
        gyro_.frames.push_back(f);
        break;
      case FrameType::kAccelTriad:
        triad_.frames.push_back(f);
        break;
      case FrameType::kMag:
        mag_.frames.push_back(f);
        break;
      case FrameType::kGpsNmea:
        gps_.frames.push_back(f);
        break;
      case FrameType::kAir:
        air_.frames.push_back(f);
        break;
      case FrameType::kHumidity:
        humidity_.frames.push_back(f);
        break;
      case FrameType::kImuTemp:
        imu_temp_.frames.push_back(f);
        break;
      case FrameType::kEvent:
        break;
    }
    end_us_ = std::max(end_us_, f.t_us);
  }
  if (array_.frames.empty()) {
    error = "recording has no accelerometer-array frames";
    return false;
  }
  if (gyro_.frames.empty()) {
    error = "recording has no rate-gyro frames";
    return false;
  }
  for (const recording::Frame& f : array_.frames) {
    if (f.value_count != 12) {
      error = "accelerometer array must have 4 sensors (the decoder is AccelArrayDecoder<float, 4>)";
      return false;
    }
  }
  const float side = rec.header.array_cube_side_m;
  if (!(side > 0.0f) || !std::isfinite(side)) {
    error = "recording header has no array cube side";
    return false;
  }
  // Frames are in time order after a clean write; a tolerant read may keep reversals: sort each stream.
  for (Stream* s : {&array_, &gyro_, &triad_, &mag_, &gps_, &air_, &humidity_, &imu_temp_}) {
    std::stable_sort(s->frames.begin(), s->frames.end(),
                     [](const recording::Frame& a, const recording::Frame& b) { return a.t_us < b.t_us; });
  }
  config_.array_cube_side_m = side;
  config_.start_unix_s = rec.header.start_unix_s;
  return true;
}

std::size_t ReplayFeed::Remaining() const {
  std::size_t n = 0;
  for (const Stream* s : {&array_, &gyro_, &triad_, &mag_, &gps_, &air_, &humidity_, &imu_temp_}) {
    n += s->frames.size() - s->next;
  }
  return n;
}

bool ReplayFeed::ReadInertial(std::uint64_t now_us, app::nav::InertialFrame& out) {
  const recording::Frame* a = array_.Take(now_us);
  if (a == nullptr) return false;
  out = app::nav::InertialFrame{};
  out.t_us = a->t_us;
  out.has_array = true;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) out.array_mps2[i][k] = a->values[3 * i + k];
  }
  // The gyro and triad sample of the same instant (the latest at or before the array sample).
  if (const recording::Frame* g = gyro_.Match(a->t_us)) {
    out.has_gyro = true;
    for (int k = 0; k < 3; ++k) out.gyro_radps[k] = g->values[k];
  }
  if (const recording::Frame* t = triad_.Match(a->t_us)) {
    out.has_triad = true;
    for (int k = 0; k < 3; ++k) out.triad_mps2[k] = t->values[k];
  }
  return true;
}

bool ReplayFeed::ReadMag(std::uint64_t now_us, app::nav::MagFrame& out) {
  const recording::Frame* f = mag_.Take(now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  for (int k = 0; k < 3; ++k) out.mag_body_nt[k] = f->values[k];
  return true;
}

std::size_t ReplayFeed::ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) {
  const recording::Frame* f = gps_.Take(now_us);
  if (f == nullptr || cap == 0) return 0;
  const std::size_t n = std::min<std::size_t>(f->text_len, cap);
  std::memcpy(line, f->text, n);
  t_us = f->t_us;
  return n;
}

bool ReplayFeed::ReadAir(std::uint64_t now_us, app::nav::AirFrame& out) {
  const recording::Frame* f = air_.Take(now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  out.static_pa = f->values[0];
  out.diff_pa = f->values[1];
  out.static_temp_c = f->values[2];
  return true;
}

bool ReplayFeed::ReadHumidity(std::uint64_t now_us, app::nav::HumidityFrame& out) {
  const recording::Frame* f = humidity_.Take(now_us);
  if (f == nullptr) return false;
  out.t_us = f->t_us;
  out.air_temp_c = f->values[0];
  out.rh_pct = f->values[1];
  return true;
}

bool ReplayFeed::ReadImuTemp(std::uint64_t now_us, float& temp_c) {
  const recording::Frame* f = imu_temp_.Take(now_us);
  if (f == nullptr) return false;
  temp_c = f->values[0];
  return true;
}

void WriteNavCsvHeader(std::FILE* f) {
  std::fputs(
      "t_s,aligned,lat_deg,lon_deg,alt_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg,true_heading_deg,"
      "mag_flags,gps_fix,gps_sats,gps_corrections,tas_mps,cas_mps,pressure_alt_m,vs_mps,oat_c,"
      "omega_gyro_z_dps,omega_array_z_dps,sensor_faults,array_excluded\n",
      f);
}

void WriteNavCsvRow(std::FILE* f, double t_s, const app::nav::NavState& s) {
  std::fprintf(
      f,
      "%.3f,%d,%.8f,%.8f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%u,%u,%u,%.3f,%.3f,%.3f,%.3f,%.2f,"
      "%.4f,%.4f,",
      t_s, s.aligned ? 1 : 0, Deg(s.lat_rad), Deg(s.lon_rad), static_cast<double>(s.alt_m),
      static_cast<double>(s.vel_ned_mps[0]), static_cast<double>(s.vel_ned_mps[1]),
      static_cast<double>(s.vel_ned_mps[2]), Deg(s.roll_rad), Deg(s.pitch_rad), Deg(s.yaw_rad),
      s.heading_valid ? Heading360(s.true_heading_rad) : -1.0, static_cast<unsigned>(s.mag_flags),
      static_cast<unsigned>(s.gps_mode), static_cast<unsigned>(s.gps_sats),
      static_cast<unsigned>(s.gps_corrections), static_cast<double>(s.tas_mps),
      static_cast<double>(s.cas_mps), static_cast<double>(s.pressure_alt_m), static_cast<double>(s.vs_mps),
      static_cast<double>(s.oat_c), Deg(s.omega_gyro_radps[2]), Deg(s.omega_array_radps[2]));
  // Sensor health columns (issue 13 item 6): "none" or "h48c2:stuck@12.345;..." and the H48C left out (-1 none).
  char faults[160];
  app::nav::NavHealth::FormatCsv(s.health, faults, sizeof faults);
  std::fprintf(f, "%s,%d\n", faults, static_cast<int>(s.health.array_excluded));
}

std::string WhereItWas(double t_s, const app::nav::NavState& s) {
  char b[320];
  std::snprintf(b, sizeof b,
                "where it was: t_s=%.3f aligned=%d lat_deg=%.7f lon_deg=%.7f alt_m=%.2f heading_deg=%.2f "
                "true_heading_deg=%.2f speed_mps=%.2f gps_fix=%u gps_corrections=%u tas_mps=%.2f "
                "pressure_alt_m=%.1f",
                t_s, s.aligned ? 1 : 0, Deg(s.lat_rad), Deg(s.lon_rad), static_cast<double>(s.alt_m),
                Heading360(s.yaw_rad), s.heading_valid ? Heading360(s.true_heading_rad) : -1.0,
                std::hypot(static_cast<double>(s.vel_ned_mps[0]), static_cast<double>(s.vel_ned_mps[1])),
                static_cast<unsigned>(s.gps_mode), static_cast<unsigned>(s.gps_corrections),
                static_cast<double>(s.tas_mps), static_cast<double>(s.pressure_alt_m));
  return b;
}

}  // namespace tn::host
