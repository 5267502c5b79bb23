// Synthetic recordings: a closed-form trajectory on the rotating WGS84 Earth and ideal sensor outputs.
//
// Kinematics (strapdown textbook relations, e.g. Titterton & Weston, "Strapdown Inertial Navigation
// Technology", 2nd ed., ch. 3): specific force f_n = dv_n/dt + (2 w_ie + w_en) x v_n - g_n, body rate
// w_ib = w_nb + C_bn (w_ie + w_en); a point r of a rigid body feels f + alpha x r + w x (w x r).
// Gravity (with the centrifugal part) comes from GeographicLib's NormalGravity, not from math/.
#include "host_sim/synth_recording.hpp"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "host_sim/sensor_encode.hpp"
#include "math/units.hpp"

namespace tn::host {
namespace {

using math::kPi;
constexpr double kEarthRate_radps = 7.292115e-5;  // WGS84

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
V3 Cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// Direction cosine matrix C_ned_from_body for aerospace 3-2-1 Euler angles.
struct M3 {
  double m[3][3];
  V3 Mul(V3 v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  V3 MulT(V3 v) const {
    return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
            m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
  }
};
M3 NedFromBody(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  return M3{{{cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy},
             {cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy},
             {-sp, sr * cp, cr * cp}}};
}

// Smooth 0 -> 1 ramp over `len` (zero slope at both ends).
double Ramp(double tau, double len) {
  if (tau <= 0) return 0;
  if (tau >= len) return 1;
  return tau / len - std::sin(2 * kPi * tau / len) / (2 * kPi);
}
// Integral of Ramp from 0 to tau.
double RampIntegral(double tau, double len) {
  if (tau <= 0) return 0;
  if (tau >= len) return len / 2 + (tau - len);
  return tau * tau / (2 * len) + len * (std::cos(2 * kPi * tau / len) - 1) / (4 * kPi * kPi);
}

class Trajectory {
 public:
  explicit Trajectory(const SynthParams& p) : p_(p) {}
  double T1() const { return p_.still_s; }
  double T2() const { return p_.still_s + p_.accel_s; }
  static constexpr double kTurnRamp_s = 5.0;

  double Speed(double t) const { return p_.cruise_speed_mps * Ramp(t - T1(), p_.accel_s); }
  double Yaw(double t) const {
    return p_.yaw0_deg * kPi / 180 + p_.turn_rate_radps * RampIntegral(t - T2(), kTurnRamp_s);
  }
  double Down(double t) const { return -p_.climb_rate_mps * Ramp(t - T2(), kTurnRamp_s); }
  V3 VelNed(double t) const {
    const double s = Speed(t), y = Yaw(t);
    return {s * std::cos(y), s * std::sin(y), Down(t)};
  }
  double Pitch(double t) const {
    const double s = Speed(t);
    return s > 1e-9 ? std::atan2(-Down(t), s) : 0.0;
  }
  double Roll(double t) const {
    return p_.roll_amp_rad * Ramp(t - T2(), kTurnRamp_s) * std::sin(2 * kPi * (t - T2()) / 8.0);
  }

