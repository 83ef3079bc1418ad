#include "strider/app/scheduler.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "strider/core/log.hpp"

namespace strider::app {

Scheduler::~Scheduler() {
  stop();
}

namespace {

// Every entry named, no name twice.
template <class Spec>
bool names_valid(std::span<const Spec> specs, const char* kind, ErrorText& error) {
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const char* name = specs[i].name;
    if (name == nullptr || name[0] == '\0') {
      error.set("task table: %s %zu has no name", kind, i);
      return false;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (std::strcmp(specs[j].name, name) == 0) {
        error.set("task table: %s name '%s' used twice", kind, name);
        return false;
      }
    }
  }
  return true;
}

}  // namespace

bool Scheduler::configure(TimeNs base_tick, std::span<const RateGroupSpec> groups,
                          std::span<const TaskSpec> tasks, ErrorText& error) {
  if (started_ || running()) {
    error.set("task table: cannot reconfigure a scheduler that has run");
    return false;
  }
  if (base_tick <= 0) {
    error.set("task table: base tick must be positive, got %lld ns",
              static_cast<long long>(base_tick));
    return false;
  }
  if (groups.empty() || groups.size() > kMaxGroups) {
    error.set("task table: %zu rate groups, expected 1..%zu", groups.size(), kMaxGroups);
    return false;
  }
  if (tasks.empty() || tasks.size() > kMaxTasks) {
    error.set("task table: %zu tasks, expected 1..%zu", tasks.size(), kMaxTasks);
    return false;
  }
  if (!names_valid(groups, "rate group", error) || !names_valid(tasks, "task", error)) {
    return false;
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const RateGroupSpec& rg = groups[g];
    if (rg.period <= 0 || rg.period % base_tick != 0) {
      error.set(
          "task table: rate group '%s' period %lld us is not a positive multiple of the "
          "base tick %lld us",
          rg.name, static_cast<long long>(rg.period / 1000),
          static_cast<long long>(base_tick / 1000));
      return false;
    }
    if (rg.priority < 1 || rg.priority > 99) {
      error.set("task table: rate group '%s' priority %d, expected 1..99", rg.name, rg.priority);
      return false;
    }
    if (rg.cpu < -1) {
      error.set("task table: rate group '%s' cpu %d, expected -1 (any) or a CPU index", rg.name,
                rg.cpu);
      return false;
    }
  }
  std::array<TimeNs, kMaxGroups> budget_sum{};
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const TaskSpec& ts = tasks[t];
    if (ts.fn.fn == nullptr) {
      error.set("task table: task '%s' has no function", ts.name);
      return false;
    }
    if (ts.group >= groups.size()) {
      error.set("task table: task '%s' names rate group %u, only %zu exist", ts.name,
                static_cast<unsigned>(ts.group), groups.size());
      return false;
    }
    const RateGroupSpec& rg = groups[ts.group];
    if (ts.period <= 0 || ts.period % base_tick != 0 || ts.period % rg.period != 0) {
      error.set(
          "task table: task '%s' period %lld us is not a positive multiple of its group "
          "'%s' period %lld us (base tick %lld us)",
          ts.name, static_cast<long long>(ts.period / 1000), rg.name,
          static_cast<long long>(rg.period / 1000), static_cast<long long>(base_tick / 1000));
      return false;
    }
    if (ts.budget <= 0 || ts.budget > ts.period) {
      error.set("task table: task '%s' budget %lld us, expected 1..%lld us (its period)", ts.name,
                static_cast<long long>(ts.budget / 1000), static_cast<long long>(ts.period / 1000));
      return false;
    }
    for (std::size_t u = 0; u < t; ++u) {
      if (tasks[u].group == ts.group && tasks[u].order == ts.order) {
        error.set("task table: tasks '%s' and '%s' share order %u in group '%s'", tasks[u].name,
                  ts.name, static_cast<unsigned>(ts.order), rg.name);
        return false;
      }
    }
    budget_sum[ts.group] += ts.budget;
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    // Worst case every member is due in the same cycle; it must still fit the period.
    if (budget_sum[g] > groups[g].period) {
      error.set(
          "task table: budgets of rate group '%s' add up to %lld us, more than its period "
          "%lld us",
          groups[g].name, static_cast<long long>(budget_sum[g] / 1000),
          static_cast<long long>(groups[g].period / 1000));
      return false;
    }
  }

  base_tick_ = base_tick;
  group_count_ = groups.size();
  task_count_ = tasks.size();
  std::copy(groups.begin(), groups.end(), groups_.begin());
  std::copy(tasks.begin(), tasks.end(), tasks_.begin());
  for (std::size_t g = 0; g < group_count_; ++g) {
    GroupState& st = state_[g];
    st = GroupState{};
    for (std::size_t t = 0; t < task_count_; ++t) {
      if (tasks_[t].group == g) st.members[st.member_count++] = static_cast<std::uint8_t>(t);
    }
    std::sort(st.members.begin(), st.members.begin() + static_cast<std::ptrdiff_t>(st.member_count),
              [this](std::uint8_t a, std::uint8_t b) { return tasks_[a].order < tasks_[b].order; });
    priority_order_[g] = static_cast<std::uint8_t>(g);
  }
  std::stable_sort(
      priority_order_.begin(), priority_order_.begin() + static_cast<std::ptrdiff_t>(group_count_),
      [this](std::uint8_t a, std::uint8_t b) { return groups_[a].priority > groups_[b].priority; });
  return true;
}

