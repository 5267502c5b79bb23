// SPI3 + DMA1 as a drivers::AsyncSpi (board code: the H48C array, drivers/h48c/h48c_spi.hpp, docs/wiring.md
// "H48C array on SPI3"). Registers per RM0090: SPI section 28 (master, mode 0,0, 8-bit, software NSS, RXDMAEN
// and TXDMAEN in CR2, 28.3.9), DMA section 10 (DMA1 request mapping table 42: SPI3_RX stream 0 channel 0,
// SPI3_TX stream 5 channel 0; peripheral-to-memory and memory-to-peripheral, direct mode, NDTR bytes, the
// stream disabled by hardware at transfer complete, flags cleared through LIFCR/HIFCR). One transfer: the
// device's chip select (a GPIOC pin) low, the RX stream armed first (transfer-complete interrupt), then the
// TX stream, whose first request starts the clock (RM0090 28.3.9: enable RX DMA before TX). The RX stream's
// transfer-complete interrupt (DMA1_Stream0_IRQHandler) tells the client. Wiring: SCK PC10, MISO PC11 to the
// modules' DIO, MOSI PC12 through 4.7 kOhm to DIO. CCM is not reachable by DMA: the client's buffers must be
// in the main SRAM.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"

namespace tn::board {

class Spi3Dma final : public drivers::AsyncSpi {
 public:
  static constexpr std::uint8_t kMaxDevices = 4;
  /// Device i's chip select is GPIOC pin cs_pin_c[i] (active low); `devices` 1..4.
  Spi3Dma(const std::array<std::uint8_t, kMaxDevices>& cs_pin_c, std::uint8_t devices);
  /// Clocks, pins (AF6), SPI3 at APB1 / 64 (656 kHz from 42 MHz; the MCP3204 allows 1 MHz at 2.7 V),
  /// DMA1 streams 0 (RX) and 5 (TX), the stream 0 interrupt in the NVIC.
  void Init();
  /// DMA1 stream 0 interrupt: the transfer's last byte has been received.
  void OnRxComplete();

 private:
  drivers::Status DoBegin(std::uint8_t device, const std::uint8_t* tx, std::uint8_t* rx, std::size_t len,
                          drivers::AsyncSpiClient* client) override;
  void DoEnd(std::uint8_t device) override;
  std::array<std::uint8_t, kMaxDevices> cs_;
  std::uint8_t devices_;
  drivers::AsyncSpiClient* volatile client_ = nullptr;
  volatile bool busy_ = false;
};

}  // namespace tn::board
