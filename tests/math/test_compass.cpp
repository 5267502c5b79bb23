// Compass and inclinometer against an independent forward model written here: a known NED field and gravity
// are rotated into the body frame with a DCM built from yaw, pitch and roll by elementary rotations
// (aerospace 3-2-1, C_ned_from_body = Rz(yaw) Ry(pitch) Rx(roll)); the compass must recover the heading the
// test chose.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "math/compass.hpp"
#include "math/magnetic_model.hpp"

namespace {

using tn::math::AttitudeSource;
using tn::math::CompassInput;
using tn::math::CompassReference;
using tn::math::ComputeCompass;
namespace flag = tn::math::compass_flag;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.80665;

using M3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

M3 Rx(double a) {
  M3 r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
M3 Ry(double a) {
  M3 r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
M3 Rz(double a) {
  M3 r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
M3 CNedFromBody(double yaw, double pitch, double roll) { return Rz(yaw) * Ry(pitch) * Rx(roll); }

// NED field from declination, inclination and total intensity.
V3 FieldNed(double decl, double incl, double f) {
  return V3(f * std::cos(incl) * std::cos(decl), f * std::cos(incl) * std::sin(decl), f * std::sin(incl));
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

struct Scenario {
  double decl_deg, incl_deg, f_nt;
};

// Fields with the declination in all four quadrants and both signs of dip (north and south hemispheres, near
// the magnetic equator, high latitudes with large declination).
const std::vector<Scenario> kFields = {
    {8.0, 65.0, 51000},    {-12.0, 70.0, 50000}, {12.8, -64.5, 57000},  {-25.0, -65.0, 26000},
    {0.0, 0.0, 33000},     {95.0, 82.0, 57000},  {-100.0, 84.0, 56000}, {175.0, -75.0, 60000},
    {-170.0, 80.0, 57500}, {2.0, -8.0, 30000},
};

TEST(Compass, EveryQuadrantEveryAxisSignManyTilts) {
  int cases = 0;
  for (const Scenario& s : kFields) {
    const V3 b_ned = FieldNed(s.decl_deg * kDeg, s.incl_deg * kDeg, s.f_nt);
    const CompassReference<double> ref{s.decl_deg * kDeg, s.incl_deg * kDeg, s.f_nt,
                                       s.f_nt * std::cos(s.incl_deg * kDeg)};
    for (double yaw_deg = 0; yaw_deg < 360; yaw_deg += 15) {  // 0, 90, 180, 270 exactly included
      for (double pitch_deg : {-84.0, -60.0, -30.0, -5.0, 0.0, 5.0, 30.0, 60.0, 84.0}) {
        for (double roll_deg : {-179.0, -135.0, -90.0, -45.0, -10.0, 0.0, 10.0, 45.0, 90.0, 135.0, 180.0}) {
          const M3 c = CNedFromBody(yaw_deg * kDeg, pitch_deg * kDeg, roll_deg * kDeg);
          CompassInput<double> in;
          in.mag_body_nt = c.transpose() * b_ned;
          in.specific_force_body_mps2 = c.transpose() * V3(0, 0, -kG);
          const auto r = ComputeCompass(in, ref);
          ASSERT_TRUE(r.ok());
          SCOPED_TRACE(::testing::Message() << "D " << s.decl_deg << " I " << s.incl_deg << " yaw " << yaw_deg
                                            << " pitch " << pitch_deg << " roll " << roll_deg);
          EXPECT_EQ(r->source, AttitudeSource::kGravity);
          EXPECT_NEAR(AngleDiff(r->roll_rad, roll_deg * kDeg), 0.0, 1e-9);
          EXPECT_NEAR(r->pitch_rad, pitch_deg * kDeg, 1e-9);
          EXPECT_NEAR(AngleDiff(r->true_heading_rad, yaw_deg * kDeg), 0.0, 1e-9);
          EXPECT_NEAR(AngleDiff(r->magnetic_heading_rad, (yaw_deg - s.decl_deg) * kDeg), 0.0, 1e-9);
          EXPECT_GE(r->true_heading_rad, 0.0);
          EXPECT_LT(r->true_heading_rad, 2 * kPi);
          EXPECT_NEAR(r->measured_dip_rad, s.incl_deg * kDeg, 1e-9);
          EXPECT_NEAR(r->measured_field_nt, s.f_nt, 1e-6);
          EXPECT_TRUE(r->heading_reliable) << r->flags;
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 10 * 24 * 9 * 11);
}

TEST(Compass, FloatInstantiationMatches) {
  for (const Scenario& s : kFields) {
    const V3 b_ned = FieldNed(s.decl_deg * kDeg, s.incl_deg * kDeg, s.f_nt);
    const CompassReference<float> ref{float(s.decl_deg * kDeg), float(s.incl_deg * kDeg), float(s.f_nt),
                                      float(s.f_nt * std::cos(s.incl_deg * kDeg))};
    for (double yaw_deg = 0; yaw_deg < 360; yaw_deg += 45) {
      for (double pitch_deg : {-70.0, -20.0, 0.0, 20.0, 70.0}) {
        for (double roll_deg : {-150.0, -60.0, 0.0, 60.0, 150.0}) {
          const M3 c = CNedFromBody(yaw_deg * kDeg, pitch_deg * kDeg, roll_deg * kDeg);
          CompassInput<float> in;
          in.mag_body_nt = (c.transpose() * b_ned).cast<float>();
          in.specific_force_body_mps2 = (c.transpose() * V3(0, 0, -kG)).cast<float>();
          const auto r = ComputeCompass(in, ref);
          ASSERT_TRUE(r.ok());
          EXPECT_NEAR(AngleDiff(r->true_heading_rad, yaw_deg * kDeg), 0.0, 1e-4)
              << yaw_deg << " " << pitch_deg << " " << roll_deg;
        }
      }
    }
  }
}

TEST(Compass, InclinometerUpsideDownAndSideways) {
  for (double pitch_deg = -89; pitch_deg <= 89; pitch_deg += 8.9) {
    for (double roll_deg = -180; roll_deg < 180; roll_deg += 7.5) {
      const M3 c = CNedFromBody(1.0, pitch_deg * kDeg, roll_deg * kDeg);
      const auto rp = tn::math::RollPitchFromGravity<double>(c.transpose() * V3(0, 0, -kG));
      EXPECT_NEAR(AngleDiff(rp.roll_rad, roll_deg * kDeg), 0.0, 1e-9) << pitch_deg << " " << roll_deg;
      EXPECT_NEAR(rp.pitch_rad, pitch_deg * kDeg, 1e-9);
      const auto rq = tn::math::RollPitchFromQuaternion(Eigen::Quaterniond(c));
      EXPECT_NEAR(AngleDiff(rq.roll_rad, roll_deg * kDeg), 0.0, 1e-9);
      EXPECT_NEAR(rq.pitch_rad, pitch_deg * kDeg, 1e-9);
    }
  }
}

TEST(Compass, MovingUsesInsAttitudeNotTheAcceleratedGravityVector) {
  // GIVEN a turning, accelerating vehicle: specific force = C^T (a - g) with a = 3 m/s^2 sideways.
  const Scenario s{-7.0, 66.0, 49000};
  const V3 b_ned = FieldNed(s.decl_deg * kDeg, s.incl_deg * kDeg, s.f_nt);
  const CompassReference<double> ref{s.decl_deg * kDeg, s.incl_deg * kDeg, s.f_nt,
                                     s.f_nt * std::cos(66 * kDeg)};
  const double yaw = 237 * kDeg, pitch = 8 * kDeg, roll = 25 * kDeg;
  const M3 c = CNedFromBody(yaw, pitch, roll);
  CompassInput<double> in;
  in.mag_body_nt = c.transpose() * b_ned;
  in.specific_force_body_mps2 = c.transpose() * (V3(-1.5, 2.6, 0.0) - V3(0, 0, kG));
  in.moving = true;
  in.ins_attitude_valid = true;
  in.q_ned_from_body = Eigen::Quaterniond(c);
  // WHEN the INS attitude is available THEN it is used and the heading is right.
  const auto r = ComputeCompass(in, ref);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->source, AttitudeSource::kIns);
  EXPECT_NEAR(AngleDiff(r->true_heading_rad, yaw), 0.0, 1e-9);
  EXPECT_NEAR(r->roll_rad, roll, 1e-9);
  EXPECT_TRUE(r->heading_reliable);
  // WHEN it is not, gravity is used, the heading is wrong by degrees and is flagged.
  in.ins_attitude_valid = false;
  const auto g = ComputeCompass(in, ref);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->source, AttitudeSource::kGravityWhileAccelerated);
  EXPECT_GT(std::fabs(AngleDiff(g->true_heading_rad, yaw)), 1 * kDeg);
  EXPECT_NE(g->flags & flag::kAttitudeUnreliable, 0u);
  EXPECT_FALSE(g->heading_reliable);
  // |f| far from g but moving=false: still detected as accelerated.
  in.moving = false;
  in.ins_attitude_valid = true;
  const auto a = ComputeCompass(in, ref);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->source, AttitudeSource::kIns);
}

class Interference : public ::testing::Test {
 protected:
  void SetUp() override {
    c_ = CNedFromBody(130 * kDeg, -12 * kDeg, 33 * kDeg);
    b_ned_ = FieldNed(4 * kDeg, 62 * kDeg, 48000);
    ref_ = {4 * kDeg, 62 * kDeg, 48000, 48000 * std::cos(62 * kDeg)};
    in_.specific_force_body_mps2 = c_.transpose() * V3(0, 0, -kG);
  }
  tn::Result<tn::math::CompassOutput<double>, tn::math::CompassError> Measure(const V3& field_ned) {
    in_.mag_body_nt = c_.transpose() * field_ned;
    return ComputeCompass(in_, ref_);
  }
  M3 c_;
  V3 b_ned_;
  CompassReference<double> ref_;
  CompassInput<double> in_;
};

TEST_F(Interference, CleanFieldWithinThresholdsRaisesNothing) {
  const auto r = Measure(FieldNed(4 * kDeg, 64 * kDeg, 48000 * 1.08));  // +8 %, +2 deg dip
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, 0u);
  EXPECT_TRUE(r->heading_reliable);
}

TEST_F(Interference, StrongerFieldRaisesFieldStrengthFlagOnly) {
  const auto r = Measure(b_ned_ * 1.25);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, flag::kFieldStrengthMismatch);
  EXPECT_FALSE(r->heading_reliable);
  const auto w = Measure(b_ned_ * 0.8);
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->flags, flag::kFieldStrengthMismatch);
}

TEST_F(Interference, TiltedFieldRaisesDipFlagOnly) {
  const auto r = Measure(FieldNed(4 * kDeg, 72 * kDeg, 48000));  // same |B|, dip 10 deg steeper
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, flag::kDipMismatch);
  EXPECT_FALSE(r->heading_reliable);
  EXPECT_NEAR(r->measured_dip_rad, 72 * kDeg, 1e-9);
}

TEST_F(Interference, NearbyIronRaisesBothFlags) {
  // A body-fixed disturbance (hard iron: a steel part close to the sensor), 30000 nT.
  in_.mag_body_nt = c_.transpose() * b_ned_ + V3(18000, -20000, 12000);
  const auto r = ComputeCompass(in_, ref_);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->flags & flag::kFieldStrengthMismatch, 0u);
  EXPECT_NE(r->flags & flag::kDipMismatch, 0u);
  EXPECT_FALSE(r->heading_reliable);
}

