// The H48C array on hardware SPI with background transfers (drivers/h48c/h48c_spi.*), against four pin-level
// MCP3204 models (host_sim/models/mcp3204_model.*, DS21298E) on the wiring of docs/wiring.md "H48C array on
// SPI3": SCK to every module's CLK, MISO straight to the shared DIO, MOSI through a series resistor to DIO.
// The fake bus below plays the SPI master in mode 0,0 bit by bit on that net; the resistor is modelled as a
// master drive of DIO that gives way the instant a module drives DIO (the module's push-pull output wins
// against 4.7 kOhm). Completion interrupts are delivered by the test (Complete()), as the DMA interrupt
// would. Expected codes: the H48C forward model (Vref + a/g x 0.3663 V, Parallax 28026) through equation 4-1
// (code = floor(4096 VIN / VREF)), and the same analog inputs read by the bit-banged H48cArray.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "drivers/h48c/h48c.hpp"
#include "drivers/h48c/h48c_spi.hpp"
#include "host_sim/models/mcp3204_model.hpp"

using namespace tn::drivers;
using namespace tn::host;

namespace {

constexpr double kVrefV = 1.65;
constexpr double kSensVPerG = 0.3663;

// SPI master with DMA-like completion on a PinNet: Begin() shifts the bytes at once (in simulated time) and
// leaves the completion pending until Complete().
class PinAsyncSpi final : public AsyncSpi, public PinListener {
 public:
  PinAsyncSpi(PinNet& net, int sck, int dio, std::vector<int> cs, std::uint32_t sck_hz)
      : net_(net), sck_(sck), dio_(dio), cs_(std::move(cs)), half_ns_(500'000'000ull / sck_hz) {
    net_.Attach(this);
    net_.SetDrive(sck_, 0, Drive::kLow);
    for (int c : cs_) net_.SetDrive(c, 0, Drive::kHigh);
  }
  struct Call {
    std::uint8_t device;
    std::size_t len;
    std::uint8_t tx[3];
  };
  std::vector<Call> calls;
  std::vector<std::uint8_t> ends;
  int fail_at = -1;  // Begin number that returns kBusError
  bool busy = false;

  bool Complete() {
    if (!pending_) return false;
    pending_ = false;
    client_->OnTransferDone();
    return true;
  }
  // The resistor: the master's drive of DIO yields as soon as a module drives it.
  void OnDrive(int line, int slot, Drive d) override {
    if (line == dio_ && slot != 0 && d != Drive::kZ && net_.GetDrive(dio_, 0) != Drive::kZ) {
      net_.SetDrive(dio_, 0, Drive::kZ);
    }
  }
  void OnEdge(int, bool) override {}

