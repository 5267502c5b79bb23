// Target bench image (build/qemu/bin/tetranav-bench.elf): runs every TN_TARGET_BENCH case, prints
// "BENCH <name> <min> <mean> <max>" in cycle-counter counts per call (instructions under QEMU -icount
// shift=0, where TIM2 counts one per instruction) with the empty-call overhead subtracted, then exits through
// semihosting. Run it with toolchain/run_target_bench.sh.
#include <cstddef>
#include <cstdint>

#include "firmware/app/format.hpp"
#include "firmware/bench/target_bench.hpp"
#include "firmware/boards/stm32f405/board.hpp"
#include "firmware/boards/stm32f405/semihosting.hpp"

namespace tn::bench {
namespace {

constexpr std::size_t kMaxCases = 256;
// Constant-initialised (zero) storage: safe to fill from other files' static constructors in any order.
Case g_cases[kMaxCases];
std::size_t g_count = 0;
std::size_t g_dropped = 0;

__attribute__((noinline)) void EmptyCase() { asm volatile("" ::: "memory"); }

class ConsoleOut final : public app::TextOut {
  void DoWrite(const char* data, std::size_t len) override {
    const auto* p = reinterpret_cast<const std::uint8_t*>(data);
    while (len > 0) {
      const std::size_t n = board::ConsoleUsart().Write(p, len);
      p += n;
      len -= n;
      if (n == 0) board::ConsoleUsart().Flush();
    }
  }
};

// One timed call: counter read, indirect call, counter read (same code path for the empty case).
__attribute__((noinline)) std::uint32_t TimeOne(BenchFn volatile fn) {
  const drivers::CycleCounter& c = board::Cycles();
  const std::uint32_t t0 = c.Now();
  fn();
  const std::uint32_t t1 = c.Now();
  return t1 - t0;
}

}  // namespace

Registrar::Registrar(const char* name, BenchFn fn, uint32_t repeats) {
  if (g_count < kMaxCases && name != nullptr && fn != nullptr) {
    g_cases[g_count++] = Case{name, fn, repeats == 0 ? 1u : repeats};
  } else {
    ++g_dropped;
  }
}

}  // namespace tn::bench

int main() {
  using namespace tn;
  board::Init();
  bench::ConsoleOut out;
  // Overhead of an empty call: the minimum over many tries (no interrupts but SysTick can land in one).
  std::uint32_t overhead = UINT32_MAX;
  for (int i = 0; i < 64; ++i) {
    const std::uint32_t d = bench::TimeOne(&bench::EmptyCase);
    if (d < overhead) overhead = d;
  }
  out.Str("BENCH_BEGIN cases ")
      .Uint(bench::g_count)
      .Str(" overhead ")
      .Uint(overhead)
      .Str(" counter_hz ")
      .Uint(board::Cycles().HzValue())
      .Line();
  for (std::size_t i = 0; i < bench::g_count; ++i) {
    const bench::Case& c = bench::g_cases[i];
    std::uint32_t lo = UINT32_MAX;
    std::uint32_t hi = 0;
    std::uint64_t sum = 0;
    for (std::uint32_t r = 0; r < c.repeats; ++r) {
      const std::uint32_t raw = bench::TimeOne(c.fn);
      const std::uint32_t d = raw > overhead ? raw - overhead : 0u;
      if (d < lo) lo = d;
      if (d > hi) hi = d;
      sum += d;
    }
    out.Str("BENCH ")
        .Str(c.name)
        .Char(' ')
        .Uint(lo)
        .Char(' ')
        .Uint(sum / c.repeats)
        .Char(' ')
        .Uint(hi)
        .Line();
  }
  out.Str("BENCH_END dropped ").Uint(bench::g_dropped).Line();
  board::ConsoleUsart().Flush();
  board::semihosting::Exit(bench::g_dropped == 0 ? 0u : 1u);
}
