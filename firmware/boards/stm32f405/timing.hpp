// Time bases of the board: SysTick millisecond clock (release times) and the two cycle counters behind the
// CycleCounter interface (DWT CYCCNT on the chip; TIM2 free-running under QEMU, where CYCCNT reads 0 and TIM2
// advances one count per instruction with -icount shift=0).
#pragma once

#include <cstdint>

#include "drivers/bus/interfaces.hpp"

namespace tn::board {

/// Clock from SysTick interrupts at kTickHz plus the SysTick down-counter for sub-tick resolution.
class SysTickClock final : public drivers::Clock {
 public:
  static constexpr std::uint32_t kTickHz = 1000;
  /// Starts SysTick on the processor clock (`cpu_hz`), one interrupt per millisecond.
  void Start(std::uint32_t cpu_hz);
  /// Call from SysTick_Handler.
  void OnTick() { ticks_ = ticks_ + 1; }
  std::uint64_t Ticks() const;

 private:
  std::uint64_t DoNowUs() const override;
  void DoDelayUs(std::uint32_t us) override;
  volatile std::uint64_t ticks_ = 0;
  std::uint32_t reload_ = 0;
};

/// Clock from a free-running 32-bit counter at `hz` (TIM2 under QEMU), extended to 64 bits. Update() must run
/// at least once per counter wrap (4.29 s at 1 GHz): the SysTick handler calls it every millisecond. Used
/// under QEMU 7.2, whose SysTick loses ticks against virtual time (measured: 16 % fewer ticks than TIM2
/// counts), so release times there come from the same virtual-time counter the execution times use.
class CounterClock final : public drivers::Clock {
 public:
  explicit CounterClock(const drivers::CycleCounter& counter) : counter_(counter) {}
  /// Folds the counter into the 64-bit total (interrupt safe).
  void Update();

 private:
  std::uint64_t DoNowUs() const override;
  void DoDelayUs(std::uint32_t us) override;
  std::uint64_t Extended() const;
  const drivers::CycleCounter& counter_;
  mutable volatile std::uint32_t last_ = 0;
  mutable volatile std::uint64_t total_ = 0;
};

/// DWT CYCCNT: one count per CPU cycle.
class DwtCycleCounter final : public drivers::CycleCounter {
 public:
  void Start(std::uint32_t cpu_hz);

 private:
  std::uint32_t DoNow() const override;
  std::uint32_t DoHz() const override { return hz_; }
  std::uint32_t hz_ = 0;
};

/// TIM2 as a free-running 32-bit up-counter: `input_hz` (its timer clock) divided by `prescaler` (1..65536).
class Tim2CycleCounter final : public drivers::CycleCounter {
 public:
  void Start(std::uint32_t input_hz, std::uint32_t prescaler = 1);

 private:
  std::uint32_t DoNow() const override;
  std::uint32_t DoHz() const override { return hz_; }
  std::uint32_t hz_ = 0;
};

}  // namespace tn::board
