// math/ins/front_end.hpp's MagGate in front of the filter's heading update and its yaw recovery, on a
// generated drive with a body-fixed magnet (the forward model of tests/math/ins/ins_test_trajectory.hpp; the
// field test here is the test's own, from the reference field and the true attitude).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "math/ins/front_end.hpp"
#include "math/ins/ins_filter.hpp"
#include "tests/math/ins/ins_test_sim.hpp"

namespace {

using namespace tn::test::ins;
namespace mi = tn::math::ins;

// A magnet on the vehicle, along body y (the field's horizontal part points north, the vehicle heads
// 17 deg): 40 uT at full strength, which fails the strength and dip test (|B| +22 %, dip -15.6 deg).
// It arrives in 0.5 s at t0, stays 10 s and leaves over 6 s: while it leaves, from about 28 uT down, the
// field passes the test again (dip within 8 deg, strength within 15 %) with its heading still 25..60 deg off:
// the disturbance's trailing edge the MagGate's hold is for.
constexpr double kT0 = 40, kRise = 0.5, kPlateau = 10, kFall = 6;
Eigen::Vector3d Magnet(double t) {
  double s = 0;
  if (t >= kT0 && t < kT0 + kRise) {
    s = (t - kT0) / kRise;
  } else if (t >= kT0 + kRise && t < kT0 + kRise + kPlateau) {
    s = 1;
  } else if (t >= kT0 + kRise + kPlateau && t < kT0 + kRise + kPlateau + kFall) {
    s = 1 - (t - kT0 - kRise - kPlateau) / kFall;
  }
  return Eigen::Vector3d(0, 40.0 * s, 0);
}

// The strength/dip test against the reference field (Trajectory::MagNed) with the true attitude: the
// tolerances of InsParams (15 %, 8 deg).
bool FieldOk(const TruthState& s, const Eigen::Vector3d& mag_body_ut) {
  const Eigen::Vector3d ref = Trajectory::MagNed();
  const Eigen::Vector3d m = s.c_nb * mag_body_ut;
  const double dip = std::atan2(m.z(), m.head<2>().norm());
  const double dip_ref = std::atan2(ref.z(), ref.head<2>().norm());
  return std::fabs(m.norm() / ref.norm() - 1) < 0.15 && std::fabs(dip - dip_ref) < 8 * kDeg;
}

struct MagRun {
  uint32_t resets = 0;
  double max_yaw_deg = 0;     // over the run
  double first_reset_s = -1;  // first time kFlagYawReset was seen
  uint32_t field_failed = 0;  // samples the test's field test refused
  uint32_t gate_held = 0;     // MagGate::held()
};

// A car (10 m/s, heading 17 deg: no turns, so that the body-fixed magnet rotates the field the same way
// throughout) with GNSS and a 10 Hz magnetometer whose samples pass through a MagGate
// (the unit's parameters, mag_hold_s as given; hold < 0: no gate at all, every sample offered).
MagRun Drive(double hold_s) {
  SimConfig c;
  c.duration_s = 90;
  c.shape.yaw_rate_amp_radps = 0;
  c.mag = true;
  c.gyro_bias = Eigen::Vector3d(0, 0, 30) * kDeg / 3600;
  c.mag_disturbance_body = Magnet;
  mi::FrontEndParams<double> fe = mi::UnitFrontEndParams<double>();
  fe.mag_hold_s = hold_s;
  mi::MagGate<double> gate(fe);
  uint32_t failed = 0;
  const uint64_t t0_us = 1000000;
  c.mag_accept = [&](double t, const TruthState& s, const Eigen::Vector3d& m) {
    const bool ok = FieldOk(s, m);
    if (!ok) ++failed;
    if (hold_s < 0) return true;
    return gate.Accept(t0_us + static_cast<uint64_t>(std::llround(t * 1e6)), ok);
  };
  mi::InsParams<double> p = MatchedParams<double>(c);
  Sim<double> sim(c, p);
  MagRun r;
  sim.Run([&](const TruthState& s, const mi::InsFilter<double>& f) {
    const Errors e = ErrorsOf(s, f.Output(), sim.trajectory());
    r.max_yaw_deg = std::max(r.max_yaw_deg, e.yaw_deg);
    if (r.first_reset_s < 0 && (f.Output().flags & mi::kFlagYawReset) != 0u) r.first_reset_s = s.t;
  });
  r.resets = sim.filter().stats(mi::kMeasMag).resets;
  r.field_failed = failed;
  r.gate_held = gate.held();
  return r;
}

// GIVEN a magnet that fails the field test for 10 s and whose trailing edge passes it with a heading 20-45
// deg off WHEN the samples go through the MagGate (hold 5 s, the unit's) THEN no yaw reset happens, during
// the disturbance or after it, and the yaw stays within 3 deg of the truth (1.6 measured). Without the hold
// (0 s) or without the gate, the same drive takes the biased heading (the filter's recovery rule: 5
// consistent rejections of a field that passes the filter's own test) and the yaw jumps by more than 15 deg:
// the test exercises the reset path the hold closes.
TEST(FrontEndHeading, NoYawResetFromOrAfterADisturbedField) {
  const MagRun held = Drive(5.0);
  const MagRun no_hold = Drive(0.0);
  const MagRun no_gate = Drive(-1.0);
  std::printf(
      "magnet: hold 5 s: %u resets, yaw max %.2f deg (%u samples failed the test, %u held); hold 0: %u "
      "resets "
      "(first at %.1f s), yaw max %.1f deg; no gate: %u resets, yaw max %.1f deg\n",
      held.resets, held.max_yaw_deg, held.field_failed, held.gate_held, no_hold.resets, no_hold.first_reset_s,
      no_hold.max_yaw_deg, no_gate.resets, no_gate.max_yaw_deg);
  EXPECT_GT(held.field_failed, 50u);             // the plateau: 10 s of 10 Hz samples
  EXPECT_GT(held.gate_held, held.field_failed);  // ... and the hold after it
  EXPECT_EQ(held.resets, 0u);
  EXPECT_LT(held.max_yaw_deg, 3.0);
  EXPECT_GE(no_hold.resets, 1u);
  EXPECT_GT(no_hold.first_reset_s, kT0 + kRise + kPlateau);  // on the trailing edge
  EXPECT_GT(no_hold.max_yaw_deg, 15.0);
  EXPECT_GE(no_gate.resets, 1u);
  EXPECT_GT(no_gate.max_yaw_deg, 15.0);
}

}  // namespace
