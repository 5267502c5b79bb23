// Independent forward model for the estimator tests: a closed-form vehicle trajectory on the WGS84 Earth
// (speed, heading, climb, roll and pitch as sine functions of time), turned into what an ideal integrating
// IMU would output by the inverse of the navigation equations,
//   f_ned = dv/dt + (2 w_ie + w_en) x v - g      (g: GeographicLib::NormalGravity, not math/gravity)
//   w_ib_body = C_bn (w_ie + w_en) + E(euler) d(euler)/dt,
// integrated over each IMU interval by composite Simpson quadrature (8 panels); latitude, longitude and
// height are integrated by RK4 at 1 ms from the closed-form velocity with GeographicLib's radii of curvature.
// Nothing here calls math/strapdown or math/ins. Sensor errors (biases, ramps, white noise) and GNSS noise
// are added by the tests.
#pragma once

#include <Eigen/Core>
#include <GeographicLib/Constants.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <random>

namespace tn::test::ins {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct TrajectoryShape {
  double speed0_mps = 10, speed_amp_mps = 3, speed_period_s = 45;
  double yaw0_rad = 0.3, yaw_rate_amp_radps = 0.15, yaw_period_s = 60;
  double climb_amp_mps = 0.5, climb_period_s = 50;
  double roll_amp_rad = 0.05, roll_period_s = 20;
  double pitch_amp_rad = 0.02, pitch_period_s = 30;
  double lat0_rad = 45.0 * kDeg, lon0_rad = 7.0 * kDeg, h0_m = 300;
  bool still = false;  // a unit standing still (all motion terms zero), yaw0 kept
};

struct TruthState {
  double t = 0;
  double lat = 0, lon = 0, h = 0;
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();  // roll, pitch, yaw (rad)
  Eigen::Matrix3d c_nb = Eigen::Matrix3d::Identity();
};

class Trajectory {
 public:
  explicit Trajectory(const TrajectoryShape& s) : s_(s), grav_(GeographicLib::NormalGravity::WGS84()) {
    lat_ = s.lat0_rad;
    lon_ = s.lon0_rad;
    h_ = s.h0_m;
  }

  // Closed-form kinematics at time t: velocity, its derivative, Euler angles and their rates.
  void Kinematics(double t, Eigen::Vector3d* v, Eigen::Vector3d* vdot, Eigen::Vector3d* eul,
                  Eigen::Vector3d* euldot) const {
    const double w = 2 * kPi;
    if (s_.still) {
      v->setZero();
      vdot->setZero();
      *eul = Eigen::Vector3d(0.01, -0.02, s_.yaw0_rad);
      euldot->setZero();
      return;
    }
    const double u = s_.speed0_mps + s_.speed_amp_mps * std::sin(w * t / s_.speed_period_s);
    const double ud = s_.speed_amp_mps * w / s_.speed_period_s * std::cos(w * t / s_.speed_period_s);
    const double a = w / s_.yaw_period_s;
    const double psi = s_.yaw0_rad + s_.yaw_rate_amp_radps / a * (1 - std::cos(a * t));
    const double psid = s_.yaw_rate_amp_radps * std::sin(a * t);
    const double b = w / s_.climb_period_s;
    const double vd = -s_.climb_amp_mps * std::sin(b * t);
    const double vdd = -s_.climb_amp_mps * b * std::cos(b * t);
    *v = Eigen::Vector3d(u * std::cos(psi), u * std::sin(psi), vd);
    *vdot = Eigen::Vector3d(ud * std::cos(psi) - u * std::sin(psi) * psid,
                            ud * std::sin(psi) + u * std::cos(psi) * psid, vdd);
    const double cr = w / s_.roll_period_s, cp = w / s_.pitch_period_s;
    *eul = Eigen::Vector3d(s_.roll_amp_rad * std::sin(cr * t), s_.pitch_amp_rad * std::sin(cp * t), psi);
    *euldot = Eigen::Vector3d(s_.roll_amp_rad * cr * std::cos(cr * t),
                              s_.pitch_amp_rad * cp * std::cos(cp * t), psid);
  }

