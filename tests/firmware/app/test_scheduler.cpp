// Scheduler: release rates, deadline-miss and overrun accounting, background slicing under load, CPU load.
// Expected values are derived here from the task periods and costs (closed-form schedule), not from the
// scheduler's output.
#include <gtest/gtest.h>

#include <cstdint>

#include "firmware/app/scheduler.hpp"

namespace {

using tn::app::Scheduler;
using tn::app::TaskSpec;

// Simulated time: tasks "execute" by advancing it; the cycle counter counts microseconds (1 MHz).
struct World {
  std::uint64_t now_us = 0;
};

class FakeClock final : public tn::drivers::Clock {
 public:
  explicit FakeClock(World& w) : w_(w) {}

 private:
  std::uint64_t DoNowUs() const override { return w_.now_us; }
  void DoDelayUs(std::uint32_t us) override { w_.now_us += us; }
  World& w_;
};

class FakeCounter final : public tn::drivers::CycleCounter {
 public:
  explicit FakeCounter(World& w) : w_(w) {}

 private:
  std::uint32_t DoNow() const override { return static_cast<std::uint32_t>(w_.now_us); }
  std::uint32_t DoHz() const override { return 1000000u; }
  World& w_;
};

// Per-task behaviour: cost of each run, optionally one long run; background tasks have `work` slices.
struct Behaviour {
  std::uint32_t cost_us = 0;
  std::uint32_t long_run_index = UINT32_MAX;  // which run (0-based) takes long_cost_us
  std::uint32_t long_cost_us = 0;
  std::uint32_t work = 0;  // background: slices still to do
  std::uint32_t calls = 0;
  bool background = false;
};

struct Ctx {
  World world;
  Behaviour b[4];
};

template <int I>
bool TaskBody(void* p) {
  Ctx& c = *static_cast<Ctx*>(p);
  Behaviour& b = c.b[I];
  if (b.background && b.work == 0) return false;  // no work left: returns at once
  c.world.now_us += (b.calls == b.long_run_index) ? b.long_cost_us : b.cost_us;
  ++b.calls;
  if (b.work > 0) --b.work;
  return b.work > 0;
}

// The board's main loop: poll until idle, then sleep to the next 1 ms tick unless a tick passed during the
// last poll (board::Idle checks the SysTick count the same way).
void RunUntil(Scheduler& s, World& w, std::uint64_t end_us) {
  while (w.now_us <= end_us) {
    const std::uint64_t before = w.now_us;
    if (s.Poll()) continue;
    if (w.now_us / 1000u == before / 1000u) w.now_us = (w.now_us / 1000u + 1u) * 1000u;
  }
}

struct Fixture {
  Ctx ctx;
  FakeClock clock{ctx.world};
  FakeCounter counter{ctx.world};
};

TEST(Scheduler, PeriodicTasksRunAtTheirRates) {
  Fixture f;
  const TaskSpec table[] = {
      {"fast", 200, 100, &TaskBody<0>}, {"mid", 50, 100, &TaskBody<1>}, {"slow", 20, 100, &TaskBody<2>}};
  Scheduler s(table, 3, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 10000000);  // releases at k*period for k*period <= 10 s (t = 10 s included)
  EXPECT_EQ(s.Stats(0).runs, 10000000u / 5000u + 1u);
  EXPECT_EQ(s.Stats(1).runs, 10000000u / 20000u + 1u);
  EXPECT_EQ(s.Stats(2).runs, 10000000u / 50000u + 1u);
  EXPECT_EQ(s.Stats(1).window_runs, 50u);  // runs in the last whole 1 s window
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.Stats(i).misses, 0u);
    EXPECT_EQ(s.Stats(i).overruns, 0u);
  }
}

TEST(Scheduler, RatesMustDivideOneSecond) {
  const TaskSpec good[] = {{"a", 200, 1, &TaskBody<0>}, {"b", 0, 1, &TaskBody<1>}};
  const TaskSpec bad3[] = {{"a", 3, 1, &TaskBody<0>}};  // 333333.3 us
  const TaskSpec bad7[] = {{"a", 7, 1, &TaskBody<0>}};
  EXPECT_TRUE(tn::app::RatesValid(good, 2));
  EXPECT_FALSE(tn::app::RatesValid(bad3, 1));
  EXPECT_FALSE(tn::app::RatesValid(bad7, 1));
  EXPECT_EQ(tn::app::PeriodUs(good[0]), 5000u);
}

