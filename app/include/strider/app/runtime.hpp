#pragma once
// The robot program: builds the HAL backends named by the robot file, the modules sized from the
// parameter file and the task table, then runs the scheduler and writes the report.
//
// Phases: init() allocates everything (arenas, buffers, objects) and validates the task table;
// run() seals the arenas (the start barrier), runs the loop, and after it stops the report is
// written. Between the barrier and the end of the loop nothing allocates on the heap.
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "strider/app/config.hpp"
#include "strider/app/scheduler.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/pose_source.hpp"

namespace strider::app {

struct RunHooks {
  // Called just after the start barrier and just before the loop ends (zero-allocation test).
  void (*on_start)(void* ctx) = nullptr;
  void (*on_stop)(void* ctx) = nullptr;
  void* ctx = nullptr;
};

// Lockstep: every rate group in the caller's thread on the simulated clock (deterministic).
// Realtime: one thread per rate group on the host clock, the simulated devices read host time.
// A mission without a world runs the real robot, always in real time.
enum class RunMode { kLockstep, kRealtime };

struct RunOptions {
  double duration_s = 0.0;  // simulated seconds
  std::uint64_t seed = 1;
  bool progress = true;        // progress lines on stdout
  bool stop_when_done = true;  // end when the route is done instead of at duration_s
  volatile std::sig_atomic_t* stats_request = nullptr;       // set by SIGUSR1, cleared here
  const volatile std::sig_atomic_t* stop_request = nullptr;  // set by SIGINT / SIGTERM
  // A `backend: wire` spinning lidar's first seconds of packets go to this pcap file.
  std::string lidar_capture;
};

struct MemoryRow {
  const char* name;
  std::size_t bytes;  // the module's objects plus the buffers it took from its arena at init
};

struct RunSummary {
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;
  std::uint64_t ticks = 0;
  bool stopped_early = false;  // by a signal
  bool route_done = false;
  // Real devices: a device that did not come up within control.startup_timeout (named).
  bool startup_failed = false;
  char failure[1024] = {0};
  // Heap allocations between the start barrier and the end of the loop, counted by the
  // executable's counting allocator; -1: not counted (tests, the asan build).
  std::int64_t steady_allocations = -1;
};

class Runtime {
 public:
  explicit Runtime(MissionConfig config);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  [[nodiscard]] bool init(std::uint64_t seed, RunMode mode, ErrorText& error);
  void print_memory_table(std::FILE* out) const;
  RunSummary run(const RunOptions& options, const RunHooks* hooks = nullptr);
  [[nodiscard]] bool write_report(const std::string& path, const RunOptions& options,
                                  const RunSummary& summary, ErrorText& error) const;

  [[nodiscard]] const Scheduler& scheduler() const;
  Scheduler& scheduler();
  // Host CPU per simulated second (ms/s): the robot's tasks less the simulator's rendering
  // inside their driver reads, and the simulator apart (its sensor models and the plant). On
  // real devices the simulator's parts are 0.
  struct Cost {
    double tasks_ms_per_s = 0.0;      // every task's time, rendering inside included
    double robot_ms_per_s = 0.0;      // tasks_ms_per_s less the rendering
    double simulator_ms_per_s = 0.0;  // rendering and the plant
    double scanners_ms_per_s = 0.0, spinning_lidar_ms_per_s = 0.0, rgbd_ms_per_s = 0.0,
           plant_ms_per_s = 0.0;
    std::uint64_t overruns = 0;   // task overruns and group cycle overruns
    const char* worst_task = "";  // the task with the most time per simulated second
    double worst_task_ms_per_s = 0.0;
  };
  [[nodiscard]] Cost cost(double sim_time_s) const;
  // Host ns the simulator rendered inside this task's driver reads (0 on real devices).
  [[nodiscard]] double task_rendering_ns(std::size_t task) const;
  [[nodiscard]] std::vector<MemoryRow> memory_rows() const;
  [[nodiscard]] std::size_t total_bytes() const;
  // Chunks the streaming architecture completed (the rolling grid moved and was refitted).
  [[nodiscard]] std::uint64_t chunks_completed() const;
  // Host time of the last chunks' work (the structure benchmark): building the chunk (refill
  // and plane fits), door and stair detection, labelling.
  struct ChunkWork {
    double build_us = 0, detect_us = 0, label_us = 0;
    std::uint32_t fits = 0;
  };
  [[nodiscard]] std::vector<ChunkWork> chunk_work() const;
  // Chunks the structure detector searched, and the structures found so far.
  [[nodiscard]] std::uint64_t structure_searches() const;
  [[nodiscard]] std::size_t doors_found() const;
  [[nodiscard]] std::size_t stairs_found() const;
  // Writes DIR/map.png: the top view of the run (docs/report.md).
  [[nodiscard]] bool write_map(const std::string& path, ErrorText& error) const;
  // Goal navigation: writes the occupancy map in the map_server format, DIR/occupancy.pgm,
  // .yaml and .png (nothing in route mode; returns true).
  [[nodiscard]] bool write_occupancy(const std::string& dir, ErrorText& error) const;

  struct Parts;

 private:
  // Every sensor delivered and every drive is operational; else false, with what is not up
  // written into `why` when given.
  [[nodiscard]] bool devices_up(char* why, std::size_t size) const;
  void shut_down();  // real devices: decelerate to rest before the drives are disabled
  [[nodiscard]] bool init_localization(hal::PoseSource*& pose, ErrorText& error);
  [[nodiscard]] bool init_navigation(const RobotConfig& rc, hal::PoseSource& pose_source,
                                     ErrorText& error);
  MissionConfig config_;
  std::unique_ptr<Parts> parts_;
};

}  // namespace strider::app
