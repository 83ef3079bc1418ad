#pragma once
// The static scheduler: a fixed table of tasks in rate groups, validated at init.
//
// Every task belongs to one rate group and runs every (task period / group period) cycles of it,
// in ascending `order`. A group runs either as its own thread (real time: SCHED_FIFO priority and
// CPU affinity when permitted, absolute deadlines) or, in simulation, all groups run in lockstep
// in the caller's thread on the simulated clock, highest priority first at each base tick.
//
// Per task: runs, min / avg / max run time, overruns (run time above budget) and slips (a cycle
// of the task missed entirely because its group was still busy when the cycle's window closed).
// Per group: cycles, slips, worst cycle time and worst start latency.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <thread>

#include "strider/core/error_text.hpp"

#include "strider/core/time.hpp"
#include "strider/hal/clock.hpp"

namespace strider::app {

using core::TimeNs;

// A plain function pointer plus context: no allocation, no std::function.
struct TaskFn {
  void (*fn)(void* ctx, TimeNs now) = nullptr;
  void* ctx = nullptr;
  void operator()(TimeNs now) const { fn(ctx, now); }
};

template <class T, void (T::*Method)(TimeNs)>
TaskFn bind_task(T& object) {
  return TaskFn{[](void* ctx, TimeNs now) { (static_cast<T*>(ctx)->*Method)(now); }, &object};
}

struct RateGroupSpec {
  const char* name = "";
  TimeNs period = 0;
  int priority = 0;  // SCHED_FIFO priority 1..99 in real time; lockstep order otherwise
  int cpu = -1;      // CPU to pin the group's thread to; -1 = any
};

struct TaskSpec {
  const char* name = "";
  std::uint8_t group = 0;  // index into the group table
  TimeNs period = 0;
  TimeNs budget = 0;
  std::uint8_t order = 0;  // position within the group, ascending
  TaskFn fn{};
};

struct TaskStats {
  std::uint64_t runs = 0;
  std::uint64_t overruns = 0;
  std::uint64_t slips = 0;
  TimeNs min = 0;
  TimeNs max = 0;
  TimeNs total = 0;
  [[nodiscard]] double avg_us() const {
    return runs == 0 ? 0.0 : core::to_us(total) / static_cast<double>(runs);
  }
};

struct GroupStats {
  std::uint64_t cycles = 0;
  std::uint64_t slips = 0;
  std::uint64_t cycle_overruns = 0;  // cycle took longer than the group period
  TimeNs cycle_max = 0;
  TimeNs latency_max = 0;  // cycle start minus its activation time
};

// Observes every task run (for traces in tests and the determinism check).
class TaskObserver {
 public:
  virtual ~TaskObserver() = default;
  virtual void on_run(std::size_t task, TimeNs activation, TimeNs exec_time) = 0;
};

using core::ErrorText;  // strider/core/error_text.hpp

struct RealtimeOptions {
  bool lock_memory = true;
  bool sched_fifo = true;
};

class Scheduler {
 public:
  static constexpr std::size_t kMaxGroups = 8;
  static constexpr std::size_t kMaxTasks = 64;

  Scheduler() = default;
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // Validates the table; on failure returns false and explains in `error`.
  [[nodiscard]] bool configure(TimeNs base_tick, std::span<const RateGroupSpec> groups,
                               std::span<const TaskSpec> tasks, ErrorText& error);

  void set_observer(TaskObserver* observer) { observer_ = observer; }

  // Lockstep: runs `ticks` base ticks on `clock`, continuing where the last call stopped.
  // Run times are measured on `exec_clock` (the host clock in a simulated mission; the
  // simulated clock itself in tests that need deterministic run times).
  void run_lockstep(hal::Clock& clock, const hal::Clock& exec_clock, std::uint64_t ticks);

  // Real time: creates one thread per group (priority, affinity, locked memory applied); they
  // wait until release(), the start barrier, after which all groups start on the same instant.
  [[nodiscard]] bool start_realtime(hal::Clock& clock, const RealtimeOptions& options,
                                    ErrorText& error);
  void release(const hal::Clock& clock);
  void stop();
  [[nodiscard]] bool running() const { return running_.load(std::memory_order_acquire); }

  [[nodiscard]] std::size_t task_count() const { return task_count_; }
  [[nodiscard]] std::size_t group_count() const { return group_count_; }
  [[nodiscard]] const TaskSpec& task(std::size_t i) const { return tasks_[i]; }
  [[nodiscard]] const RateGroupSpec& group(std::size_t i) const { return groups_[i]; }
  [[nodiscard]] TaskStats task_stats(std::size_t i) const;
  [[nodiscard]] GroupStats group_stats(std::size_t i) const;
  [[nodiscard]] TimeNs base_tick() const { return base_tick_; }
  // A group's live slip counter, for tasks that react to their own group slipping.
  [[nodiscard]] const std::atomic<std::uint64_t>& group_slips(std::size_t g) const {
    return group_stats_[g].slips;
  }

  // Writes the statistics table to a file descriptor without allocating (SIGUSR1 handler path).
  void print_stats(int fd) const;

 private:
  struct AtomicTaskStats {
    std::atomic<std::uint64_t> runs{0}, overruns{0}, slips{0};
    std::atomic<TimeNs> min{0}, max{0}, total{0};
  };
  struct AtomicGroupStats {
    std::atomic<std::uint64_t> cycles{0}, slips{0}, cycle_overruns{0};
    std::atomic<TimeNs> cycle_max{0}, latency_max{0};
  };
  static constexpr int kSlipEventsLogged = 5;
  struct GroupState {
    std::array<std::uint8_t, kMaxTasks> members{};  // task indices in run order
    std::size_t member_count = 0;
    std::int64_t next_cycle = 0;
    int slip_events = 0;  // logged so far
  };

  void run_cycle(std::size_t g, std::int64_t cycle, TimeNs activation, hal::Clock& clock,
                 const hal::Clock& exec_clock);
  void group_thread(std::size_t g, hal::Clock& clock, const RealtimeOptions& options);

  TimeNs base_tick_ = 0;
  std::array<RateGroupSpec, kMaxGroups> groups_{};
  std::array<TaskSpec, kMaxTasks> tasks_{};
  std::array<GroupState, kMaxGroups> state_{};
  std::array<AtomicTaskStats, kMaxTasks> task_stats_{};
  std::array<AtomicGroupStats, kMaxGroups> group_stats_{};
  std::array<std::uint8_t, kMaxGroups> priority_order_{};
  std::size_t group_count_ = 0;
  std::size_t task_count_ = 0;
  TimeNs start_ = 0;
  bool started_ = false;
  std::uint64_t tick_ = 0;
  TaskObserver* observer_ = nullptr;
  std::array<std::thread, kMaxGroups> threads_{};
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> go_{false};
};

}  // namespace strider::app
