// STM32F405 general-purpose timer TIM2 (32-bit). Source: RM0090 rev 19, section 18.4 (TIM2 to TIM5
// registers), register map table 92. Base address: memory_map.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Tim {
  volatile std::uint32_t CR1;    // 0x00
  volatile std::uint32_t CR2;    // 0x04
  volatile std::uint32_t SMCR;   // 0x08
  volatile std::uint32_t DIER;   // 0x0C
  volatile std::uint32_t SR;     // 0x10
  volatile std::uint32_t EGR;    // 0x14
  volatile std::uint32_t CCMR1;  // 0x18
  volatile std::uint32_t CCMR2;  // 0x1C
  volatile std::uint32_t CCER;   // 0x20
  volatile std::uint32_t CNT;    // 0x24 counter (32 bits on TIM2 and TIM5)
  volatile std::uint32_t PSC;    // 0x28 prescaler
  volatile std::uint32_t ARR;    // 0x2C auto-reload
};
static_assert(offsetof(Tim, CNT) == 0x24, "RM0090 18.4.10");
static_assert(offsetof(Tim, ARR) == 0x2C, "RM0090 18.4.12");

inline Tim& TIM2() { return At<Tim>(kTim2Base); }

inline constexpr std::uint32_t kTimCr1Cen = 1u << 0;  // RM0090 18.4.1
inline constexpr std::uint32_t kTimEgrUg = 1u << 0;   // RM0090 18.4.6

}  // namespace tn::board::regs
