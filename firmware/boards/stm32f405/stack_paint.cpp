#include "firmware/boards/stm32f405/stack_paint.hpp"

#include "firmware/app/stack_probe.hpp"

extern "C" std::uint32_t _ebss, _estack;

namespace tn::board {
namespace {
constexpr std::uint32_t kPaint = 0xC5AC5AC5u;
}

// Not inlined, and the loop runs on its own frame only: everything it writes lies below that frame.
__attribute__((noinline)) void PaintStack() {
  std::uint32_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  volatile std::uint32_t* p = &_ebss;
  volatile std::uint32_t* const end = reinterpret_cast<volatile std::uint32_t*>(sp - 64u);
  while (p < end) *p++ = kPaint;
}

std::uint32_t StackHighWaterBytes() {
  const volatile std::uint32_t* p = &_ebss;
  const volatile std::uint32_t* const top = &_estack;
  while (p < top && *p == kPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t StackSizeBytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) -
                                    reinterpret_cast<std::uintptr_t>(&_ebss));
}

app::StackProbe BoardStackProbe() {
  app::StackProbe probe;
  probe.used_bytes = &StackHighWaterBytes;
  probe.size_bytes = StackSizeBytes();
  return probe;
}

}  // namespace tn::board
