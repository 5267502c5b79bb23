// The H48C array on a hardware SPI port whose transfers run in the background (drivers::AsyncSpi: SPI3 + DMA1
// on the board, firmware/boards/stm32f405/h48c_spi_dma.*). The bit-banged H48cArray keeps the CPU on the bus
// for the whole wire time of a set; here the CPU arms one 3-byte conversion at a time and is called back when
// it has been shifted.
//
// Wire protocol: the MCP3204 in 8-bit segments, SPI mode 0,0 (DS21298E section 6.1, figure 6-1): bytes
// 0000 01 SGL D2 / D1 D0 xxxxxx / xxxxxxxx out (the x sent as 1s, see below), ??? 0 B11..B8 / B7..B0 back.
// The H48C ties the MCP3204's DIN and DOUT to one DIO pin (Parallax #28026): MISO goes straight to DIO and
// MOSI through a series resistor (docs/wiring.md: 4.7 kOhm), so DIO follows MOSI while the ADC's output is
// high-impedance (start bit to D0: the received bits there echo the command and are ignored) and the ADC's
// output wins from the null bit on (the resistor limits the current to 0.7 mA at 3.3 V, inside the 1 mA of
// the DOUT level specification). The don't-care bits go out as 1s, so a unit that does not answer leaves DIO
// high at the null bit (kCorrupt) rather than reading MOSI's zeros as code 0. SPI's bidirectional mode does
// not fit: the line turns round inside the second byte, at a bit a byte-wide peripheral cannot switch at.
//
// A set: Vref, X, Y, Z of every unit (kH48cChannelOrder, units interleaved, as H48cArray), 16 conversions
// with the chip select raised between them (the MCP3204 needs CS high between conversions, t_CSH 500 ns). The
// checks are H48cSetChecker's, the same as the bit-banged array's.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "drivers/h48c/h48c.hpp"

namespace tn::drivers {

class H48cSpiArray final : public AsyncSpiClient {
 public:
  static constexpr std::uint8_t kConversions = 4 * kH48cMaxUnits;
  /// A set still running this long after its start is abandoned by the next Start() (a lost completion
  /// interrupt). A set takes 48 bytes at 656 kHz: 0.6 ms of wire time plus the completion interrupts.
  static constexpr std::uint64_t kStuckUs = 2500;

  /// `units` 1..4: devices 0..units-1 of `bus` are the units' chip selects. Other counts: kInvalidArgument.
  H48cSpiArray(AsyncSpi& bus, std::uint8_t units, const H48cParams& p = H48cParams{});
  /// Marks every unit initialised (the identity check is the first sets' Vref classification, as the set
  /// checker does for every set).
  Status Init(std::uint64_t now_us);
  /// Starts a set at `now_us`. kBusy while one runs (nothing changed), unless it has run for kStuckUs: then
  /// it is abandoned (counted in stuck_sets()) and the new one starts. Bus errors from the first Begin().
  Status Start(std::uint64_t now_us);
  bool Busy() const { return busy_; }
  /// The finished set (once Busy() is false): kUnavailable when none has finished since the last call; a
  /// set that failed on the bus reports that error for every unit (the health counters see it).
  Status Collect(std::uint64_t now_us, H48cSet& out);
  /// AsyncSpi completion (interrupt context): raises the chip select, arms the next conversion.
  void OnTransferDone() override;

  const H48cSetChecker& checker() const { return checker_; }
  std::uint32_t stuck_sets() const { return stuck_; }
  /// The three bytes sent for conversion k of a set (for tests and the bench).
  const std::uint8_t* tx_frame(std::uint8_t k) const { return tx_[k]; }

 private:
  std::uint8_t Unit(std::uint8_t k) const { return static_cast<std::uint8_t>(k % units_); }
  AsyncSpi& bus_;
  std::uint8_t units_;
  H48cSetChecker checker_;
  std::uint8_t tx_[kConversions][3] = {};
  std::uint8_t rx_[kConversions][3] = {};
  std::uint8_t total_ = 0;
  volatile std::uint8_t next_ = 0;
  volatile bool busy_ = false;
  volatile bool ready_ = false;
  volatile Status bus_status_ = Status::kOk;
  std::uint64_t t0_us_ = 0;
  std::uint32_t stuck_ = 0;
};

}  // namespace tn::drivers
