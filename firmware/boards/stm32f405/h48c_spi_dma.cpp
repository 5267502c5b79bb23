#include "firmware/boards/stm32f405/h48c_spi_dma.hpp"

#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/dma.hpp"
#include "firmware/boards/stm32f405/regs/gpio.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/spi.hpp"

namespace tn::board {
namespace {

Spi3Dma* g_active = nullptr;  // the instance the DMA interrupt serves

regs::Spi& Spi3() { return regs::At<regs::Spi>(regs::kSpi3Base); }
regs::Dma& Dma1() { return regs::At<regs::Dma>(regs::kDma1Base); }
regs::Gpio& PortC() { return regs::GPIO(regs::GpioPort::kC); }

}  // namespace

Spi3Dma::Spi3Dma(const std::array<std::uint8_t, kMaxDevices>& cs_pin_c, std::uint8_t devices)
    : cs_(cs_pin_c), devices_(devices <= kMaxDevices ? devices : 0) {}

void Spi3Dma::Init() {
  auto& rcc = regs::RCC();
  rcc.AHB1ENR |= regs::RccAhb1GpioEn(static_cast<unsigned>(regs::GpioPort::kC)) | regs::kRccAhb1Dma1En;
  rcc.APB1ENR |= regs::kRccApb1Spi3En;
  for (std::uint8_t i = 0; i < devices_; ++i) {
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
  g_active = this;
  regs::NvicEnable(regs::kIrqDma1Stream0);
}

drivers::Status Spi3Dma::DoBegin(std::uint8_t device, const std::uint8_t* tx_buf, std::uint8_t* rx_buf,
                                 std::size_t len, drivers::AsyncSpiClient* client) {
  if (device >= devices_ || len > 0xFFFFu) return drivers::Status::kInvalidArgument;
  if (busy_) return drivers::Status::kBusy;
  auto& rx = Dma1().S[regs::kDma1Spi3RxStream];
  auto& tx = Dma1().S[regs::kDma1Spi3TxStream];
  Dma1().LIFCR = regs::kDmaFlagAll << regs::DmaFlagShift(regs::kDma1Spi3RxStream);
  Dma1().HIFCR = regs::kDmaFlagAll << regs::DmaFlagShift(regs::kDma1Spi3TxStream);
  rx.M0AR = reinterpret_cast<std::uintptr_t>(rx_buf);
  rx.NDTR = static_cast<std::uint32_t>(len);
  tx.M0AR = reinterpret_cast<std::uintptr_t>(tx_buf);
  tx.NDTR = static_cast<std::uint32_t>(len);
  client_ = client;
  busy_ = true;
  PortC().BSRR = 1u << (cs_[device] + 16u);  // select
  // RX first (very high priority, interrupt on completion), then TX starts the clock.
  rx.CR = regs::DmaCrChannel(regs::kDma1Spi3Channel) | (3u << regs::kDmaCrPlShift) | regs::kDmaCrMinc |
          regs::kDmaCrDirPeriphToMem | regs::kDmaCrTcie | regs::kDmaCrTeie | regs::kDmaCrEn;
  tx.CR = regs::DmaCrChannel(regs::kDma1Spi3Channel) | (2u << regs::kDmaCrPlShift) | regs::kDmaCrMinc |
          regs::kDmaCrDirMemToPeriph | regs::kDmaCrEn;
  return drivers::Status::kOk;
}

void Spi3Dma::DoEnd(std::uint8_t device) {
  Dma1().S[regs::kDma1Spi3RxStream].CR = 0;  // also drops TCIE, so the interrupt request goes away
  Dma1().S[regs::kDma1Spi3TxStream].CR = 0;
  if (device < devices_) PortC().BSRR = 1u << cs_[device];  // deselect
  busy_ = false;
}

void Spi3Dma::OnRxComplete() {
  Dma1().LIFCR = regs::kDmaFlagAll << regs::DmaFlagShift(regs::kDma1Spi3RxStream);
  busy_ = false;
  drivers::AsyncSpiClient* c = client_;
  if (c != nullptr) c->OnTransferDone();
}

}  // namespace tn::board

extern "C" void DMA1_Stream0_IRQHandler() {
  if (tn::board::g_active != nullptr) tn::board::g_active->OnRxComplete();
}