 private:
  SynthParams p_;
};

struct Geo {
  double lat_rad, lon_rad, h_m;
};

const double kA = GeographicLib::Constants::WGS84_a();
const double kF = GeographicLib::Constants::WGS84_f();
const double kE2 = kF * (2 - kF);

void Radii(double lat, double& meridian_m, double& normal_m) {
  const double s2 = std::sin(lat) * std::sin(lat);
  const double w = std::sqrt(1 - kE2 * s2);
  normal_m = kA / w;
  meridian_m = kA * (1 - kE2) / (w * w * w);
}

Geo GeoRate(const Geo& g, V3 v) {
  double m, n;
  Radii(g.lat_rad, m, n);
  return {v.x / (m + g.h_m), v.y / ((n + g.h_m) * std::cos(g.lat_rad)), -v.z};
}

V3 EarthRateNed(double lat) {
  return {kEarthRate_radps * std::cos(lat), 0, -kEarthRate_radps * std::sin(lat)};
}
V3 TransportRateNed(const Geo& g, V3 v) {
  double m, n;
  Radii(g.lat_rad, m, n);
  return {v.y / (n + g.h_m), -v.x / (m + g.h_m), -v.y * std::tan(g.lat_rad) / (n + g.h_m)};
}

V3 EulerRatesToBody(double roll, double pitch, double droll, double dpitch, double dyaw) {
  return {droll - dyaw * std::sin(pitch), dpitch * std::cos(roll) + dyaw * std::sin(roll) * std::cos(pitch),
          -dpitch * std::sin(roll) + dyaw * std::cos(roll) * std::cos(pitch)};
}

V3 OmegaIbBody(const Trajectory& tr, double t, const Geo& g) {
  constexpr double h = 1e-5;
  const double r = tr.Roll(t), p = tr.Pitch(t), y = tr.Yaw(t);
  const double dr = (tr.Roll(t + h) - tr.Roll(t - h)) / (2 * h);
  const double dp = (tr.Pitch(t + h) - tr.Pitch(t - h)) / (2 * h);
  const double dy = (tr.Yaw(t + h) - tr.Yaw(t - h)) / (2 * h);
  const V3 w_nb = EulerRatesToBody(r, p, dr, dp, dy);
  const M3 c = NedFromBody(r, p, y);
  const V3 v = tr.VelNed(t);
  return w_nb + c.MulT(EarthRateNed(g.lat_rad) + TransportRateNed(g, v));
}

V3 GravityNed(const Geo& g) {
  double gy, gz;  // north, up (the east component vanishes)
  GeographicLib::NormalGravity::WGS84().Gravity(g.lat_rad * 180 / kPi, g.h_m, gy, gz);
  return {gy, 0.0, -gz};
}

constexpr int kAccelHz = 200, kMagHz = 50, kAirHz = 20;

bool CheckSynthParams(const SynthParams& p, std::string& error) {
  const double checks[] = {p.duration_s,  p.still_s,  p.accel_s,  p.cruise_speed_mps,
                           p.cube_side_m, p.lat0_deg, p.lon0_deg, p.h0_m};
  for (double c : checks) {
    if (!std::isfinite(c)) {
      error = "non-finite parameter";
      return false;
    }
  }
  if (p.duration_s <= 0 || p.duration_s > kMaxSynthDuration_s || p.still_s < 0 || p.accel_s <= 0 ||
      p.cube_side_m <= 0 || std::fabs(p.lat0_deg) > 80 || p.cruise_speed_mps < 0 ||
      p.cruise_speed_mps > 100) {
    error = "parameter out of range (duration 0..3600 s, |lat| <= 80 deg, speed 0..100 m/s, side > 0)";
    return false;
  }
  return true;
}

void FillSynthHeader(const SynthParams& p, drivers::recording::FileHeader& h) {
  h.sensor_set = drivers::recording::kSensorAccelArray | drivers::recording::kSensorGyro |
                 drivers::recording::kSensorAccelTriad | drivers::recording::kSensorMag |
                 drivers::recording::kSensorGps | drivers::recording::kSensorAir |
                 drivers::recording::kSensorHumidity | drivers::recording::kSensorImuTemp;
  h.array_sensor_count = 4;
  h.array_cube_side_m = static_cast<float>(p.cube_side_m);
  h.accel_rate_hz = kAccelHz;
  h.gyro_rate_hz = kAccelHz;
  h.mag_rate_hz = kMagHz;
  h.air_rate_hz = kAirHz;
  h.gps_baud = 4800;
  h.start_unix_s = p.start_unix_s;
  std::snprintf(h.description, sizeof h.description, "synthetic demo");
}

// Gaussian sensor noise from one seeded generator; seed 0 gives ideal sensors. The draws happen in the order
// the frames are written, so a seed always gives the same recording.
class SensorNoise {
 public:
  explicit SensorNoise(std::uint32_t seed) : off_(seed == 0), rng_(seed) {}
  double operator()(double sigma) { return off_ ? 0.0 : sigma * unit_(rng_); }

