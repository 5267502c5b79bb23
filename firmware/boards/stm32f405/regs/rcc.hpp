// STM32F405 reset and clock control (RCC) registers. Source: RM0090 rev 19, section 7.3 (RCC registers),
// register map table 34. Base address: memory_map.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Rcc {
  volatile std::uint32_t CR;          // 0x00 clock control
  volatile std::uint32_t PLLCFGR;     // 0x04 PLL configuration
  volatile std::uint32_t CFGR;        // 0x08 clock configuration
  volatile std::uint32_t CIR;         // 0x0C clock interrupt
  volatile std::uint32_t AHB1RSTR;    // 0x10
  volatile std::uint32_t AHB2RSTR;    // 0x14
  volatile std::uint32_t AHB3RSTR;    // 0x18
  std::uint32_t reserved0;            // 0x1C
  volatile std::uint32_t APB1RSTR;    // 0x20
  volatile std::uint32_t APB2RSTR;    // 0x24
  std::uint32_t reserved1[2];         // 0x28
  volatile std::uint32_t AHB1ENR;     // 0x30 AHB1 peripheral clock enable (GPIOx, DMA, CCM RAM)
  volatile std::uint32_t AHB2ENR;     // 0x34
  volatile std::uint32_t AHB3ENR;     // 0x38
  std::uint32_t reserved2;            // 0x3C
  volatile std::uint32_t APB1ENR;     // 0x40 APB1 enable (TIM2-7, USART2/3, UART4/5, SPI2/3, I2C1-3, PWR)
  volatile std::uint32_t APB2ENR;     // 0x44 APB2 enable (TIM1/8, USART1/6, ADC1-3, SPI1, SYSCFG)
  std::uint32_t reserved3[2];         // 0x48
  volatile std::uint32_t AHB1LPENR;   // 0x50
  volatile std::uint32_t AHB2LPENR;   // 0x54
  volatile std::uint32_t AHB3LPENR;   // 0x58
  std::uint32_t reserved4;            // 0x5C
  volatile std::uint32_t APB1LPENR;   // 0x60
  volatile std::uint32_t APB2LPENR;   // 0x64
  std::uint32_t reserved5[2];         // 0x68
  volatile std::uint32_t BDCR;        // 0x70
  volatile std::uint32_t CSR;         // 0x74
  std::uint32_t reserved6[2];         // 0x78
  volatile std::uint32_t SSCGR;       // 0x80
  volatile std::uint32_t PLLI2SCFGR;  // 0x84
};
static_assert(offsetof(Rcc, AHB1ENR) == 0x30, "RM0090 7.3.10");
static_assert(offsetof(Rcc, APB1ENR) == 0x40, "RM0090 7.3.13");
static_assert(offsetof(Rcc, APB2ENR) == 0x44, "RM0090 7.3.14");
static_assert(offsetof(Rcc, PLLI2SCFGR) == 0x84, "RM0090 7.3.23");

inline Rcc& RCC() { return At<Rcc>(kRccBase); }

// RCC_CR bits (RM0090 7.3.1)
inline constexpr std::uint32_t kRccCrHseOn = 1u << 16;
inline constexpr std::uint32_t kRccCrHseRdy = 1u << 17;
inline constexpr std::uint32_t kRccCrPllOn = 1u << 24;
inline constexpr std::uint32_t kRccCrPllRdy = 1u << 25;
// RCC_AHB1ENR bits (RM0090 7.3.10): GPIOAEN..GPIOIEN are bits 0..8.
inline constexpr std::uint32_t RccAhb1GpioEn(unsigned port_index) { return 1u << port_index; }
inline constexpr std::uint32_t kRccAhb1CcmDataRamEn = 1u << 20;
// RCC_APB1ENR bits (RM0090 7.3.13)
inline constexpr std::uint32_t kRccApb1Tim2En = 1u << 0;
inline constexpr std::uint32_t kRccApb1Spi2En = 1u << 14;
inline constexpr std::uint32_t kRccApb1Spi3En = 1u << 15;
inline constexpr std::uint32_t kRccApb1Usart2En = 1u << 17;
inline constexpr std::uint32_t kRccApb1Usart3En = 1u << 18;
inline constexpr std::uint32_t kRccApb1I2c1En = 1u << 21;
inline constexpr std::uint32_t kRccApb1I2c2En = 1u << 22;
inline constexpr std::uint32_t kRccApb1PwrEn = 1u << 28;
// RCC_APB2ENR bits (RM0090 7.3.14)
inline constexpr std::uint32_t kRccApb2Usart1En = 1u << 4;
inline constexpr std::uint32_t kRccApb2Usart6En = 1u << 5;
inline constexpr std::uint32_t kRccApb2Adc1En = 1u << 8;
inline constexpr std::uint32_t kRccApb2Spi1En = 1u << 12;
inline constexpr std::uint32_t kRccApb2SyscfgEn = 1u << 14;

}  // namespace tn::board::regs
