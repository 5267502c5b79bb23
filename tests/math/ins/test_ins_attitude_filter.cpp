// Attitude filter (math/ins/attitude_filter.hpp) on generated motion with known truth. The forward model here
// is independent of the filter: the true attitude advances by Eigen::AngleAxis rotations at
// piecewise-constant body rates (exact for constant rates), the sensors are the true body rate + bias + white
// noise, the specific force C_body_from_ned (a_ned - g_ned) + noise and the field C_body_from_ned m_ned +
// disturbance + noise, with a fixed pseudo-random seed.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "math/ins/attitude_filter.hpp"

namespace {

using tn::math::ins::AttitudeFilter;
using tn::math::ins::AttitudeFilterParams;
using V3 = Eigen::Vector3d;
using Q = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.80665;
constexpr double kDt = 0.005;  // 200 Hz

// Berlin-like field: 49 uT, dip 68 deg (north and down components).
const V3 kMagNed(49.0 * std::cos(68 * kDeg), 0.0, 49.0 * std::sin(68 * kDeg));

struct Motion {
  std::function<V3(double)> omega_body_radps;    // true body rate at time t (held over each step)
  std::function<V3(double)> accel_ned_mps2;      // true kinematic acceleration (NED) at t
  std::function<V3(double, const Q&)> mag_dist;  // disturbance added to the body field at t (given q truth)
  V3 gyro_bias_radps = V3::Zero();
  double gyro_noise_radps = 0.002;  // per sample
  double acc_noise_mps2 = 0.02;
  double mag_noise = 0.3;
  Q q0 = Q::Identity();
};

struct Errors {
  double max_heading_rad = 0, max_incl_rad = 0, final_heading_rad = 0, final_incl_rad = 0;
  double rms_incl_rad = 0;
};

// Heading and inclination of the NED-frame error e = q_est * inv(q_true) (BROAD's split: heading about down).
void SplitError(const Q& q_est, const Q& q_true, double* heading, double* incl) {
  const Q e = q_est * q_true.conjugate();
  const double w = std::fabs(e.w()), z = std::fabs(e.z());
  *heading = 2.0 * std::atan2(z, w);
  *incl = 2.0 * std::acos(std::fmin(1.0, std::sqrt(w * w + z * z)));
}

// Runs the filter over [0, t_end] s; errors are taken after t_score_s.
template <typename T>
Errors Simulate(const Motion& m, double t_end, double t_score_s, AttitudeFilter<T>* f,
                Q* q_true_out = nullptr) {
  std::mt19937 rng(12345);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noise = [&](double s) { return V3(s * n01(rng), s * n01(rng), s * n01(rng)); };
  Q q = m.q0;
  Errors e;
  double sum_incl2 = 0;
  long n = 0;
  const int steps = static_cast<int>(t_end / kDt);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kDt;
    const V3 w = m.omega_body_radps(t);
    if (k > 0) {
      const V3 w_prev = m.omega_body_radps(t - kDt);  // rate held over the step that ends at t
      const double a = w_prev.norm() * kDt;
      if (a > 0) q = (q * Q(Eigen::AngleAxisd(a, w_prev.normalized()))).normalized();
    }
    const Eigen::Matrix3d C_body_from_ned = q.toRotationMatrix().transpose();
    const V3 f_body = C_body_from_ned * (m.accel_ned_mps2(t) - V3(0, 0, kG)) + noise(m.acc_noise_mps2);
    V3 mag = C_body_from_ned * kMagNed + noise(m.mag_noise);
    if (m.mag_dist) mag += m.mag_dist(t, q);
    // The gyro sample at t is the rate over the step that ended at t.
    const V3 gyro = (k > 0 ? m.omega_body_radps(t - kDt) : w) + m.gyro_bias_radps + noise(m.gyro_noise_radps);
    f->Update(static_cast<T>(kDt), gyro.cast<T>(), f_body.cast<T>(), mag.cast<T>(), true);
    if (t >= t_score_s) {
      double h, i;
      SplitError(f->q_ned_from_body().template cast<double>(), q, &h, &i);
      e.max_heading_rad = std::fmax(e.max_heading_rad, h);
      e.max_incl_rad = std::fmax(e.max_incl_rad, i);
      e.final_heading_rad = h;
      e.final_incl_rad = i;
      sum_incl2 += i * i;
      ++n;
    }
  }
  e.rms_incl_rad = n > 0 ? std::sqrt(sum_incl2 / static_cast<double>(n)) : 0;
  if (q_true_out != nullptr) *q_true_out = q;
  return e;
}

