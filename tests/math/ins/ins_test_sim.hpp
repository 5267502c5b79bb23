// Drives math/ins's filter with the independent forward model of ins_test_trajectory.hpp: IMU with biases,
// ramps, white noise and gaps; GNSS with noise, latency, outages and tampering hooks; magnetometer with
// disturbance hooks; still hints. The truth is compared with the filter output after every IMU sample.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_trajectory.hpp"

namespace tn::test::ins {

namespace mi = tn::math::ins;

struct SimConfig {
  TrajectoryShape shape;
  double duration_s = 120;
  double imu_dt = 0.01;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();       // rad/s
  double gyro_ramp_z_radps2 = 0, gyro_ramp_end_s = 1e9;      // z bias += ramp * t until ramp_end
  std::function<Eigen::Vector3d(double t)> gyro_bias_extra;  // added to the bias (rad/s), e.g. temperature
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();      // m/s^2
  // Scale errors (dimensionless): measured = (I + diag(k)) true + bias, per axis.
  Eigen::Vector3d gyro_scale = Eigen::Vector3d::Zero(), accel_scale = Eigen::Vector3d::Zero();
  double arw = 0.3 * kDeg / 60, vrw = 0.1 / 60;  // white noise, rad/sqrt(s), m/s/sqrt(s)
  bool gnss = true;
  double gnss_period_s = 0.2, gnss_pos_std = 2.0, gnss_vel_std = 0.1, gnss_latency_s = 0;
  double outage_start = -1, outage_end = -1;
  std::function<void(double t, mi::GnssSample<double>*)> gnss_tamper;  // edits a fix (in double)
  bool mag = false;
  double mag_period_s = 0.1, mag_noise_ut = 0.2;
  std::function<Eigen::Vector3d(double t)> mag_disturbance_body;  // added field, uT body
  // The glue in front of AddMag (e.g. math/ins/front_end.hpp's MagGate): false, the sample is not offered.
  std::function<bool(double t, const TruthState& truth, const Eigen::Vector3d& mag_body_ut)> mag_accept;
  bool still_hints = false;
  double gap_start = -1, gap_len = 0;
  bool init_from_truth = true;
  unsigned seed = 1;
};

// Filter: the 16-state InsFilter<T> or e.g. InsFilter<T, kImuBufferSize, kNumStatesScale> (scale factors).
template <typename T, typename Filter = mi::InsFilter<T>>
class Sim {
 public:
  Sim(const SimConfig& c, const mi::InsParams<T>& p) : c_(c), traj_(c.shape), filter_(p), rng_(c.seed) {}
  // Extra: the filter's option parameters (InsScaleParams, InsAirParams).
  template <typename Extra>
  Sim(const SimConfig& c, const mi::InsParams<T>& p, const Extra& extra)
      : c_(c), traj_(c.shape), filter_(p, extra), rng_(c.seed) {}

