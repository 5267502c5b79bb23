// The gyro-free accelerometer array as an aiding source of math/ins (InsFilter::AddArrayRate), on a generated
// trajectory with known truth. Forward model (written here, nothing from math/ins or math/strapdown):
//  - a unit standing at one place (45 N, 7 E, 300 m) that turns and rolls about body-fixed axes in smooth
//    segments, omega(t) = W sin^2(pi t / T) e (so the attitude is closed form, C_nb = C_0 exp(theta(t)
//    [e]x)), with still periods between them; specific force -g_ned from GeographicLib's WGS84 normal
//    gravity;
//  - four H48C at alternate corners of the 100 mm cube, a_i = a_c + alpha x r_i + omega x (omega x r_i), 5 mg
//    white noise per axis (the project's H48C figure, docs/accel_array.md) and the 12-bit quantisation of the
//    module (drivers/h48c: (code - vref) / 4095 * 3.3 V / 0.3663 V/g, 2.2 mg per code);
//  - three LISY300: the true mean rate over the 5 ms interval, a constant zero-rate offset of a few deg/s,
//    0.017 rad/s white noise per 200 Hz sample (the project's LISY300 figure, docs/navigation.md), and the
//    10-bit ADC (drivers/lisy300al: 0.977 deg/s per code, saturating at 300 deg/s).
// The four readings go through the project's decoder (AccelArrayDecoder<double, 4>); its a_c is the INS's
// specific force (as on the unit), its M = omega omega^T the array-rate measurement. Runs with and without
// GPS, with and without the array, at the full rates (1-4.5 rad/s) and scaled down to what a car sees; the
// table printed by `ArrayAidingTable` is the one in docs/estimator.md.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <GeographicLib/NormalGravity.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "drivers/h48c/h48c.hpp"
#include "drivers/lisy300al/lisy300al.hpp"
#include "math/accel_array.hpp"
#include "math/ins/ins_filter.hpp"

namespace {

namespace mi = tn::math::ins;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.005;  // 200 Hz, as the unit
constexpr double kLat = 45.0 * kDeg, kLon = 7.0 * kDeg, kH = 300.0;
constexpr double kOmegaEarth = 7.292115e-5;     // rad/s (WGS84)
constexpr double kAccelNoise = 5e-3 * 9.80665;  // 5 mg per axis
constexpr double kGyroNoise = 0.017;            // rad/s per sample
constexpr double kCubeSide = 0.1;

struct Segment {
  double dur_s;
  Vector3d axis;      // body-fixed (normalised below)
  double peak_radps;  // 0: still
};

// 120 s: 10 s still, then turns and rolls about the three axes and diagonals, both senses, 1 to 4.5 rad/s
// peaks (the gyro's 300 deg/s = 5.2 rad/s full scale bounds them), with 3-5 s still periods between them.
std::vector<Segment> Profile() {
  return {{10, Vector3d::UnitZ(), 0},   {6, Vector3d::UnitZ(), 3.0},  {3, Vector3d::UnitZ(), 0},
          {5, Vector3d::UnitX(), 4.0},  {3, Vector3d::UnitZ(), 0},    {6, Vector3d::UnitY(), 2.0},
          {3, Vector3d::UnitZ(), 0},    {5, Vector3d(1, 1, 1), 4.5},  {3, Vector3d::UnitZ(), 0},
          {6, Vector3d::UnitZ(), -2.0}, {3, Vector3d::UnitZ(), 0},    {8, Vector3d::UnitX(), -1.0},
          {3, Vector3d::UnitZ(), 0},    {6, Vector3d(1, -1, 0), 3.0}, {4, Vector3d::UnitZ(), 0},
          {5, Vector3d::UnitY(), -4.0}, {4, Vector3d::UnitZ(), 0},    {10, Vector3d::UnitZ(), 1.0},
          {5, Vector3d::UnitZ(), 0},    {6, Vector3d(0, 1, 1), -3.0}, {4, Vector3d::UnitZ(), 0},
          {6, Vector3d::UnitX(), 2.0},  {6, Vector3d::UnitZ(), 0}};
}

// Closed-form angular motion: within segment j (start t_j, length T, axis e, peak W),
// omega = W sin^2(pi u / T) e, theta = W (u/2 - T/(4 pi) sin(2 pi u / T)), alpha = W (pi/T) sin(2 pi u / T).
class Motion {
 public:
  Motion(const std::vector<Segment>& segs, double rate_scale, const Matrix3d& c_nb0) : segs_(segs) {
    double t = 0;
    Matrix3d c = c_nb0;
    for (Segment& s : segs_) {
      s.axis.normalize();
      s.peak_radps *= rate_scale;
      t0_.push_back(t);
      c0_.push_back(c);
      t += s.dur_s;
      c = c * Eigen::AngleAxisd(Theta(s, s.dur_s), s.axis).toRotationMatrix();
    }
    end_s_ = t;
  }
  double end_s() const { return end_s_; }

