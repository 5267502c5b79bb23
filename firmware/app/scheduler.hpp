// Cooperative rate-monotonic scheduler with per-task timing accounting (ArduPilot AP_Scheduler style: one
// const task table, run-to-completion task functions, no preemption between tasks).
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/bus/interfaces.hpp"

namespace tn::app {

/// A task body. `ctx` is the context pointer given to the Scheduler (the App). Periodic tasks return false.
/// A background task (rate_hz == 0) does one bounded slice of work and returns true while work remains.
using TaskFn = bool (*)(void* ctx);

/// One row of the const task table.
struct TaskSpec {
  const char* name;  ///< short name shown by STATUS
  std::uint32_t
      rate_hz;  ///< release rate; must divide 1,000,000 us evenly; 0 = background (idle-time slices)
  std::uint32_t budget_us;  ///< periodic: expected worst execution time; background: the maximum slice length
  TaskFn run;
};

/// Accounting of one task (all counters since start-up unless said otherwise).
struct TaskStats {
  std::uint32_t runs = 0;      ///< completed executions (slices for a background task)
  std::uint32_t misses = 0;    ///< releases whose job did not finish before the next release (incl. skipped)
  std::uint32_t overruns = 0;  ///< executions longer than budget_us
  std::uint32_t worst_counts = 0;      ///< longest execution [cycle-counter counts]
  std::uint64_t total_counts = 0;      ///< sum of execution times [counts]
  std::uint32_t worst_latency_us = 0;  ///< longest release-to-start delay [us] (periodic tasks)
  std::uint32_t window_runs = 0;       ///< runs in the last completed load window
  std::uint32_t load_permille = 0;     ///< share of the CPU in the last completed load window [1/1000]
  // Private bookkeeping (kept here so the scheduler needs no heap and no second array; window_run_count
  // before the 64-bit fields: no padding, 56 B a row).
  std::uint32_t window_run_count = 0;
  std::uint64_t next_release_us = 0;
  std::uint64_t window_counts = 0;
};

/// The fastest periodic tasks taken together (the "cycle": on the unit the 200 Hz chain acquisition ->
/// decode -> mechanization): per release of that rate, the sum of the execution times of those of its tasks
/// that ran for it. A cycle closes when all of them have run for the release, or (a task missed it) when one
/// of them runs for a later release.
struct CycleStats {
  std::uint32_t rate_hz = 0;          ///< the highest periodic rate in the table (0: no periodic task)
  std::uint32_t tasks = 0;            ///< tasks at that rate
  std::uint32_t cycles = 0;           ///< closed cycles
  std::uint32_t short_cycles = 0;     ///< closed with fewer than `tasks` runs (a task missed that release)
  std::uint32_t worst_counts = 0;     ///< longest cycle [counter counts]
  std::uint32_t open_counts = 0;      ///< private: the open cycle's sum so far
  std::uint64_t total_counts = 0;     ///< sum over the closed cycles [counts]
  std::uint64_t open_release_us = 0;  ///< private: the open cycle's release
  std::uint32_t open_runs = 0;        ///< private: runs in the open cycle (0: none open)
};

/// Runs the task table against a Clock (release times) and a CycleCounter (execution times).
///
/// Poll() is called from the main loop (after every wake-up from SysTick on the board, every simulated tick
/// on the host). It runs the first due periodic task in table order (table order is priority: put the 200 Hz
/// chain first) and returns true, or, when none is due, one slice of a background task if the slice budget
/// fits before the next periodic release, and returns whether a slice ran and wants more. A background
/// task that returned false is not called again until the next periodic task has run. false means idle:
/// the caller may sleep until the next tick.
///
/// Deadline of a job = its release + period. A job that starts later than the next release has missed
/// (the releases it skipped count as misses too); the schedule then re-aligns to the original release grid.
class Scheduler {
 public:
  static constexpr std::size_t kMaxTasks = 16;
  static constexpr std::uint32_t kLoadWindowUs = 1000000;  ///< CPU-load and measured-rate window

  /// `tasks`: the const table (at most kMaxTasks rows; extra rows, and every row from the first one without
  /// a function or name, are ignored: see TaskCount()).
  Scheduler(const TaskSpec* tasks, std::size_t count, const drivers::Clock& clock,
            const drivers::CycleCounter& counter, void* ctx);

