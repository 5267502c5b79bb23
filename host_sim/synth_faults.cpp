#include "host_sim/synth_faults.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "host_sim/synth_recording.hpp"
#include "host_sim/tools/csv_util.hpp"

namespace tn::host {

bool ParseFaultWindow(const std::string& text, int values, FaultWindow& w, double* v) {
  // Comma-separated numbers by the one number rule of every tnav option (csv::ParseDecimal: no hex, no inf).
  std::vector<double> nums;
  std::size_t b = 0;
  for (;;) {
    const std::size_t c = text.find(',', b);
    const std::string cell = text.substr(b, c == std::string::npos ? std::string::npos : c - b);
    double x = 0;
    if (!tools::csv::ParseDecimal(cell.c_str(), &x)) return false;
    nums.push_back(x);
    if (c == std::string::npos) break;
    b = c + 1;
  }
  if (static_cast<int>(nums.size()) != 2 + values || nums[0] < 0 || !(nums[1] > 0)) return false;
  w.active = true;
  w.start_s = nums[0];
  w.duration_s = nums[1];
  for (int i = 0; i < values; ++i) v[i] = nums[2 + static_cast<std::size_t>(i)];
  return true;
}

bool ParseH48cStuck(const std::string& text, FaultPlan& plan) {
  const std::size_t c = text.find(',');
  if (c == std::string::npos) return false;
  const std::string who = text.substr(0, c), rest = text.substr(c + 1);
  unsigned mask = 0;
  if (who == "all") {
    mask = 0xFu;
  } else if (who.size() == 1 && who[0] >= '0' && who[0] <= '3') {
    mask = 1u << static_cast<unsigned>(who[0] - '0');
  } else {
    return false;
  }
  double value = 0;
  FaultWindow w;
  if (!ParseFaultWindow(rest, 1, w, &value) && !ParseFaultWindow(rest, 0, w, nullptr)) return false;
  if (!std::isfinite(value)) return false;
  plan.h48c_stuck = w;
  plan.h48c_stuck_mask = mask;
  plan.h48c_stuck_value_mps2 = value;
  return true;
}

bool ShiftNmeaLatitude(std::string& s, double north_m, bool* at_pole) {
  if (at_pole != nullptr) *at_pole = false;
  const bool gga = s.rfind("$GPGGA,", 0) == 0, rmc = s.rfind("$GPRMC,", 0) == 0;
  if (!gga && !rmc) return true;
  if (!std::isfinite(north_m) || std::fabs(north_m) > kMaxGpsJump_m) return false;
  const std::size_t star = s.find('*');
  std::string body = s.substr(1, star == std::string::npos ? std::string::npos : star - 1);
  std::vector<std::string> f;
  std::size_t a = 0;
  for (;;) {
    const std::size_t c = body.find(',', a);
    f.push_back(body.substr(a, c == std::string::npos ? std::string::npos : c - a));
    if (c == std::string::npos) break;
    a = c + 1;
  }
  const std::size_t lat_i = gga ? 2 : 3;  // GGA: time, lat; RMC: time, status, lat
  if (f.size() <= lat_i + 1 || f[lat_i].size() < 4 || (f[lat_i + 1] != "N" && f[lat_i + 1] != "S"))
    return false;
  char* end = nullptr;
  const double ddmm = std::strtod(f[lat_i].c_str(), &end);
  if (*end != '\0' || !std::isfinite(ddmm) || ddmm < 0.0 || ddmm > 9000.0) return false;
  const double deg0 = std::floor(ddmm / 100.0);
  double lat_min = (deg0 * 60.0 + (ddmm - deg0 * 100.0)) * (f[lat_i + 1] == "S" ? -1.0 : 1.0);
  lat_min += north_m / 1852.0;
  constexpr double kPoleMin = 90.0 * 60.0;
  if (std::fabs(lat_min) > kPoleMin) {
    lat_min = std::copysign(kPoleMin, lat_min);
    if (at_pole != nullptr) *at_pole = true;
  }
  const char hemi = lat_min < 0 ? 'S' : 'N';
  // In units of 1e-5 arc-minute, so the printed minutes never round up to 60 (|lat| <= 5400' fits easily).
  const long long u = std::llround(std::fabs(lat_min) * 1e5);
  const long long deg = u / 6000000, min_u = u % 6000000;
  char b[32];
  std::snprintf(b, sizeof b, "%02lld%02lld.%05lld", deg, min_u / 100000, min_u % 100000);
  f[lat_i] = b;
  f[lat_i + 1] = std::string(1, hemi);
  body.clear();
  for (std::size_t i = 0; i < f.size(); ++i) body += (i ? "," : "") + f[i];
  s = NmeaSentence(body);
  return true;
}

bool ApplyFaults(const FaultPlan& plan, drivers::recording::Frame& f, unsigned* at_pole) {
  using drivers::recording::FrameType;
  const double t_s = static_cast<double>(f.t_us) * 1e-6;
  switch (f.type) {
    case FrameType::kAccelArray:
      if (plan.imu_dropout.Contains(t_s)) return false;
      if (plan.h48c_stuck.Contains(t_s)) {
        for (std::size_t k = 0; k < f.value_count && k < 12; ++k) {
          if ((plan.h48c_stuck_mask >> (k / 3)) & 1u)
            f.values[k] = static_cast<float>(plan.h48c_stuck_value_mps2);
        }
      }
      if (plan.bumps.Contains(t_s) && plan.bump_period_s > 0 &&
          std::fmod(t_s - plan.bumps.start_s, plan.bump_period_s) < plan.bump_len_s) {
        constexpr double kTwoPi = 6.283185307179586;
        for (std::size_t k = 0; k < f.value_count; ++k) {
          const double phase = 0.7 * static_cast<double>(k);
          f.values[k] = static_cast<float>(static_cast<double>(f.values[k]) +
                                           plan.bump_amp_mps2 * std::sin(kTwoPi * 37.0 * t_s + phase));
        }
      }
      return true;
    case FrameType::kGyro:
    case FrameType::kAccelTriad:
      return !plan.imu_dropout.Contains(t_s);
    case FrameType::kMag:
      if (plan.mag_disturbance.Contains(t_s)) {
        for (int k = 0; k < 3; ++k) {
          f.values[k] = static_cast<float>(static_cast<double>(f.values[k]) + plan.mag_disturbance_nt[k]);
        }
      }
      return true;
    case FrameType::kGpsNmea: {
      if (plan.gps_outage.Contains(t_s)) return false;
      if (plan.gps_jump.Contains(t_s)) {
        std::string s(f.text, f.text_len);
        bool pole = false;
        if (ShiftNmeaLatitude(s, plan.gps_jump_north_m, &pole) &&
            s.size() <= drivers::recording::kMaxPayload) {
          std::memcpy(f.text, s.data(), s.size());
          f.text_len = static_cast<std::uint8_t>(s.size());
          if (pole && at_pole != nullptr) ++*at_pole;
        }
      }
      return true;
    }
    default:
      return true;
  }
}

}  // namespace tn::host