V3 Zero(double) { return V3::Zero(); }

// Still for 20 s, then turns: 30 deg/s about z for 12 s, 20 deg/s about x for 9 s and back, then about y.
V3 TurningRate(double t) {
  if (t < 20) return V3::Zero();
  const double u = std::fmod(t - 20, 60);
  if (u < 12) return V3(0, 0, 30 * kDeg);
  if (u < 21) return V3(20 * kDeg, 0, 0);
  if (u < 30) return V3(-20 * kDeg, 0, 0);
  if (u < 39) return V3(0, 20 * kDeg, 0);
  if (u < 48) return V3(0, -20 * kDeg, 0);
  return V3(0, 0, -60 * kDeg);
}

// The turning motion without linear acceleration, with the given gyro bias.
Motion Turning(const V3& gyro_bias_radps = V3::Zero()) {
  Motion m;
  m.omega_body_radps = TurningRate;
  m.accel_ned_mps2 = Zero;
  m.gyro_bias_radps = gyro_bias_radps;
  return m;
}

TEST(InsAttitudeFilter, AlignsFromGravityAndFieldAtRest) {
  // GIVEN a still sensor at roll 10, pitch -20, yaw 135 deg
  Motion m;
  m.omega_body_radps = Zero;
  m.accel_ned_mps2 = Zero;
  tn::math::Euler<double> eu{10 * kDeg, -20 * kDeg, 135 * kDeg};
  m.q0 = tn::math::QuatFromEuler<double>(eu);
  AttitudeFilter<double> f;
  Q q_true;
  const Errors e = Simulate(m, 10.0, 5.0, &f, &q_true);
  // THEN roll, pitch and yaw are found within the noise (0.3 uT on 49 uT, 0.02 m/s^2 on g)
  EXPECT_LT(e.max_incl_rad, 0.3 * kDeg);
  EXPECT_LT(e.max_heading_rad, 1.0 * kDeg);
  EXPECT_TRUE(f.status().aligned);
  EXPECT_GT(f.status().rest_updates, 0u);
}

TEST(InsAttitudeFilter, LearnsGyroBiasAtRestAndInMotion) {
  // GIVEN a gyro bias of (0.5, -0.3, 0.4) deg/s, 20 s still then two minutes of turns
  Motion m = Turning(V3(0.5, -0.3, 0.4) * kDeg);
  AttitudeFilter<double> f;
  // WHEN at rest only (first 19 s)
  {
    AttitudeFilter<double> rest;
    Motion still = m;
    still.omega_body_radps = Zero;
    Simulate(still, 19.0, 0.0, &rest);
    // THEN the zero-rate update has found the bias (0.002 rad/s per-sample noise averages down)
    EXPECT_LT((rest.gyro_bias_body_radps() - m.gyro_bias_radps).norm(), 0.01 * kDeg);
    EXPECT_GT(rest.status().rest_updates, 100u);
  }
  const Errors e = Simulate(m, 140.0, 20.0, &f);
  // THEN the bias stays learned through the motion and the attitude stays within a degree
  EXPECT_LT((f.gyro_bias_body_radps() - m.gyro_bias_radps).norm(), 0.05 * kDeg);
  EXPECT_LT(e.max_incl_rad, 0.5 * kDeg);
  EXPECT_LT(e.max_heading_rad, 1.0 * kDeg);
  // and the reported standard deviation of the bias is of the size of the error, not far below it
  EXPECT_LT(f.bias_std_body_radps().maxCoeff(), 0.2 * kDeg);
}

TEST(InsAttitudeFilter, BiasLearnedInMotionWithoutRest) {
  // GIVEN the same bias but no still phase (turning from the first sample), rest detection cannot help:
  // the bias must come from the gravity and field updates through the filter's correlations.
  Motion m;
  m.omega_body_radps = [](double t) { return TurningRate(t + 20.0); };
  m.accel_ned_mps2 = Zero;
  m.gyro_bias_radps = V3(0.5, -0.3, 0.4) * kDeg;
  AttitudeFilter<double> f;
  const Errors e = Simulate(m, 240.0, 120.0, &f);
  EXPECT_EQ(f.status().rest_updates, 0u);
  EXPECT_LT((f.gyro_bias_body_radps() - m.gyro_bias_radps).norm(), 0.1 * kDeg);
  EXPECT_LT(e.max_incl_rad, 0.5 * kDeg);
  EXPECT_LT(e.max_heading_rad, 1.5 * kDeg);
}