namespace {
void atomic_max(std::atomic<TimeNs>& a, TimeNs v) {
  TimeNs cur = a.load(std::memory_order_relaxed);
  while (v > cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}
}  // namespace

void Scheduler::run_cycle(std::size_t g, std::int64_t cycle, TimeNs activation, hal::Clock& clock,
                          const hal::Clock& exec_clock) {
  GroupState& st = state_[g];
  AtomicGroupStats& gs = group_stats_[g];
  const TimeNs group_period = groups_[g].period;
  const TimeNs started_at = clock.now();
  atomic_max(gs.latency_max, started_at - activation);
  const TimeNs cycle_begin = exec_clock.now();

  for (std::size_t m = 0; m < st.member_count; ++m) {
    const std::size_t t = st.members[m];
    const TaskSpec& spec = tasks_[t];
    if (cycle % (spec.period / group_period) != 0) continue;
    const TimeNs t0 = exec_clock.now();
    spec.fn(clock.now());
    const TimeNs dt = exec_clock.now() - t0;
    AtomicTaskStats& s = task_stats_[t];
    const std::uint64_t runs = s.runs.fetch_add(1, std::memory_order_relaxed);
    s.total.fetch_add(dt, std::memory_order_relaxed);
    if (runs == 0 || dt < s.min.load(std::memory_order_relaxed)) {
      s.min.store(dt, std::memory_order_relaxed);
    }
    atomic_max(s.max, dt);
    if (dt > spec.budget) s.overruns.fetch_add(1, std::memory_order_relaxed);
    if (observer_ != nullptr) observer_->on_run(t, activation, dt);
  }
  const TimeNs cycle_time = exec_clock.now() - cycle_begin;
  atomic_max(gs.cycle_max, cycle_time);
  if (cycle_time > group_period) gs.cycle_overruns.fetch_add(1, std::memory_order_relaxed);
  gs.cycles.fetch_add(1, std::memory_order_relaxed);

  // Cycles whose whole window [a, a + period) has passed are missed: count a slip for the
  // group and for each task that would have run in them, then resume at the current window.
  const TimeNs now = clock.now();
  std::int64_t next = cycle + 1;
  const std::int64_t current_window = (now - start_) / group_period;
  if (current_window > next) {
    const std::int64_t missed = current_window - next;
    gs.slips.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
    // A slip event is logged (allocation-free), throttled per group; the counters keep counting.
    if (st.slip_events < kSlipEventsLogged) {
      ++st.slip_events;
      core::log(
          core::LogLevel::kWarn,
          "rate group '%s' slipped %lld cycle(s): cycle %lld took %.0f us of a %.0f us "
          "period%s",
          groups_[g].name, static_cast<long long>(missed), static_cast<long long>(cycle),
          core::to_us(cycle_time), core::to_us(group_period),
          st.slip_events == kSlipEventsLogged ? "; further slips are counted, not logged" : "");
    }
    for (std::size_t m = 0; m < st.member_count; ++m) {
      const std::size_t t = st.members[m];
      const std::int64_t div = tasks_[t].period / group_period;
      // Multiples of div in [next, current_window).
      const std::int64_t first = (next + div - 1) / div;
      const std::int64_t last = (current_window - 1) / div;
      if (last >= first) {
        task_stats_[t].slips.fetch_add(static_cast<std::uint64_t>(last - first + 1),
                                       std::memory_order_relaxed);
      }
    }
    next = current_window;
  }
  st.next_cycle = next;
}

void Scheduler::run_lockstep(hal::Clock& clock, const hal::Clock& exec_clock, std::uint64_t ticks) {
  if (!started_) {
    start_ = clock.now();
    started_ = true;
  }
  for (std::uint64_t i = 0; i < ticks; ++i, ++tick_) {
    const TimeNs tick_time = start_ + static_cast<TimeNs>(tick_) * base_tick_;
    clock.sleep_until(tick_time);
    for (std::size_t p = 0; p < group_count_; ++p) {
      const std::size_t g = priority_order_[p];
      const TimeNs activation = start_ + state_[g].next_cycle * groups_[g].period;
      if (activation > tick_time) continue;
      run_cycle(g, state_[g].next_cycle, activation, clock, exec_clock);
    }
  }
}

void Scheduler::group_thread(std::size_t g, hal::Clock& clock, const RealtimeOptions& options) {
  const RateGroupSpec& rg = groups_[g];
  char ebuf[64];
  if (options.sched_fifo) {
    sched_param sp{};
    sp.sched_priority = rg.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0) {
      core::log(core::LogLevel::kWarn,
                "rate group '%s': SCHED_FIFO priority %d refused (%s); running with normal "
                "scheduling, deadlines may slip",
                rg.name, rg.priority, core::errno_text(rc, ebuf, sizeof ebuf));
    }
  }
  if (rg.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(rg.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc != 0) {
      core::log(core::LogLevel::kWarn, "rate group '%s': cannot pin to CPU %d (%s); unpinned",
                rg.name, rg.cpu, core::errno_text(rc, ebuf, sizeof ebuf));
    }
  }
  // Block (futex, no spinning: a SCHED_FIFO spinner could starve the releasing thread).
  go_.wait(false, std::memory_order_acquire);
  GroupState& st = state_[g];
  while (!stop_.load(std::memory_order_acquire)) {
    const TimeNs activation = start_ + st.next_cycle * rg.period;
    clock.sleep_until(activation);
    if (stop_.load(std::memory_order_acquire)) break;
    run_cycle(g, st.next_cycle, activation, clock, clock);
  }
}

