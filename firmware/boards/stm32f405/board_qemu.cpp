// QEMU netduinoplus2 (qemu-system-arm 7.2): RCC/FLASH read 0, so no clock switching (the model's SysTick runs
// on its fixed 168 MHz system clock); DWT CYCCNT reads 0, so TIM2 is the cycle counter: with -icount shift=0
// one instruction is 1 ns of virtual time and TIM2 (modelled at 1 GHz) counts one per instruction. The
// scheduler's clock is TIM2 too (CounterClock): the model's SysTick loses ticks against virtual time, so it
// only wakes the CPU. Flash
// cannot be programmed, so the two storage slots are RAM (lost at power-off).
#include "firmware/app/ram_storage.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/regs/usart.hpp"

namespace tn::board {
namespace {

constexpr std::uint32_t kCpuHz = 168000000u;
constexpr std::uint32_t kTim2IcountHz = 1000000000u;  // QEMU stm32f2xx_timer: 1 GHz virtual-time clock
SysTickClock g_systick;
Tim2CycleCounter g_cycles;
CounterClock g_clock(g_cycles);
UsartPort g_console(regs::kUsart1Base, regs::kIrqUsart1, kCpuHz / 2u);
app::RamStorage<4096> g_slot_a;
app::RamStorage<4096> g_slot_b;

}  // namespace

void Init() { InitIcount(0); }

void InitIcount(unsigned icount_shift) {
  // With -icount shift=N one instruction takes 2^N ns of virtual time: TIM2 divided by 2^N counts one per
  // instruction again (task times in STATUS stay instruction counts), and the clock stays virtual time.
  if (icount_shift > 10u) icount_shift = 10u;
  g_cycles.Start(kTim2IcountHz, 1u << icount_shift);
  g_clock.Update();
  g_systick.Start(kCpuHz);
  StartConsoleUsart(kCpuHz / 2u);
  regs::EnableIrq();
}

const char* PlatformName() { return "qemu-netduinoplus2"; }
std::uint32_t CpuHz() { return kCpuHz; }
drivers::Clock& SystemClock() { return g_clock; }
std::uint64_t WakeTicks() { return g_systick.Ticks(); }
// No WFI under QEMU: with -icount shift=0 (sleep=on) a halted CPU gets its SysTick wake-ups late and in
// bursts (measured: 10 missed 200 Hz releases in 2 s), so the idle loop keeps polling the TIM2 clock instead.
// Virtual time is then exactly the instruction count, which also makes the emulation deterministic.
void Idle(std::uint64_t) {}

void OnSysTick() {
  g_systick.OnTick();
  g_clock.Update();
}
drivers::CycleCounter& Cycles() { return g_cycles; }
UsartPort& ConsoleUsart() { return g_console; }
drivers::NvStorage& StorageSlot(unsigned index) { return index == 0 ? g_slot_a : g_slot_b; }

}  // namespace tn::board