TEST(InsAttitudeFilter, InclinationUnderLinearAccelerationBursts) {
  // GIVEN 3 m/s^2 horizontal shaking (2 s period, zero-mean velocity) in bursts of 10 s while slowly turning:
  // a plain inclinometer would be off by atan(3/9.8) = 17 deg at the peaks.
  Motion m;
  m.omega_body_radps = [](double t) { return t < 20 ? V3(V3::Zero()) : V3(0, 0, 10 * kDeg); };
  m.accel_ned_mps2 = [](double t) {
    if (t < 20 || std::fmod(t, 20.0) >= 10.0) return V3(V3::Zero());
    const double s = std::sin(2 * kPi * t / 2.0);
    return V3(3.0 * s, 2.0 * std::cos(2 * kPi * t / 2.0), 1.0 * s);
  };
  AttitudeFilter<double> f;
  const Errors e = Simulate(m, 100.0, 20.0, &f);
  // THEN the low-passed earth-frame gravity keeps the inclination error near a degree at worst against the
  // 17 deg of an inclinometer, and the heading is untouched. Measured max / RMS: 1.13 / 0.66 deg with
  // acc_dyn_gain 0.3, under 1.5 / 0.82 deg with the cross-validated 0.15 (less added noise per g of shaking:
  // the BROAD trials favour it, this sustained 3 m/s^2 shaking less so).
  EXPECT_LT(e.max_incl_rad, 1.5 * kDeg) << e.max_incl_rad / kDeg;
  EXPECT_LT(e.rms_incl_rad, 1.0 * kDeg) << e.rms_incl_rad / kDeg;
  EXPECT_LT(e.max_heading_rad, 1.0 * kDeg);
  // The same shaking seen by an inclinometer (roll/pitch straight from one accelerometer sample) for scale.
  const V3 f_peak = V3(3.0, 0.0, 0.0) - V3(0, 0, kG);
  EXPECT_GT(std::atan2(f_peak.x(), -f_peak.z()), 15 * kDeg);
}

TEST(InsAttitudeFilter, SustainedAccelerationIsRejectedAndRecovered) {
  // GIVEN a sustained 2 m/s^2 push north for 5 s (velocity grows to 10 m/s, as on a vehicle)
  Motion m;
  m.omega_body_radps = Zero;
  m.accel_ned_mps2 = [](double t) { return (t >= 20 && t < 25) ? V3(2.0, 0, 0) : V3(V3::Zero()); };
  AttitudeFilter<double> f;
  const Errors e = Simulate(m, 60.0, 20.0, &f);
  // THEN the tilt error stays below the 11.5 deg a plain inclinometer shows (measured 8.0: without velocity
  // aiding a push that lasts longer than acc_tau_s is indistinguishable from a tilt) and is gone 30 s later
  EXPECT_LT(e.max_incl_rad, 9.0 * kDeg);
  EXPECT_LT(e.final_incl_rad, 0.5 * kDeg);
}

TEST(InsAttitudeFilter, MagneticDisturbanceKeptOutOfHeading) {
  // GIVEN a magnet next to the sensor between 50 and 80 s: a body-fixed 25 uT offset (half the field) while
  // the sensor keeps turning, with a gyro bias learned before
  Motion m = Turning(V3(0.2, -0.1, 0.3) * kDeg);
  m.mag_dist = [](double t, const Q&) {
    return (t >= 50 && t < 80) ? V3(15.0, -12.0, 16.0) : V3(V3::Zero());
  };
  AttitudeFilter<double> f;
  const Errors e = Simulate(m, 120.0, 20.0, &f);
  // THEN the disturbance is detected and the heading stays within 2 deg (gyro-only while disturbed)
  EXPECT_GE(f.status().mag_disturbed, 1u);
  EXPECT_LT(e.max_heading_rad, 2.0 * kDeg);
  EXPECT_LT(e.max_incl_rad, 0.5 * kDeg);
  EXPECT_EQ(f.status().mag_new_fields, 0u);  // a field that turns with the sensor is never a new reference

  // Without the norm and dip test (thresholds opened) the same run is tens of degrees off: the test above is
  // the mechanism at work, not a harmless disturbance.
  AttitudeFilterParams<double> open;
  open.mag_norm_rel_th = 10.0;
  open.mag_dip_th_rad = 10.0;
  open.mag_gate = 1e6;
  AttitudeFilter<double> g(open);
  const Errors eg = Simulate(m, 120.0, 20.0, &g);
  EXPECT_GT(eg.max_heading_rad, 10.0 * kDeg);
}

