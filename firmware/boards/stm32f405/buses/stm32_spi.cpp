#include "firmware/boards/stm32f405/buses/stm32_spi.hpp"

#include "firmware/boards/stm32f405/regs/rcc.hpp"

namespace tn::board {

using namespace regs;

Stm32SpiBus::Stm32SpiBus(std::uintptr_t base, const SpiPins& pins) : spi_(At<Spi>(base)) {
  Rcc& rcc = RCC();
  rcc.AHB1ENR |= RccAhb1GpioEn(static_cast<unsigned>(pins.port));
  if (base == kSpi1Base) rcc.APB2ENR |= kRccApb2Spi1En;
  if (base == kSpi2Base) rcc.APB1ENR |= kRccApb1Spi2En;
  if (base == kSpi3Base) rcc.APB1ENR |= kRccApb1Spi3En;
  (void)rcc.APB1ENR;
  Gpio& g = GPIO(pins.port);
  GpioConfigure(g, pins.sck, kGpioModeAlternate, pins.af);
  GpioConfigure(g, pins.miso, kGpioModeAlternate, pins.af);
  if (pins.mosi != 0xFF) GpioConfigure(g, pins.mosi, kGpioModeAlternate, pins.af);
  spi_.CR2 = 0;
}

drivers::Status Stm32SpiBus::Transfer(std::uint32_t cr1, const std::uint8_t* tx, std::uint8_t* rx,
                                      std::size_t len) {
  if (cr1 != cr1_ || !(spi_.CR1 & kSpiCr1Spe)) {
    // Mode and baud rate may only change with SPE = 0 (RM0090 28.5.1 notes).
    spi_.CR1 = 0;
    spi_.CR1 = cr1;
    spi_.CR1 = cr1 | kSpiCr1Spe;
    cr1_ = cr1;
  }
  (void)spi_.DR;  // drop a stale byte so RXNE belongs to this transfer
  for (std::size_t i = 0; i < len; ++i) {
    std::uint32_t n = 0;
    while (!(spi_.SR & kSpiSrTxe)) {
      if (++n > kSpinLimit) return drivers::Status::kTimeout;
    }
    spi_.DR = tx ? tx[i] : 0u;
    n = 0;
    while (!(spi_.SR & kSpiSrRxne)) {
      if (spi_.SR & (kSpiSrModf | kSpiSrOvr)) return drivers::Status::kBusError;
      if (++n > kSpinLimit) return drivers::Status::kTimeout;
    }
    const auto b = static_cast<std::uint8_t>(spi_.DR);
    if (rx) rx[i] = b;
  }
  std::uint32_t n = 0;
  while (spi_.SR & kSpiSrBsy) {  // RM0090 28.3.8: wait for BSY = 0 before releasing CS
    if (++n > kSpinLimit) return drivers::Status::kTimeout;
  }
  return drivers::Status::kOk;
}

Stm32SpiDevice::Stm32SpiDevice(Stm32SpiBus& bus, drivers::GpioPin& cs, std::uint8_t mode, std::uint8_t br)
    : bus_(bus),
      cs_(cs),
      // Master, software NSS held high (SSM + SSI, RM0090 28.3.3 step 4), MSB first, 8-bit frames.
      cr1_(kSpiCr1Mstr | kSpiCr1Ssm | kSpiCr1Ssi | ((mode & 1u) ? kSpiCr1Cpha : 0u) |
           ((mode & 2u) ? kSpiCr1Cpol : 0u) | ((static_cast<std::uint32_t>(br) & 7u) << kSpiCr1BrShift)) {
  cs_.Set(true);
  cs_.SetDirection(drivers::GpioPin::Direction::kOutput);
}

drivers::Status Stm32SpiDevice::DoTransfer(const std::uint8_t* tx, std::uint8_t* rx, std::size_t len) {
  cs_.Set(false);
  const drivers::Status s = bus_.Transfer(cr1_, tx, rx, len);
  cs_.Set(true);
  return s;
}

}  // namespace tn::board
