#include "firmware/app/scheduler.hpp"

namespace tn::app {

Scheduler::Scheduler(const TaskSpec* tasks, std::size_t count, const drivers::Clock& clock,
                     const drivers::CycleCounter& counter, void* ctx)
    : tasks_(tasks), count_(0), clock_(clock), counter_(counter), ctx_(ctx) {
  const std::size_t n = count > kMaxTasks ? kMaxTasks : count;
  while (tasks != nullptr && count_ < n && tasks[count_].run != nullptr && tasks[count_].name != nullptr)
    ++count_;
}

void Scheduler::Start() {
  start_us_ = clock_.NowUs();
  last_counter_ = counter_.Now();
  counter_total_ = 0;
  window_start_us_ = start_us_;
  window_start_counts_ = 0;
  cycle_ = CycleStats{};
  for (std::size_t i = 0; i < count_; ++i) {
    if (tasks_[i].rate_hz > cycle_.rate_hz) cycle_.rate_hz = tasks_[i].rate_hz;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    if (tasks_[i].rate_hz != 0 && tasks_[i].rate_hz == cycle_.rate_hz) ++cycle_.tasks;
    stats_[i] = TaskStats{};
    bg_idle_[i] = false;
    stats_[i].next_release_us = start_us_;
    const std::uint64_t budget =
        static_cast<std::uint64_t>(tasks_[i].budget_us) * counter_.HzValue() / 1000000u;
    budget_counts_[i] = budget > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(budget);
  }
  UpdateEarliest();
}

std::uint64_t Scheduler::CountsToUs(std::uint64_t counts) const {
  const std::uint32_t hz = counter_.HzValue();
  if (hz == 0) return 0;
  // Split to avoid overflowing 64 bits for long uptimes at GHz rates.
  return (counts / hz) * 1000000u + ((counts % hz) * 1000000u) / hz;
}

std::uint32_t Scheduler::MeanCounts(std::size_t i) const {
  const TaskStats& s = stats_[i];
  return s.runs == 0 ? 0u : static_cast<std::uint32_t>(s.total_counts / s.runs);
}

std::uint64_t Scheduler::UptimeUs() const { return clock_.NowUs() - start_us_; }

void Scheduler::UpdateCounter() {
  const std::uint32_t now = counter_.Now();
  counter_total_ += static_cast<std::uint32_t>(now - last_counter_);
  last_counter_ = now;
}

void Scheduler::UpdateWindow(std::uint64_t now_us) {
  if (now_us - window_start_us_ < kLoadWindowUs) return;
  const std::uint64_t window_counts = counter_total_ - window_start_counts_;
  std::uint64_t busy = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    TaskStats& s = stats_[i];
    busy += s.window_counts;
    s.load_permille =
        window_counts == 0 ? 0u : static_cast<std::uint32_t>((s.window_counts * 1000u) / window_counts);
    s.window_runs = s.window_run_count;
    s.window_counts = 0;
    s.window_run_count = 0;
  }
  load_permille_ = window_counts == 0 ? 0u : static_cast<std::uint32_t>((busy * 1000u) / window_counts);
  window_start_us_ = now_us;
  window_start_counts_ = counter_total_;
}

std::uint32_t Scheduler::Measure(std::size_t i) {
  const std::uint32_t t0 = counter_.Now();
  const bool more = tasks_[i].run(ctx_);
  const std::uint32_t elapsed = counter_.Now() - t0;  // modulo 2^32: exact for runs shorter than one wrap
  TaskStats& s = stats_[i];
  ++s.runs;
  ++s.window_run_count;
  s.total_counts += elapsed;
  s.window_counts += elapsed;
  if (elapsed > s.worst_counts) s.worst_counts = elapsed;
  if (elapsed > budget_counts_[i]) ++s.overruns;
  return more ? 1u : 0u;
}

void Scheduler::Dispatch(std::size_t i, std::uint64_t now_us) {
  TaskStats& s = stats_[i];
  const std::uint64_t period = PeriodUs(tasks_[i]);
  // Releases that have come due since the last run; all but the newest are lost.
  const std::uint64_t pending = (now_us - s.next_release_us) / period + 1u;
  const std::uint64_t release = s.next_release_us + (pending - 1u) * period;
  s.misses += static_cast<std::uint32_t>(pending - 1u);
  const std::uint64_t latency = now_us - release;
  if (latency > s.worst_latency_us) s.worst_latency_us = static_cast<std::uint32_t>(latency);
  s.next_release_us = release + period;
  const std::uint64_t counts_before = s.total_counts;
  static_cast<void>(Measure(i));
  if (tasks_[i].rate_hz == cycle_.rate_hz) {
    AddToCycle(release, static_cast<std::uint32_t>(s.total_counts - counts_before));
  }
  if (clock_.NowUs() > release + period) ++s.misses;
}

void Scheduler::CloseCycle() {
  ++cycle_.cycles;
  if (cycle_.open_runs < cycle_.tasks) ++cycle_.short_cycles;
  cycle_.total_counts += cycle_.open_counts;
  if (cycle_.open_counts > cycle_.worst_counts) cycle_.worst_counts = cycle_.open_counts;
  cycle_.open_counts = 0;
  cycle_.open_runs = 0;
}

// The fastest tasks share one release grid (Start() puts every task's first release at the same time), so the
// release time names the cycle a run belongs to.
void Scheduler::AddToCycle(std::uint64_t release_us, std::uint32_t counts) {
  if (cycle_.open_runs != 0 && release_us != cycle_.open_release_us) CloseCycle();  // a task missed that one
  cycle_.open_release_us = release_us;
  cycle_.open_counts += counts;
  if (++cycle_.open_runs >= cycle_.tasks) CloseCycle();
}

void Scheduler::UpdateEarliest() {
  std::uint64_t earliest = UINT64_MAX;
  for (std::size_t i = 0; i < count_; ++i) {
    if (tasks_[i].rate_hz != 0 && stats_[i].next_release_us < earliest) earliest = stats_[i].next_release_us;
  }
  earliest_release_us_ = earliest;
}

bool Scheduler::RunBackground(std::uint64_t now_us) {
  const std::uint64_t next_release = earliest_release_us_;
  const std::uint64_t slack_us = next_release > now_us ? next_release - now_us : 0u;
  // Round robin over background tasks; a slice starts only if its budget ends before the next release, so a
  // well-behaved slice never delays a periodic task.
  for (std::size_t k = 0; k < count_; ++k) {
    const std::size_t i = (next_background_ + k) % count_;
    if (tasks_[i].rate_hz != 0 || bg_idle_[i]) continue;
    if (tasks_[i].budget_us > slack_us) return false;
    next_background_ = (i + 1) % count_;
    const bool more = Measure(i) != 0;
    if (!more) bg_idle_[i] = true;
    return more;
  }
  return false;
}

bool Scheduler::Poll() {
  UpdateCounter();
  const std::uint64_t now_us = clock_.NowUs();
  UpdateWindow(now_us);
  if (now_us >= earliest_release_us_) {
    for (std::size_t i = 0; i < count_; ++i) {
      if (tasks_[i].rate_hz != 0 && now_us >= stats_[i].next_release_us) {
        Dispatch(i, now_us);
        UpdateEarliest();
        for (std::size_t k = 0; k < count_; ++k) bg_idle_[k] = false;
        UpdateCounter();
        return true;
      }
    }
  }
  const bool more = RunBackground(now_us);
  UpdateCounter();
  return more;
}

}  // namespace tn::app