TEST(InsAttitudeFilter, NewHomogeneousFieldIsAccepted) {
  // GIVEN the sensor carried into a place where the field is 20% stronger and dips 8 deg more (homogeneous:
  // the same earth-frame vector whatever the orientation), from 40 s on
  Motion m = Turning();
  const double s = 1.2;
  const V3 m2(49.0 * s * std::cos(76 * kDeg), 0.0, 49.0 * s * std::sin(76 * kDeg));
  m.mag_dist = [m2](double t, const Q& q) {
    return t >= 40 ? V3(q.toRotationMatrix().transpose() * (m2 - kMagNed)) : V3(V3::Zero());
  };
  AttitudeFilter<double> f;
  const Errors e = Simulate(m, 140.0, 20.0, &f);
  // THEN it is accepted as the new reference after mag_new_field_s and the heading is magnetometer-aided
  // again
  EXPECT_EQ(f.status().mag_new_fields, 1u);
  EXPECT_NEAR(f.mag_ref_norm(), 49.0 * s, 1.0);
  EXPECT_NEAR(f.mag_ref_dip_rad(), 76 * kDeg, 1.0 * kDeg);
  EXPECT_LT(e.final_heading_rad, 1.0 * kDeg);
  EXPECT_LT(e.max_heading_rad, 3.0 * kDeg);
}

TEST(InsAttitudeFilter, FloatMatchesDouble) {
  Motion m = Turning(V3(0.5, -0.3, 0.4) * kDeg);
  AttitudeFilter<float> ff;
  const Errors e = Simulate(m, 140.0, 20.0, &ff);
  EXPECT_LT(e.max_incl_rad, 0.5 * kDeg);
  EXPECT_LT(e.max_heading_rad, 1.0 * kDeg);
  EXPECT_LT((ff.gyro_bias_body_radps().cast<double>() - m.gyro_bias_radps).norm(), 0.05 * kDeg);
  EXPECT_EQ(ff.status().covariance_resets, 0u);
  EXPECT_TRUE(ff.covariance().allFinite());
}

TEST(InsAttitudeFilter, BadSamplesChangeNothing) {
  AttitudeFilter<double> f;
  const V3 acc(0, 0, -kG), mag = kMagNed, w = V3::Zero();
  ASSERT_TRUE(f.Update(0.005, w, acc, mag, true));
  ASSERT_TRUE(f.Update(0.005, w, acc, mag, true));
  const Q q = f.q_ned_from_body();
  const Eigen::Matrix<double, 6, 6> P = f.covariance();
  const double nan = std::nan("");
  EXPECT_FALSE(f.Update(0.005, V3(nan, 0, 0), acc, mag, true));
  EXPECT_FALSE(f.Update(0.005, w, V3(0, std::numeric_limits<double>::infinity(), 0), mag, true));
  EXPECT_FALSE(f.Update(0.005, w, acc, V3(0, 0, nan), true));
  EXPECT_FALSE(f.Update(0.0, w, acc, mag, true));
  EXPECT_FALSE(f.Update(-0.005, w, acc, mag, true));
  EXPECT_FALSE(f.Update(5.0, w, acc, mag, true));
  EXPECT_FALSE(f.Update(nan, w, acc, mag, true));
  EXPECT_EQ(f.status().bad_samples, 7u);
  EXPECT_EQ(f.q_ned_from_body().coeffs(), q.coeffs());
  EXPECT_EQ(f.covariance(), P);
  // A NaN magnetometer is fine when the caller says there is none.
  EXPECT_TRUE(f.Update(0.005, w, acc, V3(nan, nan, nan), false));
  EXPECT_FALSE(f.SetGyroBias(V3(nan, 0, 0)));
  EXPECT_FALSE(f.SetAttitude(Q(nan, 0, 0, 0)));
}

}  // namespace
