// LISY300AL gyros (ADC101S021) against pin-level ADC models on a shared SPI (SCLK, SDATA) with three CS
// lines. Expected rates from a forward model: Vout = Vdd/2 + 3.3 mV/(deg/s) * rate (LISY300AL datasheet table
// 3).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "drivers/lisy300al/lisy300al.hpp"
#include "host_sim/models/adc101s021_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kCodeRadps = 3.3 / 1024.0 / 0.0033 * kDegToRad;  // one ADC code

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int sclk = net.AddLine("SCLK", Pull::kDown);
  int miso = net.AddLine("SDATA", Pull::kUp);
  int mosi = net.AddLine("MOSI");
  int cs[3] = {net.AddLine("GCS0", Pull::kUp), net.AddLine("GCS1", Pull::kUp),
               net.AddLine("GCS2", Pull::kUp)};
  std::unique_ptr<PinSpiMaster> spi[3];
  std::unique_ptr<Adc101s021Model> adc[3];
  std::unique_ptr<Lisy300> gyro[3];
  explicit Rig(std::uint32_t sck_hz = 2'000'000) {
    for (int i = 0; i < 3; ++i) {
      spi[i] = std::make_unique<PinSpiMaster>(net, sclk, mosi, miso, cs[i], sck_hz);
      adc[i] = std::make_unique<Adc101s021Model>(net, "LISY#" + std::to_string(i), cs[i], sclk, miso, 3.3);
      adc[i]->vin_v = 1.65;
      gyro[i] = std::make_unique<Lisy300>(*spi[i], clock);
    }
  }
  void SetRateDps(int i, double dps) { adc[i]->vin_v = 1.65 + 0.0033 * dps; }
};

TEST(Lisy300Conversion, FramesAndScale) {
  std::uint16_t code = 0;
  // Frame 000 1000000000 000: code 512.
  ASSERT_EQ(Adc101s021Decode(0x10, 0x00, code), Status::kOk);
  EXPECT_EQ(code, 512);
  ASSERT_EQ(Adc101s021Decode(0x1F, 0xF8, code), Status::kOk);
  EXPECT_EQ(code, 1023);
  EXPECT_EQ(Adc101s021Decode(0xFF, 0xFF, code), Status::kCorrupt);  // floating, pulled-up SDATA
  Lisy300Params p;
  EXPECT_NEAR(Lisy300RateRadps(512, p), 0.0, 1e-7);
  // 100 deg/s -> 1.98 V -> floor(1024 * 1.98 / 3.3) = 614.
  EXPECT_NEAR(Lisy300RateRadps(614, p), 100 * kDegToRad, kCodeRadps);
  EXPECT_EQ(Lisy300Classify(1023, p), SensorState::kSaturated);
  EXPECT_EQ(Lisy300Classify(512 + 320, p), SensorState::kSaturated);
  EXPECT_EQ(Lisy300Classify(512 + 200, p), SensorState::kOk);
}

TEST(Lisy300Driver, ThreeGyrosOnSharedBus) {
  Rig r;
  for (auto& g : r.gyro) ASSERT_EQ(g->Init(), Status::kOk);
  const double rates[3] = {-250.0, 12.5, 180.0};
  for (int i = 0; i < 3; ++i) r.SetRateDps(i, rates[i]);
  for (int i = 0; i < 3; ++i) {
    Lisy300Sample s;
    ASSERT_EQ(r.gyro[i]->Read(s), Status::kOk);
    EXPECT_NEAR(s.omega_sensor_radps, rates[i] * kDegToRad, kCodeRadps) << i;
    EXPECT_EQ(s.state, SensorState::kOk);
    EXPECT_EQ(r.adc[i]->conversions, 5u);
  }
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
}

TEST(Lisy300Driver, NoAnswerSaturatedStuckStale) {
  Rig r;
  r.adc[0]->fault = Adc101s021Model::Fault::kNoAnswer;
  EXPECT_EQ(r.gyro[0]->Init(), Status::kUnavailable);
  EXPECT_EQ(r.gyro[0]->CheckHealth(r.clock.NowUs()), SensorState::kNoAnswer);

  ASSERT_EQ(r.gyro[1]->Init(), Status::kOk);
  r.SetRateDps(1, 400);
  Lisy300Sample s;
  EXPECT_EQ(r.gyro[1]->Read(s), Status::kOutOfRange);
  EXPECT_EQ(s.state, SensorState::kSaturated);

  ASSERT_EQ(r.gyro[2]->Init(), Status::kOk);
  r.adc[2]->fault = Adc101s021Model::Fault::kStuckCode;
  r.adc[2]->stuck_code = 530;
  int n = 0;
  for (; n < 500 && s.state != SensorState::kStuck; ++n) (void)r.gyro[2]->Read(s);
  EXPECT_EQ(s.state, SensorState::kStuck);
  EXPECT_EQ(n, Lisy300Params{}.stuck_limit + 1);

  r.clock.AdvanceUs(100'000);
  EXPECT_EQ(r.gyro[1]->CheckHealth(r.clock.NowUs()), SensorState::kSaturated);
  r.SetRateDps(1, 0);
  ASSERT_EQ(r.gyro[1]->Read(s), Status::kOk);
  r.clock.AdvanceUs(100'000);
  EXPECT_EQ(r.gyro[1]->CheckHealth(r.clock.NowUs()), SensorState::kStale);
}

TEST(Adc101s021ModelChecks, FlagsTooFastClockAndShortFrame) {
  Rig r(8'000'000);  // 8 MHz: over the 4 MHz maximum
  std::uint16_t code;
  Adc101s021 adc(*r.spi[0]);
  (void)adc.Read(code);
  ASSERT_FALSE(r.net.violations().empty());
  EXPECT_NE(r.net.violations().front().find("4 MHz"), std::string::npos);

  Rig r2;
  std::uint8_t rx[3];
  ASSERT_EQ(r2.spi[0]->Transfer(nullptr, rx, 3), Status::kOk);  // 24 clocks
  ASSERT_FALSE(r2.net.violations().empty());
  EXPECT_NE(r2.net.violations().front().find("16 expected"), std::string::npos);
  ASSERT_EQ(r2.spi[1]->Transfer(nullptr, rx, 1), Status::kOk);  // 8 clocks: power-down, not an error
  EXPECT_EQ(r2.adc[1]->power_downs, 1u);
}

}  // namespace
