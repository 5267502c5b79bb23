// tnav ins, writing (see tnav_ins_write.hpp).
#include "host_sim/tools/tnav_ins_write.hpp"

#include <cmath>
#include <cstdint>

#include "math/ins/ins_filter.hpp"
#include "math/units.hpp"

namespace tn::host::tools::ins_io {

using tn::math::kRadPerDeg;

// printf's exact binary-to-decimal conversion was half of the run time.
void AppendFixed(std::string* out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out->append(" nan");
    return;
  }
  static const double kPow10[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12};
  const double scaled = std::fabs(v) * kPow10[decimals];
  char buf[48];
  if (scaled >= 9e18) {
    const int n = std::snprintf(buf, sizeof buf, " %.*f", decimals, v);
    out->append(buf, static_cast<size_t>(n));
    return;
  }
  uint64_t u = static_cast<uint64_t>(std::llround(scaled));
  char* p = buf + sizeof buf;
  for (int d = 0; d < decimals; ++d) {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  }
  if (decimals > 0) *--p = '.';
  do {
    *--p = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u != 0);
  if (v < 0 && std::llround(scaled) != 0) *--p = '-';
  *--p = ' ';
  out->append(p, static_cast<size_t>(buf + sizeof buf - p));
}

bool InsOutputFiles::Open(const std::string& path, bool scale, bool air, std::string* err) {
  scale_ = scale;
  air_ = air;
  if (!nav_.Open(path, *err) || !std_.Open(path + ".std", *err) || !err_.Open(path + ".err", *err))
    return false;
  std::fprintf(nav_.get(),
               "# week t_s lat_deg lon_deg h_m vN_mps vE_mps vD_mps roll_deg pitch_deg yaw_deg\n");
  std::fprintf(std_.get(),
               "# week t_s sN_m sE_m sD_m svN_mps svE_mps svD_mps sroll_deg spitch_deg syaw_deg\n");
  std::fprintf(err_.get(),
               "# week t_s bgx_deg_h bgy_deg_h bgz_deg_h bax_mgal bay_mgal baz_mgal baro_bias_m%s\n",
               scale ? " sgx_ppm sgy_ppm sgz_ppm sax_ppm say_ppm saz_ppm"
                     : (air ? " wind_n_mps wind_e_mps airspeed_scale" : ""));
  return true;
}

void InsOutputFiles::WriteRow(const InsRow& r) {
  const double nan = std::nan("");
  std::string& line = line_;
  line.assign("0");
  AppendFixed(&line, r.t_s, 6);
  if (!r.aligned) {
    line.append(" nan nan nan nan nan nan nan nan nan\n");
    std::fputs(line.c_str(), nav_.get());
    return;
  }
  AppendFixed(&line, r.pos_ok ? r.lat_rad / kRadPerDeg : nan, 10);
  AppendFixed(&line, r.pos_ok ? r.lon_rad / kRadPerDeg : nan, 10);
  AppendFixed(&line, r.pos_ok ? r.h_m : nan, 4);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.vel_ned_mps[k], 5);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.euler_rad[k] / kRadPerDeg, 6);
  line.push_back('\n');
  std::fputs(line.c_str(), nav_.get());
  line.assign("0");
  AppendFixed(&line, r.t_s, 6);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.pos_std_m[k], 4);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.vel_std_mps[k], 5);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.att_std_rad[k] / kRadPerDeg, 5);
  line.push_back('\n');
  std::fputs(line.c_str(), std_.get());
  const double dh = 1.0 / tn::math::ins::RadpsFromDegH(1.0), mg = 1e5;
  line.assign("0");
  AppendFixed(&line, r.t_s, 6);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.gyro_bias_radps[k] * dh, 3);
  for (int k = 0; k < 3; ++k) AppendFixed(&line, r.accel_bias_mps2[k] * mg, 2);
  AppendFixed(&line, r.baro_bias_m, 4);
  if (scale_) {
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.gyro_scale[k] * 1e6, 1);
    for (int k = 0; k < 3; ++k) AppendFixed(&line, r.accel_scale[k] * 1e6, 1);
  }
  if (air_) {
    AppendFixed(&line, r.wind_ne_mps[0], 3);
    AppendFixed(&line, r.wind_ne_mps[1], 3);
    AppendFixed(&line, r.airspeed_scale, 5);
  }
  line.push_back('\n');
  std::fputs(line.c_str(), err_.get());
}

bool InsOutputFiles::Commit(std::string* err) {
  return nav_.Commit(*err) && std_.Commit(*err) && err_.Commit(*err);
}

}  // namespace tn::host::tools::ins_io