 private:
  bool ModuleDrives() const {
    for (int s = 1; s < 16; ++s) {
      if (net_.GetDrive(dio_, s) != Drive::kZ) return true;
    }
    return false;
  }
  Status DoBegin(std::uint8_t device, const std::uint8_t* tx, std::uint8_t* rx, std::size_t len,
                 AsyncSpiClient* client) override {
    if (device >= cs_.size()) return Status::kInvalidArgument;
    if (busy) return Status::kBusy;
    if (static_cast<int>(calls.size()) == fail_at) {
      calls.push_back(Call{device, len, {}});
      return Status::kBusError;
    }
    Call c{device, len, {}};
    for (std::size_t i = 0; i < len && i < 3; ++i) c.tx[i] = tx[i];
    calls.push_back(c);
    busy = true;
    client_ = client;
    ModelClock& clk = net_.clock();
    net_.SetDrive(cs_[device], 0, Drive::kLow);
    clk.AdvanceNs(half_ns_);
    for (std::size_t i = 0; i < len; ++i) {
      std::uint8_t in = 0;
      for (int b = 7; b >= 0; --b) {
        const Drive mosi = ((tx[i] >> b) & 1u) ? Drive::kHigh : Drive::kLow;
        net_.SetDrive(dio_, 0, ModuleDrives() ? Drive::kZ : mosi);
        clk.AdvanceNs(half_ns_ / 2);
        net_.SetDrive(sck_, 0, Drive::kHigh);
        in = static_cast<std::uint8_t>((in << 1) | (net_.Level(dio_) ? 1u : 0u));  // MISO samples DIO
        clk.AdvanceNs(half_ns_);
        net_.SetDrive(sck_, 0, Drive::kLow);
        clk.AdvanceNs(half_ns_ - half_ns_ / 2);
      }
      rx[i] = in;
    }
    pending_ = true;
    return Status::kOk;
  }
  void DoEnd(std::uint8_t device) override {
    ends.push_back(device);
    net_.clock().AdvanceNs(half_ns_);
    if (device < cs_.size()) net_.SetDrive(cs_[device], 0, Drive::kHigh);
    net_.clock().AdvanceNs(half_ns_);  // t_CSH 500 ns: the next Begin comes after the interrupt anyway
    busy = false;
    pending_ = false;
  }
  PinNet& net_;
  int sck_, dio_;
  std::vector<int> cs_;
  std::uint64_t half_ns_;
  bool pending_ = false;
  AsyncSpiClient* client_ = nullptr;
};

struct Rig {
  ModelClock clock;
  PinNet net{clock};
  int sck = net.AddLine("SCK", Pull::kDown);
  int dio = net.AddLine("DIO", Pull::kUp);
  std::vector<int> cs{net.AddLine("CS0", Pull::kUp), net.AddLine("CS1", Pull::kUp),
                      net.AddLine("CS2", Pull::kUp), net.AddLine("CS3", Pull::kUp)};
  std::unique_ptr<Mcp3204Model> adc[4];
  PinAsyncSpi spi{net, sck, dio, cs, 656'250};  // SPI3 at 42 MHz / 64
  H48cSpiArray array{spi, 4};

  Rig() {
    for (int i = 0; i < 4; ++i) {
      adc[i] = std::make_unique<Mcp3204Model>(net, "H48C#" + std::to_string(i),
                                              cs[static_cast<std::size_t>(i)], sck, dio, dio, 3.3, 3.3);
      SetAccelG(i, 0, 0, 0);
    }
  }
  void SetAccelG(int i, double x, double y, double z) {
    adc[i]->vin_v = {kVrefV + x * kSensVPerG, kVrefV + y * kSensVPerG, kVrefV + z * kSensVPerG, kVrefV};
  }
  Status ReadSet(std::uint64_t t_us, H48cSet& out) {
    const Status s = array.Start(t_us);
    if (s != Status::kOk) return s;
    while (spi.Complete()) {
    }
    return array.Collect(t_us + 700, out);
  }
};

std::uint16_t Code(double v) { return static_cast<std::uint16_t>(std::floor(4096.0 * v / 3.3)); }

const double kAccelG[4][3] = {{0.0, 0.0, -1.0}, {0.5, -0.25, -0.8}, {-1.2, 0.3, 0.1}, {2.1, -2.2, 0.9}};

// The four units at kAccelG, initialised at 1 ms, one set started at 5 ms and collected 0.7 ms later.
Status ReadTableSet(Rig& r, H48cSet& set) {
  for (int i = 0; i < 4; ++i) r.SetAccelG(i, kAccelG[i][0], kAccelG[i][1], kAccelG[i][2]);
  const Status s = r.array.Init(1000);
  return s != Status::kOk ? s : r.ReadSet(5000, set);
}

TEST(H48cSpiArray, SetFramingAndCodesMatchTheForwardModel) {
  Rig r;
  H48cSet set;
  ASSERT_EQ(ReadTableSet(r, set), Status::kOk);
  EXPECT_EQ(set.good_mask, 0x0F);
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
  // 16 conversions of 3 bytes: Vref of units 0..3, then X, Y, Z, each unit's own chip select raised after it.
  ASSERT_EQ(r.spi.calls.size(), 16u);
  ASSERT_EQ(r.spi.ends.size(), 16u);
  const std::uint8_t channel_order[4] = {3, 0, 1, 2};
  for (std::size_t k = 0; k < 16; ++k) {
    EXPECT_EQ(r.spi.calls[k].device, k % 4) << k;
    EXPECT_EQ(r.spi.ends[k], k % 4) << k;
    EXPECT_EQ(r.spi.calls[k].len, 3u);
    // Figure 6-1: 0000 0 1 SGL D2 | D1 D0 xxxxxx | xxxxxxxx, single-ended, the don't-care bits as 1s.
    const std::uint8_t ch = channel_order[k / 4];
    EXPECT_EQ(r.spi.calls[k].tx[0], 0x06) << k;
    EXPECT_EQ(r.spi.calls[k].tx[1], static_cast<std::uint8_t>((ch << 6) | 0x3F)) << k;
    EXPECT_EQ(r.spi.calls[k].tx[2], 0xFF) << k;
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.adc[i]->conversions, 4u) << i;
    EXPECT_EQ(r.adc[i]->last_command, 0b11010) << i;  // start, single-ended, D2 0, channel 2 (Z) last
    const auto& u = set.unit[static_cast<std::size_t>(i)];
    EXPECT_EQ(u.raw[3], Code(kVrefV)) << i;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(u.raw[static_cast<std::size_t>(a)], Code(kVrefV + kAccelG[i][a] * kSensVPerG)) << i << a;
      // Parallax formula on the codes: within one code (~0.022 m/s^2) and the 4095/4096 scale of the formula.
      EXPECT_NEAR(u.accel_sensor_mps2[static_cast<std::size_t>(a)], kAccelG[i][a] * 9.80665,
                  3.3 / 4096.0 / kSensVPerG * 9.80665 + 3.0 * 9.80665 / 4096.0)
          << i << a;
    }
  }
  // The set's time is the middle of Start and Collect (the set carries its own time).
  EXPECT_EQ(set.t_us, 5350u);
  EXPECT_EQ(set.spread_us, 700u);
}

