// Microchip 24LC256 / 24LC512 I2C serial EEPROM (datasheets DS20001203 "24AA256/24LC256/24FC256" and
// DS20001203-family 24LC512 DS21754), written against drivers::I2cBus:
// - control byte 1010 A2 A1 A0 (7-bit address 0x50 | chip select), then the word address high byte, low byte;
// - reads: random/sequential read (address write, repeated start, read; the pointer runs across pages);
// - writes: page writes of at most one page (64 bytes on the 24LC256, 128 on the 24LC512); bytes past the
// page
//   end would wrap to the page start (datasheet 6.2 note), so a write is split at every page boundary;
// - after the STOP the part runs its self-timed write cycle (5 ms max) and acknowledges nothing: the driver
//   polls for the ACK (datasheet 7.0) instead of waiting a fixed time.
// No CPU stall: BeginWrite() only queues the job; Step(), called from a task, does one bus transaction (one
// page write, or one ACK poll) and returns. Endurance is per page (1,000,000 cycles; a partial page write
// still cycles the whole page), so the driver counts page write cycles.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"

namespace tn::drivers {

enum class Eeprom24Part : std::uint8_t { k24lc256, k24lc512 };

class Eeprom24 {
 public:
  static constexpr std::uint8_t kBaseAddress = 0x50;           ///< 1010 000 (A2..A0 = 0)
  static constexpr std::uint32_t kEndurancePerPage = 1000000;  ///< erase/write cycles (datasheet features)
  static constexpr std::size_t kMaxPage = 128;
  /// ACK polls before a write cycle counts as failed: 5 ms max cycle / ~25 us per 400 kHz poll is 200; 2000
  /// covers a 100 kHz bus and tasks that poll more slowly than the bus could.
  static constexpr std::uint32_t kMaxPolls = 2000;

  /// `chip_select`: the A2..A0 pin strapping (0..7).
  Eeprom24(I2cBus& bus, Eeprom24Part part, std::uint8_t chip_select = 0)
      : bus_(bus),
        addr7_(static_cast<std::uint8_t>(kBaseAddress | (chip_select & 7u))),
        size_(part == Eeprom24Part::k24lc512 ? 65536u : 32768u),
        page_(part == Eeprom24Part::k24lc512 ? 128u : 64u) {}

  std::size_t Size() const { return size_; }
  std::size_t PageSize() const { return page_; }
  std::uint8_t Address7() const { return addr7_; }

  /// Sequential read of `len` bytes from `addr` (one transaction). Errors: kInvalidArgument, kOutOfRange,
  /// kBusy (a write job is running: the part does not answer during its write cycle), the bus error.
  Status Read(std::size_t addr, std::uint8_t* out, std::size_t len);

  /// Queues writing `len` bytes at `addr`; `data` must stay valid until the job ends. Errors:
  /// kInvalidArgument, kOutOfRange, kBusy (a job is running).
  Status BeginWrite(std::size_t addr, const std::uint8_t* data, std::size_t len);
  /// One bounded step of the job: one page-write transaction (at most PageSize() + 2 bytes on the bus) or one
  /// ACK poll. Returns kBusy while the job runs, kOk once every page is written and its cycle complete (and
  /// while idle), or the error that ended it (kTimeout: no ACK after kMaxPolls polls; a bus error).
  Status Step();
  bool Busy() const { return state_ != State::kIdle; }

  /// Cuts the job short (power loss in tests, or an abort): the part may be mid-cycle.
  void Abandon() { state_ = State::kIdle; }

  // Counters since start-up.
  std::uint32_t PageWrites() const { return page_writes_; }  ///< write cycles started (each cycles one page)
  std::uint32_t AckPolls() const { return polls_total_; }    ///< polls answered with NACK (part busy)
  std::uint32_t Failures() const { return failures_; }       ///< jobs ended by an error

 private:
  enum class State : std::uint8_t { kIdle, kWrite, kPoll };
  Status Fail(Status s);

  I2cBus& bus_;
  std::uint8_t addr7_;
  std::size_t size_, page_;
  State state_ = State::kIdle;
  const std::uint8_t* data_ = nullptr;
  std::size_t addr_ = 0, left_ = 0;
  std::uint32_t polls_ = 0;
  std::uint8_t tx_[2 + kMaxPage] = {};
  std::uint32_t page_writes_ = 0, polls_total_ = 0, failures_ = 0;
};

}  // namespace tn::drivers
