// Strapdown mechanization against physics. Every ideal sensor output is generated here, in the test, from a
// motion defined in closed form and from GeographicLib's frames and normal gravity (NormalGravity::U and
// ::Gravity), never from the code under test.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

#include "math/strapdown.hpp"
#include "tests/math/test_geodesy_reference.hpp"

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using tn::math::Geodetic;
using tn::math::Strapdown;
using tn::math::StrapdownStatus;
using tn::test::kDeg;

constexpr double kOmegaEarth = 7.292115e-5;  // rad/s, WGS84

Matrix3d Dcm321(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitX()))
      .toRotationMatrix();
}

// Ideal body-frame samples of a motion: rate and specific force at time t.
struct Truth {
  Vector3d omega_ib_b;  // rad/s
  Vector3d f_b;         // m/s^2
};

// Integrates f over [t0, t1] with 4 sub-intervals of 3-point Gauss-Legendre (exact to ~1e-12 here).
struct Increment {
  Vector3d dtheta = Vector3d::Zero();
  Vector3d dv = Vector3d::Zero();
};
Increment Integrate(const std::function<Truth(double)>& f, double t0, double t1) {
  static const double xg[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  static const double wg[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  Increment inc;
  const int n = 4;
  const double h = (t1 - t0) / n;
  for (int i = 0; i < n; ++i) {
    const double mid = t0 + (i + 0.5) * h;
    for (int k = 0; k < 3; ++k) {
      const Truth s = f(mid + 0.5 * h * xg[k]);
      inc.dtheta += 0.5 * h * wg[k] * s.omega_ib_b;
      inc.dv += 0.5 * h * wg[k] * s.f_b;
    }
  }
  return inc;
}

// Horizontal and vertical distance between two geodetic points (via GeographicLib ECEF and the local frame).
Vector3d PositionError(double lat_rad, double lon_rad, double h, double lat0_rad, double lon0_rad, double h0,
                       double* horiz_m, double* vert_m) {
  const Vector3d d = tn::test::RefEcef(lat_rad / kDeg, lon_rad / kDeg, h) -
                     tn::test::RefEcef(lat0_rad / kDeg, lon0_rad / kDeg, h0);
  const Vector3d d_ned = tn::test::RefEcefFromNed(lat0_rad / kDeg, lon0_rad / kDeg).transpose() * d;
  *horiz_m = std::hypot(d_ned.x(), d_ned.y());
  *vert_m = std::fabs(d_ned.z());
  return d_ned;
}

// A stationary, perfect IMU: it senses Earth rate and the reaction to GeographicLib's normal gravity.
template <typename T>
struct StationaryRun {
  double max_horiz_m = 0.0, max_vert_m = 0.0, max_att_rad = 0.0;
  std::vector<double> vn;  // north velocity at each step
  double min_north_m = 0.0, max_north_m = 0.0;
};

template <typename T>
StationaryRun<T> RunStationary(double lat_deg, double lon_deg, double h, double rate_hz, double duration_s,
                               const Vector3d& vel0_ned, bool record_vn) {
  const Matrix3d c_nb = Dcm321(-3.0 * kDeg, 2.0 * kDeg, 30.0 * kDeg);
  const Matrix3d c_en = tn::test::RefEcefFromNed(lat_deg, lon_deg);
  const Vector3d w_ie_n = c_en.transpose() * Vector3d(0, 0, kOmegaEarth);
  const Vector3d g_n = tn::test::RefGravityNed(lat_deg, h);
  const double dt = 1.0 / rate_hz;
  using V = Eigen::Matrix<T, 3, 1>;
  const V dtheta = (c_nb.transpose() * w_ie_n * dt).template cast<T>();
  const V dv = (c_nb.transpose() * (-g_n) * dt).template cast<T>();

  Strapdown<T> nav;
  EXPECT_EQ(nav.Init({T(lat_deg * kDeg), T(lon_deg * kDeg), T(h)}, vel0_ned.template cast<T>(),
                     Quaterniond(c_nb).template cast<T>()),
            StrapdownStatus::kOk);
  StationaryRun<T> run;
  const long steps = std::lround(duration_s * rate_hz);
  if (record_vn) run.vn.reserve(static_cast<size_t>(steps));
  for (long i = 0; i < steps; ++i) {
    EXPECT_EQ(nav.UpdateIncrements(dtheta, dv, T(dt)), StrapdownStatus::kOk);
    if (record_vn) run.vn.push_back(double(nav.vel_ned_mps().x()));
    if (i % 500 == 0 || i == steps - 1 || record_vn) {
      double hz, vt;
      const Vector3d d_ned = PositionError(double(nav.lat_rad()), double(nav.lon_rad()), double(nav.alt_m()),
                                           lat_deg * kDeg, lon_deg * kDeg, h, &hz, &vt);
      run.max_horiz_m = std::max(run.max_horiz_m, hz);
      run.max_vert_m = std::max(run.max_vert_m, vt);
      run.min_north_m = std::min(run.min_north_m, d_ned.x());
      run.max_north_m = std::max(run.max_north_m, d_ned.x());
      run.max_att_rad =
          std::max(run.max_att_rad, tn::math::QuatAngleBetween<double>(
                                        nav.q_ned_from_body().template cast<double>(), Quaterniond(c_nb)));
    }
  }
  return run;
}

// GIVEN a perfect stationary IMU at 45 deg N, 100 Hz, one hour THEN double stays within 1 m.
TEST(Strapdown, StationaryOneHourDoubleWithinOneMetre) {
  const auto run = RunStationary<double>(45.0, 10.0, 100.0, 100.0, 3600.0, Vector3d::Zero(), false);
  std::printf("double stationary 1 h: horiz %.3g m, vert %.3g m, attitude %.3g rad\n", run.max_horiz_m,
              run.max_vert_m, run.max_att_rad);
  EXPECT_LT(std::hypot(run.max_horiz_m, run.max_vert_m), 1.0);
  EXPECT_LT(run.max_att_rad, 1e-8);
}

// Float: the stated bound (docs/navigation.md). Horizontal errors stay bounded by the Schuler loop; the free
// inertial vertical channel is unstable (e-folding time sqrt(R / 2g) ~ 570 s), so a constant 1e-7 m/s^2 float
// rounding bias of f + g grows to tens of metres in an hour. Bounds: horizontal 5 m, vertical 150 m.
TEST(Strapdown, StationaryOneHourFloatWithinStatedBound) {
  const auto run = RunStationary<float>(45.0, 10.0, 100.0, 100.0, 3600.0, Vector3d::Zero(), false);
  std::printf("float stationary 1 h: horiz %.3g m, vert %.3g m, attitude %.3g rad\n", run.max_horiz_m,
              run.max_vert_m, run.max_att_rad);
  EXPECT_LT(run.max_horiz_m, 5.0);
  EXPECT_LT(run.max_vert_m, 150.0);
  EXPECT_LT(run.max_att_rad, 1e-5);
}

// GIVEN a 0.1 m/s north velocity error at rest THEN the velocity oscillates with the Schuler period
// 2 pi sqrt(R/g) = 84.4 min (within 1 %), with position amplitude v0 / omega_s. The run lasts 110 min (three
// zero crossings of v_north at T/4, 3T/4, 5T/4): the free vertical channel (e-folding ~570 s) is still within
// metres then, but would leave any sensible range in a run of several periods.
TEST(Strapdown, SchulerOscillation) {
  const double rate_hz = 20.0;
  const auto run = RunStationary<double>(45.0, 10.0, 0.0, rate_hz, 110.0 * 60.0, Vector3d(0.1, 0, 0), true);
  std::vector<double> crossings;  // zero crossings of v_north, linearly interpolated
  for (size_t i = 1; i < run.vn.size(); ++i) {
    if ((run.vn[i - 1] > 0.0) != (run.vn[i] > 0.0)) {
      const double frac = run.vn[i - 1] / (run.vn[i - 1] - run.vn[i]);
      crossings.push_back((double(i) + frac) / rate_hz);
    }
  }
  ASSERT_EQ(crossings.size(), 3u);
  const double period_min =
      2.0 * (crossings.back() - crossings.front()) / double(crossings.size() - 1) / 60.0;
  const double amp_m = 0.5 * (run.max_north_m - run.min_north_m);
  std::printf("Schuler period %.3f min from %zu crossings (first at %.2f min); north amplitude %.2f m\n",
              period_min, crossings.size(), crossings.front() / 60.0, amp_m);
  EXPECT_NEAR(period_min, 84.4, 0.01 * 84.4);
  EXPECT_NEAR(crossings.front() / 60.0, 84.4 / 4.0, 0.01 * 84.4);
  // Amplitude: v0 / omega_s = 0.1 * 84.4 * 60 / (2 pi) = 80.6 m (within 5 %; Foucault rotation is small
  // here).
  EXPECT_NEAR(amp_m, 0.1 * 84.4 * 60.0 / (2.0 * M_PI), 0.05 * 80.6);
}

// Coning: body attitude relative to NED q_cone(t) = [cos(a/2), sin(a/2) cos(W t), sin(a/2) sin(W t), 0] on
// top of a stationary attitude at 45 deg N. The body rate is 2 vec(q_cone^* dq_cone/dt) plus Earth rate; the
// true attitude is known in closed form, so the drift of each algorithm variant is measured exactly.
struct ConingResult {
  double att_err_rad;
};
template <typename T>
double RunConing(bool coning_on, bool use_omega_alpha) {
  const double lat = 45.0, lon = 10.0, h = 0.0;
  const double alpha = 2.0 * kDeg, big_w = 2.0 * M_PI * 2.0;  // 2 deg half-angle at 2 Hz
  const double rate_hz = 100.0, dt = 1.0 / rate_hz, duration = 60.0;
  const Matrix3d c0 = Dcm321(0.0, 0.0, 20.0 * kDeg);
  const Matrix3d c_en = tn::test::RefEcefFromNed(lat, lon);
  const Vector3d w_ie_n = c_en.transpose() * Vector3d(0, 0, kOmegaEarth);
  const Vector3d g_n = tn::test::RefGravityNed(lat, h);
  auto q_cone = [&](double t) {
    return Quaterniond(std::cos(alpha / 2), std::sin(alpha / 2) * std::cos(big_w * t),
                       std::sin(alpha / 2) * std::sin(big_w * t), 0.0);
  };
  auto omega_nb_b = [&](double t) {
    const Quaterniond qd(0.0, -std::sin(alpha / 2) * big_w * std::sin(big_w * t),
                         std::sin(alpha / 2) * big_w * std::cos(big_w * t), 0.0);
    return Vector3d(2.0 * (q_cone(t).conjugate() * qd).vec());
  };
  auto truth = [&](double t) {
    const Matrix3d c_nb = c0 * q_cone(t).toRotationMatrix();
    return Truth{omega_nb_b(t) + c_nb.transpose() * w_ie_n, c_nb.transpose() * (-g_n)};
  };
  tn::math::StrapdownParams p;
  p.coning_correction = coning_on;
  Strapdown<T> nav(p);
  EXPECT_EQ(nav.Init({T(lat * kDeg), T(lon * kDeg), T(h)}, Eigen::Matrix<T, 3, 1>::Zero(),
                     Quaterniond(c0 * q_cone(0).toRotationMatrix()).template cast<T>()),
            StrapdownStatus::kOk);
  const long steps = std::lround(duration * rate_hz);
  for (long i = 1; i <= steps; ++i) {
    const double t1 = i * dt;
    if (use_omega_alpha) {
      const Truth s = truth(t1);
      const double e = 1e-5;  // alpha by central difference of the closed-form rate
      const Vector3d alpha_b = (truth(t1 + e).omega_ib_b - truth(t1 - e).omega_ib_b) / (2 * e);
      EXPECT_EQ(nav.UpdateOmegaAlpha(s.omega_ib_b.cast<T>(), alpha_b.cast<T>(), s.f_b.cast<T>(), T(dt)),
                StrapdownStatus::kOk);
    } else {
      const Increment inc = Integrate(truth, t1 - dt, t1);
      EXPECT_EQ(nav.UpdateIncrements(inc.dtheta.cast<T>(), inc.dv.cast<T>(), T(dt)), StrapdownStatus::kOk);
    }
  }
  const Quaterniond q_true(c0 * q_cone(duration).toRotationMatrix());
  return tn::math::QuatAngleBetween<double>(nav.q_ned_from_body().template cast<double>(), q_true);
}

TEST(Strapdown, ConingCorrectionCutsAttitudeDrift) {
  const double off = RunConing<double>(false, false);
  const double on = RunConing<double>(true, false);
  std::printf("coning 60 s, increments: error without correction %.3g rad, with %.3g rad\n", off, on);
  // Uncorrected drift ~ W sin^2(a/2) (1 - sinc(W dt)) t ~ 1.6e-5 rad in 60 s; the two-sample term removes
  // all but the fourth-order residual.
  EXPECT_GT(off, 5e-6);
  EXPECT_LT(on, 0.05 * off);

  const double off_f = RunConing<float>(false, false);
  const double on_f = RunConing<float>(true, false);
  std::printf("coning 60 s, float: without %.3g rad, with %.3g rad\n", off_f, on_f);
  EXPECT_LT(on_f, 0.2 * off_f);
}

TEST(Strapdown, OmegaAlphaHigherOrderTermCutsAttitudeDrift) {
  const double off = RunConing<double>(false, true);
  const double on = RunConing<double>(true, true);
  std::printf("coning 60 s, omega+alpha: error without the coning term %.3g rad, with %.3g rad\n", off, on);
  EXPECT_LT(on, 0.2 * off);
}

// Sculling: roll oscillation theta_x = A sin(W t) in phase with a body-y acceleration B sin(W t) on top of
// the stationary IMU. The NED velocity then rectifies at ~A B / 2 = 0.05 m/s^2; its truth is integrated here
// on a 100 kHz grid from v' = C_nb(t) (0, B sin W t, 0) - 2 omega_ie x v + (dg/dh) dh (Coriolis and the
// gravity gradient from GeographicLib matter at the 1e-4 m/s level over 10 s; transport rate is below 1e-6
// m/s).
template <typename T>
double RunSculling(bool sculling_on) {
  const double lat = 45.0, lon = 10.0, h = 0.0;
  const double amp = 0.02, b = 5.0, big_w = 2.0 * M_PI * 5.0, rate_hz = 100.0, dt = 1.0 / rate_hz;
  const double duration = 10.0;
  const Matrix3d c0 = Dcm321(0.0, 0.0, 40.0 * kDeg);
  const Vector3d w_ie_n = tn::test::RefEcefFromNed(lat, lon).transpose() * Vector3d(0, 0, kOmegaEarth);
  const Vector3d g_n = tn::test::RefGravityNed(lat, h);
  auto c_nb = [&](double t) {
    return Matrix3d(c0 * Eigen::AngleAxisd(amp * std::sin(big_w * t), Vector3d::UnitX()));
  };
  auto a_extra_b = [&](double t) { return Vector3d(0.0, b * std::sin(big_w * t), 0.0); };
  auto truth = [&](double t) {
    const Matrix3d c = c_nb(t);
    const Vector3d w_nb_b(amp * big_w * std::cos(big_w * t), 0.0, 0.0);
    return Truth{w_nb_b + c.transpose() * w_ie_n, c.transpose() * (-g_n) + a_extra_b(t)};
  };
  tn::math::StrapdownParams p;
  p.sculling_correction = sculling_on;
  Strapdown<T> nav(p);
  EXPECT_EQ(nav.Init({T(lat * kDeg), T(lon * kDeg), T(h)}, Eigen::Matrix<T, 3, 1>::Zero(),
                     Quaterniond(c_nb(0.0)).template cast<T>()),
            StrapdownStatus::kOk);
  const long steps = std::lround(duration * rate_hz);
  for (long i = 1; i <= steps; ++i) {
    const Increment inc = Integrate(truth, (i - 1) * dt, i * dt);
    EXPECT_EQ(nav.UpdateIncrements(inc.dtheta.cast<T>(), inc.dv.cast<T>(), T(dt)), StrapdownStatus::kOk);
  }
  const Vector3d dg_dh =
      0.5 * (tn::test::RefGravityNed(lat, h + 1.0) - tn::test::RefGravityNed(lat, h - 1.0));
  Vector3d v_true = Vector3d::Zero();
  double dh = 0.0;
  const long n_fine = steps * 1000;
  const double hf = duration / double(n_fine);
  for (long i = 0; i < n_fine; ++i) {
    const double t = (i + 0.5) * hf;
    const Vector3d acc = c_nb(t) * a_extra_b(t) - 2.0 * w_ie_n.cross(v_true) + dg_dh * dh;
    const Vector3d v_next = v_true + acc * hf;
    dh -= 0.5 * (v_true.z() + v_next.z()) * hf;
    v_true = v_next;
  }
  return (nav.vel_ned_mps().template cast<double>() - v_true).norm();
}

TEST(Strapdown, ScullingCorrectionCutsVelocityDrift) {
  const double off = RunSculling<double>(false);
  const double on = RunSculling<double>(true);
  std::printf("sculling 10 s: velocity error without rotation+sculling terms %.3g m/s, with %.3g m/s\n", off,
              on);
  EXPECT_GT(off, 5e-3);
  EXPECT_LT(on, 0.03 * off);
}

// Closed-form trajectory: a climbing constant-rate turn defined in a local tangent plane fixed to the Earth
// at the start point (speed 60 m/s, turn rate 3 deg/s, climb 5 m/s, bank 15 deg, pitch 4.8 deg, 120 s). ECEF
// position r(t) = r0 + M p(t) with M from GeographicLib; specific force f = a_e + 2 W x v_e - gamma(r) with
// gamma from GeographicLib::NormalGravity::U; the truth lat/lon/h from GeographicLib::Geocentric::Reverse.
struct TurnTruth {
  double lat0 = 47.0, lon0 = 179.95, h0 = 500.0;  // crosses the antimeridian during the turn
  double v = 60.0, w = 3.0 * kDeg, climb = 5.0, roll = 15.0 * kDeg, pitch = 4.8 * kDeg;
  Vector3d r0;
  Matrix3d m;  // C_ecef_from_ltp(ned)
  TurnTruth() {
    r0 = tn::test::RefEcef(lat0, lon0, h0);
    m = tn::test::RefEcefFromNed(lat0, lon0);
  }
  double R() const { return v / w; }
  Vector3d PosLtp(double t) const { return {R() * std::sin(w * t), R() * (1 - std::cos(w * t)), -climb * t}; }
  Vector3d VelLtp(double t) const { return {v * std::cos(w * t), v * std::sin(w * t), -climb}; }
  Vector3d AccLtp(double t) const { return {-v * w * std::sin(w * t), v * w * std::cos(w * t), 0.0}; }
  Matrix3d CltpB(double t) const { return Dcm321(roll, pitch, w * t); }
  Vector3d PosEcef(double t) const { return r0 + m * PosLtp(t); }
  Matrix3d CeB(double t) const { return m * CltpB(t); }
  Truth Sample(double t) const {
    const Vector3d we(0, 0, kOmegaEarth);
    const Matrix3d c_be = CeB(t).transpose();
    const Vector3d w_eb_b = CltpB(t).transpose() * Vector3d(0, 0, w);
    const Vector3d r = PosEcef(t), ve = m * VelLtp(t), ae = m * AccLtp(t);
    const Vector3d f_e = ae + 2.0 * we.cross(ve) - tn::test::RefGravityEcef(r);
    return Truth{w_eb_b + c_be * we, c_be * f_e};
  }
  void Nav(double t, double* lat, double* lon, double* h, Vector3d* v_ned, Quaterniond* q) const {
    const Vector3d r = PosEcef(t);
    GeographicLib::Geocentric::WGS84().Reverse(r.x(), r.y(), r.z(), *lat, *lon, *h);
    const Matrix3d c_ne = tn::test::RefEcefFromNed(*lat, *lon).transpose();
    *v_ned = c_ne * m * VelLtp(t);
    *q = Quaterniond(c_ne * CeB(t));
  }
};

struct TrajErrors {
  double pos_m = 0, vel_mps = 0, att_rad = 0;
};

template <typename T>
TrajErrors RunTurn(bool use_rates) {
  const TurnTruth tr;
  const double rate_hz = 100.0, dt = 1.0 / rate_hz, duration = 120.0;
  double lat, lon, h;
  Vector3d v;
  Quaterniond q;
  tr.Nav(0.0, &lat, &lon, &h, &v, &q);
  Strapdown<T> nav;
  EXPECT_EQ(nav.Init({T(lat * kDeg), T(lon * kDeg), T(h)}, v.cast<T>(), q.cast<T>()), StrapdownStatus::kOk);
  auto sample = [&](double t) { return tr.Sample(t); };
  TrajErrors err;
  const long steps = std::lround(duration * rate_hz);
  for (long i = 1; i <= steps; ++i) {
    const double t1 = i * dt;
    if (use_rates) {
      const Truth s = tr.Sample(t1);
      EXPECT_EQ(nav.UpdateRates(s.omega_ib_b.cast<T>(), s.f_b.cast<T>(), T(dt)), StrapdownStatus::kOk);
    } else {
      const Increment inc = Integrate(sample, t1 - dt, t1);
      EXPECT_EQ(nav.UpdateIncrements(inc.dtheta.cast<T>(), inc.dv.cast<T>(), T(dt)), StrapdownStatus::kOk);
    }
    if (i % 100 == 0) {
      tr.Nav(t1, &lat, &lon, &h, &v, &q);
      const auto out = nav.Output();
      const Vector3d pos_ref = tn::test::RefEcef(lat, lon, h);
      const Vector3d pos =
          tn::test::RefEcef(double(out.lat_rad) / kDeg, double(out.lon_rad) / kDeg, double(out.alt_m));
      err.pos_m = std::max(err.pos_m, (pos - pos_ref).norm());
      err.vel_mps = std::max(err.vel_mps, (out.vel_ned_mps.template cast<double>() - v).norm());
      err.att_rad = std::max(
          err.att_rad, tn::math::QuatAngleBetween<double>(out.q_ned_from_body.template cast<double>(), q));
      // The ECEF output agrees with its own lat/lon/h (float: within the format's resolution).
      EXPECT_LT((out.pos_ecef_m.template cast<double>() - pos).norm(), sizeof(T) == 8 ? 1e-6 : 4.0);
    }
  }
  // Euler output vs the truth's own angles at the end: yaw = w t (wrapped), pitch, roll (LTP vs local NED
  // differ by the ~0.1 deg of arc travelled, so compare loosely here; the quaternion check above is exact).
  const auto out = nav.Output();
  EXPECT_NEAR(double(out.euler.roll_rad), tr.roll, 0.3 * kDeg);
  EXPECT_NEAR(double(out.euler.pitch_rad), tr.pitch, 0.3 * kDeg);
  EXPECT_NEAR(std::remainder(double(out.euler.yaw_rad) - tr.w * duration, 2 * M_PI), 0.0, 0.3 * kDeg);
  EXPECT_LT(std::fabs(double(out.lon_rad)), M_PI + 1e-6);  // wrapped into (-pi, pi] after the antimeridian
  return err;
}

TEST(Strapdown, FollowsClosedFormClimbingTurnIncrements) {
  const TrajErrors e = RunTurn<double>(false);
  std::printf("turn 120 s double increments: pos %.3g m, vel %.3g m/s, att %.3g rad\n", e.pos_m, e.vel_mps,
              e.att_rad);
  EXPECT_LT(e.pos_m, 0.05);
  EXPECT_LT(e.vel_mps, 2e-3);
  EXPECT_LT(e.att_rad, 1e-7);
}

TEST(Strapdown, FollowsClosedFormClimbingTurnFloat) {
  const TrajErrors e = RunTurn<float>(false);
  std::printf("turn 120 s float increments: pos %.3g m, vel %.3g m/s, att %.3g rad\n", e.pos_m, e.vel_mps,
              e.att_rad);
  EXPECT_LT(e.pos_m, 5.0);
  EXPECT_LT(e.vel_mps, 0.1);
  EXPECT_LT(e.att_rad, 1e-4);
}

TEST(Strapdown, FollowsClosedFormClimbingTurnRates) {
  const TrajErrors e = RunTurn<double>(true);
  std::printf("turn 120 s double rates: pos %.3g m, vel %.3g m/s, att %.3g rad\n", e.pos_m, e.vel_mps,
              e.att_rad);
  EXPECT_LT(e.pos_m, 1.0);
  EXPECT_LT(e.vel_mps, 0.02);
  EXPECT_LT(e.att_rad, 1e-5);
}

TEST(Strapdown, BadInputsRejectedAndStateUnchanged) {
  Strapdown<float> nav;
  const Eigen::Vector3f z = Eigen::Vector3f::Zero();
  const Eigen::Vector3f f(0, 0, -9.8f);
  EXPECT_EQ(nav.UpdateIncrements(z, f, 0.01f), StrapdownStatus::kNotInitialized);
  EXPECT_EQ(nav.Init({1.6f, 0, 0}, z, Eigen::Quaternionf::Identity()), StrapdownStatus::kOutOfRange);
  Eigen::Quaternionf bad(2, 0, 0, 0);
  EXPECT_EQ(nav.Init({0.5f, 0, 0}, z, bad), StrapdownStatus::kOutOfRange);
  EXPECT_EQ(nav.Init({std::nanf(""), 0, 0}, z, Eigen::Quaternionf::Identity()), StrapdownStatus::kNonFinite);
  EXPECT_FALSE(nav.initialized());
  ASSERT_EQ(nav.Init({0.5f, 0.1f, 10.0f}, Eigen::Vector3f(1, 2, 3), Eigen::Quaternionf::Identity()),
            StrapdownStatus::kOk);
  const uint32_t faults = nav.fault_count();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(nav.UpdateIncrements(Eigen::Vector3f(nan, 0, 0), f, 0.01f), StrapdownStatus::kNonFinite);
  EXPECT_EQ(nav.UpdateRates(z, Eigen::Vector3f(0, std::numeric_limits<float>::infinity(), 0), 0.01f),
            StrapdownStatus::kNonFinite);
  EXPECT_EQ(nav.UpdateOmegaAlpha(z, Eigen::Vector3f(nan, 0, 0), f, 0.01f), StrapdownStatus::kNonFinite);
  EXPECT_EQ(nav.UpdateIncrements(z, f, 0.0f), StrapdownStatus::kBadTimeStep);
  EXPECT_EQ(nav.UpdateIncrements(z, f, -0.01f), StrapdownStatus::kBadTimeStep);
  EXPECT_EQ(nav.UpdateIncrements(z, f, 5.0f), StrapdownStatus::kBadTimeStep);
  EXPECT_EQ(nav.UpdateIncrements(z, f, nan), StrapdownStatus::kNonFinite);
  // A step that would fly the height out of range is refused.
  EXPECT_EQ(nav.UpdateIncrements(z, Eigen::Vector3f(0, 0, -1e9f), 0.5f), StrapdownStatus::kOutOfRange);
  EXPECT_EQ(nav.fault_count(), faults + 8);
  EXPECT_FLOAT_EQ(nav.lat_rad(), 0.5f);
  EXPECT_FLOAT_EQ(nav.lon_rad(), 0.1f);
  EXPECT_FLOAT_EQ(nav.alt_m(), 10.0f);
  EXPECT_EQ(nav.vel_ned_mps(), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(nav.q_ned_from_body().coeffs(), Eigen::Quaternionf::Identity().coeffs());
}

}  // namespace
