// The H48C array on SPI3 with DMA (board option; docs/wiring.md "H48C array on SPI3"): the bit-banged 3-wire
// bus (drivers/bitbang) keeps the CPU busy for the whole wire time of a set (about 12 % of the chip at 200 Hz);
// here SPI3 shifts the 16 MCP3204 conversions of a set (Vref, X, Y, Z of four units, 3 bytes each, mode 0,0,
// DS21298E section 6.1) while DMA1 moves the bytes, and the CPU only handles one DMA interrupt per conversion
// (chip select up, next conversion armed). Wiring: SCK PC10, MISO PC11 to each module's DIO, MOSI PC12 through
// 1 kOhm to DIO (the H48C ties the MCP3204's DIN and DOUT together), chip selects as for the bit-banged bus.
// The set's checks are drivers::H48cSetChecker, the same as the bit-banged H48cArray's.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/h48c/h48c.hpp"

namespace tn::board {

class H48cSpiDma {
 public:
  static constexpr std::uint8_t kConversionsPerUnit = 4;
  /// Chip selects: GPIOC pins of units 0..3 (active low). `units` 1..4.
  H48cSpiDma(const std::array<std::uint8_t, drivers::kH48cMaxUnits>& cs_pin_c, std::uint8_t units,
             const drivers::H48cParams& p = drivers::H48cParams{});
  /// Clocks, pins (AF6), SPI3 master mode 0,0 at APB1 / 64 (656 kHz from 42 MHz; the MCP3204 allows 1 MHz at
  /// 2.7 V), DMA1 streams 0 (RX, interrupt) and 5 (TX), NVIC. Marks every unit initialised (the identity
  /// check is the first sets' Vref classification).
  void Init(std::uint64_t now_us);
  /// Starts a set at `now_us`. kBusy while one is running (nothing changed).
  drivers::Status Start(std::uint64_t now_us);
  bool Busy() const { return busy_; }
  /// The finished set (after Busy() turned false): kUnavailable when none has finished since the last call.
  drivers::Status Collect(std::uint64_t now_us, drivers::H48cSet& out);
  /// DMA1 stream 0 transfer-complete interrupt: one conversion done.
  void OnRxComplete();
  const drivers::H48cSetChecker& checker() const { return checker_; }

 private:
  void Arm();  // chip select down, both streams on for conversion next_
  std::array<std::uint8_t, drivers::kH48cMaxUnits> cs_;
  std::uint8_t units_;
  drivers::H48cSetChecker checker_;
  std::uint8_t tx_[16][3] = {};
  std::uint8_t rx_[16][3] = {};
  volatile std::uint8_t next_ = 0;
  std::uint8_t total_ = 0;
  volatile bool busy_ = false;
  bool ready_ = false;
  std::uint64_t t0_us_ = 0;
};

}  // namespace tn::board
