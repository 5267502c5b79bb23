// Target micro-benchmarks: instruction counts on the emulated Cortex-M4 (QEMU netduinoplus2, -icount shift=0,
// where TIM2->CNT advances once per instruction) and cycle counts on a real board (DWT CYCCNT).
//
// Each area adds its own firmware/bench/bench_<area>.cpp with cases like:
//
//   #include "firmware/bench/target_bench.hpp"
//   TN_TARGET_BENCH(wmm_evaluate_float, 10) {   // name, repeats
//     static tn::math::Foo foo;                   // set-up outside the measured call is free to do here once
//     tn::bench::DoNotOptimize(&result);
//   }
//
// The bench image (build/qemu/bin/tetranav-bench.elf) runs every registered case `repeats` times, prints
// "BENCH <name> <min> <mean> <max>" (instructions per call, call overhead subtracted) and exits. These are
// figures for docs/performance.md, never pass/fail tests.
#pragma once

#include <cstdint>

namespace tn::bench {

using BenchFn = void (*)();

struct Case {
  const char* name;
  BenchFn fn;
  uint32_t repeats;
};

// Registers a case at static-initialisation time (bounded table, no heap).
class Registrar {
 public:
  Registrar(const char* name, BenchFn fn, uint32_t repeats);
};

// Keeps the compiler from discarding a result.
inline void DoNotOptimize(const void* p) { asm volatile("" : : "r"(p) : "memory"); }

}  // namespace tn::bench

#define TN_TARGET_BENCH(name, repeats)                                                          \
  static void tn_bench_fn_##name();                                                             \
  static const ::tn::bench::Registrar tn_bench_reg_##name(#name, &tn_bench_fn_##name, repeats); \
  static void tn_bench_fn_##name()
