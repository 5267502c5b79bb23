// The sensor front end (firmware/app/front_end.hpp): observers see each sample raw, the caller gets it with
// the stored calibration applied; stream selection, the observer table's limits, and an observer that
// detaches itself from inside a call. The calibration below is written by hand and its results worked out by
// hand: calibrated = A (raw - b) (calib/sensor_model.hpp, no temperature terms).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/front_end.hpp"
#include "firmware/app/services.hpp"
#include "tests/support/app_rig.hpp"

namespace {

namespace cal = tn::app::calibration;
using tn::app::ImuRaw;
using tn::app::nav::MagFrame;

class Log final : public tn::app::SensorObserver {
 public:
  std::vector<ImuRaw> imu;
  std::vector<MagFrame> mag;
  int air = 0, nmea = 0;
  bool detach_on_imu = false;
  void OnImu(tn::app::UnitContext& unit, const ImuRaw& raw) override {
    imu.push_back(raw);
    if (detach_on_imu) unit.front_end.Detach(this);
  }
  void OnMag(tn::app::UnitContext&, const MagFrame& raw) override { mag.push_back(raw); }
  void OnAir(tn::app::UnitContext&, const tn::app::nav::AirFrame&) override { ++air; }
  void OnNmea(tn::app::UnitContext&, std::uint64_t, const char*, std::size_t) override { ++nmea; }
};

ImuRaw GyroSample(std::uint64_t t_us) {
  ImuRaw raw;
  raw.t_us = t_us;
  for (int s = 0; s < 4; ++s) raw.accel_sensor_mps2[s][2] = -9.8f + 0.1f * static_cast<float>(s);
  raw.gyro_axis_radps[0] = 0.11f;
  raw.gyro_axis_radps[1] = -0.02f;
  raw.gyro_axis_radps[2] = 0.005f;
  raw.valid = true;
  return raw;
}

TEST(SensorFrontEnd, ObserversSeeRawTheCallerGetsCalibrated) {
  tn::test::AppRig<> r;
  cal::CalibrationSet set;
  // Magnetometer: hard iron b = (4200, -3100, 1500) nT, A with one cross-axis term.
  set.model[cal::kMag].bias = tn::calib::Vec3<float>(4200.0f, -3100.0f, 1500.0f);
  set.model[cal::kMag].matrix << 1.1f, 0.02f, 0.0f, 0.0f, 0.9f, 0.0f, 0.0f, 0.0f, 1.0f;
  // Gyros: zero-rate offsets b = (0.01, -0.02, 0.005) rad/s, A = I.
  set.model[cal::kGyro].bias = tn::calib::Vec3<float>(0.01f, -0.02f, 0.005f);
  set.valid_mask = (1u << cal::kMag) | (1u << cal::kGyro);
  ASSERT_EQ(cal::SaveAndActivate(r.app, set), tn::app::Status::kOk);

  Log log;
  tn::app::SensorFrontEnd& fe = r.app.services().front_end;
  ASSERT_TRUE(fe.Attach(&log, tn::app::kStreamImu | tn::app::kStreamMag));

  MagFrame m;
  m.t_us = 123456;
  m.mag_sensor_nt[0] = 20000.0f;
  m.mag_sensor_nt[1] = -3000.0f;
  m.mag_sensor_nt[2] = 41000.0f;
  const tn::app::MagSample s = fe.Mag(r.app, m);
  // raw - b = (15800, 100, 39500); A (raw - b) = (1.1 * 15800 + 0.02 * 100, 0.9 * 100, 39500).
  EXPECT_EQ(s.t_us, 123456u);
  EXPECT_NEAR(s.mag_body_nt[0], 17382.0f, 0.01f);
  EXPECT_NEAR(s.mag_body_nt[1], 90.0f, 0.01f);
  EXPECT_NEAR(s.mag_body_nt[2], 39500.0f, 0.01f);
  ASSERT_EQ(log.mag.size(), 1u);
  EXPECT_EQ(log.mag[0].t_us, 123456u);
  EXPECT_EQ(log.mag[0].mag_sensor_nt[0], 20000.0f);
  EXPECT_EQ(log.mag[0].mag_sensor_nt[1], -3000.0f);
  EXPECT_EQ(log.mag[0].mag_sensor_nt[2], 41000.0f);

  ImuRaw raw = GyroSample(5000);
  fe.Imu(r.app, raw);
  ASSERT_EQ(log.imu.size(), 1u);
  EXPECT_EQ(log.imu[0].gyro_axis_radps[0], 0.11f);  // the observer's copy: raw
  EXPECT_EQ(log.imu[0].gyro_axis_radps[1], -0.02f);
  EXPECT_NEAR(raw.gyro_axis_radps[0], 0.1f, 1e-6f);  // the caller's: offsets removed
  EXPECT_NEAR(raw.gyro_axis_radps[1], 0.0f, 1e-6f);
  EXPECT_NEAR(raw.gyro_axis_radps[2], 0.0f, 1e-6f);
  EXPECT_EQ(raw.accel_sensor_mps2[1][2], -9.8f + 0.1f);  // no accelerometer model stored: unchanged
  EXPECT_EQ(raw.t_us, 5000u);
}

TEST(SensorFrontEnd, StreamsAndTableLimits) {
  tn::test::AppRig<> r;
  tn::app::SensorFrontEnd& fe = r.app.services().front_end;
  Log a, b, c, d;
  EXPECT_FALSE(fe.Attach(nullptr, tn::app::kStreamAll));
  EXPECT_FALSE(fe.Attach(&a, 0));
  EXPECT_FALSE(fe.Attach(&a, 0xF0));  // no stream bit
  ASSERT_TRUE(fe.Attach(&a, tn::app::kStreamMag));
  EXPECT_FALSE(fe.Attach(&a, tn::app::kStreamImu));  // already attached
  ASSERT_TRUE(fe.Attach(&b, tn::app::kStreamAll));
  ASSERT_TRUE(fe.Attach(&c, tn::app::kStreamImu));
  EXPECT_FALSE(fe.Attach(&d, tn::app::kStreamImu));  // three at once
  EXPECT_EQ(fe.ObserverCount(tn::app::kStreamImu), 2u);
  EXPECT_EQ(fe.ObserverCount(tn::app::kStreamMag), 2u);
  EXPECT_EQ(fe.ObserverCount(tn::app::kStreamNmea), 1u);

  ImuRaw raw = GyroSample(0);
  fe.Imu(r.app, raw);
  MagFrame m;
  static_cast<void>(fe.Mag(r.app, m));
  tn::app::nav::AirFrame air;
  fe.Air(r.app, air);
  fe.Nmea(r.app, 0, "$GPGGA", 6);
  fe.Nmea(r.app, 0, "", 0);  // empty: nobody is called
  EXPECT_EQ(a.imu.size(), 0u);
  EXPECT_EQ(a.mag.size(), 1u);
  EXPECT_EQ(a.air + a.nmea, 0);
  EXPECT_EQ(b.imu.size(), 1u);
  EXPECT_EQ(b.mag.size(), 1u);
  EXPECT_EQ(b.air, 1);
  EXPECT_EQ(b.nmea, 1);
  EXPECT_EQ(c.imu.size(), 1u);
  EXPECT_EQ(c.mag.size(), 0u);

  fe.Detach(&b);
  fe.Detach(&b);  // not attached: no-op
  EXPECT_EQ(fe.ObserverCount(tn::app::kStreamNmea), 0u);
  EXPECT_TRUE(fe.Attach(&d, tn::app::kStreamImu));  // the slot is free again
}

TEST(SensorFrontEnd, ObserverMayDetachItselfInsideACall) {
  tn::test::AppRig<> r;
  tn::app::SensorFrontEnd& fe = r.app.services().front_end;
  Log first, second;
  first.detach_on_imu = true;
  ASSERT_TRUE(fe.Attach(&first, tn::app::kStreamImu));
  ASSERT_TRUE(fe.Attach(&second, tn::app::kStreamImu));
  ImuRaw raw = GyroSample(0);
  fe.Imu(r.app, raw);
  raw = GyroSample(5000);
  fe.Imu(r.app, raw);
  EXPECT_EQ(first.imu.size(), 1u);
  ASSERT_EQ(second.imu.size(), 2u);
  EXPECT_EQ(second.imu[1].t_us, 5000u);
  EXPECT_EQ(fe.ObserverCount(tn::app::kStreamImu), 1u);
}

}  // namespace
