// The real STM32F405: 8 MHz crystal (HSE) -> PLL 168 MHz, APB1 42 MHz, APB2 84 MHz; DWT cycle counter;
// flash sectors 10 and 11 as storage.
#include "firmware/app/memory_placement.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/flash_storage.hpp"
#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/flash.hpp"
#include "firmware/boards/stm32f405/regs/rcc.hpp"
#include "firmware/boards/stm32f405/regs/usart.hpp"

namespace tn::board {
namespace {

constexpr std::uint32_t kHseHz = 8000000u;
constexpr std::uint32_t kHsiHz = 16000000u;
constexpr std::uint32_t kPllHz = 168000000u;
// RCC_PLLCFGR (RM0090 7.3.2): PLLM 5:0, PLLN 14:6, PLLP 17:16 (00 = /2), PLLSRC 22 (1 = HSE), PLLQ 27:24.
// VCO in = 8 MHz / 8 = 1 MHz (RM0090 recommends 2 MHz for jitter; 1 MHz is within 1-2 MHz), VCO = 336 MHz,
// SYSCLK = 336 / 2 = 168 MHz, 48 MHz domain = 336 / 7.
constexpr std::uint32_t kPllCfg = 8u | (336u << 6) | (0u << 16) | (1u << 22) | (7u << 24);
// RCC_CFGR (RM0090 7.3.3): SW 1:0 (10 = PLL), SWS 3:2, HPRE 7:4 (0 = /1), PPRE1 12:10 (101 = /4), PPRE2 15:13
// (100 = /2).
constexpr std::uint32_t kCfgrPrescalers = (0u << 4) | (5u << 10) | (4u << 13);
constexpr std::uint32_t kCfgrSwPll = 2u;
constexpr std::uint32_t kCfgrSwsMask = 3u << 2;
constexpr std::uint32_t kCfgrSwsPll = 2u << 2;

std::uint32_t g_cpu_hz = kHsiHz;
SysTickClock g_clock;
DwtCycleCounter g_cycles;
TN_CCM_BSS UsartPort g_console(regs::kUsart1Base, regs::kIrqUsart1, kHsiHz);  // IRQ-driven, no DMA
FlashSectorStorage g_slot_a(10, 0x080C0000u, 128u * 1024u);
FlashSectorStorage g_slot_b(11, 0x080E0000u, 128u * 1024u);

bool WaitBit(volatile std::uint32_t& reg, std::uint32_t mask, std::uint32_t value) {
  for (std::uint32_t i = 0; i < 1000000u; ++i) {
    if ((reg & mask) == value) return true;
  }
  return false;
}

// Switches to 168 MHz from the crystal; stays on the 16 MHz HSI if the crystal or PLL does not start.
std::uint32_t StartClocks() {
  auto& rcc = regs::RCC();
  rcc.CR |= regs::kRccCrHseOn;
  if (!WaitBit(rcc.CR, regs::kRccCrHseRdy, regs::kRccCrHseRdy)) return kHsiHz;
  rcc.PLLCFGR = kPllCfg;
  rcc.CR |= regs::kRccCrPllOn;
  if (!WaitBit(rcc.CR, regs::kRccCrPllRdy, regs::kRccCrPllRdy)) return kHsiHz;
  // 5 wait states at 168 MHz and 2.7-3.6 V (RM0090 table 10), plus prefetch and caches.
  regs::FLASH().ACR =
      regs::FlashAcrLatency(5) | regs::kFlashAcrPrften | regs::kFlashAcrIcen | regs::kFlashAcrDcen;
  rcc.CFGR = kCfgrPrescalers;
  rcc.CFGR = kCfgrPrescalers | kCfgrSwPll;
  if (!WaitBit(rcc.CFGR, kCfgrSwsMask, kCfgrSwsPll)) return kHsiHz;
  return kPllHz;
}

}  // namespace

void Init() {
  g_cpu_hz = StartClocks();
  const std::uint32_t apb2_hz = g_cpu_hz == kPllHz ? g_cpu_hz / 2u : g_cpu_hz;
  g_console.SetPclk(apb2_hz);
  g_clock.Start(g_cpu_hz);
  g_cycles.Start(g_cpu_hz);
  StartConsoleUsart(apb2_hz);
  regs::EnableIrq();
}

const char* PlatformName() { return "stm32f405"; }
std::uint32_t CpuHz() { return g_cpu_hz; }
drivers::Clock& SystemClock() { return g_clock; }
std::uint64_t WakeTicks() { return g_clock.Ticks(); }
void OnSysTick() { g_clock.OnTick(); }

void Idle(std::uint64_t tick) {
  // Sleep unless a tick arrived while the tasks ran. With interrupts masked WFI still wakes on a pending
  // interrupt, so a tick between the check and the WFI is not slept through.
  regs::DisableIrq();
  if (g_clock.Ticks() == tick) regs::WaitForInterrupt();
  regs::EnableIrq();
}
drivers::CycleCounter& Cycles() { return g_cycles; }
UsartPort& ConsoleUsart() { return g_console; }
drivers::NvStorage& StorageSlot(unsigned index) { return index == 0 ? g_slot_a : g_slot_b; }

}  // namespace tn::board
