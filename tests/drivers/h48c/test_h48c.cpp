// H48C array driver against four pin-level MCP3204 models on one shared CLK/DIO 3-wire bus.
// Expected accelerations come from a forward model of the module written here: the H48C output voltage is
// Vref + a/g * 0.3663 V (Parallax 28026 datasheet, 3.3 V supply), digitised by the MCP3204 model (eq. 4-1).
#include <gtest/gtest.h>

#include <memory>

#include "drivers/h48c/h48c.hpp"
#include "host_sim/models/mcp3204_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

constexpr double kG = 9.80665;
constexpr double kVrefV = 1.65;
constexpr double kSensVPerG = 0.3663;
// One MCP3204 code in m/s^2 plus the 4095-vs-4096 scale difference of the Parallax formula at 3 g.
constexpr double kTolMps2 = 3.3 / 4096.0 / kSensVPerG * kG + 3.0 * kG / 4096.0;

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int clk = net.AddLine("CLK", Pull::kDown);
  int dio = net.AddLine("DIO", Pull::kUp);  // docs/wiring.md: 10k pull-up on the shared DIO
  int cs[4] = {net.AddLine("CS0", Pull::kUp), net.AddLine("CS1", Pull::kUp), net.AddLine("CS2", Pull::kUp),
               net.AddLine("CS3", Pull::kUp)};
  SimGpioPin clk_pin{net, clk};
  SimGpioPin dio_pin{net, dio};
  SimGpioPin cs_pin[4] = {{net, cs[0]}, {net, cs[1]}, {net, cs[2]}, {net, cs[3]}};
  std::unique_ptr<Mcp3204Model> adc[4];
  ThreeWireBitBang bus{clk_pin, dio_pin, clock, 1};
  H48cArray array{bus, {&cs_pin[0], &cs_pin[1], &cs_pin[2], &cs_pin[3]}, 4};

  Rig() {
    for (int i = 0; i < 4; ++i) {
      adc[i] =
          std::make_unique<Mcp3204Model>(net, "H48C#" + std::to_string(i), cs[i], clk, dio, dio, 3.3, 3.3);
      SetAccelG(i, 0, 0, 0);
    }
  }
  void SetAccelG(int i, double x, double y, double z) {
    adc[i]->vin_v = {kVrefV + x * kSensVPerG, kVrefV + y * kSensVPerG, kVrefV + z * kSensVPerG, kVrefV};
  }
};

TEST(H48cConversion, ForwardModelOneG) {
  // 1 g on an axis: 2.0163 V -> floor(4096 * 2.0163 / 3.3) = 2502; Vref 1.65 V -> 2048.
  H48cParams p;
  EXPECT_NEAR(H48cAccelMps2(2502, 2048, p), kG, kTolMps2);
  EXPECT_NEAR(H48cAccelMps2(2048, 2048, p), 0.0, 1e-6);
  // -2 g: 1.65 - 0.7326 = 0.9174 V -> code 1138.
  EXPECT_NEAR(H48cAccelMps2(1138, 2048, p), -2 * kG, kTolMps2);
}

TEST(H48cConversion, Classify) {
  H48cParams p;
  EXPECT_EQ(H48cClassify({2048, 2502, 1600, 2048}, p), SensorState::kOk);
  EXPECT_EQ(H48cClassify({4095, 2048, 2048, 2048}, p), SensorState::kSaturated);
  EXPECT_EQ(H48cClassify({2048, 2048, 2048, 1500}, p), SensorState::kOutOfRange);
}

