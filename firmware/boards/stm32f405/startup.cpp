// Reset handler and vector table of the STM32F405 (RM0090 table 61: 82 peripheral interrupts after the 16
// Cortex-M4 exceptions). Order matters: FPU on (CPACR, before any float instruction), .data copy, .bss clear,
// static constructors (.preinit_array/.init_array), then main().
#include <cstddef>
#include <cstdint>
#include <new>

#include "firmware/boards/stm32f405/regs/cortex_m4.hpp"
#include "firmware/boards/stm32f405/stack_paint.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sccmbss, _eccmbss, _estack;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

[[noreturn]] void Reset_Handler();
void Default_Handler();
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler() __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler() __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler() __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler() __attribute__((weak, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
void USART1_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void USART2_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void USART3_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void TIM2_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void DMA1_Stream0_IRQHandler() __attribute__((weak, alias("Default_Handler")));
}

namespace {

constexpr std::size_t kPeripheralIrqs = 82;
using Handler = void (*)();

struct VectorTable {
  void* initial_sp;
  Handler core[15];
  Handler irq[kPeripheralIrqs];
};

constexpr VectorTable MakeTable() {
  VectorTable t{&_estack,
                {Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,
                 UsageFault_Handler, nullptr, nullptr, nullptr, nullptr, SVC_Handler, DebugMon_Handler,
                 nullptr, PendSV_Handler, SysTick_Handler},
                {}};
  for (auto& h : t.irq) h = Default_Handler;
  t.irq[11] = DMA1_Stream0_IRQHandler;  // position 11 (the H48C array on SPI3: h48c_spi_dma.cpp)
  t.irq[28] = TIM2_IRQHandler;          // RM0090 table 61 position 28
  t.irq[37] = USART1_IRQHandler;        // position 37
  t.irq[38] = USART2_IRQHandler;
  t.irq[39] = USART3_IRQHandler;
  return t;
}

}  // namespace

__attribute__((section(".isr_vector"), used)) const VectorTable g_vector_table = MakeTable();

extern "C" void Reset_Handler() {
  tn::board::regs::SCB_CPACR() |= tn::board::regs::kCpacrCp10Cp11Full;
  asm volatile("dsb\n isb" ::: "memory");
  const std::uint32_t* src = &_sidata;
  for (std::uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (std::uint32_t* dst = &_sccmbss; dst < &_eccmbss;) *dst++ = 0;
  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  tn::board::PaintStack();  // for the high-water mark in STATUS (stack_paint.hpp)
  static_cast<void>(main());
  for (;;) tn::board::regs::WaitForInterrupt();
}

// Unexpected interrupt or fault: stop here (a debugger shows the active exception in IPSR).
extern "C" void Default_Handler() {
  for (;;) {
  }
}

// No heap after start-up (docs/architecture.md): _sbrk always fails, so malloc returns null; operator new is
// not defined at all, so any use fails to link. The delete operators exist only because virtual destructors
// reference them; nothing is ever heap-allocated, so reaching one is a programming error.
// `used`: with link-time optimisation only libc (linked after the LTO step) refers to it.
extern "C" [[gnu::used]] void* _sbrk(std::ptrdiff_t) { return reinterpret_cast<void*>(-1); }
void operator delete(void*) noexcept { Default_Handler(); }
void operator delete(void*, std::size_t) noexcept { Default_Handler(); }
// The firmware never exits, so destructors of statics are never registered (avoids newlib's atexit tables).
extern "C" int atexit(void (*)()) { return 0; }
extern "C" int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
extern "C" void __cxa_pure_virtual() { Default_Handler(); }
void* __dso_handle = nullptr;