bool Scheduler::start_realtime(hal::Clock& clock, const RealtimeOptions& options,
                               ErrorText& error) {
  if (group_count_ == 0) {
    error.set("scheduler: start before a valid task table was configured");
    return false;
  }
  if (started_ || running()) {
    error.set("scheduler: already started");
    return false;
  }
  char ebuf[64];
  if (options.lock_memory && ::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    core::log(core::LogLevel::kWarn,
              "mlockall failed (%s): memory may be paged out; run as root or raise "
              "RLIMIT_MEMLOCK (ulimit -l)",
              core::errno_text(errno, ebuf, sizeof ebuf));
  }
  stop_.store(false);
  go_.store(false);
  for (std::size_t g = 0; g < group_count_; ++g) {
    threads_[g] = std::thread([this, g, &clock, options] { group_thread(g, clock, options); });
  }
  started_ = true;
  running_.store(true, std::memory_order_release);
  return true;
}

void Scheduler::release(const hal::Clock& clock) {
  // The first activation is one base tick from now, the same instant for every group.
  start_ = clock.now() + base_tick_;
  go_.store(true, std::memory_order_release);
  go_.notify_all();
}

void Scheduler::stop() {
  stop_.store(true, std::memory_order_release);
  go_.store(true, std::memory_order_release);  // threads still waiting for release exit
  go_.notify_all();
  for (std::size_t g = 0; g < kMaxGroups; ++g) {
    if (threads_[g].joinable()) threads_[g].join();
  }
  running_.store(false, std::memory_order_release);
}

TaskStats Scheduler::task_stats(std::size_t i) const {
  const AtomicTaskStats& s = task_stats_[i];
  TaskStats out;
  out.runs = s.runs.load(std::memory_order_relaxed);
  out.overruns = s.overruns.load(std::memory_order_relaxed);
  out.slips = s.slips.load(std::memory_order_relaxed);
  out.min = s.min.load(std::memory_order_relaxed);
  out.max = s.max.load(std::memory_order_relaxed);
  out.total = s.total.load(std::memory_order_relaxed);
  return out;
}

GroupStats Scheduler::group_stats(std::size_t i) const {
  const AtomicGroupStats& s = group_stats_[i];
  GroupStats out;
  out.cycles = s.cycles.load(std::memory_order_relaxed);
  out.slips = s.slips.load(std::memory_order_relaxed);
  out.cycle_overruns = s.cycle_overruns.load(std::memory_order_relaxed);
  out.cycle_max = s.cycle_max.load(std::memory_order_relaxed);
  out.latency_max = s.latency_max.load(std::memory_order_relaxed);
  return out;
}

void Scheduler::print_stats(int fd) const {
  char line[256];
  auto emit = [&](int n) {
    if (n > 0) {
      ssize_t w =
          ::write(fd, line, std::min<std::size_t>(static_cast<std::size_t>(n), sizeof line - 1));
      (void)w;
    }
  };
  emit(std::snprintf(line, sizeof line, "%-20s %-12s %8s %10s %9s %9s %9s %8s %6s\n", "task",
                     "group", "rate_hz", "runs", "min_us", "avg_us", "max_us", "overruns",
                     "slips"));
  for (std::size_t t = 0; t < task_count_; ++t) {
    const TaskStats s = task_stats(t);
    emit(std::snprintf(
        line, sizeof line, "%-20s %-12s %8.1f %10llu %9.1f %9.1f %9.1f %8llu %6llu\n",
        tasks_[t].name, groups_[tasks_[t].group].name, 1e9 / static_cast<double>(tasks_[t].period),
        static_cast<unsigned long long>(s.runs), core::to_us(s.min), s.avg_us(), core::to_us(s.max),
        static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.slips)));
  }
  for (std::size_t g = 0; g < group_count_; ++g) {
    const GroupStats s = group_stats(g);
    emit(std::snprintf(line, sizeof line,
                       "group %-12s cycles %llu slips %llu cycle_max_us %.1f latency_max_us %.1f\n",
                       groups_[g].name, static_cast<unsigned long long>(s.cycles),
                       static_cast<unsigned long long>(s.slips), core::to_us(s.cycle_max),
                       core::to_us(s.latency_max)));
  }
}

}  // namespace strider::app
