// Transaction-checked model of a Microchip 24LC256 / 24LC512 I2C EEPROM (DS20001203, DS21754) behind an
// I2cBus, on a ModelClock that advances by the bus time of every transfer (9 bits per byte plus start/stop at
// `scl_hz`). It checks what the datasheet requires and records every breach in `violations`:
// - address 1010 A2A1A0 (else NACK); during the self-timed write cycle (t_wc, 5 ms max) nothing is
//   acknowledged (ACK polling, datasheet 7.0);
// - a write needs both word-address bytes; address bits above the part's size are a violation;
// - a page write of more than one page, or one that crosses a page boundary, is a violation (the part would
//   wrap to the start of the page and overwrite it: the model does that too);
// - a write cycle starts only on a STOP after at least one data byte; a write of the address alone just sets
//   the pointer; sequential reads run across pages and wrap at the end of the array.
// Power loss: PowerCutAfter(n) cuts the supply after n more events, an event being one data byte latched into
// the page buffer or one write cycle. A cut while bytes are latched loses them (no cycle); a cut during a
// write cycle leaves that page write partly done: the first half of its bytes programmed, the rest corrupted
// (the cell contents of an interrupted EEPROM cycle are undefined). After a cut nothing answers until
// PowerOn(). Every write cycle counts against its page (`page_cycles`), the endurance unit of the datasheet.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/bus/interfaces.hpp"
#include "host_sim/models/pin_net.hpp"

namespace tn::host {

class Eeprom24Model : public drivers::I2cBus {
 public:
  Eeprom24Model(ModelClock& clock, std::size_t size_bytes, std::size_t page_bytes,
                std::uint8_t chip_select = 0, std::uint32_t scl_hz = 400000)
      : mem(size_bytes, 0xFF),
        page_cycles(size_bytes / page_bytes, 0),
        clock_(clock),
        page_(page_bytes),
        addr7_(static_cast<std::uint8_t>(0x50 | (chip_select & 7u))),
        scl_hz_(scl_hz) {}

  std::vector<std::uint8_t> mem;           ///< the array (factory state 0xFF)
  std::vector<std::uint32_t> page_cycles;  ///< write cycles per page
  std::vector<std::string> violations;
  std::uint64_t t_wc_ns = 5000000;  ///< write-cycle time (datasheet max 5 ms)
  std::uint32_t nacked_while_busy = 0;

  void PowerCutAfter(std::uint64_t events) { cut_after_ = events; }
  bool powered() const { return powered_; }
  /// Power back on: an interrupted cycle is over (its page as left by the cut), pointer 0, idle.
  void PowerOn();
  std::uint64_t events() const { return events_; }

 private:
  drivers::Status DoWriteRead(std::uint8_t addr7, const std::uint8_t* tx, std::size_t tx_len,
                              std::uint8_t* rx, std::size_t rx_len) override;
  bool Event();  // counts one event; false when the power is cut by it
  void BusTime(std::size_t bytes) {
    clock_.AdvanceNs(static_cast<std::uint64_t>((9 * bytes + 2) * 1000000000ull / scl_hz_));
  }
  ModelClock& clock_;
  std::size_t page_;
  std::uint8_t addr7_;
  std::uint32_t scl_hz_;
  std::size_t ptr_ = 0;
  std::uint64_t busy_until_ns_ = 0;
  std::uint64_t cut_after_ = UINT64_MAX, events_ = 0;
  bool powered_ = true;
};

}  // namespace tn::host
