// math/ins magnetometer fusion (ins_mag_fusion_impl.hpp): the heading update corrects the heading only.
// The field and the IMU increments are the forward model of a unit at rest with a known attitude (closed
// form: the NED field rotated into the body, gravity and the Earth rate in the body frame), so the expected
// heading is the true one and the expected tilt the one the filter started from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "math/ins/ins_filter.hpp"
#include "math/rotation.hpp"
#include "math/units.hpp"

namespace {

namespace mi = tn::math::ins;
using tn::math::kRadPerDeg;

// The field at the shared ArduCopter flight's site (Canberra, IGRF-14 on 2015-11-15: docs/flight_logs.md):
// 58,169 nT, dip -65.96 deg, declination 12.39 deg, as north / east / down components.
Eigen::Vector3d FieldNed_nt() {
  const double f = 58169.0, dip = -65.96 * kRadPerDeg, decl = 12.39 * kRadPerDeg;
  const double h = f * std::cos(dip);
  return {h * std::cos(decl), h * std::sin(decl), f * std::sin(dip)};
}

Eigen::Matrix3d NedFromBody(double roll_deg, double pitch_deg, double yaw_deg) {
  return (Eigen::AngleAxisd(yaw_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kRadPerDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kRadPerDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

struct Result {
  double roll0_deg, pitch0_deg, yaw0_deg;  // the estimate after Initialize
  double roll_deg, pitch_deg, yaw_deg;     // after 2 s of magnetometer updates
  uint32_t used;
};

// A unit at rest at the true attitude (roll, pitch, yaw_true); the filter starts with the right tilt and the
// heading yaw_true - 10 deg, the declination given; 2 s of 100 Hz IMU and 10 Hz magnetometer samples.
Result FlyAtRest(double roll_deg, double pitch_deg, double yaw_true_deg, double tilt_yaw_corr) {
  mi::InsParams<double> p;
  p.mag_declination_rad = 12.39 * kRadPerDeg;
  p.init_yaw_std_rad = 10.0 * kRadPerDeg;
  // The gyro biases known (the forward model has none): a heading update that corrects a body gyro bias is
  // right, but on a tilted unit the corrected bias then turns the tilt through the integration, which would
  // hide what this test looks at, the update's own gain on roll and pitch.
  p.init_gyro_bias_std_radps = 1e-7;
  p.gyro_bias_std_radps = 1e-9;
  mi::InsFilter<double> f(p);
  const double lat = -35.36237 * kRadPerDeg, lon = 149.16585 * kRadPerDeg, h = 590.0;
  const Eigen::Matrix3d c_true = NedFromBody(roll_deg, pitch_deg, yaw_true_deg);
  const Eigen::Quaterniond q0(NedFromBody(roll_deg, pitch_deg, yaw_true_deg - 10.0));
  const uint64_t t0_us = 1000000;
  EXPECT_EQ(f.Initialize(t0_us, {lat, lon, h}, Eigen::Vector3d::Zero(), q0), mi::InsStatus::kOk);
  if (tilt_yaw_corr != 0.0) {
    // A tilt estimate correlated with the heading (as after an in-motion alignment or a turn): the update's
    // gain would carry a heading innovation into roll and pitch through these entries.
    auto& pm = const_cast<mi::StateMat<double, mi::kNumStates>&>(f.covariance());
    for (int a = 0; a < 2; ++a) {
      pm(mi::kAtt + a, mi::kAtt + 2) = pm(mi::kAtt + 2, mi::kAtt + a) =
          tilt_yaw_corr * std::sqrt(pm(mi::kAtt + a, mi::kAtt + a) * pm(mi::kAtt + 2, mi::kAtt + 2));
    }
  }
  const mi::InsOutput<double> o0 = f.Output();
  // At rest: the specific force is the reaction to gravity (normal gravity near 9.797 m/s^2 at 35.4 deg S and
  // 590 m; an error in it only moves the velocity here, no measurement reaches the tilt) and the gyros see
  // the Earth rate.
  const double we = 7.292115e-5, dt = 0.01;
  const Eigen::Vector3d f_ned(0.0, 0.0, -9.7966), w_ned(we * std::cos(lat), 0.0, -we * std::sin(lat));
  const Eigen::Vector3d m_body = c_true.transpose() * FieldNed_nt();
  for (int k = 1; k <= 200; ++k) {
    const uint64_t t_us = t0_us + static_cast<uint64_t>(k) * 10000u;
    mi::ImuSample<double> s;
    s.t_us = t_us;
    s.dt_s = dt;
    s.dtheta_body_rad = c_true.transpose() * w_ned * dt;
    s.dv_body_mps = c_true.transpose() * f_ned * dt;
    EXPECT_EQ(f.AddImu(s), mi::InsStatus::kOk);
    if (k % 10 == 0) {
      mi::MagSample<double> m;
      m.t_us = t_us;
      m.mag_body_nt = m_body;
      EXPECT_EQ(f.AddMag(m), mi::InsStatus::kOk);
    }
  }
  const mi::InsOutput<double> o = f.Output();
  auto deg = [](double r) { return r / kRadPerDeg; };
  return {deg(o0.euler.roll_rad), deg(o0.euler.pitch_rad), deg(o0.euler.yaw_rad),     deg(o.euler.roll_rad),
          deg(o.euler.pitch_rad), deg(o.euler.yaw_rad),    f.stats(mi::kMeasMag).used};
}

// GIVEN a unit at rest, tilted (roll 10, pitch 20 deg, or pitch -25 and roll -15), its heading estimate 10
// deg off, with and without a tilt/heading correlation in the covariance WHEN 2 s of magnetometer samples are
// fused THEN the heading reaches the true one (the forward model's yaw) and roll and pitch do not move: the
// magnetometer corrects the heading only (tilt-compensated with the estimated attitude, no gain on the tilt).
TEST(InsMagFusion, HeadingCorrectedTiltUntouched) {
  const struct {
    double roll_deg, pitch_deg, yaw_deg, corr;
  } cases[] = {{10.0, 20.0, 40.0, 0.0}, {10.0, 20.0, 40.0, 0.5}, {-15.0, -25.0, -120.0, -0.5}};
  for (const auto& c : cases) {
    const Result r = FlyAtRest(c.roll_deg, c.pitch_deg, c.yaw_deg, c.corr);
    SCOPED_TRACE(testing::Message() << "roll " << c.roll_deg << " pitch " << c.pitch_deg << " corr "
                                    << c.corr);
    EXPECT_NEAR(r.yaw0_deg, c.yaw_deg - 10.0, 1e-9);
    EXPECT_EQ(r.used, 20u);
    EXPECT_NEAR(std::remainder(r.yaw_deg - c.yaw_deg, 360.0), 0.0, 0.3);
    // Without an update on them the tilt moves only by the Earth-rate and transport-rate residue of the
    // integration (micro-degrees over 2 s).
    EXPECT_NEAR(r.roll_deg, c.roll_deg, 1e-3);
    EXPECT_NEAR(r.pitch_deg, c.pitch_deg, 1e-3);
  }
}

}  // namespace
