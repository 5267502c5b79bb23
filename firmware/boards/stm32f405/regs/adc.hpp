// STM32F405 analog-to-digital converter registers. Source: RM0090 rev 19, section 13.13 (ADC registers),
// register map table 71 (ADC1 at offset 0x000, ADC2 0x100, ADC3 0x200, common registers 0x300). Base address:
// memory_map.hpp (APB2).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Adc {
  volatile std::uint32_t SR;       // 0x00 status
  volatile std::uint32_t CR1;      // 0x04 control 1
  volatile std::uint32_t CR2;      // 0x08 control 2
  volatile std::uint32_t SMPR1;    // 0x0C sample time, channels 10..18
  volatile std::uint32_t SMPR2;    // 0x10 sample time, channels 0..9
  volatile std::uint32_t JOFR[4];  // 0x14..0x20 injected offsets
  volatile std::uint32_t HTR;      // 0x24 watchdog high threshold
  volatile std::uint32_t LTR;      // 0x28 watchdog low threshold
  volatile std::uint32_t SQR1;     // 0x2C regular sequence 1 (L[3:0] = length - 1)
  volatile std::uint32_t SQR2;     // 0x30
  volatile std::uint32_t SQR3;     // 0x34 regular sequence 3 (SQ1 in bits 4:0)
  volatile std::uint32_t JSQR;     // 0x38
  volatile std::uint32_t JDR[4];   // 0x3C..0x48
  volatile std::uint32_t DR;       // 0x4C regular data
};
static_assert(offsetof(Adc, SMPR2) == 0x10, "RM0090 13.13.5");
static_assert(offsetof(Adc, SQR1) == 0x2C, "RM0090 13.13.9");
static_assert(offsetof(Adc, SQR3) == 0x34, "RM0090 13.13.11");
static_assert(offsetof(Adc, DR) == 0x4C, "RM0090 13.13.14");
static_assert(sizeof(Adc) == 0x50, "RM0090 table 71");

struct AdcCommon {
  volatile std::uint32_t CSR;  // 0x300 common status
  volatile std::uint32_t CCR;  // 0x304 common control (ADCPRE, TSVREFE)
  volatile std::uint32_t CDR;  // 0x308 common regular data (dual/triple mode)
};
static_assert(sizeof(AdcCommon) == 0x0C, "RM0090 13.13.16-18");

inline Adc& ADC1() { return At<Adc>(kAdc1Base); }
inline AdcCommon& ADC_COMMON() { return At<AdcCommon>(kAdcCommonBase); }

// ADC_SR (RM0090 13.13.1)
inline constexpr std::uint32_t kAdcSrEoc = 1u << 1;
inline constexpr std::uint32_t kAdcSrOvr = 1u << 5;
// ADC_CR1 (13.13.2): RES[1:0] at bits 25:24 (00 = 12 bit)
inline constexpr unsigned kAdcCr1ResShift = 24;
// ADC_CR2 (13.13.3)
inline constexpr std::uint32_t kAdcCr2Adon = 1u << 0;
inline constexpr std::uint32_t kAdcCr2Cont = 1u << 1;
inline constexpr std::uint32_t kAdcCr2Eocs = 1u << 10;
inline constexpr std::uint32_t kAdcCr2Align = 1u << 11;
inline constexpr std::uint32_t kAdcCr2SwStart = 1u << 30;
// ADC_CCR (13.13.17): ADCPRE[1:0] at bits 17:16 (01 = PCLK2 / 4 = 21 MHz, within the 36 MHz maximum)
inline constexpr unsigned kAdcCcrAdcPreShift = 16;
inline constexpr std::uint32_t kAdcCcrTsVrefE = 1u << 23;
// Sample time codes SMPx[2:0] (13.13.4-5): 0 = 3 cycles ... 7 = 480 cycles
inline constexpr std::uint32_t kAdcSmp480Cycles = 7u;

}  // namespace tn::board::regs
