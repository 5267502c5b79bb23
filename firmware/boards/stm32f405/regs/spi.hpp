// STM32F405 serial peripheral interface (SPI) registers. Source: RM0090 rev 19, section 28.5 (SPI and I2S
// registers), register map table 127. Base addresses: memory_map.hpp (SPI1 on APB2; SPI2 and SPI3 on
// APB1).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Spi {
  volatile std::uint32_t CR1;      // 0x00 control 1
  volatile std::uint32_t CR2;      // 0x04 control 2
  volatile std::uint32_t SR;       // 0x08 status
  volatile std::uint32_t DR;       // 0x0C data
  volatile std::uint32_t CRCPR;    // 0x10 CRC polynomial
  volatile std::uint32_t RXCRCR;   // 0x14
  volatile std::uint32_t TXCRCR;   // 0x18
  volatile std::uint32_t I2SCFGR;  // 0x1C
  volatile std::uint32_t I2SPR;    // 0x20
};
static_assert(offsetof(Spi, SR) == 0x08, "RM0090 28.5.3");
static_assert(offsetof(Spi, DR) == 0x0C, "RM0090 28.5.4");
static_assert(offsetof(Spi, I2SPR) == 0x20, "RM0090 28.5.9");
static_assert(sizeof(Spi) == 0x24, "RM0090 table 127");

// SPI_CR1 (RM0090 28.5.1)
inline constexpr std::uint32_t kSpiCr1Cpha = 1u << 0;
inline constexpr std::uint32_t kSpiCr1Cpol = 1u << 1;
inline constexpr std::uint32_t kSpiCr1Mstr = 1u << 2;
inline constexpr unsigned kSpiCr1BrShift = 3;  // BR[2:0]: fPCLK / 2^(BR+1)
inline constexpr std::uint32_t kSpiCr1BrMask = 7u << kSpiCr1BrShift;
inline constexpr std::uint32_t kSpiCr1Spe = 1u << 6;
inline constexpr std::uint32_t kSpiCr1LsbFirst = 1u << 7;
inline constexpr std::uint32_t kSpiCr1Ssi = 1u << 8;
inline constexpr std::uint32_t kSpiCr1Ssm = 1u << 9;
inline constexpr std::uint32_t kSpiCr1RxOnly = 1u << 10;
inline constexpr std::uint32_t kSpiCr1Dff = 1u << 11;
inline constexpr std::uint32_t kSpiCr1BidiMode = 1u << 15;
// SPI_SR (RM0090 28.5.3)
inline constexpr std::uint32_t kSpiSrRxne = 1u << 0;
inline constexpr std::uint32_t kSpiSrTxe = 1u << 1;
inline constexpr std::uint32_t kSpiSrModf = 1u << 5;
inline constexpr std::uint32_t kSpiSrOvr = 1u << 6;
inline constexpr std::uint32_t kSpiSrBsy = 1u << 7;
inline constexpr std::uint32_t kSpiSrFre = 1u << 8;

}  // namespace tn::board::regs
