// STM32F405 memory map: the base addresses of the peripherals the board code uses, and the one accessor
// that turns a base address into its register block. Source: RM0090 rev 19, table 1 (register boundary
// addresses). Each peripheral's own layout and bits are in its header beside this one.
#pragma once

#include <cstdint>

namespace tn::board::regs {

// APB1
inline constexpr std::uintptr_t kTim2Base = 0x40000000u;
inline constexpr std::uintptr_t kSpi2Base = 0x40003800u;
inline constexpr std::uintptr_t kSpi3Base = 0x40003C00u;
inline constexpr std::uintptr_t kUsart2Base = 0x40004400u;
inline constexpr std::uintptr_t kUsart3Base = 0x40004800u;
inline constexpr std::uintptr_t kI2c1Base = 0x40005400u;
inline constexpr std::uintptr_t kI2c2Base = 0x40005800u;
inline constexpr std::uintptr_t kI2c3Base = 0x40005C00u;
// APB2
inline constexpr std::uintptr_t kUsart1Base = 0x40011000u;
inline constexpr std::uintptr_t kUsart6Base = 0x40011400u;
inline constexpr std::uintptr_t kAdc1Base = 0x40012000u;
inline constexpr std::uintptr_t kAdcCommonBase = 0x40012300u;  // ADC1 + 0x300 (RM0090 table 71)
inline constexpr std::uintptr_t kSpi1Base = 0x40013000u;
// AHB1
inline constexpr std::uintptr_t kGpioBase = 0x40020000u;  // GPIOA; ports 0x400 apart (GPIOB 0x4002 0400 ...)
inline constexpr std::uintptr_t kRccBase = 0x40023800u;
inline constexpr std::uintptr_t kFlashBase = 0x40023C00u;  // flash interface registers
inline constexpr std::uintptr_t kDma1Base = 0x40026000u;
inline constexpr std::uintptr_t kDma2Base = 0x40026400u;

/// The register block `Regs` (I2c, Spi, Dma, Usart, Rcc, Adc, ...) of the peripheral at `base`.
template <typename Regs>
inline Regs& At(std::uintptr_t base) {
  return *reinterpret_cast<Regs*>(base);
}

}  // namespace tn::board::regs