TEST_F(Interference, ThresholdsComeFromParams) {
  tn::math::CompassParams<double> p;
  p.field_tolerance_fraction = 0.3;
  in_.mag_body_nt = c_.transpose() * (b_ned_ * 1.25);
  const auto r = ComputeCompass(in_, ref_, p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, 0u);
}

TEST_F(Interference, ModelFieldFromWmmFeedsTheReference) {
  // Boulder, CO, 2026.0: with the model's own field as the measurement nothing is flagged and true heading is
  // the yaw the test chose.
  const auto e = tn::math::EvaluateMagneticModel<double>(tn::math::MagneticModelId::kWmm2025, 40.015 * kDeg,
                                                         -105.27 * kDeg, 1655.0, 2026.0);
  ASSERT_TRUE(e.ok());
  const auto ref = tn::math::CompassReferenceFromModel(*e);
  in_.mag_body_nt = c_.transpose() * V3(e->x_nt, e->y_nt, e->z_nt);
  const auto r = ComputeCompass(in_, ref);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, 0u);
  EXPECT_NEAR(AngleDiff(r->true_heading_rad, 130 * kDeg), 0.0, 1e-9);
}

TEST(CompassLimits, NearGimbalLockAndBlackoutAreFlagged) {
  const V3 b_ned = FieldNed(3 * kDeg, 60 * kDeg, 50000);
  const CompassReference<double> ref{3 * kDeg, 60 * kDeg, 50000, 25000};
  const M3 c = CNedFromBody(0.4, 88 * kDeg, 0.2);
  CompassInput<double> in;
  in.mag_body_nt = c.transpose() * b_ned;
  in.specific_force_body_mps2 = c.transpose() * V3(0, 0, -kG);
  const auto r = ComputeCompass(in, ref);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->flags, flag::kTiltTooLarge);
  const CompassReference<double> weak{3 * kDeg, 88 * kDeg, 50000, 1500};
  in.specific_force_body_mps2 = V3(0, 0, -kG);
  in.mag_body_nt = FieldNed(3 * kDeg, 88.28 * kDeg, 50000);
  const auto w = ComputeCompass(in, weak);
  ASSERT_TRUE(w.ok());
  EXPECT_NE(w->flags & flag::kWeakHorizontalField, 0u);
  EXPECT_FALSE(w->heading_reliable);
}

