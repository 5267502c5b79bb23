// 24LC256 / 24LC512 driver against the transaction-checked model (host_sim/models/eeprom24_model.hpp). The
// expected numbers follow from the datasheet (DS20001203: 64-byte pages, 32 KB; 24LC512: 128-byte pages,
// 64 KB; 5 ms write cycle, no ACK during it) and the bus timing, not from the driver.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "drivers/eeprom24/eeprom24.hpp"
#include "host_sim/models/eeprom24_model.hpp"

using tn::drivers::Eeprom24;
using tn::drivers::Eeprom24Part;
using tn::drivers::Status;
using tn::host::Eeprom24Model;
using tn::host::ModelClock;

namespace {

std::vector<std::uint8_t> Pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + 37 * i + (i >> 3));
  return v;
}

// Runs the job to its end; returns the final status and counts the steps.
Status RunJob(Eeprom24& e, int& steps) {
  Status s = Status::kBusy;
  steps = 0;
  while ((s = e.Step()) == Status::kBusy && steps < 1000000) ++steps;
  return s;
}

TEST(Eeprom24, WriteSplitsAtPageBoundariesAndPollsForTheAck) {
  ModelClock clock;
  Eeprom24Model model(clock, 32768, 64);
  Eeprom24 e(model, Eeprom24Part::k24lc256);
  // 300 bytes from address 1000 (= 15 * 64 + 40): pages 15 (24 bytes), 16..19 (4 x 64), 20 (20 bytes).
  const auto data = Pattern(300, 1);
  EXPECT_EQ(e.BeginWrite(1000, data.data(), data.size()), Status::kBusy);
  EXPECT_TRUE(e.Busy());
  EXPECT_EQ(e.BeginWrite(0, data.data(), 1), Status::kBusy);  // one job at a time
  int steps = 0;
  ASSERT_EQ(RunJob(e, steps), Status::kOk);
  EXPECT_TRUE(model.violations.empty()) << model.violations.front();
  EXPECT_EQ(e.PageWrites(), 6u);
  for (std::size_t p = 15; p <= 20; ++p) EXPECT_EQ(model.page_cycles[p], 1u) << p;
  EXPECT_EQ(model.page_cycles[14], 0u);
  EXPECT_EQ(model.page_cycles[21], 0u);
  for (std::size_t i = 0; i < data.size(); ++i) ASSERT_EQ(model.mem[1000 + i], data[i]) << i;
  EXPECT_EQ(model.mem[999], 0xFF);
  EXPECT_EQ(model.mem[1300], 0xFF);
  // ACK polling: a NACKed poll is start + control byte (9 bits) + stop = 11 bit times = 27.5 us at 400 kHz,
  // so a 5 ms cycle takes 5 ms / 27.5 us = 181.8 polls (181 or 182 per page).
  EXPECT_NEAR(static_cast<double>(e.AckPolls()) / 6.0, 5000.0 / 27.5, 1.0);
  EXPECT_EQ(model.nacked_while_busy, e.AckPolls());
  EXPECT_EQ(steps + 1, static_cast<int>(6 + 6 + e.AckPolls()));  // one transaction per step

  std::vector<std::uint8_t> back(300);
  ASSERT_EQ(e.Read(1000, back.data(), back.size()), Status::kOk);  // sequential read across pages
  EXPECT_EQ(back, data);
}

TEST(Eeprom24, Part24lc512Has128BytePagesAnd64KiB) {
  ModelClock clock;
  Eeprom24Model model(clock, 65536, 128);
  Eeprom24 e(model, Eeprom24Part::k24lc512, 3);
  Eeprom24Model wrong_cs(clock, 65536, 128, 0);
  EXPECT_EQ(e.Size(), 65536u);
  EXPECT_EQ(e.PageSize(), 128u);
  EXPECT_EQ(e.Address7(), 0x53);
  Eeprom24Model m3(clock, 65536, 128, 3);
  Eeprom24 e3(m3, Eeprom24Part::k24lc512, 3);
  const auto data = Pattern(256, 9);
  ASSERT_EQ(e3.BeginWrite(65536 - 256, data.data(), data.size()), Status::kBusy);
  int steps = 0;
  ASSERT_EQ(RunJob(e3, steps), Status::kOk);
  EXPECT_EQ(e3.PageWrites(), 2u);  // two aligned 128-byte pages
  EXPECT_TRUE(m3.violations.empty());
  // The device at another chip select does not answer.
  Eeprom24 nobody(wrong_cs, Eeprom24Part::k24lc512, 5);
  std::uint8_t b = 0;
  EXPECT_EQ(nobody.Read(0, &b, 1), Status::kNack);
}

TEST(Eeprom24, BadArgumentsChangeNothing) {
  ModelClock clock;
  Eeprom24Model model(clock, 32768, 64);
  Eeprom24 e(model, Eeprom24Part::k24lc256);
  std::uint8_t b[4] = {};
  EXPECT_EQ(e.BeginWrite(32767, b, 2), Status::kOutOfRange);
  EXPECT_EQ(e.BeginWrite(0, nullptr, 2), Status::kInvalidArgument);
  EXPECT_EQ(e.BeginWrite(0, b, 0), Status::kInvalidArgument);
  EXPECT_EQ(e.Read(32768, b, 1), Status::kOutOfRange);
  EXPECT_EQ(e.Read(0, nullptr, 1), Status::kInvalidArgument);
  EXPECT_FALSE(e.Busy());
  EXPECT_EQ(e.PageWrites(), 0u);
  EXPECT_EQ(e.Step(), Status::kOk);  // idle
  // A read during a write job is refused (the part would NACK mid-cycle).
  ASSERT_EQ(e.BeginWrite(0, b, 4), Status::kBusy);
  EXPECT_EQ(e.Read(0, b, 1), Status::kBusy);
}

TEST(Eeprom24, MissingDeviceTimesOutInsteadOfHanging) {
  ModelClock clock;
  Eeprom24Model model(clock, 32768, 64, 7);  // strapped elsewhere: never answers address 0x50
  Eeprom24 e(model, Eeprom24Part::k24lc256);
  std::uint8_t b[4] = {1, 2, 3, 4};
  ASSERT_EQ(e.BeginWrite(0, b, 4), Status::kBusy);
  int steps = 0;
  EXPECT_EQ(RunJob(e, steps), Status::kTimeout);
  EXPECT_EQ(steps, static_cast<int>(Eeprom24::kMaxPolls));
  EXPECT_EQ(e.Failures(), 1u);
  EXPECT_FALSE(e.Busy());
}

// The model itself flags what a careless driver would do (so the clean runs above mean something).
TEST(Eeprom24Model, FlagsPageCrossingAndShortAddress) {
  ModelClock clock;
  Eeprom24Model model(clock, 32768, 64);
  std::uint8_t tx[70] = {0x00, 60};
  for (int i = 2; i < 70; ++i) tx[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(model.WriteRead(0x50, tx, 2 + 8, nullptr, 0), Status::kOk);  // 60..67 crosses 64
  ASSERT_EQ(model.violations.size(), 1u);
  EXPECT_EQ(model.mem[0],
            6);  // wrapped to the page start: byte 5 of the data (index 2 + 4) went to address 0
  EXPECT_EQ(model.WriteRead(0x50, tx, 2, nullptr, 0), Status::kNack);  // write cycle running
  clock.AdvanceUs(5000);
  EXPECT_EQ(model.WriteRead(0x50, tx, 1, nullptr, 0), Status::kOk);
  EXPECT_EQ(model.violations.size(), 2u);
}

}  // namespace
