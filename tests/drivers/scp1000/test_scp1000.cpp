// SCP1000 driver against the register-level model. Conversion checks use the datasheet's scale factors
// (pressure LSB 0.25 Pa, temperature LSB 0.05 degC) on hand-made register values.
#include <gtest/gtest.h>

#include "drivers/scp1000/scp1000.hpp"
#include "host_sim/models/scp1000_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

TEST(Scp1000Conversion, RegisterValues) {
  // 101325 Pa * 4 = 405300 = 0x62F34: DATARD8 = 0x06, DATARD16 = 0x2F34.
  EXPECT_FLOAT_EQ(Scp1000PressurePa(0x06, 0x2F34), 101325.0f);
  EXPECT_FLOAT_EQ(Scp1000PressurePa(0xFE, 0x2F34), 101325.0f);  // only bits 2:0 of DATARD8 count
  EXPECT_FLOAT_EQ(Scp1000TemperatureC(430), 21.5f);             // 21.5 * 20
  EXPECT_FLOAT_EQ(Scp1000TemperatureC(0x3FFF), -0.05f);         // 14-bit two's complement -1
  EXPECT_FLOAT_EQ(Scp1000TemperatureC(0x3E70), -20.0f);         // -400
  EXPECT_EQ(Scp1000AddressByte(0x07, false), 0x1C);
  EXPECT_EQ(Scp1000AddressByte(0x03, true), 0x0E);
}

struct Rig {
  ModelClock clock;
  Scp1000Model model{clock};
  Scp1000 baro{model, clock};
};

TEST(Scp1000Driver, StartupThenHighSpeedMeasurements) {
  Rig r;
  r.model.pressure_pa = 84'512.25;
  r.model.temperature_c = 12.35;
  ASSERT_EQ(r.baro.Init(), Status::kOk);
  EXPECT_EQ(r.model.operation, 0x09);
  EXPECT_EQ(r.baro.revid(), 0x03);
  int got = 0;
  for (int k = 0; k < 100 && got < 4; ++k) {
    r.clock.AdvanceUs(20'000);
    Scp1000Sample s;
    const Status st = r.baro.Read(s);
    if (st == Status::kBusy) continue;
    ASSERT_EQ(st, Status::kOk);
    ++got;
    EXPECT_NEAR(s.pressure_pa, 84'512.25, 0.5 + 0.125);  // +-2 counts model noise, 0.25 Pa each
    EXPECT_NEAR(s.temperature_c, 12.35, 0.025 + 1e-4);
    EXPECT_FALSE(s.real_time_error);
  }
  EXPECT_EQ(got, 4);
  EXPECT_TRUE(r.model.violations.empty()) << r.model.violations.front();
}

TEST(Scp1000Driver, InitFaults) {
  struct Case {
    Scp1000Model::Fault fault;
    std::uint8_t revid;
    Status expected;
  } cases[] = {
      {Scp1000Model::Fault::kNoAnswer, 0x03, Status::kUnavailable},
      {Scp1000Model::Fault::kStartupHang, 0x03, Status::kTimeout},
      {Scp1000Model::Fault::kEepromError, 0x03, Status::kSelfTestFailed},
      {Scp1000Model::Fault::kNone, 0x00, Status::kIdentityMismatch},
  };
  for (const Case& c : cases) {
    Rig r;
    r.model.fault = c.fault;
    r.model.revid = c.revid;
    EXPECT_EQ(r.baro.Init(), c.expected) << static_cast<int>(c.fault);
    EXPECT_NE(r.baro.CheckHealth(r.clock.NowUs()), SensorState::kOk);
    EXPECT_TRUE(r.model.violations.empty()) << r.model.violations.front();
  }
}

TEST(Scp1000Driver, RealTimeErrorOutOfRangeTimeoutStuck) {
  Rig r;
  ASSERT_EQ(r.baro.Init(), Status::kOk);
  r.clock.AdvanceUs(250'000);  // two measurements without a read: the second overwrote the first
  Scp1000Sample s;
  ASSERT_EQ(r.baro.Read(s), Status::kOk);
  EXPECT_TRUE(s.real_time_error);

  r.model.pressure_pa = 20'000;  // below the 30 kPa range
  r.clock.AdvanceUs(120'000);
  EXPECT_EQ(r.baro.Read(s), Status::kOutOfRange);
  EXPECT_EQ(s.state, SensorState::kOutOfRange);

  r.model.pressure_pa = 101'000;
  r.model.fault = Scp1000Model::Fault::kNoData;
  Status st = Status::kBusy;
  for (int k = 0; k < 100 && st == Status::kBusy; ++k) {
    r.clock.AdvanceUs(100'000);
    st = r.baro.Read(s);
  }
  EXPECT_EQ(st, Status::kTimeout);

  Rig r2;
  ASSERT_EQ(r2.baro.Init(), Status::kOk);
  r2.model.fault = Scp1000Model::Fault::kStuck;
  for (int k = 0; k < 200 && s.state != SensorState::kStuck; ++k) {
    r2.clock.AdvanceUs(120'000);
    (void)r2.baro.Read(s);
  }
  EXPECT_EQ(s.state, SensorState::kStuck);
}

TEST(Scp1000Driver, InvalidModeRejected) {
  ModelClock clock;
  Scp1000Model model(clock);
  Scp1000Params p;
  p.mode = 0x0C;  // triggered low-power mode is not supported by this driver
  Scp1000 baro(model, clock, p);
  EXPECT_EQ(baro.Init(), Status::kInvalidArgument);
  EXPECT_EQ(model.operation, 0);
  Scp1000Sample s;
  EXPECT_EQ(baro.Read(s), Status::kUnavailable);
}

TEST(Scp1000ModelChecks, FlagsBadFrames) {
  ModelClock clock;
  Scp1000Model m(clock);
  SpiDevice& spi = m;
  clock.AdvanceUs(100'000);
  std::uint8_t rx[3];
  const std::uint8_t short16[2] = {0x20 << 2, 0};  // DATARD16 with an 8-bit frame
  (void)spi.Transfer(short16, rx, 2);
  const std::uint8_t ro[2] = {(0x07 << 2) | 2, 0};  // write STATUS
  (void)spi.Transfer(ro, rx, 2);
  const std::uint8_t hs[2] = {(0x03 << 2) | 2, 0x09};
  const std::uint8_t hr[2] = {(0x03 << 2) | 2, 0x0A};  // mode change without stop
  (void)spi.Transfer(hs, rx, 2);
  (void)spi.Transfer(hr, rx, 2);
  ASSERT_EQ(m.violations.size(), 3u);
}

}  // namespace
