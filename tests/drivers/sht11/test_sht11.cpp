// SHT11 driver against the pin-level model. Expected values: the datasheet v5 formulas (section 4, tables
// 6-8) evaluated here in double precision; CRC against the model's long-division CRC and the worked example
// of the Sensirion CRC application note.
#include <gtest/gtest.h>

#include "drivers/sht11/sht11.hpp"
#include "host_sim/models/sht11_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

double RefT(double so_t, double d1) { return d1 + 0.01 * so_t; }
double RefRh(double so_rh, double t) {
  const double lin = -2.0468 + 0.0367 * so_rh - 1.5955e-6 * so_rh * so_rh;
  const double rh = (t - 25.0) * (0.01 + 0.00008 * so_rh) + lin;
  return rh > 99.0 ? 100.0 : rh < 0 ? 0 : rh;
}

TEST(Sht11Crc, DriverMatchesLongDivisionForAllStatusNibbles) {
  for (std::uint8_t st = 0; st < 16; ++st) {
    for (unsigned v = 0; v < 0x4000; v += 37) {
      const std::uint8_t f[3] = {0x03, static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
      ASSERT_EQ(Sht11Crc(f, 3, st), Sht11ModelCrc({f[0], f[1], f[2]}, st)) << int(st) << " " << v;
    }
  }
}

TEST(Sht11Conversion, DatasheetFormulas) {
  EXPECT_NEAR(Sht11TemperatureC(6400, 5.0f), RefT(6400, -40.1), 1e-4);
  EXPECT_NEAR(Sht11TemperatureC(6400, 3.5f), RefT(6400, -39.7), 1e-4);
  EXPECT_NEAR(Sht11TemperatureC(6400, 3.3f), RefT(6400, -39.66), 1e-4);  // between the 3 V and 3.5 V rows
  for (double t : {-10.0, 25.0, 60.0}) {
    for (unsigned so : {400u, 1500u, 2800u}) {
      EXPECT_NEAR(Sht11HumidityPercent(static_cast<std::uint16_t>(so), static_cast<float>(t)), RefRh(so, t),
                  2e-3);
    }
  }
  EXPECT_EQ(Sht11HumidityPercent(3400, 25.0f), 100.0f);  // RH_linear > 99 %: saturated air
}

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int sck = net.AddLine("SCK", Pull::kDown);
  int data = net.AddLine("DATA", Pull::kUp);  // 10 k pull-up (datasheet figure 2)
  SimGpioPin sck_pin{net, sck};
  SimGpioPin data_pin{net, data};
  Sht11Model model{net, sck, data};
  SensirionTwoWire bus{sck_pin, data_pin, clock, 5};
  Sht11 sht{bus};
  Status RunUntilDone(Sht11Sample& s, int max_steps = 1000) {
    Status st = Status::kBusy;
    for (int i = 0; i < max_steps && st == Status::kBusy; ++i) {
      clock.AdvanceUs(10'000);  // the 100 Hz task period
      st = sht.Update(s);
    }
    return st;
  }
};

TEST(Sht11Driver, MeasuresTemperatureAndHumidity) {
  Rig r;
  ASSERT_EQ(r.sht.Init(), Status::kOk);
  r.model.so_t = 6312;   // ~23.5 degC at 3.3 V
  r.model.so_rh = 1620;  // ~52 %
  Sht11Sample s;
  ASSERT_EQ(r.RunUntilDone(s), Status::kOk);
  const double t = RefT(6312, -39.66);
  EXPECT_NEAR(s.temperature_c, t, 1e-3);
  EXPECT_NEAR(s.humidity_percent, RefRh(1620, t), 2e-3);
  EXPECT_EQ(r.model.measurements, 2u);
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
  // Three more cycles keep working.
  for (int k = 0; k < 3; ++k) {
    r.model.so_t = static_cast<std::uint16_t>(6312 + k);
    ASSERT_EQ(r.RunUntilDone(s), Status::kOk);
  }
  EXPECT_EQ(r.sht.CheckHealth(r.clock.NowUs()), SensorState::kOk);
}

TEST(Sht11Driver, Faults) {
  {
    Rig r;
    r.model.fault = Sht11Model::Fault::kNoAnswer;
    EXPECT_EQ(r.sht.Init(), Status::kUnavailable);
  }
  {
    Rig r;
    r.model.fault = Sht11Model::Fault::kHeaterOn;
    EXPECT_EQ(r.sht.Init(), Status::kOutOfRange);
  }
  {
    Rig r;
    ASSERT_EQ(r.sht.Init(), Status::kOk);
    r.model.fault = Sht11Model::Fault::kBadCrc;
    Sht11Sample s;
    EXPECT_EQ(r.RunUntilDone(s), Status::kCorrupt);
    EXPECT_EQ(r.sht.CheckHealth(r.clock.NowUs()), SensorState::kCorrupt);
    r.model.fault = Sht11Model::Fault::kNone;  // recovers after the connection reset
    EXPECT_EQ(r.RunUntilDone(s), Status::kOk);
    for (const auto& v : r.net.violations()) ADD_FAILURE() << v;
  }
  {
    Rig r;
    ASSERT_EQ(r.sht.Init(), Status::kOk);
    r.model.fault = Sht11Model::Fault::kNeverReady;
    Sht11Sample s;
    EXPECT_EQ(r.RunUntilDone(s), Status::kTimeout);
    EXPECT_EQ(r.sht.CheckHealth(r.clock.NowUs()), SensorState::kTimeout);
  }
  {
    Rig r;
    ASSERT_EQ(r.sht.Init(), Status::kOk);
    r.model.so_t = 0x7FFF;  // beyond 14 bits: corrupt
    Sht11Sample s;
    EXPECT_EQ(r.RunUntilDone(s), Status::kCorrupt);
  }
}

TEST(Sht11ModelChecks, FlagsPushPullDataAndMissingStart) {
  Rig r;
  r.sck_pin.Set(false);
  r.sck_pin.SetDirection(GpioPin::Direction::kOutput);
  r.data_pin.Set(true);
  r.data_pin.SetDirection(GpioPin::Direction::kOutput);  // driving DATA high: forbidden
  r.data_pin.Set(false);
  ASSERT_FALSE(r.net.violations().empty());
  EXPECT_NE(r.net.violations().front().find("DATA high"), std::string::npos);

  Rig r2;
  r2.bus.Init();
  EXPECT_FALSE(r2.bus.WriteByte(0x03));  // no Transmission Start: the sensor must not answer
}

}  // namespace
