// STM32F405 DMA controllers (DMA1, DMA2). Source: RM0090 rev 19, section 10.5 (DMA registers), register map
// table 44; request mapping table 42 (DMA1); base addresses memory_map.hpp (DMA1, DMA2 on AHB1); interrupt
// positions RM0090 table 61.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct DmaStream {
  volatile std::uint32_t CR;    // 0x10 + 0x18 x stream: configuration (10.5.5)
  volatile std::uint32_t NDTR;  // 0x14 + 0x18 x: number of data items (10.5.6)
  volatile std::uint32_t PAR;   // 0x18 + 0x18 x: peripheral address (10.5.7)
  volatile std::uint32_t M0AR;  // 0x1C + 0x18 x: memory 0 address (10.5.8)
  volatile std::uint32_t M1AR;  // 0x20 + 0x18 x: memory 1 address (10.5.9)
  volatile std::uint32_t FCR;   // 0x24 + 0x18 x: FIFO control (10.5.10)
};
static_assert(sizeof(DmaStream) == 0x18, "RM0090 table 44: streams 0x18 apart");

struct Dma {
  volatile std::uint32_t LISR;   // 0x00 low interrupt status, streams 0..3 (10.5.1)
  volatile std::uint32_t HISR;   // 0x04 high interrupt status, streams 4..7 (10.5.2)
  volatile std::uint32_t LIFCR;  // 0x08 low interrupt flag clear (10.5.3)
  volatile std::uint32_t HIFCR;  // 0x0C high interrupt flag clear (10.5.4)
  DmaStream S[8];
};
static_assert(offsetof(Dma, LIFCR) == 0x08, "RM0090 10.5.3");
static_assert(offsetof(Dma, S) == 0x10, "RM0090 10.5.5: S0CR at 0x10");
static_assert(sizeof(Dma) == 0xD0, "RM0090 table 44: S7FCR at 0xCC");

// DMA_SxCR (RM0090 10.5.5)
inline constexpr std::uint32_t kDmaCrEn = 1u << 0;
inline constexpr std::uint32_t kDmaCrTeie = 1u << 2;
inline constexpr std::uint32_t kDmaCrTcie = 1u << 4;
inline constexpr std::uint32_t kDmaCrDirPeriphToMem = 0u << 6;  // DIR[1:0] = 00
inline constexpr std::uint32_t kDmaCrDirMemToPeriph = 1u << 6;  // DIR[1:0] = 01
inline constexpr std::uint32_t kDmaCrMinc = 1u << 10;           // PSIZE = MSIZE = 00: bytes
inline constexpr unsigned kDmaCrPlShift = 16;                   // PL[1:0]: 00 low .. 11 very high
inline constexpr std::uint32_t DmaCrChannel(unsigned ch) { return (ch & 7u) << 25; }  // CHSEL[2:0]

// DMA_LISR / DMA_HISR flags (RM0090 10.5.1/10.5.2): per stream FEIF, DMEIF, TEIF, HTIF, TCIF at bits 0, 2, 3,
// 4, 5 above an offset of 0, 6, 16, 22 for streams 0..3 (LISR) and 4..7 (HISR); the clear registers (LIFCR,
// HIFCR) use the same positions.
inline constexpr unsigned DmaFlagShift(unsigned stream) {
  return (stream & 3u) == 0 ? 0u : (stream & 3u) == 1 ? 6u : (stream & 3u) == 2 ? 16u : 22u;
}
inline constexpr std::uint32_t kDmaFlagTe = 1u << 3;
inline constexpr std::uint32_t kDmaFlagTc = 1u << 5;
inline constexpr std::uint32_t kDmaFlagAll = 0x3Du;  // FE, DME, TE, HT, TC

// RCC_AHB1ENR (RM0090 7.3.10)
inline constexpr std::uint32_t kRccAhb1Dma1En = 1u << 21;

// SPI_CR2 DMA enables (RM0090 28.5.2)
inline constexpr std::uint32_t kSpiCr2RxDmaEn = 1u << 0;
inline constexpr std::uint32_t kSpiCr2TxDmaEn = 1u << 1;

// DMA1 requests of SPI3 (RM0090 table 42, channel 0): SPI3_RX on stream 0, SPI3_TX on stream 5.
inline constexpr unsigned kDma1Spi3Channel = 0;
inline constexpr unsigned kDma1Spi3RxStream = 0;
inline constexpr unsigned kDma1Spi3TxStream = 5;
// NVIC position of DMA1 stream 0 (RM0090 table 61).
inline constexpr unsigned kIrqDma1Stream0 = 11;

}  // namespace tn::board::regs
