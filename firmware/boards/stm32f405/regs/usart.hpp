// STM32F405 USART registers. Source: RM0090 rev 19, section 30.6 (USART registers), register map table 149.
// Base addresses: memory_map.hpp (USART1 and USART6 on APB2, USART2 and USART3 on APB1).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Usart {
  volatile std::uint32_t SR;    // 0x00 status
  volatile std::uint32_t DR;    // 0x04 data
  volatile std::uint32_t BRR;   // 0x08 baud rate (mantissa 15:4, fraction 3:0 for OVER8 = 0)
  volatile std::uint32_t CR1;   // 0x0C control 1
  volatile std::uint32_t CR2;   // 0x10 control 2
  volatile std::uint32_t CR3;   // 0x14 control 3
  volatile std::uint32_t GTPR;  // 0x18 guard time and prescaler
};
static_assert(offsetof(Usart, DR) == 0x04, "RM0090 30.6.2");
static_assert(offsetof(Usart, CR1) == 0x0C, "RM0090 30.6.4");
static_assert(offsetof(Usart, GTPR) == 0x18, "RM0090 30.6.7");

// USART_SR bits (RM0090 30.6.1)
inline constexpr std::uint32_t kUsartSrPe = 1u << 0;
inline constexpr std::uint32_t kUsartSrFe = 1u << 1;
inline constexpr std::uint32_t kUsartSrNf = 1u << 2;
inline constexpr std::uint32_t kUsartSrOre = 1u << 3;
inline constexpr std::uint32_t kUsartSrRxne = 1u << 5;
inline constexpr std::uint32_t kUsartSrTc = 1u << 6;
inline constexpr std::uint32_t kUsartSrTxe = 1u << 7;
// USART_CR1 bits (RM0090 30.6.4)
inline constexpr std::uint32_t kUsartCr1Re = 1u << 2;
inline constexpr std::uint32_t kUsartCr1Te = 1u << 3;
inline constexpr std::uint32_t kUsartCr1Rxneie = 1u << 5;
inline constexpr std::uint32_t kUsartCr1Txeie = 1u << 7;
inline constexpr std::uint32_t kUsartCr1Ue = 1u << 13;

// NVIC interrupt numbers (RM0090 table 61): USART1 37, USART2 38, USART3 39, USART6 71.
inline constexpr unsigned kIrqUsart1 = 37;
inline constexpr unsigned kIrqUsart2 = 38;
inline constexpr unsigned kIrqUsart3 = 39;
inline constexpr unsigned kIrqUsart6 = 71;

/// BRR value for oversampling by 16 (RM0090 30.3.4): USARTDIV = f_pclk / (16 baud), rounded to 1/16.
constexpr std::uint32_t UsartBrr(std::uint32_t pclk_hz, std::uint32_t baud) {
  return (pclk_hz + baud / 2u) / baud;  // = 16 * USARTDIV rounded: mantissa<<4 | fraction
}
static_assert(UsartBrr(84000000u, 115200u) == 729u,
              "RM0090 table 136 style check: 84 MHz / 115200 = 45.5625");

}  // namespace tn::board::regs