TEST(H48cArrayTest, ReadsFourUnitsAsOneSet) {
  Rig r;
  ASSERT_EQ(r.array.Init(), Status::kOk);
  const double g[4][3] = {{0, 0, -1}, {0.5, -0.25, -1}, {-1.5, 2.0, 0.1}, {2.8, -2.8, 0}};
  for (int i = 0; i < 4; ++i) r.SetAccelG(i, g[i][0], g[i][1], g[i][2]);
  H48cSet set;
  const std::uint64_t before = r.clock.NowUs();
  ASSERT_EQ(r.array.ReadSet(set), Status::kOk);
  const std::uint64_t after = r.clock.NowUs();
  EXPECT_EQ(set.good_mask, 0x0F);
  EXPECT_GE(set.t_us, before);
  EXPECT_LE(set.t_us, after);
  // 16 conversions of 18 clocks at 2 us per clock must fit well inside the 5 ms period of 200 Hz.
  EXPECT_LT(set.spread_us, 1000u);
  for (int i = 0; i < 4; ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(set.unit[i].accel_sensor_mps2[a], g[i][a] * kG, kTolMps2) << "unit " << i << " axis " << a;
    }
    EXPECT_EQ(r.adc[i]->conversions, 3u + 4u);  // 3 Vref reads at init + one set
    // Last channel read is Z: start=1, SGL=1, D2=0, D1 D0 = 10 (table 5-1).
    EXPECT_EQ(r.adc[i]->last_command, 0b11010);
  }
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
}

TEST(H48cArrayTest, TwoHundredHzForOneSecond) {
  Rig r;
  ASSERT_EQ(r.array.Init(), Status::kOk);
  std::uint64_t last_t = 0;
  for (int k = 0; k < 200; ++k) {
    const std::uint64_t period_start = r.clock.NowUs();
    r.SetAccelG(0, 0.001 * k, 0, -1);  // slowly changing so the stuck check stays quiet
    for (int i = 1; i < 4; ++i) r.SetAccelG(i, 0, 0.001 * k, -1);
    H48cSet set;
    ASSERT_EQ(r.array.ReadSet(set), Status::kOk) << k;
    EXPECT_GT(set.t_us, last_t);
    last_t = set.t_us;
    const std::uint64_t used = r.clock.NowUs() - period_start;
    ASSERT_LT(used, 5000u);
    r.clock.AdvanceUs(5000 - used);
    EXPECT_EQ(r.array.CheckHealth(0, r.clock.NowUs()), SensorState::kOk);
  }
  EXPECT_TRUE(r.net.violations().empty());
}

TEST(H48cArrayTest, UnitWithoutAnswerIsReportedAndOthersStillRead) {
  Rig r;
  r.adc[2]->fault = Mcp3204Model::Fault::kNoAnswer;  // DIO stays at the pull-up: null bit reads 1
  EXPECT_EQ(r.array.Init(), Status::kUnavailable);
  H48cSet set;
  EXPECT_NE(r.array.ReadSet(set), Status::kOk);
  EXPECT_EQ(set.good_mask, 0b1011);
  EXPECT_EQ(set.unit[2].state, SensorState::kNoAnswer);
  EXPECT_EQ(r.array.CheckHealth(2, r.clock.NowUs()), SensorState::kNoAnswer);
  EXPECT_EQ(r.array.CheckHealth(1, r.clock.NowUs()), SensorState::kOk);
}

TEST(H48cArrayTest, StuckConverterDetected) {
  Rig r;
  ASSERT_EQ(r.array.Init(), Status::kOk);
  r.adc[1]->fault = Mcp3204Model::Fault::kStuckCode;
  r.adc[1]->stuck_code = 2048;
  H48cSet set;
  SensorState last = SensorState::kOk;
  int n = 0;
  for (; n < 150 && last != SensorState::kStuck; ++n) {
    for (int i = 0; i < 4; ++i) r.SetAccelG(i, 0.001 * n, 0, -1);
    (void)r.array.ReadSet(set);
    last = set.unit[1].state;
    EXPECT_EQ(set.unit[0].state, SensorState::kOk);
  }
  EXPECT_EQ(last, SensorState::kStuck);
  EXPECT_EQ(n, H48cParams{}.stuck_limit + 1);
}

