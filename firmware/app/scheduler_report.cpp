// The scheduler's text reports: the boot banner's task table and STATUS's accounting. Off the 200 Hz path
// (compiled -Os on the board, firmware/CMakeLists.txt); the scheduler itself stays -O2.
#include "firmware/app/format.hpp"
#include "firmware/app/scheduler.hpp"

namespace tn::app {
namespace {

// The name in a `width` column, then the rate in 8 ("bg" for a background task).
void NameAndRate(TextOut& out, const TaskSpec& t, std::size_t width) {
  out.Left(t.name, width);
  if (t.rate_hz == 0) {
    out.Str("      bg");
  } else {
    out.Uint(t.rate_hz, 8);
  }
}

// Counts of a cycle counter running at `hz` as microseconds (0 without a counter rate).
float CountsToUsF(std::uint32_t hz, std::uint64_t counts) {
  return hz == 0 ? 0.0f : static_cast<float>(counts) * (1.0e6f / static_cast<float>(hz));
}

// "cycle200 tasks 3 cycles N short N worst_us X mean_us Y": the fastest rate's tasks summed per release (the
// 200 Hz chain acquisition + decode + estimator step; Scheduler::Cycle).
void PrintCycle(const Scheduler& s, std::uint32_t hz, TextOut& out) {
  const CycleStats& c = s.Cycle();
  if (c.rate_hz == 0) return;
  out.Str("cycle")
      .Uint(c.rate_hz)
      .Str(" tasks ")
      .Uint(c.tasks)
      .Str(" cycles ")
      .Uint(c.cycles)
      .Str(" short ")
      .Uint(c.short_cycles)
      .Str(" worst_us ")
      .Fixed(CountsToUsF(hz, c.worst_counts), 2)
      .Str(" mean_us ")
      .Fixed(CountsToUsF(hz, s.CycleMeanCounts()), 2)
      .Line();
}

}  // namespace

void PrintTaskTable(const Scheduler& s, TextOut& out) {
  out.Left("task", 16).Str(" rate_hz budget_us").Line();
  for (std::size_t i = 0; i < s.TaskCount(); ++i) {
    const TaskSpec& t = s.Spec(i);
    NameAndRate(out, t, 16);
    out.Uint(t.budget_us, 10).Line();
  }
}

void PrintSchedulerStatus(const Scheduler& s, std::uint32_t counter_hz, std::uint32_t tx_dropped,
                          TextOut& out) {
  out.Str("uptime_us ")
      .Uint(s.UptimeUs())
      .Str(" counter_us ")
      .Uint(s.CountsToUs(s.CounterTotal()))
      .Str(" cpu_load_pct ")
      .Fixed(static_cast<float>(s.LoadPermille()) * 0.1f, 1)
      .Str(" tx_dropped ")
      .Uint(tx_dropped)
      .Line();
  out.Left("task", 14)
      .Str(" rate_hz meas_hz budget_us       runs   misses overruns  worst_us   mean_us load_pct")
      .Line();
  for (std::size_t i = 0; i < s.TaskCount(); ++i) {
    const TaskSpec& t = s.Spec(i);
    const TaskStats& st = s.Stats(i);
    NameAndRate(out, t, 14);
    out.Uint(st.window_runs, 8)
        .Uint(t.budget_us, 10)
        .Uint(st.runs, 11)
        .Uint(st.misses, 9)
        .Uint(st.overruns, 9)
        .Fixed(CountsToUsF(counter_hz, st.worst_counts), 2, 10)
        .Fixed(CountsToUsF(counter_hz, s.MeanCounts(i)), 2, 10)
        .Fixed(static_cast<float>(st.load_permille) * 0.1f, 1, 9)
        .Line();
  }
  PrintCycle(s, counter_hz, out);
}

}  // namespace tn::app
