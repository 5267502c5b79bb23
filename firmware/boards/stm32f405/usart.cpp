#include "firmware/boards/stm32f405/usart.hpp"

#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/usart.hpp"

namespace tn::board {
namespace {
regs::Usart& Port(std::uintptr_t base) { return regs::At<regs::Usart>(base); }
}  // namespace

drivers::Status UsartPort::Start(std::uint32_t baud) {
  regs::Usart& u = Port(base_);
  u.CR1 = 0;
  if (DoSetBaud(baud) != drivers::Status::kOk) return drivers::Status::kInvalidArgument;
  u.CR2 = 0;  // 1 stop bit
  u.CR3 = 0;  // no flow control, no DMA
  u.CR1 = regs::kUsartCr1Ue | regs::kUsartCr1Te | regs::kUsartCr1Re | regs::kUsartCr1Rxneie;
  regs::NvicEnable(irq_);
  return drivers::Status::kOk;
}

drivers::Status UsartPort::DoSetBaud(std::uint32_t baud) {
  // BRR must be at least 16 (USARTDIV >= 1) and fit 16 bits (RM0090 30.6.3).
  const std::uint32_t brr = regs::UsartBrr(pclk_hz_, baud);
  if (baud > pclk_hz_ / 16u || brr < 16u || brr > 0xFFFFu) return drivers::Status::kInvalidArgument;
  Port(base_).BRR = brr;
  return drivers::Status::kOk;
}

void UsartPort::OnInterrupt() {
  regs::Usart& u = Port(base_);
  const std::uint32_t sr = u.SR;
  if ((sr & (regs::kUsartSrRxne | regs::kUsartSrOre | regs::kUsartSrFe | regs::kUsartSrNf |
             regs::kUsartSrPe)) != 0) {
    // Reading SR then DR clears RXNE and the error flags (RM0090 30.6.1).
    const auto byte = static_cast<std::uint8_t>(u.DR & 0xFFu);
    if ((sr & regs::kUsartSrOre) != 0) {
      errors_ = errors_ + 1;
      overruns_ = overruns_ + 1;
    } else if ((sr & (regs::kUsartSrFe | regs::kUsartSrNf | regs::kUsartSrPe)) != 0) {
      errors_ = errors_ + 1;
      line_errors_ = line_errors_ + 1;
    } else if (!rx_.Push(byte)) {
      errors_ = errors_ + 1;  // ring overflow: the byte is lost
      ring_dropped_ = ring_dropped_ + 1;
    }
  }
  if ((u.CR1 & regs::kUsartCr1Txeie) != 0 && (sr & regs::kUsartSrTxe) != 0) {
    std::uint8_t b;
    if (tx_.Pop(b)) {
      u.DR = b;
    } else {
      u.CR1 = u.CR1 & ~regs::kUsartCr1Txeie;
    }
  }
}

void UsartPort::Kick() {
  regs::Usart& u = Port(base_);
  const std::uint32_t primask = regs::SavePrimask();
  regs::DisableIrq();
  std::uint8_t b;
  while ((u.SR & regs::kUsartSrTxe) != 0 && tx_.Pop(b)) u.DR = b;
  if (!tx_.Empty()) u.CR1 = u.CR1 | regs::kUsartCr1Txeie;
  regs::RestorePrimask(primask);
}

std::size_t UsartPort::DoWrite(const std::uint8_t* data, std::size_t len) {
  const std::size_t n = tx_.Push(data, len);
  Kick();
  return n;
}

std::size_t UsartPort::DoRead(std::uint8_t* out, std::size_t max_len) { return rx_.Pop(out, max_len); }

void UsartPort::Flush() {
  while (!tx_.Empty()) Kick();
  while ((Port(base_).SR & regs::kUsartSrTc) == 0) {
  }
}

}  // namespace tn::board
