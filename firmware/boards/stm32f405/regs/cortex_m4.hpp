// Cortex-M4 core peripherals used by the board: SysTick, SCB (ICSR, VTOR, CPACR), NVIC, DWT, CoreDebug.
// Source: ARMv7-M Architecture Reference Manual (DDI 0403E) B3.2-B3.4 and C1.8, and PM0214 (STM32F4
// programming manual) section 4.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tn::board::regs {

struct SysTick {
  volatile std::uint32_t CSR;    // 0xE000E010 control and status
  volatile std::uint32_t RVR;    // 0xE000E014 reload value (24 bits)
  volatile std::uint32_t CVR;    // 0xE000E018 current value
  volatile std::uint32_t CALIB;  // 0xE000E01C
};
static_assert(offsetof(SysTick, CVR) == 0x08, "PM0214 4.5");
inline SysTick& SYSTICK() { return *reinterpret_cast<SysTick*>(0xE000E010u); }
inline constexpr std::uint32_t kSysTickEnable = 1u << 0;
inline constexpr std::uint32_t kSysTickTickInt = 1u << 1;
inline constexpr std::uint32_t kSysTickClkSourceCpu = 1u << 2;
inline constexpr std::uint32_t kSysTickCountFlag = 1u << 16;

// System control block (PM0214 4.4): ICSR 0xE000ED04, VTOR 0xE000ED08, CPACR 0xE000ED88.
inline volatile std::uint32_t& SCB_ICSR() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED04u); }
inline volatile std::uint32_t& SCB_VTOR() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED08u); }
inline volatile std::uint32_t& SCB_CPACR() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u); }
inline constexpr std::uint32_t kCpacrCp10Cp11Full = 0xFu << 20;  // full access to the FPU (PM0214 4.6.1)

// NVIC (PM0214 4.3): ISER 0xE000E100, ICER 0xE000E180, 32 interrupts per word.
inline void NvicEnable(unsigned irq) {
  reinterpret_cast<volatile std::uint32_t*>(0xE000E100u)[irq / 32] = 1u << (irq % 32);
}
inline void NvicDisable(unsigned irq) {
  reinterpret_cast<volatile std::uint32_t*>(0xE000E180u)[irq / 32] = 1u << (irq % 32);
}

// DWT cycle counter (ARMv7-M C1.8): DWT_CTRL 0xE0001000 (CYCCNTENA bit 0), DWT_CYCCNT 0xE0001004;
// needs DEMCR.TRCENA (0xE000EDFC bit 24).
inline volatile std::uint32_t& DWT_CTRL() { return *reinterpret_cast<volatile std::uint32_t*>(0xE0001000u); }
inline volatile std::uint32_t& DWT_CYCCNT() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE0001004u);
}
inline volatile std::uint32_t& DEMCR() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000EDFCu); }
inline constexpr std::uint32_t kDemcrTrcena = 1u << 24;
inline constexpr std::uint32_t kDwtCtrlCyccntena = 1u << 0;

inline void DisableIrq() { asm volatile("cpsid i" ::: "memory"); }
inline void EnableIrq() { asm volatile("cpsie i" ::: "memory"); }
inline std::uint32_t SavePrimask() {
  std::uint32_t v;
  asm volatile("mrs %0, primask" : "=r"(v)::"memory");
  return v;
}
inline void RestorePrimask(std::uint32_t v) { asm volatile("msr primask, %0" ::"r"(v) : "memory"); }
inline void WaitForInterrupt() { asm volatile("wfi"); }

}  // namespace tn::board::regs
