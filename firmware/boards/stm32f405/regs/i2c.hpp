// STM32F405 inter-integrated circuit (I2C) registers. Source: RM0090 rev 19, section 27.6 (I2C registers),
// register map table 123. Base addresses: memory_map.hpp (I2C1..3 on APB1).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct I2c {
  volatile std::uint32_t CR1;    // 0x00 control 1
  volatile std::uint32_t CR2;    // 0x04 control 2
  volatile std::uint32_t OAR1;   // 0x08 own address 1
  volatile std::uint32_t OAR2;   // 0x0C own address 2
  volatile std::uint32_t DR;     // 0x10 data
  volatile std::uint32_t SR1;    // 0x14 status 1
  volatile std::uint32_t SR2;    // 0x18 status 2
  volatile std::uint32_t CCR;    // 0x1C clock control
  volatile std::uint32_t TRISE;  // 0x20 rise time
  volatile std::uint32_t FLTR;   // 0x24 noise filter
};
static_assert(offsetof(I2c, DR) == 0x10, "RM0090 27.6.5");
static_assert(offsetof(I2c, SR1) == 0x14, "RM0090 27.6.6");
static_assert(offsetof(I2c, CCR) == 0x1C, "RM0090 27.6.8");
static_assert(offsetof(I2c, FLTR) == 0x24, "RM0090 27.6.10");
static_assert(sizeof(I2c) == 0x28, "RM0090 table 123");

// I2C_CR1 (RM0090 27.6.1)
inline constexpr std::uint32_t kI2cCr1Pe = 1u << 0;
inline constexpr std::uint32_t kI2cCr1Start = 1u << 8;
inline constexpr std::uint32_t kI2cCr1Stop = 1u << 9;
inline constexpr std::uint32_t kI2cCr1Ack = 1u << 10;
inline constexpr std::uint32_t kI2cCr1Pos = 1u << 11;
inline constexpr std::uint32_t kI2cCr1Swrst = 1u << 15;
// I2C_CR2 (RM0090 27.6.2): FREQ[5:0] = APB1 clock in MHz (2..42)
inline constexpr std::uint32_t kI2cCr2FreqMask = 0x3Fu;
// I2C_SR1 (RM0090 27.6.6)
inline constexpr std::uint32_t kI2cSr1Sb = 1u << 0;
inline constexpr std::uint32_t kI2cSr1Addr = 1u << 1;
inline constexpr std::uint32_t kI2cSr1Btf = 1u << 2;
inline constexpr std::uint32_t kI2cSr1Rxne = 1u << 6;
inline constexpr std::uint32_t kI2cSr1Txe = 1u << 7;
inline constexpr std::uint32_t kI2cSr1Berr = 1u << 8;
inline constexpr std::uint32_t kI2cSr1Arlo = 1u << 9;
inline constexpr std::uint32_t kI2cSr1Af = 1u << 10;
inline constexpr std::uint32_t kI2cSr1Ovr = 1u << 11;
inline constexpr std::uint32_t kI2cSr1Timeout = 1u << 14;
// I2C_SR2 (RM0090 27.6.7)
inline constexpr std::uint32_t kI2cSr2Busy = 1u << 1;
// I2C_CCR (RM0090 27.6.8)
inline constexpr std::uint32_t kI2cCcrFs = 1u << 15;
inline constexpr std::uint32_t kI2cCcrDuty = 1u << 14;

/// CCR value: standard mode Thigh = Tlow = CCR * TPCLK1; fast mode (DUTY 0) Tlow = 2 Thigh = 2 CCR TPCLK1.
constexpr std::uint32_t I2cCcr(std::uint32_t pclk1_hz, std::uint32_t scl_hz) {
  return scl_hz > 100'000u ? (kI2cCcrFs | (pclk1_hz / (3u * scl_hz))) : (pclk1_hz / (2u * scl_hz));
}
/// TRISE: maximum rise time (1000 ns standard, 300 ns fast mode) in PCLK1 periods, plus one (RM0090 27.6.9).
constexpr std::uint32_t I2cTrise(std::uint32_t pclk1_hz, std::uint32_t scl_hz) {
  return (scl_hz > 100'000u ? pclk1_hz / 1'000'000u * 300u / 1000u : pclk1_hz / 1'000'000u) + 1u;
}
static_assert(I2cCcr(42'000'000u, 400'000u) == (kI2cCcrFs | 35u), "RM0090 27.6.8 example arithmetic");
static_assert(I2cCcr(42'000'000u, 100'000u) == 210u, "RM0090 27.6.8 example arithmetic");
static_assert(I2cTrise(42'000'000u, 100'000u) == 43u, "RM0090 27.6.9: 1000 ns / 23.8 ns + 1");

}  // namespace tn::board::regs