  // Attitude, body rate w.r.t. NED, angular acceleration (body), at t.
  void At(double t, Matrix3d* c_nb, Vector3d* w_nb, Vector3d* alpha) const {
    const size_t j = Index(t);
    const Segment& s = segs_[j];
    const double u = t - t0_[j];
    const double sn = std::sin(kPi * u / s.dur_s);
    *c_nb = c0_[j] * Eigen::AngleAxisd(Theta(s, u), s.axis).toRotationMatrix();
    *w_nb = s.peak_radps * sn * sn * s.axis;
    *alpha = s.peak_radps * (kPi / s.dur_s) * std::sin(2 * kPi * u / s.dur_s) * s.axis;
  }
  bool Still(double t) const { return segs_[Index(t)].peak_radps == 0; }
  // Body rotation-vector increment over (t0, t1] of the motion w.r.t. NED (both inside one segment).
  Vector3d Increment(double t0, double t1) const {
    const size_t j = Index(0.5 * (t0 + t1));
    const Segment& s = segs_[j];
    return (Theta(s, t1 - t0_[j]) - Theta(s, t0 - t0_[j])) * s.axis;
  }

 private:
  static double Theta(const Segment& s, double u) {
    return s.peak_radps * (0.5 * u - s.dur_s / (4 * kPi) * std::sin(2 * kPi * u / s.dur_s));
  }
  size_t Index(double t) const {
    size_t j = 0;
    while (j + 1 < segs_.size() && t >= t0_[j + 1]) ++j;
    return j;
  }
  std::vector<Segment> segs_;
  std::vector<double> t0_;
  std::vector<Matrix3d> c0_;
  double end_s_ = 0;
};

struct RunConfig {
  double rate_scale = 1.0;
  bool gps = false;
  bool array = false;
  Vector3d gyro_bias_radps = Vector3d(1.5, -2.0, 2.5) * kDeg;
  double array_latency_s = 0;  // array samples handed to the filter this late (delayed fusion)
  double fusion_delay_s = 0;
  double w_offset_radps2 = 0;  // a fault: constant error added to every entry of the array's M
  bool still_hints = false;    // AddStill every 0.1 s in the still periods (zero velocity and zero rate)
  double accel_bias_mg = 0;    // residual (after calibration) bias of each H48C axis, 1-sigma, drawn per run
  bool zero_array_at_rest = false;  // the caller subtracts the mean M of the first still period (10 s)
  double end_s = 1e9;               // stop the profile early
  unsigned seed = 3;
};

struct RunResult {
  double t_sigma_below_s = -1;  // first time the largest gyro-bias 1-sigma < 0.2 deg/s (-1: never)
  double t_error_below_s = -1;  // time from which |bias error| stays < 0.2 deg/s (-1: not at the end)
  double bias_err_30_dps = 0, bias_err_end_dps = 0;  // |bias error| at 30 s and at the end
  Vector3d bias_err_end = Vector3d::Zero(), bias_std_end = Vector3d::Zero();  // per axis, rad/s
  double att_err_end_deg = 0, att_err_max_deg = 0;
  double att_drift_late_deg =
      0;  // rotation of the attitude error from 60 s to the end (the drift once learned)
  uint32_t array_used = 0, array_rejected = 0;
  uint32_t flags = 0;
  int beyond_3_5_sigma = 0;  // bias axes whose final error exceeds 3.5 sigma (over all seeds of a mean)
};

constexpr double kThresholdDps = 0.2;

template <typename T>
RunResult Simulate(const RunConfig& rc) {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const Matrix3d c_nb0 = Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  const Motion motion(Profile(), rc.rate_scale, c_nb0);
  // Gravity (with the centrifugal term) at the site: GeographicLib, not math/gravity.
  double gy = 0, gz = 0;
  (void)GeographicLib::NormalGravity::WGS84().Gravity(kLat / kDeg, kH, gy, gz);
  const Vector3d f_ned(-gy, 0, gz);  // specific force of a point at rest: -g (north, east, down)
  const Vector3d w_ie_ned(kOmegaEarth * std::cos(kLat), 0, -kOmegaEarth * std::sin(kLat));
  const double s = kCubeSide / 2;
  const std::array<Vector3d, 4> r = {Vector3d(-s, -s, s), Vector3d(s, s, s), Vector3d(s, -s, -s),
                                     Vector3d(-s, s, -s)};
  const tn::drivers::H48cParams h48c;
  const double accel_lsb = h48c.supply_v / 4095.0 / h48c.sensitivity_v_per_g * 9.80665;
  const tn::drivers::Lisy300Params lisy;
  const double gyro_lsb = lisy.supply_v / 1024.0 / lisy.sensitivity_v_per_dps * kDeg;

  tn::math::AccelArrayParams<T> ap;
  ap.omega_sq_floor_radps2 = 1.04;
  ap.prediction_floor_radps = 0.005;
  auto dec =
      tn::math::AccelArrayDecoder<T, 4>::Create(tn::math::CubeArrayPositions<T>(T(kCubeSide)), nullptr, ap);
  EXPECT_TRUE(dec.ok());
  tn::math::AccelArrayDecoder<T, 4> decoder = *dec;
  // 1-sigma of one entry of W = A P: sigma_a sqrt((P^T P)_kk), P^T P = (R R^T)^-1 = 1 / (4 s^2) I for this
  // layout; sigma_a includes the quantisation (LSB^2 / 12).
  const double sigma_a = std::sqrt(kAccelNoise * kAccelNoise + accel_lsb * accel_lsb / 12);
  const double w_std = sigma_a / (2 * s);
  const double sigma_g = std::sqrt(kGyroNoise * kGyroNoise + gyro_lsb * gyro_lsb / 12);

  mi::InsParams<T> p;
  p.arw_rad_rt_s = T(sigma_g * std::sqrt(kDt));
  p.vrw_mps_rt_s = T(0.5 * sigma_a * std::sqrt(kDt));  // a_c is the mean of four readings
  p.init_gyro_bias_std_radps = T(3.0 * kDeg);          // LISY300 zero-rate spread after a rough bench zero
  p.init_tilt_std_rad = T(1.0 * kDeg);
  p.init_yaw_std_rad = T(3.0 * kDeg);
  p.init_pos_std_m = T(3);
  p.init_vel_std_mps = T(0.1);
  p.fusion_delay_s = T(rc.fusion_delay_s);
  p.zaru_std_radps = T(sigma_g);  // one LISY300 sample per zero-rate update
  mi::InsFilter<T> f(p);
  const uint64_t t0_us = 1000000;
  auto us = [&](double t) { return t0_us + static_cast<uint64_t>(std::llround(t * 1e6)); };
  EXPECT_EQ(f.Initialize(us(0), {kLat, kLon, kH}, V3::Zero(), Eigen::Quaterniond(c_nb0).cast<T>()),
            mi::InsStatus::kOk);

  std::mt19937 rng(rc.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::array<Vector3d, 4> accel_bias;
  for (Vector3d& b : accel_bias) {
    for (int j = 0; j < 3; ++j) b(j) = rc.accel_bias_mg * 1e-3 * 9.80665 * n01(rng);
  }
  RunResult out;
  Matrix3d err_60 = Matrix3d::Identity();
  std::vector<mi::ArrayRateSample<T>> pending;
  tn::math::Mat3<T> m_zero_sum = tn::math::Mat3<T>::Zero();
  int m_zero_n = 0;  // array samples in flight (latency)
  const int steps = static_cast<int>(std::llround(std::min(rc.end_s, motion.end_s()) / kDt));
  for (int k = 1; k <= steps; ++k) {
    const double t = k * kDt, tm = t - 0.5 * kDt;
    // Gyros: mean inertial rate over the interval + offset + noise, through the 10-bit ADC.
    Matrix3d c_mid;
    Vector3d w_nb, alpha;
    motion.At(tm, &c_mid, &w_nb, &alpha);
    const Vector3d dth_true = motion.Increment(t - kDt, t) + c_mid.transpose() * w_ie_ned * kDt;
    Vector3d gyro;
    for (int i = 0; i < 3; ++i) {
      const double rate = dth_true(i) / kDt + rc.gyro_bias_radps(i) + kGyroNoise * n01(rng);
      const long code = std::lround(lisy.zero_rate_code + rate / gyro_lsb);
      gyro(i) =
          tn::drivers::Lisy300RateRadps(static_cast<uint16_t>(std::min(1023L, std::max(0L, code))), lisy);
    }
    // Array at the interval's mid-time: rigid-body readings, noise, 12-bit codes, the project's decoder.
    const Vector3d w_ib = w_nb + c_mid.transpose() * w_ie_ned;
    const Vector3d f_c = c_mid.transpose() * f_ned;
    std::array<V3, 4> readings;
    for (size_t i = 0; i < 4; ++i) {
      const Vector3d a = f_c + alpha.cross(r[i]) + w_ib.cross(w_ib.cross(r[i])) + accel_bias[i];
      for (int j = 0; j < 3; ++j) {
        const long code = std::lround(h48c.vref_nominal_code + (a(j) + kAccelNoise * n01(rng)) / accel_lsb);
        readings[i](j) = tn::drivers::H48cAccelMps2(
            static_cast<uint16_t>(std::min(4095L, std::max(0L, code))), h48c.vref_nominal_code, h48c);
      }
    }
    const auto m = decoder.Decode(readings, T(kDt));
    EXPECT_TRUE(m.ok());
    mi::ImuSample<T> imu;
    imu.t_us = us(t);
    imu.dt_s = T(kDt);
    imu.dtheta_body_rad = (gyro * kDt).cast<T>();
    imu.dv_body_mps = m->a_c_mps2 * T(kDt);
    EXPECT_EQ(f.AddImu(imu), mi::InsStatus::kOk);
    const bool zeroing = rc.zero_array_at_rest && tm < 10.0;
    if (zeroing) {
      m_zero_sum += m->omega_outer_radps2;
      ++m_zero_n;
    }
    if (rc.array && !zeroing) {
      mi::ArrayRateSample<T> a;
      a.t_us = us(tm);
      a.omega_outer_radps2 = m->omega_outer_radps2 + tn::math::Mat3<T>::Constant(T(rc.w_offset_radps2));
      if (m_zero_n > 0) a.omega_outer_radps2 -= m_zero_sum / T(m_zero_n);
      a.w_std_radps2 = T(w_std);
      pending.push_back(a);
      while (!pending.empty() &&
             pending.front().t_us + static_cast<uint64_t>(rc.array_latency_s * 1e6) <= us(t)) {
        const mi::InsStatus st = f.AddArrayRate(pending.front());
        EXPECT_TRUE(st == mi::InsStatus::kOk || st == mi::InsStatus::kBufferFull);
        pending.erase(pending.begin());
      }
    }
    if (rc.gps && k % 40 == 0) {  // 5 Hz, the unit at rest: 2 m / 0.1 m/s noise
      mi::GnssSample<T> g;
      g.t_us = us(t);
      const double rm =
          6378137.0 * (1 - 0.00669438) / std::pow(1 - 0.00669438 * std::sin(kLat) * std::sin(kLat), 1.5);
      const double rn = 6378137.0 / std::sqrt(1 - 0.00669438 * std::sin(kLat) * std::sin(kLat));
      g.lat_rad = kLat + 2.0 * n01(rng) / (rm + kH);
      g.lon_rad = kLon + 2.0 * n01(rng) / ((rn + kH) * std::cos(kLat));
      g.h_m = T(kH + 2.0 * n01(rng));
      g.pos_std_ned_m = V3::Constant(T(2.0));
      g.has_vel = true;
      for (int i = 0; i < 3; ++i) g.vel_ned_mps(i) = T(0.1 * n01(rng));
      g.vel_std_ned_mps = V3::Constant(T(0.1));
      (void)f.AddGnss(g);
    }
    if (rc.still_hints && k % 20 == 0 && motion.Still(t)) (void)f.AddStill(us(t));
    // Scoring at the filter output time.
    const mi::InsOutput<T> o = f.Output();
    Matrix3d c_true;
    motion.At(static_cast<double>(o.t_us - t0_us) * 1e-6, &c_true, &w_nb, &alpha);
    const Vector3d berr = o.gyro_bias_radps.template cast<double>() - rc.gyro_bias_radps;
    const double berr_dps = berr.norm() / kDeg;
    const Matrix3d err = c_true * o.q_ned_from_body.template cast<double>().toRotationMatrix().transpose();
    const double att_deg = Eigen::AngleAxisd(err).angle() / kDeg;
    if (std::fabs(t - 60.0) < 0.5 * kDt) err_60 = err;
    out.att_drift_late_deg = Eigen::AngleAxisd(err * err_60.transpose()).angle() / kDeg;
    out.att_err_max_deg = std::max(out.att_err_max_deg, att_deg);
    out.att_err_end_deg = att_deg;
    if (out.t_sigma_below_s < 0 &&
        static_cast<double>(o.gyro_bias_std_radps.maxCoeff()) < kThresholdDps * kDeg)
      out.t_sigma_below_s = t;
    if (berr_dps >= kThresholdDps) {
      out.t_error_below_s = -1;
    } else if (out.t_error_below_s < 0) {
      out.t_error_below_s = t;
    }
    if (std::fabs(t - 30.0) < 0.5 * kDt) out.bias_err_30_dps = berr_dps;
    out.bias_err_end_dps = berr_dps;
    out.bias_err_end = berr;
    out.bias_std_end = o.gyro_bias_std_radps.template cast<double>();
    out.flags = o.flags;
  }
  out.array_used = f.stats(mi::kMeasArray).used;
  out.array_rejected = f.stats(mi::kMeasArray).rejected;
  return out;
}

// Runs `seeds` noise realisations (seeds 3, 4, ...) and combines them: times are the mean (t_sigma_below)
// and the latest (t_error_below) over the runs, -1 when any run never got there; bias errors are RMS over the
// runs, attitude errors means, counters per run.
template <typename T>
RunResult Averaged(RunConfig rc, int seeds) {
  RunResult m;
  m.t_sigma_below_s = m.t_error_below_s = 0;
  for (int k = 0; k < seeds; ++k) {
    rc.seed = 3u + static_cast<unsigned>(k);
    const RunResult r = Simulate<T>(rc);
    m.t_sigma_below_s =
        (r.t_sigma_below_s < 0 || m.t_sigma_below_s < 0) ? -1 : m.t_sigma_below_s + r.t_sigma_below_s / seeds;
    m.t_error_below_s = (r.t_error_below_s < 0 || m.t_error_below_s < 0)
                            ? -1
                            : std::max(m.t_error_below_s, r.t_error_below_s);
    m.bias_err_30_dps += r.bias_err_30_dps * r.bias_err_30_dps / seeds;
    m.bias_err_end_dps += r.bias_err_end_dps * r.bias_err_end_dps / seeds;
    m.att_err_end_deg += r.att_err_end_deg / seeds;
    m.att_err_max_deg += r.att_err_max_deg / seeds;
    m.att_drift_late_deg += r.att_drift_late_deg / seeds;
    m.array_used += r.array_used;
    m.array_rejected += r.array_rejected;
    m.flags |= r.flags;
    for (int i = 0; i < 3; ++i)
      m.beyond_3_5_sigma += std::fabs(r.bias_err_end(i)) > 3.5 * r.bias_std_end(i) ? 1 : 0;
  }
  m.bias_err_30_dps = std::sqrt(m.bias_err_30_dps);
  m.bias_err_end_dps = std::sqrt(m.bias_err_end_dps);
  m.array_used /= static_cast<uint32_t>(seeds);
  m.array_rejected /= static_cast<uint32_t>(seeds);
  return m;
}

// The full docs table (every row, TN_ARRAY_AIDING_SEEDS = 1..64 noise realisations per row) when that
// variable is set; otherwise (ctest, also under ASan) one realisation of the rows the assertions need.
int Seeds() {
  const char* e = std::getenv("TN_ARRAY_AIDING_SEEDS");
  const int n = e != nullptr ? std::atoi(e) : 0;
  return n >= 1 && n <= 64 ? n : 0;
}

std::string Time(double t) {
  if (t < 0) return "never";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", t);
  return b;
}

void PrintRow(const char* rates, const char* gps, const char* array, const RunResult& r) {
  std::printf("| %s | %s | %s | %s | %s | %.2f | %.4f | %.1f | %.1f | %.2f | %u/%u |\n", rates, gps, array,
              Time(r.t_sigma_below_s).c_str(), Time(r.t_error_below_s).c_str(), r.bias_err_30_dps,
              r.bias_err_end_dps, r.att_err_end_deg, r.att_err_max_deg, r.att_drift_late_deg, r.array_used,
              r.array_rejected);
}

// The docs table and the findings, at the full rates of the profile (peaks 1-4.5 rad/s), 0.2 x (0.2-0.9
// rad/s: a small vehicle swerving) and 0.05 x (0.05-0.22 rad/s: a car's turns).
TEST(InsArrayAiding, ArrayAidingTable) {
  struct Scale {
    double k;
    const char* label;
  };
  const Scale scales[] = {{1.0, "1-4.5 rad/s"}, {0.2, "0.2-0.9 rad/s"}, {0.05, "0.05-0.22 rad/s"}};
  RunResult res[3][2][2];  // [scale][gps][array]
  const bool full = Seeds() > 0;
  const int seeds = full ? Seeds() : 1;
  std::printf("%d noise realisations per row (TN_ARRAY_AIDING_SEEDS)%s\n", seeds,
              full ? "" : "; unset: only the rows the assertions need");
  std::printf(
      "| peak rates | GPS | array | 1-sigma < 0.2 deg/s | error < 0.2 deg/s from | bias error 30 s (deg/s) | "
      "bias error 120 s (deg/s) | attitude error 120 s (deg) | max (deg) | drift 60-120 s (deg) | array "
      "updates used/rejected |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (int si = 0; si < 3; ++si) {
    for (int g = 0; g < 2; ++g) {
      for (int a = 0; a < 2; ++a) {
        if (!full && si > 0 && (g == 1 || si == 1)) continue;
        RunConfig rc;
        rc.rate_scale = scales[si].k;
        rc.gps = g == 1;
        rc.array = a == 1;
        res[si][g][a] = Averaged<double>(rc, seeds);
        PrintRow(scales[si].label, rc.gps ? "5 Hz" : "none", rc.array ? "yes" : "no", res[si][g][a]);
      }
    }
  }
  // Further rows at the full rates without GPS: still hints (zero velocity / zero rate in the still periods),
  // residual H48C biases after calibration, and the target's float build.
  if (full) {
    RunConfig still, still_arr, cal05, cal2, cal2z;
    still.still_hints = still_arr.still_hints = true;
    still_arr.array = cal05.array = cal2.array = cal2z.array = true;
    cal05.accel_bias_mg = 0.5;
    cal2.accel_bias_mg = cal2z.accel_bias_mg = 2.0;
    cal2z.zero_array_at_rest = true;
    const RunResult r_still = Averaged<double>(still, seeds),
                    r_still_arr = Averaged<double>(still_arr, seeds);
    const RunResult r_cal05 = Averaged<double>(cal05, seeds), r_cal2 = Averaged<double>(cal2, seeds);
    const RunResult r_cal2z = Averaged<double>(cal2z, seeds);
    PrintRow("1-4.5 rad/s", "none, still hints", "no", r_still);
    PrintRow("1-4.5 rad/s", "none, still hints", "yes", r_still_arr);
    PrintRow("1-4.5 rad/s", "none", "yes, H48C residual bias 0.5 mg", r_cal05);
    PrintRow("1-4.5 rad/s", "none", "yes, H48C residual bias 2 mg", r_cal2);
    PrintRow("1-4.5 rad/s", "none", "yes, H48C residual bias 2 mg, M zeroed in the first 10 s", r_cal2z);
    // A still period with a zero-rate update learns a constant bias by itself: the array does not hurt.
    EXPECT_LT(r_still.bias_err_end_dps, kThresholdDps);
    EXPECT_LT(r_still_arr.bias_err_end_dps, kThresholdDps);
    // Residual H48C biases go into the gyro bias; zeroing M at rest removes them.
    EXPECT_GT(r_cal05.bias_err_end_dps, res[0][0][1].bias_err_end_dps);
    EXPECT_GT(r_cal2.bias_err_end_dps, 0.5);
    EXPECT_LT(r_cal2z.bias_err_end_dps, 0.25 * r_cal2.bias_err_end_dps);
    EXPECT_LT(r_cal2z.bias_err_end_dps, kThresholdDps);
  }
  RunConfig fl;
  fl.array = true;
  const RunResult r_float = Averaged<float>(fl, seeds);
  PrintRow("1-4.5 rad/s", "none", "yes, float filter and decoder", r_float);

  const RunResult& fast_free = res[0][0][0];
  const RunResult& fast_free_arr = res[0][0][1];
  const RunResult& fast_gps = res[0][1][0];
  const RunResult& fast_gps_arr = res[0][1][1];
  // Without GPS and without the array nothing observes the gyro bias: it stays at its truth (3.5 deg/s norm)
  // and the attitude runs away; with the array it is learned within the first manoeuvres, and once learned
  // the attitude drifts a small fraction as much.
  EXPECT_GT(fast_free.bias_err_end_dps, 3.0);
  EXPECT_GT(fast_free_arr.t_sigma_below_s, 0);
  EXPECT_LT(fast_free_arr.t_sigma_below_s, 40);
  EXPECT_LT(fast_free_arr.bias_err_end_dps, kThresholdDps);
  EXPECT_LT(fast_free_arr.att_drift_late_deg, 0.1 * fast_free.att_drift_late_deg);
  EXPECT_LT(fast_free_arr.att_err_end_deg, 0.25 * fast_free.att_err_end_deg);
  // The filter is honest about it: every axis within 3.5 sigma at the end.
  EXPECT_EQ(fast_free_arr.beyond_3_5_sigma, 0);
  EXPECT_EQ(fast_free_arr.array_rejected, 0u);
  // With GPS the bias is learned without the array too (tilt errors show in the velocity, and the rotations
  // carry every bias component through the tilt axes); the array gets there faster.
  ASSERT_GT(fast_gps.t_sigma_below_s, 0);
  ASSERT_GT(fast_gps_arr.t_sigma_below_s, 0);
  EXPECT_LT(fast_gps_arr.t_sigma_below_s, 0.75 * fast_gps.t_sigma_below_s);
  EXPECT_LT(fast_gps.bias_err_end_dps, 0.1);
  EXPECT_LT(fast_gps_arr.bias_err_end_dps, 0.1);
  // A fifth of the rates (0.2-0.9 rad/s): the products are 25 times smaller against the same H48C noise; the
  // array still pulls the bias well below the unaided one without GPS, but far slower than at full rates.
  if (full) {
    const RunResult& slow_free = res[1][0][0];
    const RunResult& slow_free_arr = res[1][0][1];
    EXPECT_LT(slow_free_arr.bias_err_end_dps, 0.25 * slow_free.bias_err_end_dps);
    EXPECT_GT(slow_free_arr.bias_err_end_dps, 2 * fast_free_arr.bias_err_end_dps);
  }
  // A car's rates (0.05-0.22 rad/s): no help on the attitude drift (the no-help finding).
  const RunResult& car_free = res[2][0][0];
  const RunResult& car_free_arr = res[2][0][1];
  EXPECT_LT(car_free_arr.t_sigma_below_s, 0);  // never below 0.2 deg/s
  EXPECT_GT(car_free_arr.att_drift_late_deg, 0.5 * car_free.att_drift_late_deg);
  EXPECT_GT(car_free_arr.bias_err_30_dps, 3 * fast_free_arr.bias_err_30_dps);
  // Float (the target) gives the double result.
  EXPECT_LT(r_float.bias_err_end_dps, kThresholdDps);
  EXPECT_NEAR(r_float.att_drift_late_deg, fast_free_arr.att_drift_late_deg, 0.5);
}

// Delayed fusion: array samples that arrive 60 ms after their time of validity, with the filter 100 ms behind
// now, give the same bias as fusing them at once (same noise), and nothing is dropped.
TEST(InsArrayAiding, DelayedArraySamplesAreFusedAtTheirTime) {
  RunConfig now, late;
  now.array = late.array = true;
  late.array_latency_s = 0.06;
  late.fusion_delay_s = 0.1;
  now.end_s = late.end_s = 60;  // the bias is learned by 40 s
  const RunResult a = Simulate<double>(now), b = Simulate<double>(late);
  EXPECT_LT(b.bias_err_end_dps, kThresholdDps);
  EXPECT_NEAR(a.bias_err_end_dps, b.bias_err_end_dps, 0.05);
  EXPECT_LE(a.array_used - b.array_used, 2u);  // the last windows are still inside the delay at the end
  EXPECT_EQ(b.array_rejected, 0u);
}

// A faulty array (every entry of M off by 2 (rad/s)^2, e.g. a sensor that lost its calibration) fails the
// gate instead of pulling the bias: the flag and the rejection counter say so.
TEST(InsArrayAiding, FaultyArrayIsRejected) {
  RunConfig rc;
  rc.array = true;
  rc.w_offset_radps2 = 2.0;
  rc.end_s = 40;
  const RunResult r = Simulate<double>(rc);
  EXPECT_GT(r.array_rejected, 0.9 * (r.array_used + r.array_rejected));
  EXPECT_NE(r.flags & mi::kFlagArrayRejected, 0u);
}

TEST(InsArrayAiding, BadSamplesChangeNothing) {
  mi::InsFilter<float> f;
  mi::ArrayRateSample<float> a;
  a.t_us = 1000000;
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kNotAligned);
  ASSERT_EQ(f.Initialize(1000000, {0.7, 0.1, 300.0}, tn::math::Vec3<float>::Zero(),
                         tn::math::Quat<float>::Identity()),
            mi::InsStatus::kOk);
  const auto p0 = f.covariance();
  a.omega_outer_radps2(1, 2) = std::nanf("");
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kNonFinite);
  a.omega_outer_radps2.setZero();
  a.w_std_radps2 = 0;
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kOutOfRange);
  a.w_std_radps2 = 0.49f;
  a.omega_outer_radps2(0, 0) = 2e4f;
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kOutOfRange);
  a.omega_outer_radps2.setZero();
  a.t_us = 1000000 + 5000;  // after the newest IMU sample: add the IMU sample first
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kBadTime);
  EXPECT_TRUE(f.covariance() == p0);
  mi::ImuSample<float> imu;
  imu.t_us = 1005000;
  imu.dt_s = 0.005f;
  imu.dv_body_mps = tn::math::Vec3<float>(0, 0, -9.8f * 0.005f);
  ASSERT_EQ(f.AddImu(imu), mi::InsStatus::kOk);
  const auto p1 = f.covariance();
  a.t_us = 1000000 - 1;  // before the last filtered interval
  EXPECT_EQ(f.AddArrayRate(a), mi::InsStatus::kTooLate);
  EXPECT_TRUE(f.covariance() == p1);
  EXPECT_EQ(f.stats(mi::kMeasArray).used + f.stats(mi::kMeasArray).rejected, 0u);
  EXPECT_TRUE(f.covariance() == p1);
}

}  // namespace