TEST(H48cSpiArray, SameCodesAsTheBitBangedArray) {
  Rig r;
  H48cSet spi_set;
  ASSERT_EQ(ReadTableSet(r, spi_set), Status::kOk);

  // The original wiring: CLK and DIO bit-banged (tests/drivers/h48c/test_h48c.cpp's rig), same analog inputs.
  ModelClock clock;
  PinNet net{clock};
  const int clk = net.AddLine("CLK", Pull::kDown);
  const int dio = net.AddLine("DIO", Pull::kUp);
  const int cs[4] = {net.AddLine("CS0", Pull::kUp), net.AddLine("CS1", Pull::kUp),
                     net.AddLine("CS2", Pull::kUp), net.AddLine("CS3", Pull::kUp)};
  SimGpioPin clk_pin{net, clk}, dio_pin{net, dio};
  SimGpioPin cs_pin[4] = {{net, cs[0]}, {net, cs[1]}, {net, cs[2]}, {net, cs[3]}};
  std::unique_ptr<Mcp3204Model> adc[4];
  for (int i = 0; i < 4; ++i) {
    adc[i] = std::make_unique<Mcp3204Model>(net, "bb#" + std::to_string(i), cs[i], clk, dio, dio, 3.3, 3.3);
    adc[i]->vin_v = r.adc[i]->vin_v;
  }
  ThreeWireBitBang bus{clk_pin, dio_pin, clock, 1};
  H48cArray bitbang{bus, {&cs_pin[0], &cs_pin[1], &cs_pin[2], &cs_pin[3]}, 4};
  ASSERT_EQ(bitbang.Init(), Status::kOk);
  H48cSet bb_set;
  ASSERT_EQ(bitbang.ReadSet(bb_set), Status::kOk);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(spi_set.unit[i].raw, bb_set.unit[i].raw) << i;
    EXPECT_EQ(spi_set.unit[i].accel_sensor_mps2, bb_set.unit[i].accel_sensor_mps2) << i;
  }
  EXPECT_EQ(spi_set.good_mask, bb_set.good_mask);
}

