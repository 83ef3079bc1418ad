// The default mission (config/missions/office.yaml, the office world, every sensor, lockstep)
// run to its end as `scripts/run-sim` runs it, and what it cost on this machine's host clock:
//   * the real-time factor (simulated over wall seconds);
//   * the robot's CPU per simulated second (its tasks, less the simulator's rendering inside
//     their driver reads), the simulator's apart (sensor models and the plant), per task;
//   * task and group-cycle overruns, and the costliest task of the robot's own.
//   build/host/tests/bench/strider_bench_mission [--mission FILE] [--seed N]
// The last line is machine-readable:
//   mission rtf=.. robot_ms_per_s=.. sim_ms_per_s=.. overruns=.. worst_task=NAME:MS
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"

int main(int argc, char** argv) {
  using namespace strider;
  std::string file = std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml";
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--mission") == 0 && i + 1 < argc) {
      file = argv[++i];
    } else if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: strider_bench_mission [--mission FILE] [--seed N]\n");
      return 2;
    }
  }
  app::MissionConfig mission = app::load_mission(file, std::string());
  const double duration = mission.duration_s;
  app::Runtime runtime(std::move(mission));
  app::ErrorText err;
  if (!runtime.init(seed, app::RunMode::kLockstep, err)) {
    std::fprintf(stderr, "strider_bench_mission: %s\n", err.text);
    return 2;
  }
  app::RunOptions options;
  options.duration_s = duration;
  options.seed = seed;
  options.progress = false;
  const app::RunSummary summary = runtime.run(options);
  const app::Runtime::Cost c = runtime.cost(summary.sim_time_s);
  const app::Scheduler& s = runtime.scheduler();
  std::printf("%s, seed %llu: %.1f simulated s in %.1f wall s\n", file.c_str(),
              static_cast<unsigned long long>(seed), summary.sim_time_s, summary.wall_time_s);
  std::printf("%-16s %10s %10s %10s %10s %9s\n", "task", "ms/s", "own ms/s", "avg us", "max us",
              "overruns");
  const double per_s = summary.sim_time_s > 0.0 ? 1.0 / summary.sim_time_s : 0.0;
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    const app::TaskStats ts = s.task_stats(t);
    const double ms = static_cast<double>(ts.total) * 1e-6 * per_s;
    const double own =
        (static_cast<double>(ts.total) - runtime.task_rendering_ns(t)) * 1e-6 * per_s;
    std::printf("%-16s %10.2f %10.2f %10.1f %10.1f %9llu\n", s.task(t).name, ms, own, ts.avg_us(),
                core::to_us(ts.max), static_cast<unsigned long long>(ts.overruns));
  }
  std::printf("simulator: scanners %.1f, spinning lidar %.1f, rgbd %.1f, plant %.1f ms/s\n",
              c.scanners_ms_per_s, c.spinning_lidar_ms_per_s, c.rgbd_ms_per_s, c.plant_ms_per_s);
  std::printf(
      "mission rtf=%.2f robot_ms_per_s=%.1f sim_ms_per_s=%.1f overruns=%llu worst_task=%s:%.1f\n",
      summary.realtime_factor, c.robot_ms_per_s, c.simulator_ms_per_s,
      static_cast<unsigned long long>(c.overruns), c.worst_task, c.worst_task_ms_per_s);
  return 0;
}