TEST(Scheduler, LongJobCountsMissedDeadlinesAndOverrun) {
  // GIVEN a 100 Hz task (deadline = next release) with a 5 ms budget whose 3rd job (release 20 ms) takes 25
  // ms
  Fixture f;
  f.ctx.b[0].long_run_index = 2;
  f.ctx.b[0].long_cost_us = 25000;
  const TaskSpec table[] = {{"t", 100, 5000, &TaskBody<0>}};
  Scheduler s(table, 1, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 100000);
  // THEN: job@20 ms ends at 45 ms > deadline 30 ms (miss 1); release 30 ms never runs (miss 2); release 40 ms
  // starts at 45 ms (latency 5 ms) and meets its 50 ms deadline. Releases 0,10,20,40,50,...,100 run: 10 jobs.
  EXPECT_EQ(s.Stats(0).misses, 2u);
  EXPECT_EQ(s.Stats(0).overruns, 1u);
  EXPECT_EQ(s.Stats(0).runs, 10u);
  EXPECT_EQ(s.Stats(0).worst_latency_us, 5000u);
  EXPECT_EQ(s.Stats(0).worst_counts, 25000u);
  EXPECT_EQ(s.Stats(0).total_counts, 25000u);
  EXPECT_EQ(s.MeanCounts(0), 2500u);
}

TEST(Scheduler, LowerPriorityTaskDelayedPastItsDeadlineCountsAMiss) {
  // A 200 Hz task costing 4 ms and a 200 Hz task costing 2 ms: the second always finishes at 6 ms > 5 ms.
  Fixture f;
  f.ctx.b[0].cost_us = 4000;
  f.ctx.b[1].cost_us = 2000;
  const TaskSpec table[] = {{"hi", 200, 4000, &TaskBody<0>}, {"lo", 200, 2000, &TaskBody<1>}};
  Scheduler s(table, 2, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 50000);
  // Each 5 ms frame needs 6 ms: the first task (higher priority) still meets every deadline, the second
  // misses and falls behind.
  EXPECT_EQ(s.Stats(0).misses, 0u);
  EXPECT_GT(s.Stats(1).misses, 0u);
  EXPECT_LT(s.Stats(1).runs, s.Stats(0).runs);
  EXPECT_EQ(s.Stats(0).overruns, 0u);  // each job is within its own budget
}

TEST(Scheduler, BackgroundSlicesNeverDelayPeriodicTasks) {
  // GIVEN a 200 Hz task costing 1 ms and a background job of 100 slices of 2 ms (budget 2 ms)
  Fixture f;
  f.ctx.b[0].cost_us = 1000;
  f.ctx.b[1].cost_us = 2000;
  f.ctx.b[1].work = 100;
  f.ctx.b[1].background = true;
  const TaskSpec table[] = {{"imu", 200, 1000, &TaskBody<0>}, {"opt", 0, 2000, &TaskBody<1>}};
  Scheduler s(table, 2, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 400000);
  // THEN every 5 ms frame has 4 ms slack = two 2 ms slices, so 100 slices finish in 50 frames (250 ms), and
  // the periodic task always starts exactly at its release.
  EXPECT_EQ(f.ctx.b[1].work, 0u);
  EXPECT_EQ(f.ctx.b[1].calls, 100u);  // slices that did work
  EXPECT_EQ(s.Stats(0).misses, 0u);
  EXPECT_EQ(s.Stats(0).worst_latency_us, 0u);
  EXPECT_EQ(s.Stats(0).runs, 400000u / 5000u + 1u);
}

TEST(Scheduler, BackgroundSliceLongerThanSlackNeverStarts) {
  Fixture f;
  f.ctx.b[0].cost_us = 1000;
  f.ctx.b[1].cost_us = 4500;
  f.ctx.b[1].work = 10;
  f.ctx.b[1].background = true;
  const TaskSpec table[] = {{"imu", 200, 1000, &TaskBody<0>}, {"opt", 0, 4500, &TaskBody<1>}};
  Scheduler s(table, 2, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 100000);
  EXPECT_EQ(s.Stats(1).runs, 0u);  // slack is 4 ms < 4.5 ms budget
  EXPECT_EQ(s.Stats(0).misses, 0u);
  EXPECT_EQ(s.Stats(0).worst_latency_us, 0u);
}

TEST(Scheduler, CpuLoadOverAWindow) {
  // 200 Hz x 1 ms = 20 % of the CPU; 50 Hz x 2 ms = 10 %.
  Fixture f;
  f.ctx.b[0].cost_us = 1000;
  f.ctx.b[1].cost_us = 2000;
  const TaskSpec table[] = {{"a", 200, 1000, &TaskBody<0>}, {"b", 50, 2000, &TaskBody<1>}};
  Scheduler s(table, 2, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 2500000);
  EXPECT_NEAR(static_cast<double>(s.Stats(0).load_permille), 200.0, 2.0);
  EXPECT_NEAR(static_cast<double>(s.Stats(1).load_permille), 100.0, 2.0);
  EXPECT_NEAR(static_cast<double>(s.LoadPermille()), 300.0, 3.0);
  EXPECT_EQ(s.Stats(0).worst_counts, 1000u);
  EXPECT_EQ(s.MeanCounts(1), 2000u);
}