namespace {

// The decoder's M (AccelArrayMotion::omega_outer_radps2) is omega omega^T for a noise-free rigid body, and
// with 5 mg of noise at rest its entries average to zero (unbiased: what the aiding relies on) while the
// clamped magnitude the rate is built from does not (docs/accel_array.md: ~+60 deg/s at rest).
TEST(InsArrayAiding, DecoderProductsAreUnbiased) {
  const double s = kCubeSide / 2;
  const std::array<Vector3d, 4> r = {Vector3d(-s, -s, s), Vector3d(s, s, s), Vector3d(s, -s, -s),
                                     Vector3d(-s, s, -s)};
  auto dec = tn::math::AccelArrayDecoder<double, 4>::Create(tn::math::CubeArrayPositions<double>(kCubeSide));
  ASSERT_TRUE(dec.ok());
  tn::math::AccelArrayDecoder<double, 4> d = *dec;
  const Vector3d w(1.3, -2.1, 0.7), alpha(4.0, -1.0, 2.5), f_c(0.3, -0.2, -9.8);
  std::array<Vector3d, 4> f;
  for (size_t i = 0; i < 4; ++i) f[i] = f_c + alpha.cross(r[i]) + w.cross(w.cross(r[i]));
  const auto m = d.Decode(f, 0.005);
  ASSERT_TRUE(m.ok());
  EXPECT_LT((m->omega_outer_radps2 - w * w.transpose()).cwiseAbs().maxCoeff(), 1e-9);

  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  Matrix3d mean = Matrix3d::Zero();
  double abs_mean = 0;
  const int n = 4000;
  d.Reset();
  for (int k = 0; k < n; ++k) {
    for (size_t i = 0; i < 4; ++i) {
      for (int j = 0; j < 3; ++j) f[i](j) = f_c(j) + kAccelNoise * n01(rng);
    }
    const auto mk = d.Decode(f, 0.005);
    ASSERT_TRUE(mk.ok());
    mean += mk->omega_outer_radps2 / n;
    abs_mean += mk->omega_abs_radps.norm() / n;
  }
  // sigma of an entry of M at 5 mg: <= 0.43 (rad/s)^2 (diagonal, 0.75 var(W)); 5 sigma of the mean of 4000.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5 * 0.43 / std::sqrt(double(n)));
  EXPECT_GT(abs_mean, 0.5);  // rad/s: the clamped magnitude "reads" a rate at rest
}

}  // namespace