  // Runs to the end; calls `check(truth, filter)` after every IMU sample once aligned.
  // `imu_hook` (optional) may edit each IMU sample before AddImu (input glue under test).
  void Run(const std::function<void(const TruthState&, const Filter&)>& check,
           const std::function<void(double t, mi::ImuSample<T>*)>& imu_hook = nullptr) {
    std::normal_distribution<double> n01(0.0, 1.0);
    const uint64_t t0_us = 1000000;
    auto us = [&](double t) { return t0_us + static_cast<uint64_t>(std::llround(t * 1e6)); };
    if (c_.init_from_truth) {
      const TruthState s = traj_.Truth();
      const Eigen::Quaterniond q(s.c_nb);
      (void)filter_.Initialize(us(0), {s.lat, s.lon, s.h}, s.v_ned.cast<T>(), q.cast<T>());
    }
    double next_gnss = c_.gnss_period_s, next_mag = 0, next_still = 0;
    struct Pending {
      double arrive;
      mi::GnssSample<T> g;
    };
    Pending pend[16];
    int npend = 0;
    const int steps = static_cast<int>(std::llround(c_.duration_s / c_.imu_dt));
    for (int k = 0; k < steps; ++k) {
      Eigen::Vector3d dth, dv;
      traj_.Step(c_.imu_dt, &dth, &dv);
      const double t = traj_.t();
      const TruthState truth = traj_.Truth();
      Eigen::Vector3d bg = c_.gyro_bias;
      bg.z() += c_.gyro_ramp_z_radps2 * std::min(t, c_.gyro_ramp_end_s);
      if (c_.gyro_bias_extra) bg += c_.gyro_bias_extra(t);
      dth = dth.cwiseProduct(Eigen::Vector3d::Ones() + c_.gyro_scale) + bg * c_.imu_dt;
      dv = dv.cwiseProduct(Eigen::Vector3d::Ones() + c_.accel_scale) + c_.accel_bias * c_.imu_dt;
      for (int i = 0; i < 3; ++i) {
        dth(i) += c_.arw * std::sqrt(c_.imu_dt) * n01(rng_);
        dv(i) += c_.vrw * std::sqrt(c_.imu_dt) * n01(rng_);
      }
      // GNSS fix valid now, arriving after the latency.
      if (c_.gnss && t + 1e-9 >= next_gnss) {
        next_gnss += c_.gnss_period_s;
        if (!(t >= c_.outage_start && t <= c_.outage_end)) {
          double rm, rn;
          traj_.Radii(truth.lat, truth.h, &rm, &rn);
          mi::GnssSample<double> g;
          g.t_us = us(t);
          g.lat_rad = truth.lat + c_.gnss_pos_std * n01(rng_) / rm;
          g.lon_rad = truth.lon + c_.gnss_pos_std * n01(rng_) / (rn * std::cos(truth.lat));
          g.h_m = truth.h + c_.gnss_pos_std * n01(rng_);
          g.pos_std_ned_m = Eigen::Vector3d::Constant(c_.gnss_pos_std);
          g.has_vel = true;
          for (int i = 0; i < 3; ++i) g.vel_ned_mps(i) = truth.v_ned(i) + c_.gnss_vel_std * n01(rng_);
          g.vel_std_ned_mps = Eigen::Vector3d::Constant(c_.gnss_vel_std);
          if (c_.gnss_tamper) c_.gnss_tamper(t, &g);
          mi::GnssSample<T> gt;
          gt.t_us = g.t_us;
          gt.lat_rad = g.lat_rad;
          gt.lon_rad = g.lon_rad;
          gt.h_m = static_cast<T>(g.h_m);
          gt.pos_std_ned_m = g.pos_std_ned_m.cast<T>();
          gt.has_vel = true;
          gt.vel_ned_mps = g.vel_ned_mps.cast<T>();
          gt.vel_std_ned_mps = g.vel_std_ned_mps.cast<T>();
          if (npend < 16) pend[npend++] = Pending{t + c_.gnss_latency_s, gt};
        }
      }
      int keep = 0;
      for (int i = 0; i < npend; ++i) {
        if (pend[i].arrive <= t + 1e-9) {
          (void)filter_.AddGnss(pend[i].g);
        } else {
          pend[keep++] = pend[i];
        }
      }
      npend = keep;
      if (c_.mag && t + 1e-9 >= next_mag) {
        next_mag += c_.mag_period_s;
        Eigen::Vector3d m = truth.c_nb.transpose() * Trajectory::MagNed();
        for (int i = 0; i < 3; ++i) m(i) += c_.mag_noise_ut * n01(rng_);
        if (c_.mag_disturbance_body) m += c_.mag_disturbance_body(t);
        if (!c_.mag_accept || c_.mag_accept(t, truth, m)) {
          mi::MagSample<T> ms;
          ms.t_us = us(t);
          ms.mag_body_nt = (m * 1e3).cast<T>();  // the trajectory's field and the noise are in uT
          (void)filter_.AddMag(ms);
        }
      }
      if (c_.still_hints && t + 1e-9 >= next_still) {
        next_still += 0.1;
        (void)filter_.AddStill(us(t));
      }
      if (t > c_.gap_start && t <= c_.gap_start + c_.gap_len) continue;  // IMU samples lost
      mi::ImuSample<T> s;
      s.t_us = us(t);
      s.dtheta_body_rad = dth.cast<T>();
      s.dv_body_mps = dv.cast<T>();
      s.dt_s = static_cast<T>(c_.imu_dt);
      if (imu_hook) imu_hook(t, &s);
      (void)filter_.AddImu(s);
      if (filter_.aligned()) check(truth, filter_);
    }
  }

  const Filter& filter() const { return filter_; }
  Filter& mutable_filter() { return filter_; }  // e.g. to attach a smoother tap before Run
  const Trajectory& trajectory() const { return traj_; }

