// Model of one STM32F405 flash sector (RM0090 3.6) as NvStorage for power-loss tests of the record store:
// erase sets every byte to 0xFF; programming can only clear bits (a byte that needs a 0 -> 1 change fails
// with kBusError, as PGSERR/PGPERR would); erase and program operations are counted (endurance: 10,000 erase
// cycles per sector, DS8626 table "Flash memory endurance and data retention"). Power loss: PowerCutAfter(n)
// cuts the supply after n more events, an event being one byte programmed or one sector erase. A cut during
// an erase leaves the sector half erased: the first half 0xFF, the second half with its bits partly cleared
// (an interrupted erase leaves undefined contents). After a cut every operation fails (kBusError) until
// PowerOn().
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "drivers/bus/interfaces.hpp"

namespace tn::host {

class FlashSectorModel final : public drivers::NvStorage {
 public:
  static constexpr std::uint32_t kEnduranceCycles = 10000;
  explicit FlashSectorModel(std::size_t size) : bytes(size, 0xFF) {}

  std::vector<std::uint8_t> bytes;
  std::uint32_t erase_cycles = 0;  ///< erases started (an interrupted one counts)
  std::uint32_t bytes_programmed = 0;

  void PowerCutAfter(std::uint64_t events) { cut_after_ = events; }
  void PowerOn() {
    powered_ = true;
    cut_after_ = UINT64_MAX;
  }
  bool powered() const { return powered_; }

 private:
  bool Event();
  std::size_t DoSize() const override { return bytes.size(); }
  drivers::Status DoRead(std::size_t offset, std::uint8_t* out, std::size_t len) override;
  drivers::Status DoWrite(std::size_t offset, const std::uint8_t* data, std::size_t len) override;
  drivers::Status DoErase() override;
  std::uint64_t cut_after_ = UINT64_MAX;
  bool powered_ = true;
};

}  // namespace tn::host