TEST(H48cArrayTest, SaturationAndBadReference) {
  Rig r;
  ASSERT_EQ(r.array.Init(), Status::kOk);
  r.SetAccelG(0, 3.5, 0, 0);  // beyond +-3 g
  r.adc[3]->vin_v[3] = 1.2;   // 0 g reference far off Vdd/2
  H48cSet set;
  EXPECT_NE(r.array.ReadSet(set), Status::kOk);
  EXPECT_EQ(set.unit[0].state, SensorState::kSaturated);
  EXPECT_EQ(set.unit[3].state, SensorState::kOutOfRange);
  EXPECT_EQ(set.good_mask, 0b0110);
}

TEST(H48cArrayTest, BadReferenceAtInitIsIdentityMismatch) {
  Rig r;
  r.adc[0]->vin_v[3] = 0.3;
  EXPECT_EQ(r.array.Init(), Status::kIdentityMismatch);
}

TEST(H48cArrayTest, BadConstructionArgumentsAreRejected) {
  Rig r;
  H48cArray five(r.bus, {&r.cs_pin[0], &r.cs_pin[1], &r.cs_pin[2], &r.cs_pin[3]}, 5);
  H48cArray missing(r.bus, {&r.cs_pin[0], nullptr, &r.cs_pin[2], &r.cs_pin[3]}, 4);
  H48cSet set;
  EXPECT_EQ(five.Init(), Status::kInvalidArgument);
  EXPECT_EQ(five.ReadSet(set), Status::kInvalidArgument);
  EXPECT_EQ(missing.Init(), Status::kInvalidArgument);
  EXPECT_EQ(missing.ReadSet(set), Status::kInvalidArgument);
  EXPECT_EQ(r.net.edges(), 0u);  // nothing moved on the bus
}

TEST(H48cArrayTest, StaleWhenNotRead) {
  Rig r;
  ASSERT_EQ(r.array.Init(), Status::kOk);
  H48cSet set;
  ASSERT_EQ(r.array.ReadSet(set), Status::kOk);
  r.clock.AdvanceUs(30'000);
  EXPECT_EQ(r.array.CheckHealth(0, r.clock.NowUs()), SensorState::kStale);
}

TEST(Mcp3204ModelChecks, FlagsMasterThatKeepsDrivingDio) {
  // The model must catch a protocol error: a master that does not release DIO before the null bit.
  Rig r;
  r.bus.Init();
  for (auto& p : r.cs_pin) {
    p.Set(true);
    p.SetDirection(tn::drivers::GpioPin::Direction::kOutput);
  }
  r.cs_pin[0].Set(false);
  r.bus.Write(0b11000, 5, BitOrder::kMsbFirst, /*turnaround=*/false);
  r.dio_pin.Set(false);
  r.dio_pin.SetDirection(tn::drivers::GpioPin::Direction::kOutput);
  r.adc[0]->vin_v[0] = 3.0;  // the device will drive 1s against the master's 0
  for (int i = 0; i < 13; ++i) {
    r.clock.AdvanceUs(1);
    r.clk_pin.Set(true);
    r.clock.AdvanceUs(1);
    r.clk_pin.Set(false);
  }
  ASSERT_FALSE(r.net.violations().empty());
  EXPECT_NE(r.net.violations().front().find("contention"), std::string::npos);
}

TEST(Mcp3204ModelChecks, FlagsTooFastClock) {
  Rig r;
  ThreeWireBitBang fast(r.clk_pin, r.dio_pin, r.clock, 1);
  r.bus.Init();
  for (auto& p : r.cs_pin) {
    p.Set(true);
    p.SetDirection(tn::drivers::GpioPin::Direction::kOutput);
  }
  r.cs_pin[0].Set(false);
  r.dio_pin.Set(true);
  r.dio_pin.SetDirection(tn::drivers::GpioPin::Direction::kOutput);
  r.clk_pin.Set(true);
  r.clock.AdvanceNs(100);  // 100 ns high: below tHI = 500 ns at 3.3 V
  r.clk_pin.Set(false);
  r.clock.AdvanceNs(100);
  r.clk_pin.Set(true);
  ASSERT_FALSE(r.net.violations().empty());
  EXPECT_NE(r.net.violations().front().find("tHI"), std::string::npos);
}

}  // namespace
