// STM32F405 general-purpose I/O registers. Source: RM0090 rev 19, section 8.4 (GPIO registers), register map
// table 39. Port base addresses: memory_map.hpp (GPIOA, one port every 0x400).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Gpio {
  volatile std::uint32_t MODER;    // 0x00 mode: 2 bits per pin (00 input, 01 output, 10 alternate, 11 analog)
  volatile std::uint32_t OTYPER;   // 0x04 output type: 0 push-pull, 1 open-drain
  volatile std::uint32_t OSPEEDR;  // 0x08 output speed: 2 bits per pin
  volatile std::uint32_t PUPDR;    // 0x0C pull-up/down: 2 bits per pin (00 none, 01 up, 10 down)
  volatile std::uint32_t IDR;      // 0x10 input data
  volatile std::uint32_t ODR;      // 0x14 output data
  volatile std::uint32_t BSRR;     // 0x18 bit set (0..15) / reset (16..31), atomic
  volatile std::uint32_t LCKR;     // 0x1C configuration lock
  volatile std::uint32_t AFR[2];   // 0x20 AFRL (pins 0-7), 0x24 AFRH (pins 8-15): 4 bits per pin
};
static_assert(offsetof(Gpio, BSRR) == 0x18, "RM0090 8.4.7");
static_assert(offsetof(Gpio, AFR) == 0x20, "RM0090 8.4.9");
static_assert(sizeof(Gpio) == 0x28, "RM0090 table 39");

enum class GpioPort : unsigned { kA = 0, kB, kC, kD, kE, kF, kG, kH, kI };

inline constexpr std::uintptr_t kGpioStride = 0x400u;
inline Gpio& GPIO(GpioPort port) { return At<Gpio>(kGpioBase + kGpioStride * static_cast<unsigned>(port)); }

inline constexpr std::uint32_t kGpioModeInput = 0u;
inline constexpr std::uint32_t kGpioModeOutput = 1u;
inline constexpr std::uint32_t kGpioModeAlternate = 2u;
inline constexpr std::uint32_t kGpioModeAnalog = 3u;

/// Sets pin `pin` (0..15) of `g` to `mode` (kGpioMode*), and for alternate mode to function `af` (0..15).
/// Always inlined: set-up code in -O2 and -Os files alike, so no out-of-line copy of one level can serve the
/// other in the link-time optimised image (toolchain/check_size_optimized.py).
[[gnu::always_inline]] inline void GpioConfigure(Gpio& g, unsigned pin, std::uint32_t mode,
                                                 std::uint32_t af = 0) {
  g.MODER = (g.MODER & ~(3u << (2 * pin))) | (mode << (2 * pin));
  if (mode == kGpioModeAlternate) {
    volatile std::uint32_t& afr = g.AFR[pin / 8];
    const unsigned shift = 4 * (pin % 8);
    afr = (afr & ~(0xFu << shift)) | (af << shift);
  }
}

}  // namespace tn::board::regs
