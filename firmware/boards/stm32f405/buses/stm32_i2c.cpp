#include "firmware/boards/stm32f405/buses/stm32_i2c.hpp"

#include <initializer_list>

#include "firmware/boards/stm32f405/regs/rcc.hpp"

namespace tn::board {

using namespace regs;
using drivers::Status;

Stm32I2cBus::Stm32I2cBus(std::uintptr_t base, const I2cPins& pins, std::uint32_t pclk1_hz,
                         std::uint32_t scl_hz)
    : i2c_(At<I2c>(base)), pclk1_hz_(pclk1_hz), scl_hz_(scl_hz) {
  Rcc& rcc = RCC();
  rcc.AHB1ENR |= RccAhb1GpioEn(static_cast<unsigned>(pins.port));
  if (base == kI2c1Base) rcc.APB1ENR |= kRccApb1I2c1En;
  if (base == kI2c2Base) rcc.APB1ENR |= kRccApb1I2c2En;
  (void)rcc.APB1ENR;
  Gpio& g = GPIO(pins.port);
  for (std::uint8_t p : {pins.scl, pins.sda}) {
    g.OTYPER |= 1u << p;                                         // open drain (I2C)
    g.PUPDR = (g.PUPDR & ~(3u << (2u * p))) | (1u << (2u * p));  // weak pull-up; the module has 4k7/10k too
    GpioConfigure(g, p, kGpioModeAlternate, 4);
  }
  Configure();
}

void Stm32I2cBus::Configure() {
  i2c_.CR1 = kI2cCr1Swrst;
  i2c_.CR1 = 0;
  i2c_.CR2 = (pclk1_hz_ / 1'000'000u) & kI2cCr2FreqMask;
  i2c_.CCR = I2cCcr(pclk1_hz_, scl_hz_);
  i2c_.TRISE = I2cTrise(pclk1_hz_, scl_hz_);
  i2c_.CR1 = kI2cCr1Pe;
}

Status Stm32I2cBus::Fail(Status s) {
  i2c_.CR1 |= kI2cCr1Stop;
  i2c_.SR1 = 0;  // clear AF/BERR/ARLO (rc_w0)
  if (s != Status::kNack) {
    ++recoveries_;
    Configure();
  }
  return s;
}

Status Stm32I2cBus::WaitSr1(std::uint32_t mask) {
  for (std::uint32_t n = 0; n < kSpinLimit; ++n) {
    const std::uint32_t sr1 = i2c_.SR1;
    if (sr1 & kI2cSr1Af) return Status::kNack;
    if (sr1 & (kI2cSr1Berr | kI2cSr1Arlo | kI2cSr1Ovr)) return Status::kBusError;
    if (sr1 & mask) return Status::kOk;
  }
  return Status::kTimeout;
}

Status Stm32I2cBus::DoWriteRead(std::uint8_t addr7, const std::uint8_t* tx, std::size_t tx_len,
                                std::uint8_t* rx, std::size_t rx_len) {
  std::uint32_t n = 0;
  while (i2c_.SR2 & kI2cSr2Busy) {
    if (++n > kSpinLimit) return Fail(Status::kBusy);
  }
  Status s;
  if (tx_len) {
    i2c_.CR1 |= kI2cCr1Start;
    if ((s = WaitSr1(kI2cSr1Sb)) != Status::kOk) return Fail(s);  // EV5
    i2c_.DR = static_cast<std::uint32_t>(addr7) << 1;
    if ((s = WaitSr1(kI2cSr1Addr)) != Status::kOk) return Fail(s);  // EV6
    (void)i2c_.SR2;
    for (std::size_t i = 0; i < tx_len; ++i) {
      if ((s = WaitSr1(kI2cSr1Txe)) != Status::kOk) return Fail(s);  // EV8
      i2c_.DR = tx[i];
    }
    if ((s = WaitSr1(kI2cSr1Btf)) != Status::kOk) return Fail(s);  // EV8_2
  }
  if (rx_len == 0) {
    i2c_.CR1 |= kI2cCr1Stop;
    return Status::kOk;
  }
  // Repeated start (or first start) for the read phase.
  i2c_.CR1 = (i2c_.CR1 | kI2cCr1Start | kI2cCr1Ack) & ~kI2cCr1Pos;
  if ((s = WaitSr1(kI2cSr1Sb)) != Status::kOk) return Fail(s);
  i2c_.DR = (static_cast<std::uint32_t>(addr7) << 1) | 1u;
  if (rx_len == 2) i2c_.CR1 |= kI2cCr1Pos;  // figure 244: POS and ACK before ADDR is cleared
  if ((s = WaitSr1(kI2cSr1Addr)) != Status::kOk) return Fail(s);
  if (rx_len == 1) {
    i2c_.CR1 &= ~kI2cCr1Ack;  // figure 243: NACK the only byte, STOP after ADDR
    (void)i2c_.SR2;
    i2c_.CR1 |= kI2cCr1Stop;
    if ((s = WaitSr1(kI2cSr1Rxne)) != Status::kOk) return Fail(s);
    rx[0] = static_cast<std::uint8_t>(i2c_.DR);
    return Status::kOk;
  }
  if (rx_len == 2) {
    (void)i2c_.SR2;
    i2c_.CR1 &= ~kI2cCr1Ack;
    if ((s = WaitSr1(kI2cSr1Btf)) != Status::kOk) return Fail(s);
    i2c_.CR1 |= kI2cCr1Stop;
    rx[0] = static_cast<std::uint8_t>(i2c_.DR);
    rx[1] = static_cast<std::uint8_t>(i2c_.DR);
    i2c_.CR1 &= ~kI2cCr1Pos;
    return Status::kOk;
  }
  (void)i2c_.SR2;
  // N > 2 (RM0090 27.3.3 "Closing the communication", method 2): read until 3 bytes remain, then wait BTF,
  // clear ACK, read N-2, wait BTF, STOP, read N-1 and N.
  for (std::size_t i = 0; i < rx_len; ++i) {
    const std::size_t left = rx_len - i;
    if (left == 3) {
      if ((s = WaitSr1(kI2cSr1Btf)) != Status::kOk) return Fail(s);
      i2c_.CR1 &= ~kI2cCr1Ack;
      rx[i] = static_cast<std::uint8_t>(i2c_.DR);
      if ((s = WaitSr1(kI2cSr1Btf)) != Status::kOk) return Fail(s);
      i2c_.CR1 |= kI2cCr1Stop;
      rx[i + 1] = static_cast<std::uint8_t>(i2c_.DR);
      rx[i + 2] = static_cast<std::uint8_t>(i2c_.DR);
      return Status::kOk;
    }
    if ((s = WaitSr1(kI2cSr1Rxne)) != Status::kOk) return Fail(s);
    rx[i] = static_cast<std::uint8_t>(i2c_.DR);
  }
  return Status::kOk;
}

}  // namespace tn::board