  /// Starts the release grid at the current time: every periodic task is due immediately.
  void Start();
  /// See the class comment. Returns false when nothing ran (idle).
  bool Poll();

  std::size_t TaskCount() const { return count_; }
  const TaskSpec& Spec(std::size_t i) const { return tasks_[i]; }
  const TaskStats& Stats(std::size_t i) const { return stats_[i]; }
  /// Busy share of the CPU (all tasks) in the last completed window [1/1000].
  std::uint32_t LoadPermille() const { return load_permille_; }
  /// Cycle-counter counts since Start(), extended to 64 bits (Poll must run at least once per counter wrap).
  std::uint64_t CounterTotal() const { return counter_total_; }
  /// Converts counter counts to microseconds with the counter's rate.
  std::uint64_t CountsToUs(std::uint64_t counts) const;
  /// Mean execution time of task i [counter counts] (0 before its first run).
  std::uint32_t MeanCounts(std::size_t i) const;
  /// Microseconds since Start() according to the Clock.
  std::uint64_t UptimeUs() const;
  /// The fastest rate's tasks per release (see CycleStats).
  const CycleStats& Cycle() const { return cycle_; }
  /// Mean cycle [counter counts] (0 before the first closed cycle).
  std::uint32_t CycleMeanCounts() const {
    return cycle_.cycles == 0 ? 0u : static_cast<std::uint32_t>(cycle_.total_counts / cycle_.cycles);
  }

 private:
  void Dispatch(std::size_t i, std::uint64_t now_us);
  bool RunBackground(std::uint64_t now_us);
  void UpdateCounter();
  void UpdateWindow(std::uint64_t now_us);
  std::uint32_t Measure(std::size_t i);
  void AddToCycle(std::uint64_t release_us, std::uint32_t counts);
  void CloseCycle();

  const TaskSpec* tasks_;
  std::size_t count_;
  const drivers::Clock& clock_;
  const drivers::CycleCounter& counter_;
  void* ctx_;
  TaskStats stats_[kMaxTasks];
  CycleStats cycle_;
  std::size_t next_background_ = 0;
  std::uint64_t start_us_ = 0;
  std::uint32_t last_counter_ = 0;
  std::uint64_t counter_total_ = 0;
  std::uint64_t window_start_us_ = 0;
  std::uint64_t window_start_counts_ = 0;
  std::uint32_t load_permille_ = 0;
  std::uint32_t budget_counts_[kMaxTasks] = {};
  // Background task returned false (no more work): not called again until a periodic task has run, so an
  // idle background task costs one call per tick, not one per poll.
  bool bg_idle_[kMaxTasks] = {};
  std::uint64_t earliest_release_us_ = 0;  // min next_release_us over periodic tasks (fast idle check)
  void UpdateEarliest();                   // budget_us in counter counts (saturated), set by Start()
};

class TextOut;

/// The task table as shown at boot: per task its name, rate ("bg" for a background task) and budget
/// (scheduler_report.cpp).
void PrintTaskTable(const Scheduler& s, TextOut& out);
/// STATUS's scheduler lines: uptime, CPU load and `tx_dropped` (console bytes lost); per task its rate, the
/// rate measured over the last load window, budget, runs, misses, overruns, worst and mean execution time
/// [us, from counts at `counter_hz`] and CPU share; then the fastest rate's cycle (Cycle(); no line without
/// one).
void PrintSchedulerStatus(const Scheduler& s, std::uint32_t counter_hz, std::uint32_t tx_dropped,
                          TextOut& out);

/// Period of a task in microseconds (0 for background tasks).
constexpr std::uint32_t PeriodUs(const TaskSpec& t) { return t.rate_hz == 0 ? 0u : 1000000u / t.rate_hz; }

/// True when every periodic rate divides one second into whole microseconds (checked with static_assert on
/// the app's table, so a bad rate is a compile error).
constexpr bool RatesValid(const TaskSpec* tasks, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (tasks[i].rate_hz != 0 && (tasks[i].rate_hz > 1000000u || 1000000u % tasks[i].rate_hz != 0))
      return false;
  }
  return count <= 16;
}

}  // namespace tn::app
