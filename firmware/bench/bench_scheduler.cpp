// Scheduler overhead per 1 ms tick, with the application's task table shape (same rates, empty bodies), so
// the figure is the scheduler's own cost: min = a tick where nothing is due, max = a tick where all 7
// periodic tasks are due, mean = average over one simulated second (1000 ticks). Each call advances a fake
// clock by one tick and polls until idle, as the board's main loop does after each SysTick wake-up.
#include "firmware/app/app.hpp"
#include "firmware/app/scheduler.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/bench/target_bench.hpp"
#include "firmware/boards/stm32f405/board.hpp"

namespace {

class FakeClock final : public tn::drivers::Clock {
 public:
  std::uint64_t now_us = 0;

 private:
  std::uint64_t DoNowUs() const override { return now_us; }
  void DoDelayUs(std::uint32_t us) override { now_us += us; }
};

bool Empty(void*) { return false; }

using tn::app::kAirRate_hz;
using tn::app::kConsoleRate_hz;
using tn::app::kGpsRate_hz;
using tn::app::kImuRate_hz;
using tn::app::kMagRate_hz;

constexpr tn::app::TaskSpec kShape[] = {
    {"a", kImuRate_hz, 400, &Empty},      {"b", kImuRate_hz, 300, &Empty}, {"c", kImuRate_hz, 500, &Empty},
    {"d", kMagRate_hz, 300, &Empty},      {"e", kGpsRate_hz, 500, &Empty}, {"f", kAirRate_hz, 500, &Empty},
    {"g", kConsoleRate_hz, 3000, &Empty}, {"h", 0, 1000, &Empty},
};

FakeClock g_clock;

tn::app::Scheduler& Sched() {
  static tn::app::Scheduler s(kShape, sizeof(kShape) / sizeof(kShape[0]), g_clock, tn::board::Cycles(),
                              nullptr);
  static bool started = false;
  if (!started) {
    s.Start();
    started = true;
  }
  return s;
}

}  // namespace

TN_TARGET_BENCH(scheduler_tick, 1000) {
  tn::app::Scheduler& s = Sched();
  g_clock.now_us += 1000;
  while (s.Poll()) {
  }
}

TN_TARGET_BENCH(scheduler_poll_idle, 100) {
  // Nothing due and the background task has no work: the cost of one idle Poll().
  static_cast<void>(Sched().Poll());
}