 private:
  bool off_;
  std::mt19937 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
};

// The true motion at one accelerometer epoch: what every sensor frame of the epoch is made from.
struct SynthEpoch {
  long k;                // epoch index at kAccelHz
  double t_s;            // time since the start
  std::uint64_t t_us;    // the frames' time stamp
  V3 vel_ned_mps;        // velocity over the Earth
  M3 c_ned_from_body;    // attitude
  V3 f_body_mps2;        // specific force
  V3 omega_body_radps;   // inertial rate
  V3 alpha_body_radps2;  // angular acceleration
};

SynthEpoch Kinematics(const Trajectory& tr, const Geo& g, long k) {
  SynthEpoch e;
  e.k = k;
  const double t = static_cast<double>(k) * (1.0 / kAccelHz);  // as the RK4 steps of dt = 1 / kAccelHz
  e.t_s = t;
  e.t_us = static_cast<std::uint64_t>(k) * 1000000u / kAccelHz;
  const V3 v = tr.VelNed(t);
  e.vel_ned_mps = v;
  constexpr double hd = 1e-5;
  const V3 dv = (1.0 / (2 * hd)) * (tr.VelNed(t + hd) - tr.VelNed(t - hd));
  const V3 f_ned = dv + Cross(2.0 * EarthRateNed(g.lat_rad) + TransportRateNed(g, v), v) - GravityNed(g);
  e.c_ned_from_body = NedFromBody(tr.Roll(t), tr.Pitch(t), tr.Yaw(t));
  e.f_body_mps2 = e.c_ned_from_body.MulT(f_ned);
  e.omega_body_radps = OmegaIbBody(tr, t, g);
  constexpr double ha = 1e-4;
  const Geo rate = GeoRate(g, v);
  const Geo gp{g.lat_rad + ha * rate.lat_rad, g.lon_rad + ha * rate.lon_rad, g.h_m + ha * rate.h_m};
  const Geo gm{g.lat_rad - ha * rate.lat_rad, g.lon_rad - ha * rate.lon_rad, g.h_m - ha * rate.h_m};
  e.alpha_body_radps2 = (1.0 / (2 * ha)) * (OmegaIbBody(tr, t + ha, gp) - OmegaIbBody(tr, t - ha, gm));
  return e;
}

SynthTruth TruthOf(const Trajectory& tr, const Geo& g, const SynthEpoch& e) {
  SynthTruth st;
  st.t_s = e.t_s;
  st.lat_deg = g.lat_rad / math::kRadPerDeg;
  st.lon_deg = g.lon_rad / math::kRadPerDeg;
  st.h_m = g.h_m;
  const V3 v = e.vel_ned_mps, w = e.omega_body_radps, f_b = e.f_body_mps2;
  st.vel_ned_mps[0] = v.x, st.vel_ned_mps[1] = v.y, st.vel_ned_mps[2] = v.z;
  st.roll_rad = tr.Roll(e.t_s), st.pitch_rad = tr.Pitch(e.t_s), st.yaw_rad = tr.Yaw(e.t_s);
  st.omega_ib_body_radps[0] = w.x, st.omega_ib_body_radps[1] = w.y, st.omega_ib_body_radps[2] = w.z;
  st.f_body_mps2[0] = f_b.x, st.f_body_mps2[1] = f_b.y, st.f_body_mps2[2] = f_b.z;
  return st;
}

// Accelerometer array (sensor frames aligned with the body), gyros, triad and, at kMagHz, the magnetometer.
void PushInertialFrames(const SynthParams& p, const SynthEpoch& e, const double (&r_body_m)[4][3],
                        SensorNoise& noise, Recording& rec) {
  const V3 f_b = e.f_body_mps2, w = e.omega_body_radps, alpha = e.alpha_body_radps2;
  double arr[12];
  const double f3[3] = {f_b.x, f_b.y, f_b.z}, w3[3] = {w.x, w.y, w.z}, al3[3] = {alpha.x, alpha.y, alpha.z};
  ArraySpecificForce(f3, w3, al3, r_body_m, arr);
  for (double& a : arr) a += noise(p.accel_noise_mps2);
  PushValues(rec, drivers::recording::FrameType::kAccelArray, e.t_us, arr, 12);
  const double on = e.t_s >= p.gyro_bias_from_s ? 1.0 : 0.0;
  const double gy[3] = {w.x + on * p.gyro_bias_radps[0] + noise(p.gyro_noise_radps),
                        w.y + on * p.gyro_bias_radps[1] + noise(p.gyro_noise_radps),
                        w.z + on * p.gyro_bias_radps[2] + noise(p.gyro_noise_radps)};
  PushValues(rec, drivers::recording::FrameType::kGyro, e.t_us, gy, 3);
  const double tri[3] = {f_b.x + noise(p.accel_noise_mps2), f_b.y + noise(p.accel_noise_mps2),
                         f_b.z + noise(p.accel_noise_mps2)};
  PushValues(rec, drivers::recording::FrameType::kAccelTriad, e.t_us, tri, 3);
  if (e.k % (kAccelHz / kMagHz) == 0) {
    const V3 mag_ned{p.mag_ned_nt[0], p.mag_ned_nt[1], p.mag_ned_nt[2]};
    const V3 m = e.c_ned_from_body.MulT(mag_ned);
    const double mv[3] = {m.x + noise(p.mag_noise_nt), m.y + noise(p.mag_noise_nt),
                          m.z + noise(p.mag_noise_nt)};
    PushValues(rec, drivers::recording::FrameType::kMag, e.t_us, mv, 3);
  }
}

// Air data at kAirHz: static pressure, the impact pressure of the airspeed the pitot reads, temperature.
void PushAirFrame(const SynthParams& p, const SynthEpoch& e, double p_pa, double t_k, SensorNoise& noise,
                  Recording& rec) {
  // Saint-Venant impact pressure for the airspeed the pitot reads: pitot_scale times the true airspeed
  // |v - w| in a steady horizontal wind w (still air: airspeed = ground speed).
  const V3 v = e.vel_ned_mps;
  const double ax = v.x - p.wind_ned_mps[0], ay = v.y - p.wind_ned_mps[1];
  const double tas = p.pitot_scale * std::sqrt(ax * ax + ay * ay + v.z * v.z);
  const double a_sound = std::sqrt(1.4 * 287.05287 * t_k);
  const double mach = tas / a_sound;
  const double qc = p_pa * (std::pow(1 + 0.2 * mach * mach, 3.5) - 1);
  const double air[3] = {p_pa + noise(p.static_noise_pa), qc + noise(p.diff_noise_pa), t_k - 273.15};
  PushValues(rec, drivers::recording::FrameType::kAir, e.t_us, air, 3);
}

// Once a second: humidity, IMU temperature and the GPS fix of this whole second, sent 100-140 ms later as
// GGA, RMC, GSA (as a SiRF III does), unless the second falls in the outage.
void PushSecondFrames(const SynthParams& p, const SynthEpoch& e, const Geo& g, double h_msl, double t_k,
                      SensorNoise& noise, Recording& rec) {
  const double hum[2] = {t_k - 273.15, p.rh_pct};
  PushValues(rec, drivers::recording::FrameType::kHumidity, e.t_us, hum, 2);
  const double imu_t = 30.0;
  PushValues(rec, drivers::recording::FrameType::kImuTemp, e.t_us, &imu_t, 1);
  const std::uint64_t utc = p.start_unix_s + static_cast<std::uint64_t>(e.k / kAccelHz);
  NmeaFix fix;
  fix.unix_s = static_cast<double>(utc);
  double m_r, n_r;
  Radii(g.lat_rad, m_r, n_r);
  const double lat_deg = g.lat_rad / math::kRadPerDeg, lon_deg = g.lon_rad / math::kRadPerDeg;
  fix.lat_deg = lat_deg + noise(p.gps_noise_m) / (m_r + g.h_m) / math::kRadPerDeg;
  fix.lon_deg = lon_deg + noise(p.gps_noise_m) / ((n_r + g.h_m) * std::cos(g.lat_rad)) / math::kRadPerDeg;
  fix.alt_msl_m = h_msl;
  fix.geoid_sep_m = p.geoid_sep_m;
  fix.vel_north_mps = e.vel_ned_mps.x;
  fix.vel_east_mps = e.vel_ned_mps.y;
  std::string gga, rmc, gsa;
  NmeaFixSentences(fix, gga, rmc, gsa);
  const bool outage = e.t_s >= p.gps_outage_start_s && e.t_s < p.gps_outage_end_s;
  if (!outage) {
    PushText(rec, e.t_us + 100000, gga);
    PushText(rec, e.t_us + 120000, rmc);
    PushText(rec, e.t_us + 140000, gsa);
  }
}

// RK4 step of the geodetic position over [t, t + dt] with the analytic velocity.
Geo Rk4Step(const Trajectory& tr, const Geo& g, double t, double dt) {
  const Geo k1 = GeoRate(g, tr.VelNed(t));
  const Geo g2{g.lat_rad + 0.5 * dt * k1.lat_rad, g.lon_rad + 0.5 * dt * k1.lon_rad,
               g.h_m + 0.5 * dt * k1.h_m};
  const Geo k2 = GeoRate(g2, tr.VelNed(t + 0.5 * dt));
  const Geo g3{g.lat_rad + 0.5 * dt * k2.lat_rad, g.lon_rad + 0.5 * dt * k2.lon_rad,
               g.h_m + 0.5 * dt * k2.h_m};
  const Geo k3 = GeoRate(g3, tr.VelNed(t + 0.5 * dt));
  const Geo g4{g.lat_rad + dt * k3.lat_rad, g.lon_rad + dt * k3.lon_rad, g.h_m + dt * k3.h_m};
  const Geo k4 = GeoRate(g4, tr.VelNed(t + dt));
  Geo next = g;
  next.lat_rad += dt / 6 * (k1.lat_rad + 2 * k2.lat_rad + 2 * k3.lat_rad + k4.lat_rad);
  next.lon_rad += dt / 6 * (k1.lon_rad + 2 * k2.lon_rad + 2 * k3.lon_rad + k4.lon_rad);
  next.h_m += dt / 6 * (k1.h_m + 2 * k2.h_m + 2 * k3.h_m + k4.h_m);
  return next;
}

}  // namespace

bool GenerateSynthRecording(const SynthParams& p, Recording& rec, std::vector<SynthTruth>& truth,
                            std::string& error) {
  if (!CheckSynthParams(p, error)) return false;
  rec = Recording{};
  truth.clear();
  FillSynthHeader(p, rec.header);
  SensorNoise noise(p.seed);
  const Trajectory tr(p);
  double r_body_m[4][3];
  TetrahedronPositions(p.cube_side_m, r_body_m);

  Geo g{p.lat0_deg * math::kRadPerDeg, p.lon0_deg * math::kRadPerDeg, p.h0_m};
  const double dt = 1.0 / kAccelHz;
  const long n = static_cast<long>(std::floor(p.duration_s * kAccelHz + 0.5));
  rec.frames.reserve(static_cast<std::size_t>(n) * 3 + 64);
  for (long k = 0; k <= n; ++k) {
    const SynthEpoch e = Kinematics(tr, g, k);
    truth.push_back(TruthOf(tr, g, e));
    PushInertialFrames(p, e, r_body_m, noise, rec);
    const double h_msl = g.h_m - p.geoid_sep_m;
    double p_pa, t_k;
    Troposphere(h_msl, p_pa, t_k);
    if (k % (kAccelHz / kAirHz) == 0) PushAirFrame(p, e, p_pa, t_k, noise, rec);
    if (k % kAccelHz == 0) PushSecondFrames(p, e, g, h_msl, t_k, noise, rec);
    if (k == n) break;
    g = Rk4Step(tr, g, e.t_s, dt);
  }
  std::stable_sort(
      rec.frames.begin(), rec.frames.end(),
      [](const drivers::recording::Frame& a, const drivers::recording::Frame& b) { return a.t_us < b.t_us; });
  return true;
}

}  // namespace tn::host
