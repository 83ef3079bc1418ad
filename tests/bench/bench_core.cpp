// Core runtime costs: the fixed containers and the scheduler's per-tick overhead.
#include <benchmark/benchmark.h>

#include "strider/app/scheduler.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/ring_buffer.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider {
namespace {

void BM_RingBufferPushOverwrite(benchmark::State& state) {
  core::Arena arena("bench");
  core::RingBuffer<std::uint64_t> r;
  if (!r.init(arena, 1 << 16)) state.SkipWithError("init");
  std::uint64_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(r.push_overwrite(i++));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingBufferPushOverwrite);

void BM_SpscPushPop(benchmark::State& state) {
  core::Arena arena("bench");
  core::SpscRing<std::uint64_t> q;
  if (!q.init(arena, 1024)) state.SkipWithError("init");
  std::uint64_t v = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.try_push(v));
    benchmark::DoNotOptimize(q.try_pop(v));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SpscPushPop);

struct Nop {
  std::uint64_t n = 0;
  void run(core::TimeNs) { benchmark::DoNotOptimize(++n); }
};

// Scheduler overhead per base tick with a table shaped like Strider's (4 groups, 8 tasks).
void BM_SchedulerLockstepTick(benchmark::State& state) {
  using core::from_ms;
  using core::from_us;
  hal::sim::SimClock clock;
  Nop nops[8];
  const app::RateGroupSpec groups[] = {{"fast", from_ms(5), 80, -1},
                                       {"control", from_ms(20), 70, -1},
                                       {"perception", from_ms(25), 60, -1},
                                       {"slow", from_ms(100), 40, -1}};
  const std::uint8_t group_of[8] = {0, 0, 1, 1, 2, 2, 2, 3};
  const core::TimeNs period_of[8] = {from_ms(5),  from_ms(5),  from_ms(20),  from_ms(20),
                                     from_ms(25), from_ms(25), from_ms(100), from_ms(100)};
  const char* names[8] = {"a", "b", "c", "d", "e", "f", "g", "h"};
  app::TaskSpec tasks[8];
  for (int i = 0; i < 8; ++i) {
    tasks[i] = {names[i],
                group_of[i],
                period_of[i],
                from_us(100),
                static_cast<std::uint8_t>(i),
                app::bind_task<Nop, &Nop::run>(nops[i])};
  }
  app::Scheduler s;
  app::ErrorText err;
  if (!s.configure(from_ms(5), groups, tasks, err)) state.SkipWithError(err.text);
  for (auto _ : state) s.run_lockstep(clock, clock, 1);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SchedulerLockstepTick);

}  // namespace
}  // namespace strider

BENCHMARK_MAIN();