  static Eigen::Matrix3d Dcm(const Eigen::Vector3d& e) {
    return (Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }

  void Radii(double lat, double h, double* rm, double* rn) const {
    const double a = GeographicLib::Constants::WGS84_a(), f = GeographicLib::Constants::WGS84_f();
    const double e2 = f * (2 - f), s = std::sin(lat), w2 = 1 - e2 * s * s;
    *rn = a / std::sqrt(w2) + h;
    *rm = a * (1 - e2) / (w2 * std::sqrt(w2)) + h;
  }

  // Ideal specific force and angular rate (body FRD) at time t and position (lat, h).
  void Sensors(double t, double lat, double h, Eigen::Vector3d* f_b, Eigen::Vector3d* w_b) const {
    Eigen::Vector3d v, vdot, e, ed;
    Kinematics(t, &v, &vdot, &e, &ed);
    double rm, rn;
    Radii(lat, h, &rm, &rn);
    const double we = 7.292115e-5;
    const Eigen::Vector3d w_ie(we * std::cos(lat), 0, -we * std::sin(lat));
    const Eigen::Vector3d w_en(v.y() / rn, -v.x() / rm, -v.y() * std::tan(lat) / rn);
    double gy, gz;
    grav_.Gravity(lat / kDeg, h, gy, gz);
    const Eigen::Vector3d g(gy, 0, -gz);
    const Eigen::Matrix3d c = Dcm(e);
    *f_b = c.transpose() * (vdot + (2 * w_ie + w_en).cross(v) - g);
    const double sr = std::sin(e.x()), cr = std::cos(e.x()), sp = std::sin(e.y()), cp = std::cos(e.y());
    const Eigen::Vector3d w_nb(ed.x() - ed.z() * sp, ed.y() * cr + ed.z() * sr * cp,
                               -ed.y() * sr + ed.z() * cr * cp);
    *w_b = c.transpose() * (w_ie + w_en) + w_nb;
  }

  // Advances the truth from t_ to t_ + dt and returns the ideal IMU increments over that interval.
  void Step(double dt, Eigen::Vector3d* dtheta, Eigen::Vector3d* dv) {
    dtheta->setZero();
    dv->setZero();
    const int panels = 8;
    const double hs = dt / panels;
    for (int k = 0; k <= panels; ++k) {
      const double tk = t_ + k * hs;
      const double wgt = (k == 0 || k == panels) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      Eigen::Vector3d f, w;
      Sensors(tk, lat_, h_, &f, &w);  // position changes ~mm over 5 ms: negligible in the rates
      *dtheta += wgt * w;
      *dv += wgt * f;
    }
    *dtheta *= hs / 3;
    *dv *= hs / 3;
    // Position by RK4 at <= 1 ms.
    const int sub = std::max(1, static_cast<int>(std::ceil(dt / 1e-3)));
    const double hh = dt / sub;
    for (int k = 0; k < sub; ++k) {
      const double tk = t_ + k * hh;
      auto deriv = [&](double t, double lat, double h, double* dl, double* dlo, double* dh) {
        Eigen::Vector3d v, vd, e, ed;
        Kinematics(t, &v, &vd, &e, &ed);
        double rm, rn;
        Radii(lat, h, &rm, &rn);
        *dl = v.x() / rm;
        *dlo = v.y() / (rn * std::cos(lat));
        *dh = -v.z();
      };
      double k1[3], k2[3], k3[3], k4[3];
      deriv(tk, lat_, h_, &k1[0], &k1[1], &k1[2]);
      deriv(tk + hh / 2, lat_ + hh / 2 * k1[0], h_ + hh / 2 * k1[2], &k2[0], &k2[1], &k2[2]);
      deriv(tk + hh / 2, lat_ + hh / 2 * k2[0], h_ + hh / 2 * k2[2], &k3[0], &k3[1], &k3[2]);
      deriv(tk + hh, lat_ + hh * k3[0], h_ + hh * k3[2], &k4[0], &k4[1], &k4[2]);
      lat_ += hh / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
      lon_ += hh / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
      h_ += hh / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
    }
    t_ += dt;
  }

  TruthState Truth() const {
    TruthState s;
    s.t = t_;
    s.lat = lat_;
    s.lon = lon_;
    s.h = h_;
    Eigen::Vector3d vd, ed;
    Kinematics(t_, &s.v_ned, &vd, &s.euler, &ed);
    s.c_nb = Dcm(s.euler);
    return s;
  }

  // NED offset (m) of point b from the truth (flat Earth at the truth; fine for metres-level errors).
  Eigen::Vector3d NedError(double lat, double lon, double h) const {
    double rm, rn;
    Radii(lat_, h_, &rm, &rn);
    return Eigen::Vector3d((lat - lat_) * rm, (lon - lon_) * rn * std::cos(lat_), -(h - h_));
  }

  double t() const { return t_; }

  // The Earth's magnetic field at the test site, NED, uT (declination 0 in the tests' convention).
  static Eigen::Vector3d MagNed() { return Eigen::Vector3d(22.0, 0.0, 42.0); }

 private:
  TrajectoryShape s_;
  const GeographicLib::NormalGravity& grav_;
  double t_ = 0, lat_ = 0, lon_ = 0, h_ = 0;
};

}  // namespace tn::test::ins