TEST(H48cSpiArray, BusyCollectBeforeTheEndAndALostInterrupt) {
  Rig r;
  ASSERT_EQ(r.array.Init(0), Status::kOk);
  H48cSet set;
  EXPECT_EQ(r.array.Collect(100, set), Status::kUnavailable);  // nothing started
  ASSERT_EQ(r.array.Start(1000), Status::kOk);
  ASSERT_TRUE(r.array.Busy());
  EXPECT_EQ(r.array.Start(1100), Status::kBusy);  // nothing changed: still the first conversion
  EXPECT_EQ(r.spi.calls.size(), 1u);
  EXPECT_EQ(r.array.Collect(1200, set), Status::kUnavailable);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(r.spi.Complete());
  EXPECT_TRUE(r.array.Busy());
  // The interrupts stop (a lost completion): the next starts are refused until kStuckUs, then it restarts.
  EXPECT_EQ(r.array.Start(1000 + H48cSpiArray::kStuckUs - 1), Status::kBusy);
  EXPECT_EQ(r.array.stuck_sets(), 0u);
  EXPECT_EQ(r.array.Start(1000 + H48cSpiArray::kStuckUs), Status::kOk);
  EXPECT_EQ(r.array.stuck_sets(), 1u);
  EXPECT_EQ(r.spi.ends.back(), 1u);  // conversion 5 (unit 1's X) deselected when abandoned
  while (r.spi.Complete()) {
  }
  ASSERT_EQ(r.array.Collect(4000, set), Status::kOk);
  EXPECT_EQ(set.good_mask, 0x0F);
  EXPECT_EQ(r.array.Collect(4100, set), Status::kUnavailable);  // collected once
  EXPECT_TRUE(r.net.violations().empty()) << r.net.violations().front();
}

TEST(H48cSpiArray, SilentUnitAndBusErrorAreReportedPerUnit) {
  Rig r;
  ASSERT_EQ(r.array.Init(0), Status::kOk);
  r.adc[2]->fault = Mcp3204Model::Fault::kNoAnswer;  // DIO follows MOSI's 1s: the null bit reads 1
  H48cSet set;
  EXPECT_EQ(r.ReadSet(5000, set), Status::kCorrupt);
  EXPECT_EQ(set.good_mask, 0x0B);
  EXPECT_EQ(set.unit[2].state, SensorState::kNoAnswer);
  EXPECT_EQ(set.unit[0].state, SensorState::kOk);

  r.adc[2]->fault = Mcp3204Model::Fault::kNone;
  r.spi.fail_at = static_cast<int>(r.spi.calls.size()) + 6;  // the 7th conversion of the next set
  EXPECT_EQ(r.ReadSet(10000, set), Status::kBusError);
  EXPECT_EQ(set.good_mask, 0x00);
  EXPECT_FALSE(r.array.Busy());
  r.spi.fail_at = -1;
  EXPECT_EQ(r.ReadSet(15000, set), Status::kOk);  // and the next set is good again
  EXPECT_EQ(set.good_mask, 0x0F);
}

TEST(H48cSpiArray, BadUnitCountTouchesNoBus) {
  Rig r;
  H48cSpiArray none(r.spi, 0), five(r.spi, 5);
  H48cSet set;
  EXPECT_EQ(none.Init(0), Status::kInvalidArgument);
  EXPECT_EQ(none.Start(0), Status::kInvalidArgument);
  EXPECT_EQ(five.Start(0), Status::kInvalidArgument);
  EXPECT_EQ(none.Collect(0, set), Status::kUnavailable);
  EXPECT_TRUE(r.spi.calls.empty());
}

}  // namespace
