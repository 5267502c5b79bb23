#include "firmware/boards/stm32f405/h48c_spi_dma.hpp"

#include "drivers/mcp3204/mcp3204.hpp"
#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/dma.hpp"
#include "firmware/boards/stm32f405/regs/gpio.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/spi.hpp"

namespace tn::board {
namespace {

H48cSpiDma* g_active = nullptr;  // the instance the DMA interrupt serves

regs::Spi& Spi3() { return regs::SPI_AT(regs::kSpi3Base); }
regs::Dma& Dma1() { return regs::DMA_AT(regs::kDma1Base); }
regs::Gpio& PortC() { return regs::GPIO(regs::GpioPort::kC); }

}  // namespace

H48cSpiDma::H48cSpiDma(const std::array<std::uint8_t, drivers::kH48cMaxUnits>& cs_pin_c, std::uint8_t units,
                       const drivers::H48cParams& p)
    : cs_(cs_pin_c), units_(units >= 1 && units <= drivers::kH48cMaxUnits ? units : 0), checker_(units_, p) {
  // The conversion order of the bit-banged array: Vref, X, Y, Z, each channel of every unit back to back.
  std::uint8_t k = 0;
  for (std::uint8_t c : drivers::kH48cChannelOrder) {
    for (std::uint8_t i = 0; i < units_; ++i) drivers::Mcp3204SpiFrame(c, true, tx_[k++]);
  }
  total_ = k;
}

void H48cSpiDma::Init(std::uint64_t now_us) {
  auto& rcc = regs::RCC();
  rcc.AHB1ENR |= regs::RccAhb1GpioEn(static_cast<unsigned>(regs::GpioPort::kC)) | regs::kRccAhb1Dma1En;
  rcc.APB1ENR |= regs::kRccApb1Spi3En;
  for (std::uint8_t i = 0; i < units_; ++i) {
    PortC().BSRR = 1u << cs_[i];  // deselected before the pin drives
    regs::GpioConfigure(PortC(), cs_[i], regs::kGpioModeOutput);
  }
  // SPI3: PC10 SCK, PC11 MISO, PC12 MOSI, alternate function 6 (DS8626 table 9).
  for (unsigned pin : {10u, 11u, 12u}) regs::GpioConfigure(PortC(), pin, regs::kGpioModeAlternate, 6);
  auto& spi = Spi3();
  spi.CR1 = 0;
  spi.CR2 = regs::kSpiCr2RxDmaEn | regs::kSpiCr2TxDmaEn;
  // Master, mode 0,0, BR = 5 (fPCLK / 64), software slave select held high, 8-bit, MSB first.
  spi.CR1 = regs::kSpiCr1Mstr | (5u << regs::kSpiCr1BrShift) | regs::kSpiCr1Ssm | regs::kSpiCr1Ssi;
  spi.CR1 |= regs::kSpiCr1Spe;
  auto& rx = Dma1().S[regs::kDma1Spi3RxStream];
  auto& tx = Dma1().S[regs::kDma1Spi3TxStream];
  rx.CR = 0;
  tx.CR = 0;
  rx.PAR = reinterpret_cast<std::uintptr_t>(&spi.DR);
  tx.PAR = reinterpret_cast<std::uintptr_t>(&spi.DR);
  rx.FCR = 0;  // direct mode
  tx.FCR = 0;
  for (std::uint8_t i = 0; i < units_; ++i) checker_.Reset(i, drivers::Status::kOk, now_us);
  g_active = this;
  regs::NvicEnable(regs::kIrqDma1Stream0);
}

void H48cSpiDma::Arm() {
  const std::uint8_t k = next_;
  const std::uint8_t unit = static_cast<std::uint8_t>(k % units_);
  auto& rx = Dma1().S[regs::kDma1Spi3RxStream];
  auto& tx = Dma1().S[regs::kDma1Spi3TxStream];
  Dma1().LIFCR = regs::kDmaFlagAll << regs::DmaFlagShift(regs::kDma1Spi3RxStream);
  Dma1().HIFCR = regs::kDmaFlagAll << regs::DmaFlagShift(regs::kDma1Spi3TxStream);
  rx.M0AR = reinterpret_cast<std::uintptr_t>(rx_[k]);
  rx.NDTR = 3;
  tx.M0AR = reinterpret_cast<std::uintptr_t>(tx_[k]);
  tx.NDTR = 3;
  PortC().BSRR = 1u << (cs_[unit] + 16u);  // select
  // RX first (very high priority, interrupt on completion), then TX starts the clock.
  rx.CR = regs::DmaCrChannel(regs::kDma1Spi3Channel) | (3u << regs::kDmaCrPlShift) | regs::kDmaCrMinc |
          regs::kDmaCrDirPeriphToMem | regs::kDmaCrTcie | regs::kDmaCrTeie | regs::kDmaCrEn;
  tx.CR = regs::DmaCrChannel(regs::kDma1Spi3Channel) | (2u << regs::kDmaCrPlShift) | regs::kDmaCrMinc |
          regs::kDmaCrDirMemToPeriph | regs::kDmaCrEn;
}

drivers::Status H48cSpiDma::Start(std::uint64_t now_us) {
  if (units_ == 0) return drivers::Status::kInvalidArgument;
  if (busy_) return drivers::Status::kBusy;
  t0_us_ = now_us;
  next_ = 0;
  ready_ = false;
  busy_ = true;
  Arm();
  return drivers::Status::kOk;
}

void H48cSpiDma::OnRxComplete() {
  if (!busy_) return;
  const std::uint8_t k = next_;
  PortC().BSRR = 1u << cs_[k % units_];  // deselect: the MCP3204 needs CS high between conversions
  Dma1().S[regs::kDma1Spi3RxStream].CR = 0;
  Dma1().S[regs::kDma1Spi3TxStream].CR = 0;
  if (k + 1u < total_) {
    next_ = static_cast<std::uint8_t>(k + 1u);
    Arm();
  } else {
    busy_ = false;
    ready_ = true;
  }
}

drivers::Status H48cSpiDma::Collect(std::uint64_t now_us, drivers::H48cSet& out) {
  if (busy_ || !ready_) return drivers::Status::kUnavailable;
  ready_ = false;
  out = drivers::H48cSet{};
  std::array<drivers::Status, drivers::kH48cMaxUnits> st{};
  st.fill(drivers::Status::kOk);
  std::uint8_t k = 0;
  for (std::uint8_t c : drivers::kH48cChannelOrder) {
    for (std::uint8_t i = 0; i < units_; ++i, ++k) {
      std::uint16_t code = 0;
      const drivers::Status s = drivers::Mcp3204DecodeSpi(rx_[k], code);
      out.unit[i].raw[c] = code;
      if (s != drivers::Status::kOk && st[i] == drivers::Status::kOk) st[i] = s;
    }
  }
  return checker_.Finish(st, t0_us_, now_us, out);
}

}  // namespace tn::board

extern "C" void DMA1_Stream0_IRQHandler() {
  if (tn::board::g_active != nullptr) tn::board::g_active->OnRxComplete();
}
