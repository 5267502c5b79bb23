// HMC5883L driver against the register-level model. Fields are given in gauss and expected in nT
// (1 G = 1e5 nT); gains from datasheet table 9.
#include <gtest/gtest.h>

#include "drivers/hmc5883l/hmc5883l.hpp"
#include "host_sim/models/hmc5883l_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

TEST(Hmc5883lConversion, CountsOrderAndScale) {
  // Bus order X, Z, Y: X = 0x0100 (256), Z = 0xFF00 (-256), Y = 0xF000 (-4096 overflow).
  const std::uint8_t d[6] = {0x01, 0x00, 0xFF, 0x00, 0xF0, 0x00};
  const auto c = Hmc5883lCountsXyz(d);
  EXPECT_EQ(c[0], 256);
  EXPECT_EQ(c[1], -4096);
  EXPECT_EQ(c[2], -256);
  EXPECT_NEAR(Hmc5883lFieldNt(1090, 1), 1.0e5, 1e-2);  // 1090 LSB = 1 G at gain 1
  EXPECT_NEAR(Hmc5883lFieldNt(-230, 7), -1.0e5, 1e-2);
  EXPECT_TRUE(Hmc5883lSelfTestInWindow({452, 452, 421}, 5));  // 1.16 G * 390, 1.08 G * 390
  EXPECT_FALSE(Hmc5883lSelfTestInWindow({100, 452, 421}, 5));
  Hmc5883lParams p;
  EXPECT_EQ(Hmc5883lCra(p), 0x78);  // 8 averages, 75 Hz, normal (table 4 example "0x70" is 15 Hz)
  EXPECT_EQ(Hmc5883lCrb(p), 0x20);
}

struct Rig {
  ModelClock clock;
  Hmc5883lModel model{clock};
  Hmc5883l mag{model, clock};
};

TEST(Hmc5883lDriver, InitSelfTestAndContinuousReads) {
  Rig r;
  r.model.field_gauss = {0.20, -0.05, 0.45};  // a mid-latitude field
  ASSERT_EQ(r.mag.Init(), Status::kOk);
  EXPECT_EQ(r.mag.self_test_gain(), 5);
  EXPECT_EQ(r.model.regs[0], 0x78);
  EXPECT_EQ(r.model.regs[1], 0x20);
  EXPECT_EQ(r.model.regs[2], 0x00);
  int got = 0;
  Hmc5883lSample s;
  for (int k = 0; k < 100 && got < 5; ++k) {
    r.clock.AdvanceUs(5000);
    const Status st = r.mag.Read(s);
    if (st == Status::kBusy) continue;
    ASSERT_EQ(st, Status::kOk);
    ++got;
    // +-2 LSB model noise + 0.5 LSB rounding at 1090 LSB/G (+0.1 LSB float margin).
    EXPECT_NEAR(s.mag_sensor_nt[0], 0.20e5, 2.6e5 / 1090);
    EXPECT_NEAR(s.mag_sensor_nt[1], -0.05e5, 2.6e5 / 1090);
    EXPECT_NEAR(s.mag_sensor_nt[2], 0.45e5, 2.6e5 / 1090);
  }
  EXPECT_EQ(got, 5);
  EXPECT_TRUE(r.model.violations.empty()) << r.model.violations.front();
  EXPECT_EQ(r.mag.CheckHealth(r.clock.NowUs()), SensorState::kOk);
}

TEST(Hmc5883lDriver, OverflowMinus4096IsSaturation) {
  Rig r;
  ASSERT_EQ(r.mag.Init(), Status::kOk);
  r.model.field_gauss = {0.1, 2.5, 0.1};  // Y beyond +-1.3 G at gain 1 -> -4096
  Hmc5883lSample s;
  Status st = Status::kBusy;
  for (int k = 0; k < 100 && st == Status::kBusy; ++k) {
    r.clock.AdvanceUs(5000);
    st = r.mag.Read(s);
  }
  EXPECT_EQ(st, Status::kOutOfRange);
  EXPECT_EQ(s.state, SensorState::kSaturated);
  EXPECT_EQ(s.overflow_mask, 0b010);
  EXPECT_EQ(s.counts[1], -4096);
  EXPECT_EQ(s.mag_sensor_nt[1], 0.0f);
  EXPECT_NEAR(s.mag_sensor_nt[0], 0.1e5, 2.6e5 / 1090);
}