TEST(CompassLimits, BadInputIsRejected) {
  const CompassReference<double> ref{0.1, 1.0, 50000, 27000};
  CompassInput<double> in;
  in.specific_force_body_mps2 = V3(0, 0, -kG);
  in.mag_body_nt = V3(27000, 0, 42000);
  ASSERT_TRUE(ComputeCompass(in, ref).ok());
  CompassInput<double> bad = in;
  bad.mag_body_nt.x() = std::nan("");
  EXPECT_EQ(ComputeCompass(bad, ref).error(), tn::math::CompassError::kNonFiniteInput);
  bad = in;
  bad.specific_force_body_mps2.z() = INFINITY;
  EXPECT_EQ(ComputeCompass(bad, ref).error(), tn::math::CompassError::kNonFiniteInput);
  bad = in;
  bad.mag_body_nt.setZero();
  EXPECT_EQ(ComputeCompass(bad, ref).error(), tn::math::CompassError::kNoMagneticField);
  bad = in;
  bad.specific_force_body_mps2.setZero();  // free fall, no INS
  EXPECT_EQ(ComputeCompass(bad, ref).error(), tn::math::CompassError::kNoGravity);
  bad.ins_attitude_valid = true;  // free fall with an INS attitude is fine
  EXPECT_TRUE(ComputeCompass(bad, ref).ok());
  bad = in;
  bad.ins_attitude_valid = true;
  bad.q_ned_from_body.w() = std::nan("");
  EXPECT_EQ(ComputeCompass(bad, ref).error(), tn::math::CompassError::kNonFiniteInput);
  CompassReference<double> bad_ref = ref;
  bad_ref.f_nt = 0;
  EXPECT_EQ(ComputeCompass(in, bad_ref).error(), tn::math::CompassError::kInvalidReference);
  bad_ref = ref;
  bad_ref.decl_rad = std::nan("");
  EXPECT_EQ(ComputeCompass(in, bad_ref).error(), tn::math::CompassError::kNonFiniteInput);
}

}  // namespace
