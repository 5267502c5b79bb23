// Interrupt-driven USART driver, generic over the port (USART1 console, USART2 GPS, USART3): RX interrupt
// into a ring buffer, buffered TX drained by the TXE interrupt.
#pragma once

#include <cstdint>

#include "drivers/bus/interfaces.hpp"
#include "firmware/app/ring_buffer.hpp"

namespace tn::board {

class UsartPort final : public drivers::Uart {
 public:
  static constexpr std::size_t kRxSize = 256;
  static constexpr std::size_t kTxSize = 4096;

  /// `base`: regs::kUsart{1,2,3}Base; `irq`: its NVIC number; `pclk_hz`: its APB clock.
  UsartPort(std::uintptr_t base, unsigned irq, std::uint32_t pclk_hz)
      : base_(base), irq_(irq), pclk_hz_(pclk_hz) {}

  /// Configures 8N1 at `baud`, enables RX interrupt, transmitter and receiver. The port's RCC clock and pins
  /// must already be enabled (board Init). Bytes received before this call are lost (QEMU drops them too).
  drivers::Status Start(std::uint32_t baud);
  /// Call from the port's IRQ handler.
  void OnInterrupt();
  /// Sets the APB clock the baud rate is derived from (before Start).
  void SetPclk(std::uint32_t pclk_hz) { pclk_hz_ = pclk_hz; }
  /// Blocks until every queued byte has left (start-up banner, fatal messages, bench output).
  void Flush();

 private:
  std::size_t DoWrite(const std::uint8_t* data, std::size_t len) override;
  std::size_t DoRead(std::uint8_t* out, std::size_t max_len) override;
  drivers::Status DoSetBaud(std::uint32_t baud) override;
  std::uint32_t DoErrorCount() const override { return errors_; }
  drivers::UartRxErrors DoRxErrors() const override {
    drivers::UartRxErrors e;
    e.overruns = overruns_;
    e.line_errors = line_errors_;
    e.ring_dropped = ring_dropped_;
    return e;
  }
  // Moves queued bytes into DR while TXE is set (interrupts masked: the ISR is the other consumer), then
  // leaves TXEIE on while bytes remain. (QEMU 7.2 never raises the TXE interrupt but always shows TXE set,
  // so there everything leaves here.)
  void Kick();

  std::uintptr_t base_;
  unsigned irq_;
  std::uint32_t pclk_hz_;
  app::RingBuffer<kRxSize> rx_;
  app::RingBuffer<kTxSize> tx_;
  volatile std::uint32_t errors_ = 0;  ///< sum of the three below
  volatile std::uint32_t overruns_ = 0, line_errors_ = 0, ring_dropped_ = 0;
};

}  // namespace tn::board