TEST(Scheduler, TableLongerThanMaxIsTruncated) {
  Fixture f;
  TaskSpec table[Scheduler::kMaxTasks + 2];
  for (auto& t : table) t = TaskSpec{"x", 10, 1, &TaskBody<0>};
  Scheduler s(table, Scheduler::kMaxTasks + 2, f.clock, f.counter, &f.ctx);
  EXPECT_EQ(s.TaskCount(), Scheduler::kMaxTasks);
  // A row without a function ends the table.
  const TaskSpec holed[] = {{"a", 10, 1, &TaskBody<0>}, {"b", 10, 1, nullptr}, {"c", 10, 1, &TaskBody<1>}};
  Scheduler h(holed, 3, f.clock, f.counter, &f.ctx);
  EXPECT_EQ(h.TaskCount(), 1u);
}

// A periodic task's cost per run, and one run (0-based index) that takes long_cost_us instead.
void SetCosts(Behaviour& b, std::uint32_t cost_us, std::uint32_t long_run_index = UINT32_MAX,
              std::uint32_t long_cost_us = 0) {
  b.cost_us = cost_us;
  b.long_run_index = long_run_index;
  b.long_cost_us = long_cost_us;
}

}  // namespace

TEST(Scheduler, CycleSumsTheFastestTasksOfOneRelease) {
  // GIVEN the unit's shape: three 200 Hz tasks costing 400, 200 and 900 us, whose 8th (release 35 ms) and
  // 21st (release 100 ms) runs take 1200 us (the second task) and 2000 us (the third) instead, a 50 Hz task
  // of 1500 us and a background job of 500 us slices: neither of the last two is part of the 200 Hz cycle.
  Fixture f;
  SetCosts(f.ctx.b[0], 400);
  SetCosts(f.ctx.b[1], 200, 7, 1200);
  SetCosts(f.ctx.b[2], 900, 20, 2000);
  SetCosts(f.ctx.b[3], 500);
  f.ctx.b[3].work = 40;
  f.ctx.b[3].background = true;
  const TaskSpec table[] = {{"acq", 200, 2000, &TaskBody<0>},
                            {"dec", 200, 2000, &TaskBody<1>},
                            {"mech", 200, 2000, &TaskBody<2>},
                            {"slow", 50, 1500, &TaskBody<0>},  // shares task 0's body: costs 400 us
                            {"bg", 0, 500, &TaskBody<3>}};
  Scheduler s(table, 5, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 1004000);  // the release at 1 s runs to its end; the next (1.005 s) does not start
  // THEN 201 releases (0 .. 1 s), every one a full cycle of 1,500 us except 35 ms (400 + 1200 + 900 = 2,500)
  // and 100 ms (400 + 200 + 2000 = 2,600): the worst cycle is 2,600 us, not the sum of the worst runs
  // (3,600).
  const tn::app::CycleStats& c = s.Cycle();
  EXPECT_EQ(c.rate_hz, 200u);
  EXPECT_EQ(c.tasks, 3u);
  EXPECT_EQ(c.cycles, 201u);
  EXPECT_EQ(c.short_cycles, 0u);
  EXPECT_EQ(c.worst_counts, 2600u);
  EXPECT_EQ(c.total_counts, 201u * 1500u + 1000u + 1100u);
  EXPECT_EQ(s.CycleMeanCounts(), (201u * 1500u + 2100u) / 201u);
  EXPECT_EQ(s.Stats(1).worst_counts + s.Stats(2).worst_counts + s.Stats(0).worst_counts, 3600u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.Stats(i).misses, 0u);
  EXPECT_EQ(f.ctx.b[3].work, 0u);  // the background job ran (its slices are not in the cycle)
}

TEST(Scheduler, CycleWithATaskThatMissedItsReleaseIsShort) {
  // GIVEN two 200 Hz tasks of 1,000 us; the first one's 2nd run (release 5 ms) takes 5,500 us: it ends at
  // 10.5 ms, so the second task's release 5 ms is skipped (it runs next for release 10 ms, after the first).
  Fixture f;
  SetCosts(f.ctx.b[0], 1000, 1, 5500);
  SetCosts(f.ctx.b[1], 1000);
  const TaskSpec table[] = {{"a", 200, 1000, &TaskBody<0>}, {"b", 200, 1000, &TaskBody<1>}};
  Scheduler s(table, 2, f.clock, f.counter, &f.ctx);
  s.Start();
  RunUntil(s, f.ctx.world, 54000);
  // THEN 11 releases: 0 ms (2,000 us), 5 ms (the first task alone: 5,500 us, short), 10 .. 50 ms (2,000 us).
  const tn::app::CycleStats& c = s.Cycle();
  EXPECT_EQ(c.tasks, 2u);
  EXPECT_EQ(c.cycles, 11u);
  EXPECT_EQ(c.short_cycles, 1u);
  EXPECT_EQ(c.worst_counts, 5500u);
  EXPECT_EQ(c.total_counts, 10u * 2000u + 5500u);
  EXPECT_EQ(s.Stats(0).misses, 1u);  // ended at 10.5 ms, after its 10 ms deadline
  EXPECT_EQ(s.Stats(1).misses, 1u);  // release 5 ms skipped
}
