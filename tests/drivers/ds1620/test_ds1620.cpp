// DS1620 driver against the pin-level model. Register encodings from the datasheet's temperature/data table
// (+125 = 0FAh, +25 = 032h, +0.5 = 001h, -0.5 = 1FFh, -25 = 1CEh, -55 = 192h).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/ds1620/ds1620.hpp"
#include "host_sim/models/ds1620_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

TEST(Ds1620Conversion, DatasheetTable) {
  const struct {
    float c;
    std::uint16_t reg;
  } table[] = {{125.0f, 0x0FA}, {25.0f, 0x032},  {0.5f, 0x001},  {0.0f, 0x000},
               {-0.5f, 0x1FF},  {-25.0f, 0x1CE}, {-55.0f, 0x192}};
  for (const auto& e : table) {
    EXPECT_EQ(Ds1620RegisterToC(e.reg), e.c);
    std::uint16_t r = 0;
    ASSERT_EQ(Ds1620CToRegister(e.c, r), Status::kOk);
    EXPECT_EQ(r, e.reg);
  }
  std::uint16_t r;
  EXPECT_EQ(Ds1620CToRegister(130.0f, r), Status::kOutOfRange);
  EXPECT_EQ(Ds1620CToRegister(std::nanf(""), r), Status::kOutOfRange);
  // High resolution: 25.0 read, COUNT_PER_C 100, COUNT_REMAIN 60 -> 25 - 0.25 + 0.40 = 25.15.
  EXPECT_NEAR(Ds1620HighResC(0x032, 60, 100), 25.15f, 1e-5f);
}

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int rst = net.AddLine("RST", Pull::kDown);
  int clk = net.AddLine("CLK", Pull::kDown);
  int dq = net.AddLine("DQ", Pull::kUp);
  SimGpioPin rst_pin{net, rst};
  SimGpioPin clk_pin{net, clk};
  SimGpioPin dq_pin{net, dq};
  Ds1620Model model{net, rst, clk, dq};
  ThreeWireBitBang bus{clk_pin, dq_pin, clock, 1};
  Ds1620 therm{bus, rst_pin};
};

TEST(Ds1620Driver, InitConfiguresOnceAndReads) {
  Rig r;
  ASSERT_EQ(r.therm.Init(), Status::kOk);
  EXPECT_EQ(r.model.config & 0x03, 0x02);  // CPU = 1, continuous
  EXPECT_EQ(r.model.th, 80u);              // 40 degC
  EXPECT_EQ(r.model.tl, 76u);              // 38 degC
  EXPECT_EQ(r.model.eeprom_writes, 3u);
  for (const auto& v : r.net.violations()) ADD_FAILURE() << v;
  // A second init with the same settings does not wear the EEPROM.
  ASSERT_EQ(r.therm.Init(), Status::kOk);
  EXPECT_EQ(r.model.eeprom_writes, 3u);

  Ds1620Sample s;
  EXPECT_EQ(r.therm.Read(s), Status::kBusy);  // first conversion not done yet
  r.model.temperature_c = 36.8;
  r.clock.AdvanceUs(800'000);
  ASSERT_EQ(r.therm.Read(s), Status::kOk);
  EXPECT_EQ(s.temperature_c, 37.0f);
  EXPECT_NEAR(s.temperature_fine_c, 36.8f, 0.011f);
  EXPECT_TRUE(s.below_tl);  // heater demand
  EXPECT_FALSE(s.above_th);
  EXPECT_FALSE(r.model.tcom);
  r.model.temperature_c = 41.0;
  r.clock.AdvanceUs(800'000);
  ASSERT_EQ(r.therm.Read(s), Status::kOk);
  EXPECT_TRUE(s.above_th);
  EXPECT_TRUE(r.model.tcom);
  for (const auto& v : r.net.violations()) ADD_FAILURE() << v;
}

TEST(Ds1620Driver, Faults) {
  {
    Rig r;
    r.model.fault = Ds1620Model::Fault::kNoAnswer;  // DQ pulled up: config reads FFh
    EXPECT_EQ(r.therm.Init(), Status::kUnavailable);
    EXPECT_EQ(r.therm.CheckHealth(r.clock.NowUs()), SensorState::kNoAnswer);
  }
  {
    Rig r;
    r.model.fault = Ds1620Model::Fault::kEepromStuck;
    EXPECT_EQ(r.therm.Init(), Status::kTimeout);
  }
  {
    Rig r;
    EXPECT_EQ(r.therm.SetThermostat(30.0f, 35.0f), Status::kInvalidArgument);
    EXPECT_EQ(r.therm.SetThermostat(std::nanf(""), 35.0f), Status::kInvalidArgument);
    EXPECT_EQ(r.therm.SetThermostat(140.0f, 35.0f), Status::kInvalidArgument);
    EXPECT_EQ(r.model.eeprom_writes, 0u);
    EXPECT_EQ(r.net.edges(), 0u);  // rejected before any bus traffic
  }
  {
    Rig r;
    ASSERT_EQ(r.therm.Init(), Status::kOk);
    r.model.fault = Ds1620Model::Fault::kNoConversion;
    Ds1620Sample s;
    for (int k = 0; k < 10; ++k) {
      r.clock.AdvanceUs(500'000);
      EXPECT_EQ(r.therm.Read(s), Status::kBusy);
    }
    EXPECT_EQ(r.therm.CheckHealth(r.clock.NowUs()), SensorState::kStale);
  }
}

TEST(Ds1620ModelChecks, FlagsAbortedWriteAndUndrivenDq) {
  Rig r;
  r.bus.Init();
  r.rst_pin.SetDirection(GpioPin::Direction::kOutput);
  r.rst_pin.Set(true);
  r.bus.Write(0x01, 8, BitOrder::kLsbFirst, false);  // write TH ...
  r.bus.Write(0x50, 5, BitOrder::kLsbFirst, true);   // ... but only 5 of 9 bits
  r.rst_pin.Set(false);
  ASSERT_FALSE(r.net.violations().empty());
  EXPECT_NE(r.net.violations().front().find("aborted"), std::string::npos);
  r.rst_pin.Set(true);
  (void)r.bus.Read(8, BitOrder::kLsbFirst, ReadPhase::kSampleThenPulse);  // clocks with DQ released
  bool undriven = false;
  for (const auto& v : r.net.violations()) undriven |= v.find("not driven") != std::string::npos;
  EXPECT_TRUE(undriven);
}

}  // namespace
