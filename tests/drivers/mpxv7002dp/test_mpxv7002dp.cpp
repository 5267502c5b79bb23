// MPXV7002DP through an MCP3204 on 4-wire SPI (pin-level master + pin-level MCP3204 model).
// Forward model from the datasheet transfer function: Vout = VS (0.2 P[kPa] + 0.5), through 1:2 dividers.
#include <gtest/gtest.h>

#include "drivers/mpxv7002dp/mpxv7002dp.hpp"
#include "host_sim/models/mcp3204_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int sck = net.AddLine("SCK", Pull::kDown);
  int mosi = net.AddLine("MOSI");
  int miso = net.AddLine("MISO", Pull::kUp);
  int cs = net.AddLine("ADC_CS", Pull::kUp);
  PinSpiMaster spi{net, sck, mosi, miso, cs, 1'000'000};  // 1 MHz: within 2 MHz at 5 V / 1 MHz at 2.7 V
  Mcp3204Model adc{net, "MCP3204-air", cs, sck, mosi, miso, 3.3, 3.3};
  Mcp3204Spi driver_adc{spi};
  Mpxv7002 dp{driver_adc, clock};
  void Set(double p_kpa, double vs = 5.0) {
    adc.vin_v[0] = 0.5 * vs * (0.2 * p_kpa + 0.5);
    adc.vin_v[1] = 0.5 * vs;
  }
};

TEST(Mpxv7002Conversion, TransferFunction) {
  EXPECT_NEAR(Mpxv7002DifferentialPa(2048, 4096 - 1) - 0.0f, 0.0f, 1.0f);  // ratio 0.5 -> 0 Pa
  EXPECT_NEAR(Mpxv7002DifferentialPa(2700, 3000), 2000.0f, 0.1f);          // ratio 0.9 -> +2 kPa (4.5 V)
  EXPECT_NEAR(Mpxv7002DifferentialPa(300, 3000), -2000.0f, 0.1f);          // ratio 0.1 -> -2 kPa (0.5 V)
  EXPECT_EQ(Mpxv7002DifferentialPa(100, 0), 0.0f);
  Mpxv7002Params p;
  EXPECT_NEAR(Mpxv7002SupplyV(3103, p), 5.0f, 0.005f);  // 2.5 V at the pin = code 3103
}

TEST(Mpxv7002Driver, ReadsAcrossRangeAndSupplyChanges) {
  Rig r;
  r.Set(0.0);
  ASSERT_EQ(r.dp.Init(), Status::kOk);
  // One code of the output channel is 1/(0.2 * 3103) kPa ~ 1.6 Pa; the supply code adds the same again.
  const double tol_pa = 4.0;
  for (double p_kpa : {-1.9, -0.5, 0.0, 0.123, 0.61, 1.95}) {
    for (double vs : {4.8, 5.0, 5.2}) {
      r.Set(p_kpa, vs);
      Mpxv7002Sample s;
      ASSERT_EQ(r.dp.Read(s), Status::kOk) << p_kpa << " " << vs;
      EXPECT_NEAR(s.dp_pa, p_kpa * 1000.0, tol_pa) << p_kpa << " " << vs;
      EXPECT_NEAR(s.supply_v, vs, 0.005);
    }
  }
  // Channel selection bits: supply (CH1) then output (CH0), single-ended: 11000.
  EXPECT_EQ(r.adc.last_command, 0b11000);
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
}

TEST(Mpxv7002Driver, ZeroOffsetSaturationSupplyAndNoAnswer) {
  Rig r;
  r.Set(0.25);  // a part with +0.25 kPa offset at rest
  ASSERT_EQ(r.dp.Init(), Status::kOk);
  r.dp.SetZeroOffsetPa(250.0f);
  Mpxv7002Sample s;
  ASSERT_EQ(r.dp.Read(s), Status::kOk);
  EXPECT_NEAR(s.dp_pa, 0.0, 4.0);
  r.dp.SetZeroOffsetPa(0.0f);
  r.Set(2.3);
  EXPECT_EQ(r.dp.Read(s), Status::kOutOfRange);
  EXPECT_EQ(s.state, SensorState::kSaturated);
  r.Set(0.0, 4.3);  // brown-out
  EXPECT_EQ(r.dp.Read(s), Status::kOutOfRange);
  EXPECT_EQ(s.state, SensorState::kOutOfRange);

  Rig dead;
  dead.adc.fault = Mcp3204Model::Fault::kNoAnswer;  // MISO pulled up: null bit reads 1
  EXPECT_EQ(dead.dp.Init(), Status::kUnavailable);
  Rig low;
  low.Set(0.0, 4.0);
  EXPECT_EQ(low.dp.Init(), Status::kOutOfRange);
}

TEST(Mpxv7002Driver, InvalidParamsRejected) {
  Rig r;
  Mpxv7002Params p;
  p.supply_channel = p.out_channel;
  Mpxv7002 bad(r.driver_adc, r.clock, p);
  EXPECT_EQ(bad.Init(), Status::kInvalidArgument);
  std::uint16_t code;
  EXPECT_EQ(r.driver_adc.Read(4, true, code), Status::kInvalidArgument);
  EXPECT_EQ(r.spi.transfers, 0u);
}

TEST(Mcp3204SpiFraming, BytesMatchFigure6_1) {
  std::uint8_t tx[3];
  Mcp3204SpiFrame(3, true, tx);  // start, SGL, D2=0 | D1=1, D0=1
  EXPECT_EQ(tx[0], 0x06);
  EXPECT_EQ(tx[1], 0xC0);
  EXPECT_EQ(tx[2], 0x00);
  Mcp3204SpiFrame(0, false, tx);
  EXPECT_EQ(tx[0], 0x04);
  EXPECT_EQ(tx[1], 0x00);
  std::uint16_t code;
  const std::uint8_t rx[3] = {0xFF, 0x0A, 0xBC};
  ASSERT_EQ(Mcp3204DecodeSpi(rx, code), Status::kOk);
  EXPECT_EQ(code, 0xABC);
  const std::uint8_t bad[3] = {0xFF, 0x1A, 0xBC};
  EXPECT_EQ(Mcp3204DecodeSpi(bad, code), Status::kCorrupt);
}

}  // namespace