TEST(Hmc5883lDriver, InitFaults) {
  {
    Rig r;
    r.model.fault = Hmc5883lModel::Fault::kNoAnswer;
    EXPECT_EQ(r.mag.Init(), Status::kUnavailable);
    EXPECT_EQ(r.mag.CheckHealth(r.clock.NowUs()), SensorState::kNoAnswer);
  }
  {
    Rig r;
    r.model.fault = Hmc5883lModel::Fault::kWrongId;
    EXPECT_EQ(r.mag.Init(), Status::kIdentityMismatch);
  }
  {
    Rig r;
    r.model.fault = Hmc5883lModel::Fault::kNoBias;  // self-test coil dead: readings stay near the Earth field
    EXPECT_EQ(r.mag.Init(), Status::kSelfTestFailed);
    EXPECT_TRUE(r.model.violations.empty());
  }
  {
    Rig r;
    r.model.fault = Hmc5883lModel::Fault::kNoData;
    EXPECT_EQ(r.mag.Init(), Status::kTimeout);
  }
  {
    Rig r;
    // Strong ambient field: positive bias alone would leave the window (Z: (0.6 + 1.08) * 390 = 655 > 575);
    // the positive/negative difference cancels it.
    r.model.field_gauss = {0.6, -0.6, 0.6};
    EXPECT_EQ(r.mag.Init(), Status::kOk);
    EXPECT_EQ(r.mag.self_test_gain(), 5);
  }
}

TEST(Hmc5883lDriver, SelfTestRetriesAtHigherGainAfterOverflow) {
  // 4.5 G on X (e.g. a magnet nearby): positive bias at gain 5 gives (4.5 + 1.16) * 390 = 2207 > 2047 ->
  // -4096. At gain 6: +bias 1868, -bias 1102, response 383 counts, inside 243..575 scaled by 330/390 =
  // 206..487.
  Rig r;
  r.model.field_gauss = {4.5, 0.0, 0.0};
  EXPECT_EQ(r.mag.Init(), Status::kOk);
  EXPECT_EQ(r.mag.self_test_gain(), 6);
  EXPECT_TRUE(r.model.violations.empty());
}

TEST(Hmc5883lDriver, DataStopsThenTimeoutAndStuck) {
  Rig r;
  ASSERT_EQ(r.mag.Init(), Status::kOk);
  r.model.fault = Hmc5883lModel::Fault::kNoData;
  Hmc5883lSample s;
  Status st = Status::kBusy;
  for (int k = 0; k < 100 && st != Status::kTimeout; ++k) {
    r.clock.AdvanceUs(5000);
    st = r.mag.Read(s);
  }
  EXPECT_EQ(st, Status::kTimeout);
  EXPECT_EQ(r.mag.CheckHealth(r.clock.NowUs()), SensorState::kTimeout);

  Rig r2;
  ASSERT_EQ(r2.mag.Init(), Status::kOk);
  r2.model.fault = Hmc5883lModel::Fault::kStuck;
  for (int k = 0; k < 5000 && s.state != SensorState::kStuck; ++k) {
    r2.clock.AdvanceUs(14000);
    (void)r2.mag.Read(s);
  }
  EXPECT_EQ(s.state, SensorState::kStuck);
}

TEST(Hmc5883lDriver, InvalidParamsRejectedWithoutBusTraffic) {
  ModelClock clock;
  Hmc5883lModel model(clock);
  Hmc5883lParams p;
  p.gain = 9;
  Hmc5883l mag(model, clock, p);
  EXPECT_EQ(mag.Init(), Status::kInvalidArgument);
  EXPECT_EQ(model.regs[0], 0x10);  // power-on CRA untouched
  Hmc5883lSample s;
  EXPECT_EQ(mag.Read(s), Status::kUnavailable);  // not initialised
}

TEST(Hmc5883lModelChecks, RejectsWritesToReadOnlyAndReservedBits) {
  ModelClock clock;
  Hmc5883lModel m(clock);
  const std::uint8_t bad_cra[2] = {0, 0x80};
  const std::uint8_t ro[2] = {9, 0};
  EXPECT_EQ(static_cast<tn::drivers::I2cBus&>(m).WriteRead(0x1E, bad_cra, 2, nullptr, 0), Status::kOk);
  EXPECT_EQ(static_cast<tn::drivers::I2cBus&>(m).WriteRead(0x1E, ro, 2, nullptr, 0), Status::kOk);
  EXPECT_EQ(static_cast<tn::drivers::I2cBus&>(m).WriteRead(0x3C, ro, 2, nullptr, 0),
            Status::kNack);  // 8-bit addr
  ASSERT_EQ(m.violations.size(), 2u);
}

}  // namespace
