// STM32F405 embedded flash interface. Source: RM0090 rev 19, section 3.9 (flash interface registers),
// register map table 13; sector layout table 5; unlock keys 3.9.2. Base: memory_map.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/boards/stm32f405/regs/memory_map.hpp"

namespace tn::board::regs {

struct Flash {
  volatile std::uint32_t ACR;      // 0x00 access control (latency, caches)
  volatile std::uint32_t KEYR;     // 0x04 key
  volatile std::uint32_t OPTKEYR;  // 0x08 option key
  volatile std::uint32_t SR;       // 0x0C status
  volatile std::uint32_t CR;       // 0x10 control
  volatile std::uint32_t OPTCR;    // 0x14 option control
};
static_assert(offsetof(Flash, SR) == 0x0C, "RM0090 3.9.4");
static_assert(offsetof(Flash, CR) == 0x10, "RM0090 3.9.5");

inline Flash& FLASH() { return At<Flash>(kFlashBase); }

inline constexpr std::uint32_t kFlashKey1 = 0x45670123u;  // RM0090 3.9.2
inline constexpr std::uint32_t kFlashKey2 = 0xCDEF89ABu;
// FLASH_ACR (RM0090 3.9.1): LATENCY 2:0, PRFTEN 8, ICEN 9, DCEN 10.
inline constexpr std::uint32_t FlashAcrLatency(std::uint32_t ws) { return ws & 7u; }
inline constexpr std::uint32_t kFlashAcrPrften = 1u << 8;
inline constexpr std::uint32_t kFlashAcrIcen = 1u << 9;
inline constexpr std::uint32_t kFlashAcrDcen = 1u << 10;
// FLASH_SR (RM0090 3.9.4)
inline constexpr std::uint32_t kFlashSrEop = 1u << 0;
inline constexpr std::uint32_t kFlashSrOperr = 1u << 1;
inline constexpr std::uint32_t kFlashSrWrperr = 1u << 4;
inline constexpr std::uint32_t kFlashSrPgaerr = 1u << 5;
inline constexpr std::uint32_t kFlashSrPgperr = 1u << 6;
inline constexpr std::uint32_t kFlashSrPgserr = 1u << 7;
inline constexpr std::uint32_t kFlashSrBsy = 1u << 16;
inline constexpr std::uint32_t kFlashSrErrors =
    kFlashSrOperr | kFlashSrWrperr | kFlashSrPgaerr | kFlashSrPgperr | kFlashSrPgserr;
// FLASH_CR (RM0090 3.9.5): PG 0, SER 1, SNB 6:3, PSIZE 9:8 (00 x8 ... 10 x32), STRT 16, LOCK 31.
inline constexpr std::uint32_t kFlashCrPg = 1u << 0;
inline constexpr std::uint32_t kFlashCrSer = 1u << 1;
inline constexpr std::uint32_t FlashCrSnb(std::uint32_t sector) { return (sector & 0xFu) << 3; }
inline constexpr std::uint32_t kFlashCrPsizeX8 = 0u << 8;
inline constexpr std::uint32_t kFlashCrPsizeX32 = 2u << 8;
inline constexpr std::uint32_t kFlashCrStrt = 1u << 16;
inline constexpr std::uint32_t kFlashCrLock = 1u << 31;

}  // namespace tn::board::regs
