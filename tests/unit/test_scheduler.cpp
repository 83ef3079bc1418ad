#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "strider/app/scheduler.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider::app {
namespace {

using core::from_ms;
using core::from_us;

struct Counter {
  int runs = 0;
  void run(TimeNs) { ++runs; }
};

TaskFn noop() {
  return TaskFn{[](void*, TimeNs) {}, nullptr};
}

struct TableCase {
  const char* what;
  TimeNs base_tick;
  std::vector<RateGroupSpec> groups;
  std::vector<TaskSpec> tasks;
  const char* expect;
};

std::vector<RateGroupSpec> two_groups() {
  return {{"fast", from_ms(5), 80, -1}, {"slow", from_ms(20), 40, -1}};
}

void PrintTo(const TableCase& c, std::ostream* os) {
  *os << c.what;
}

class TableValidation : public ::testing::TestWithParam<TableCase> {};

TEST_P(TableValidation, RefusedWithItsOwnMessage) {
  const TableCase& c = GetParam();
  Scheduler s;
  ErrorText err;
  EXPECT_FALSE(s.configure(c.base_tick, c.groups, c.tasks, err)) << c.what;
  EXPECT_NE(std::string(err.text).find(c.expect), std::string::npos)
      << c.what << ": got '" << err.text << "'";
}

INSTANTIATE_TEST_SUITE_P(
    Rules, TableValidation,
    ::testing::Values(
        TableCase{"zero base tick",
                  0,
                  two_groups(),
                  {{"a", 0, from_ms(5), from_us(100), 0, noop()}},
                  "base tick must be positive"},
        TableCase{"group period not a multiple",
                  from_ms(2),
                  two_groups(),
                  {{"a", 1, from_ms(20), from_us(100), 0, noop()}},
                  "rate group 'fast' period 5000 us is not a positive multiple of the base tick"},
        TableCase{"task period not a multiple of its group",
                  from_ms(5),
                  two_groups(),
                  {{"a", 1, from_ms(30), from_us(100), 0, noop()}},
                  "task 'a' period 30000 us is not a positive multiple of its group 'slow'"},
        TableCase{"budget above period",
                  from_ms(5),
                  two_groups(),
                  {{"a", 0, from_ms(5), from_ms(6), 0, noop()}},
                  "task 'a' budget 6000 us"},
        TableCase{"budgets overflow the group",
                  from_ms(5),
                  two_groups(),
                  {{"a", 0, from_ms(5), from_ms(3), 0, noop()},
                   {"b", 0, from_ms(10), from_ms(3), 1, noop()}},
                  "budgets of rate group 'fast' add up to 6000 us"},
        TableCase{"unknown group",
                  from_ms(5),
                  two_groups(),
                  {{"a", 5, from_ms(5), from_us(100), 0, noop()}},
                  "task 'a' names rate group 5"},
        TableCase{"duplicate task",
                  from_ms(5),
                  two_groups(),
                  {{"a", 0, from_ms(5), from_us(100), 0, noop()},
                   {"a", 1, from_ms(20), from_us(100), 0, noop()}},
                  "task name 'a' used twice"},
        TableCase{"duplicate order",
                  from_ms(5),
                  two_groups(),
                  {{"a", 0, from_ms(5), from_us(100), 0, noop()},
                   {"b", 0, from_ms(5), from_us(100), 0, noop()}},
                  "share order 0"},
        TableCase{"missing function",
                  from_ms(5),
                  two_groups(),
                  {{"a", 0, from_ms(5), from_us(100), 0, TaskFn{}}},
                  "has no function"},
        TableCase{"bad priority",
                  from_ms(5),
                  {{"fast", from_ms(5), 120, -1}},
                  {{"a", 0, from_ms(5), from_us(100), 0, noop()}},
                  "priority 120"},
        TableCase{"duplicate group",
                  from_ms(5),
                  {{"g", from_ms(5), 10, -1}, {"g", from_ms(10), 20, -1}},
                  {{"a", 0, from_ms(5), from_us(100), 0, noop()}},
                  "rate group name 'g' used twice"},
        TableCase{"no tasks", from_ms(5), two_groups(), {}, "0 tasks"}));

TEST(Scheduler, ValidTableIsAccepted) {
  Scheduler s;
  ErrorText err;
  const auto groups = two_groups();
  const std::vector<TaskSpec> tasks{{"a", 0, from_ms(5), from_ms(2), 0, noop()},
                                    {"b", 0, from_ms(10), from_ms(3), 1, noop()},
                                    {"c", 1, from_ms(40), from_ms(20), 0, noop()}};
  EXPECT_TRUE(s.configure(from_ms(5), groups, tasks, err)) << err.text;
  EXPECT_EQ(s.task_count(), 3U);
}

// Records (task, activation) pairs.
struct Trace : TaskObserver {
  std::vector<std::pair<std::size_t, TimeNs>> runs;
  void on_run(std::size_t task, TimeNs activation, TimeNs) override {
    runs.emplace_back(task, activation);
  }
};

TEST(Scheduler, LockstepRunsGroupsByPriorityAndTasksByOrderAtTheirRates) {
  hal::sim::SimClock clock;
  Counter fast_a, fast_b, slow;
  const auto groups = two_groups();
  // Listed out of order on purpose: order decides, not position in the table.
  const std::vector<TaskSpec> tasks{
      {"slow", 1, from_ms(20), from_ms(1), 0, bind_task<Counter, &Counter::run>(slow)},
      {"fast_b", 0, from_ms(10), from_ms(1), 1, bind_task<Counter, &Counter::run>(fast_b)},
      {"fast_a", 0, from_ms(5), from_ms(1), 0, bind_task<Counter, &Counter::run>(fast_a)}};
  Scheduler s;
  ErrorText err;
  ASSERT_TRUE(s.configure(from_ms(5), groups, tasks, err)) << err.text;
  Trace trace;
  s.set_observer(&trace);
  s.run_lockstep(clock, clock, 8);  // 40 ms
  EXPECT_EQ(fast_a.runs, 8);
  EXPECT_EQ(fast_b.runs, 4);
  EXPECT_EQ(slow.runs, 2);
  ASSERT_GE(trace.runs.size(), 3U);
  // Tick 0: fast group first (higher priority), fast_a before fast_b, then slow.
  EXPECT_EQ(trace.runs[0].first, 2U);
  EXPECT_EQ(trace.runs[1].first, 1U);
  EXPECT_EQ(trace.runs[2].first, 0U);
  EXPECT_EQ(clock.now(), from_ms(35));
  EXPECT_EQ(s.task_stats(0).overruns + s.task_stats(1).overruns + s.task_stats(2).overruns, 0U);
  EXPECT_EQ(s.task_stats(2).slips, 0U);
}

// A task that "runs" for a given simulated time by advancing the simulated clock.
struct Sleeper {
  hal::sim::SimClock* clock;
  TimeNs long_run;
  int long_at;  // run index that takes long
  int runs = 0;
  void run(TimeNs) {
    if (runs++ == long_at) clock->advance(long_run);
  }
};

TEST(Scheduler, LongTaskCountsOverrunAndExactSlipsInLockstep) {
  hal::sim::SimClock clock;
  Sleeper sleeper{&clock, from_ms(35), 2};  // third run, at t = 20 ms, lasts 35 ms
  Counter other;
  const std::vector<RateGroupSpec> groups{{"g", from_ms(10), 50, -1}};
  const std::vector<TaskSpec> tasks{
      {"sleeper", 0, from_ms(10), from_ms(2), 0, bind_task<Sleeper, &Sleeper::run>(sleeper)},
      {"other", 0, from_ms(20), from_ms(2), 1, bind_task<Counter, &Counter::run>(other)}};
  Scheduler s;
  ErrorText err;
  ASSERT_TRUE(s.configure(from_ms(10), groups, tasks, err)) << err.text;
  s.run_lockstep(clock, clock, 10);  // ticks at 0..90 ms
  const TaskStats st = s.task_stats(0);
  EXPECT_EQ(st.overruns, 1U);
  EXPECT_EQ(st.max, from_ms(35));
  // The cycle at 20 ms ends at 55 ms: cycles 30 and 40 ms are missed entirely, 50 ms runs late.
  EXPECT_EQ(st.slips, 2U);
  EXPECT_EQ(s.group_stats(0).slips, 2U);
  EXPECT_EQ(s.task_stats(1).slips, 1U);  // "other" (every 20 ms) lost its 40 ms run
  EXPECT_EQ(s.group_stats(0).cycle_overruns, 1U);
  EXPECT_EQ(s.group_stats(0).latency_max, from_ms(5));
  EXPECT_EQ(st.runs, 8U);
}

// Random work on the simulated clock, driven by a seeded generator.
struct RandomWork {
  hal::sim::SimClock* clock;
  core::Rng rng;
  std::uint64_t checksum = 0;
  void run(TimeNs now) {
    const std::uint64_t r = rng.next();
    checksum = checksum * 31 + r + static_cast<std::uint64_t>(now);
    if (r % 13 == 0) clock->advance(from_us(static_cast<std::int64_t>(r % 30000)));
  }
};

std::vector<std::pair<std::size_t, TimeNs>> run_random_schedule(std::uint64_t seed,
                                                                std::uint64_t& checksum) {
  hal::sim::SimClock clock;
  RandomWork a{&clock, core::Rng(seed)}, b{&clock, core::Rng(seed + 1)};
  const std::vector<RateGroupSpec> groups{{"g1", from_ms(5), 60, -1}, {"g2", from_ms(15), 30, -1}};
  const std::vector<TaskSpec> tasks{
      {"a", 0, from_ms(5), from_ms(4), 0, bind_task<RandomWork, &RandomWork::run>(a)},
      {"b", 1, from_ms(15), from_ms(10), 0, bind_task<RandomWork, &RandomWork::run>(b)}};
  Scheduler s;
  ErrorText err;
  EXPECT_TRUE(s.configure(from_ms(5), groups, tasks, err));
  Trace trace;
  s.set_observer(&trace);
  s.run_lockstep(clock, clock, 2000);
  checksum = a.checksum ^ b.checksum;
  return trace.runs;
}

TEST(Scheduler, LockstepIsDeterministicForASeed) {
  std::uint64_t c1 = 0, c2 = 0, c3 = 0;
  const auto t1 = run_random_schedule(42, c1);
  const auto t2 = run_random_schedule(42, c2);
  const auto t3 = run_random_schedule(43, c3);
  ASSERT_GT(t1.size(), 1000U);
  EXPECT_EQ(t1, t2);
  EXPECT_EQ(c1, c2);
  EXPECT_NE(t1, t3);  // the trace really depends on the work (the check can fail)
}

// Real time on the host clock: a task that busy-waits far past its budget and period.
struct BusyWait {
  const hal::Clock* clock;
  int every;
  TimeNs duration;
  int runs = 0;
  int long_runs = 0;
  void run(TimeNs) {
    if (runs++ % every == every - 1) {
      ++long_runs;
      const TimeNs until = clock->now() + duration;
      while (clock->now() < until) {
      }
    }
  }
};

TEST(Scheduler, RealtimeDetectsOverrunsAndSlips) {
  hal::linux_backend::LinuxClock clock;
  BusyWait busy{&clock, 10, from_ms(9)};
  Counter slow;
  const std::vector<RateGroupSpec> groups{{"fast", from_ms(2), 10, -1},
                                          {"slow", from_ms(10), 5, -1}};
  const std::vector<TaskSpec> tasks{
      {"busy", 0, from_ms(2), from_ms(1), 0, bind_task<BusyWait, &BusyWait::run>(busy)},
      {"slow", 1, from_ms(10), from_ms(5), 0, bind_task<Counter, &Counter::run>(slow)}};
  Scheduler s;
  ErrorText err;
  ASSERT_TRUE(s.configure(from_ms(2), groups, tasks, err)) << err.text;
  RealtimeOptions opt;
  opt.lock_memory = false;  // the test does not need locked pages
  ASSERT_TRUE(s.start_realtime(clock, opt, err)) << err.text;
  s.release(clock);
  clock.sleep_until(clock.now() + from_ms(300));
  s.stop();
  const TaskStats st = s.task_stats(0);
  ASSERT_GE(busy.long_runs, 3);
  // Every 9 ms run overruns its 1 ms budget and misses at least three 2 ms windows.
  EXPECT_GE(st.overruns, static_cast<std::uint64_t>(busy.long_runs));
  EXPECT_GE(st.slips, 3U * static_cast<std::uint64_t>(busy.long_runs));
  EXPECT_GE(st.max, from_ms(9));
  EXPECT_GT(slow.runs, 10);
  EXPECT_EQ(s.task_stats(1).runs, static_cast<std::uint64_t>(slow.runs));
}

TEST(Scheduler, PrintStatsWritesEveryTask) {
  hal::sim::SimClock clock;
  Counter c;
  const std::vector<RateGroupSpec> groups{{"g", from_ms(10), 50, -1}};
  const std::vector<TaskSpec> tasks{
      {"counter_task", 0, from_ms(10), from_ms(2), 0, bind_task<Counter, &Counter::run>(c)}};
  Scheduler s;
  ErrorText err;
  ASSERT_TRUE(s.configure(from_ms(10), groups, tasks, err));
  s.run_lockstep(clock, clock, 3);
  char path[] = "/tmp/strider_stats_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  s.print_stats(fd);
  ::lseek(fd, 0, SEEK_SET);
  char buf[4096] = {0};
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  ::unlink(path);
  ASSERT_GT(n, 0);
  const std::string text(buf);
  EXPECT_NE(text.find("counter_task"), std::string::npos);
  EXPECT_NE(text.find("overruns"), std::string::npos);
  EXPECT_NE(text.find("cycles 3"), std::string::npos);
}

}  // namespace
}  // namespace strider::app