 private:
  SimConfig c_;
  Trajectory traj_;
  Filter filter_;
  std::mt19937 rng_;
};

// Errors of an output against the truth: NED position (truth - estimate), velocity, attitude phi with
// C_true = (I + [phi x]) C_est, and the yaw error (deg).
struct Errors {
  Eigen::Vector3d dp, dv, phi;
  double yaw_deg = 0, tilt_deg = 0, horiz_m = 0;
};

template <typename T>
Errors ErrorsOf(const TruthState& s, const mi::InsOutput<T>& o, const Trajectory& traj) {
  Errors e;
  e.dp = -traj.NedError(o.lat_rad, o.lon_rad, static_cast<double>(o.h_m));
  e.dv = s.v_ned - o.vel_ned_mps.template cast<double>();
  const Eigen::Matrix3d ce = o.q_ned_from_body.template cast<double>().toRotationMatrix();
  const Eigen::Matrix3d m = s.c_nb * ce.transpose();
  const Eigen::Matrix3d a = 0.5 * (m - m.transpose());
  e.phi = Eigen::Vector3d(a(2, 1), a(0, 2), a(1, 0));
  double dy = s.euler.z() - static_cast<double>(o.euler.yaw_rad);
  while (dy > kPi) dy -= 2 * kPi;
  while (dy < -kPi) dy += 2 * kPi;
  e.yaw_deg = std::fabs(dy) / kDeg;
  e.tilt_deg = e.phi.head<2>().norm() / kDeg;
  e.horiz_m = e.dp.head<2>().norm();
  return e;
}

// Chi-square quantile by the Wilson-Hilferty approximation (Johnson, Kotz & Balakrishnan, Continuous
// Univariate Distributions vol. 1, eq. 18.24), accurate to ~0.5% for k >= 30.
inline double Chi2Quantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

// Monte-Carlo NEES: per checkpoint the NEES summed over `runs` runs of a `dof`-dimensional error. Consistent:
// all but two of the run averages inside the chi-square 99% interval of the average, and their overall mean
// within 0.6..1.5 dof. Returns "" or what failed.
inline std::string NeesInconsistency(const std::vector<double>& nees_sum, int runs, int dof) {
  const double k = static_cast<double>(dof) * runs;
  const double lo = Chi2Quantile(k, -2.576) / runs, hi = Chi2Quantile(k, 2.576) / runs;
  int inside = 0;
  double mean = 0;
  std::string avgs;
  for (double s : nees_sum) {
    const double avg = s / runs;
    mean += avg / static_cast<double>(nees_sum.size());
    if (avg >= lo && avg <= hi) ++inside;
    avgs += " " + std::to_string(avg);
  }
  if (inside >= static_cast<int>(nees_sum.size()) - 2 && mean > 0.6 * dof && mean < 1.5 * dof) return "";
  return "NEES averages" + avgs + " (mean " + std::to_string(mean) + "), 99% interval [" +
         std::to_string(lo) + ", " + std::to_string(hi) + "], " + std::to_string(inside) + " inside";
}

// Draws the simulated (constant) gyro and accelerometer biases from the filter's initial sigmas, per axis
// gyro then accelerometer (the Monte-Carlo NEES runs).
inline void DrawBiasesFromPrior(const mi::InsParams<double>& p, std::mt19937* draw, SimConfig* c) {
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    c->gyro_bias(i) = p.init_gyro_bias_std_radps * n01(*draw);
    c->accel_bias(i) = p.init_accel_bias_std_mps2 * n01(*draw);
  }
}

// Filter parameters matching SimConfig's sensor model.
template <typename T>
mi::InsParams<T> MatchedParams(const SimConfig& c) {
  mi::InsParams<T> p;
  p.arw_rad_rt_s = static_cast<T>(c.arw);
  p.vrw_mps_rt_s = static_cast<T>(c.vrw);
  return p;
}

// Parameters of the Monte-Carlo NEES runs: matched noise, the start known to 1 mm, 1 mm/s and 0.1 mrad, the
// biases random constants (the simulated ones are constant; their draws come from the initial sigmas).
template <typename T>
mi::InsParams<T> NeesParams(const SimConfig& c) {
  mi::InsParams<T> p = MatchedParams<T>(c);
  p.init_pos_std_m = T(1e-3);
  p.init_vel_std_mps = T(1e-3);
  p.init_tilt_std_rad = T(1e-4);
  p.init_yaw_std_rad = T(1e-4);
  p.gyro_bias_tau_s = T(0);
  p.accel_bias_tau_s = T(0);
  return p;
}

}  // namespace tn::test::ins
