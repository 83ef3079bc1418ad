#include "strider/app/runtime.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include "runtime_parts.hpp"
#include "strider/core/log.hpp"

namespace strider::app {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
constexpr std::int64_t kImuPeriodUs = task_row("imu").period_us;  // checked at compile time
}  // namespace

Runtime::Runtime(MissionConfig config) : config_(std::move(config)) {}
Runtime::~Runtime() = default;

const Scheduler& Runtime::scheduler() const {
  return parts_->scheduler;
}
Scheduler& Runtime::scheduler() {
  return parts_->scheduler;
}

namespace {

hal::LaserScannerInfo scanner_info(const ScannerConfig& c) {
  hal::LaserScannerInfo in;
  in.steps = c.steps;
  const double fov = c.fov_deg * kDegToRad;
  in.angle_min = static_cast<float>(-0.5 * fov);
  in.angle_increment = static_cast<float>(fov / (c.steps - 1));
  in.range_min = static_cast<float>(c.range_min);
  in.range_max = static_cast<float>(c.range_max);
  in.scan_period = static_cast<core::TimeNs>(1e9 / c.rate_hz);
  // A UTM-30LX sweeps 1440 steps per revolution; the fan covers steps/1440 of the period.
  in.time_increment = in.scan_period / 1440;
  in.has_intensities = true;
  return in;
}

}  // namespace

bool Runtime::init(std::uint64_t seed, RunMode mode, ErrorText& error) {
  parts_ = std::make_unique<Parts>();
  Parts& p = *parts_;
  p.realtime = mode == RunMode::kRealtime;
  // What the simulated devices read time from: the simulated clock in lockstep, the host
  // clock when the rate groups run as real-time threads.
  hal::Clock& dev_clock = p.realtime ? static_cast<hal::Clock&>(p.host_clock) : p.clock;
  const RobotConfig& rc = config_.robot;
  const WorldConfig& wc = config_.world;

  // World and body.
  if (!p.world.init(p.hal_arena, wc.walls.size())) {
    error.set("init: cannot allocate %zu walls", wc.walls.size());
    return false;
  }
  for (const WallConfig& w : wc.walls) {
    if (!p.world.add_wall({w.a[0], w.a[1], w.b[0], w.b[1], w.height, w.thickness})) return false;
  }
  if (wc.ceiling > 0.0) p.world.set_ceiling(wc.ceiling);
  p.body.pose = wc.start;

  // Sensors. Each gets its own noise stream derived from the mission seed.
  std::uint16_t sensor_id = 0;
  auto scanner = [&](std::optional<hal::sim::SimLaserScanner>& slot, const ScannerConfig& c,
                     const char* name) {
    hal::sim::SimScannerConfig sc;
    sc.info = scanner_info(c);
    sc.mount = c.mount.pose();
    sc.seed = seed * 1000 + sensor_id;
    slot.emplace(sc, dev_clock, p.world, p.body);
    return p.scan_task.add(p.perception_arena, *slot, sc.mount, sensor_id++, name);
  };
  if (rc.coronal_lidar && !scanner(p.coronal, *rc.coronal_lidar, "coronal_lidar")) {
    error.set("init: coronal lidar buffers");
    return false;
  }
  if (rc.horizontal_lidar && !scanner(p.horizontal, *rc.horizontal_lidar, "horizontal_lidar")) {
    error.set("init: horizontal lidar buffers");
    return false;
  }
  std::size_t scan_points = 0;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    scan_points += p.scan_task.slots[i].device->info().steps;
  }
  if (!p.scan_task.projector.init(p.perception_arena, scan_points == 0 ? 1 : scan_points)) {
    error.set("init: scan projector");
    return false;
  }
  p.scan_task.pose.pose = &p.body.pose;

  if (rc.spinning_lidar) {
    const SpinningLidarConfig& c = *rc.spinning_lidar;
    hal::sim::SimSpinningLidarConfig lc;
    lc.channels = c.channels;
    lc.fov_min_deg = static_cast<float>(c.fov_min_deg);
    lc.fov_max_deg = static_cast<float>(c.fov_max_deg);
    lc.azimuth_step_deg = static_cast<float>(c.azimuth_step_deg);
    lc.rate_hz = static_cast<float>(c.rate_hz);
    lc.range_min = static_cast<float>(c.range_min);
    lc.range_max = static_cast<float>(c.range_max);
    lc.max_points_per_batch =
        c.channels * static_cast<std::uint32_t>(std::lround(360.0 / c.azimuth_step_deg));
    lc.mount = c.mount.pose();
    lc.seed = seed * 1000 + 10;
    p.lidar.emplace(lc, dev_clock, p.world, p.body);
    if (!p.lidar_task.init(p.perception_arena, *p.lidar, lc.mount)) {
      error.set("init: spinning lidar buffers");
      return false;
    }
    p.lidar_task.pose.pose = &p.body.pose;
  }

  if (rc.rgbd) {
    const RgbdConfig& c = *rc.rgbd;
    hal::sim::SimRgbdConfig cc;
    cc.intrinsics.width = c.width;
    cc.intrinsics.height = c.height;
    cc.intrinsics.fx = static_cast<float>(c.fx);
    cc.intrinsics.fy = static_cast<float>(c.fy);
    cc.intrinsics.cx = static_cast<float>(c.cx);
    cc.intrinsics.cy = static_cast<float>(c.cy);
    cc.rate_hz = static_cast<float>(c.rate_hz);
    cc.range_max = static_cast<float>(c.range_max);
    cc.mount = c.mount.pose();
    cc.seed = seed * 1000 + 20;
    p.rgbd.emplace(cc, dev_clock, p.world, p.body);
    if (!p.rgbd->init(p.hal_arena) || !p.camera_task.init(p.perception_arena, *p.rgbd)) {
      error.set("init: camera buffers");
      return false;
    }
  }

  hal::sim::SimImuConfig ic;
  ic.rate_hz = static_cast<float>(rc.imu.rate_hz);
  ic.seed = seed * 1000 + 30;
  p.imu.emplace(ic, dev_clock, p.body);
  if (!p.imu_task.init(p.app_arena, *p.imu, rc.imu.rate_hz, core::from_us(kImuPeriodUs))) {
    error.set("init: imu buffers");
    return false;
  }

  // Safety lines: the simulated e-stop starts released (a real line is read, never assumed).
  p.estop_line.emplace(dev_clock, false);
  if (!p.estop_line->init(p.hal_arena, 64)) {
    error.set("init: e-stop edge ring");
    return false;
  }
  p.estop_task.input = &*p.estop_line;

  p.can_net.emplace(dev_clock);
  p.can = p.can_net->attach(p.hal_arena, rc.can.rx_queue);
  if (p.can == nullptr) {
    error.set("init: CAN endpoint");
    return false;
  }
  p.can_task.bus = p.can;

  p.drive_task.emplace(rc.base.limits);
  p.drive_task->estop = &p.estop_task;
  p.drive_task->motor_enable = &p.motor_enable;

  // Task table: bind each row to its task object; rows for absent sensors are left out.
  for (std::size_t g = 0; g < std::size(kGroupTable); ++g) {
    const GroupConfig* gc = nullptr;
    for (const GroupConfig& c : config_.params.groups) {
      if (c.name == kGroupTable[g].name) gc = &c;
    }
    p.groups[g] = RateGroupSpec{kGroupTable[g].name, core::from_us(kGroupTable[g].period_us),
                                gc != nullptr ? gc->priority : 1, gc != nullptr ? gc->cpu : -1};
  }
  for (const TaskRow& row : kTaskTable) {
    TaskFn fn{};
    const std::string_view n = row.name;
    if (n == "imu")
      fn = bind_task<ImuTask, &ImuTask::run>(p.imu_task);
    else if (n == "estop")
      fn = bind_task<EstopTask, &EstopTask::run>(p.estop_task);
    else if (n == "can_io")
      fn = bind_task<CanTask, &CanTask::run>(p.can_task);
    else if (n == "drive")
      fn = bind_task<DriveTask, &DriveTask::run>(*p.drive_task);
    else if (n == "scan_ingest") {
      if (p.scan_task.count == 0) continue;
      fn = bind_task<ScanTask, &ScanTask::run>(p.scan_task);
    } else if (n == "rgbd") {
      if (!p.rgbd) continue;
      fn = bind_task<CameraTask, &CameraTask::run>(p.camera_task);
    } else if (n == "lidar_ingest") {
      if (!p.lidar) continue;
      fn = bind_task<LidarTask, &LidarTask::run>(p.lidar_task);
    } else if (n == "health")
      fn = bind_task<HealthTask, &HealthTask::run>(p.health_task);
    p.tasks[p.task_count++] =
        TaskSpec{row.name,  row.group, core::from_us(row.period_us), core::from_us(row.budget_us),
                 row.order, fn};
  }

  // Staleness watches: a sensor is stale when its newest data is older than three periods.
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    const ScannerSlot& s = p.scan_task.slots[i];
    p.health_task.watch(s.name, &s.last_stamp,
                        3 * s.device->info().scan_period + core::from_ms(25));
  }
  if (p.lidar) {
    p.health_task.watch("spinning_lidar", &p.lidar_task.last_stamp,
                        core::from_seconds(3.0 / rc.spinning_lidar->rate_hz) + core::from_ms(100));
  }
  if (p.rgbd) {
    p.health_task.watch("rgbd", &p.camera_task.last_stamp,
                        core::from_seconds(3.0 / rc.rgbd->rate_hz) + core::from_ms(25));
  }

  return p.scheduler.configure(core::from_us(config_.params.base_tick_us), p.groups,
                               {p.tasks, p.task_count}, error);
}

std::vector<MemoryRow> Runtime::memory_rows() const {
  const Parts& p = *parts_;
  const std::size_t scheduler = sizeof(p.scheduler);
  const std::size_t hal = p.hal_arena.bytes() + sizeof(p.clock) + sizeof(p.world) + sizeof(p.body) +
                          sizeof(p.can_net) + sizeof(p.coronal) + sizeof(p.horizontal) +
                          sizeof(p.lidar) + sizeof(p.rgbd) + sizeof(p.imu) + sizeof(p.estop_line) +
                          sizeof(p.motor_enable);
  const std::size_t perception = p.perception_arena.bytes() + sizeof(p.scan_task) +
                                 sizeof(p.lidar_task) + sizeof(p.camera_task);
  const std::size_t nav = p.nav_arena.bytes() + sizeof(p.drive_task);
  const std::size_t app = p.app_arena.bytes() + sizeof(Parts) -
                          (scheduler + hal - p.hal_arena.bytes()) -
                          (perception - p.perception_arena.bytes()) - sizeof(p.drive_task);
  return {{"scheduler", scheduler},
          {"hal.sim", hal},
          {"perception", perception},
          {"nav", nav},
          {"app", app}};
}

std::size_t Runtime::total_bytes() const {
  std::size_t total = 0;
  for (const MemoryRow& r : memory_rows()) total += r.bytes;
  return total;
}

void Runtime::print_memory_table(std::FILE* out) const {
  std::fprintf(out, "memory (allocated at start-up)\n");
  std::fprintf(out, "  %-12s %14s\n", "module", "bytes");
  for (const MemoryRow& r : memory_rows()) std::fprintf(out, "  %-12s %14zu\n", r.name, r.bytes);
  std::fprintf(out, "  %-12s %14zu\n", "total", total_bytes());
}

namespace {

void write_progress(double sim, double total, double wall) {
  char line[160];
  const int len =
      std::snprintf(line, sizeof line, "strider: %.1f / %.1f s, %.0f%%, real-time factor %.1f\n",
                    sim, total, 100.0 * sim / total, wall > 0.0 ? sim / wall : 0.0);
  if (len > 0) {
    ssize_t w = ::write(STDOUT_FILENO, line, static_cast<std::size_t>(len));
    (void)w;
  }
}

// Between slices of the loop: SIGUSR1 statistics and SIGINT / SIGTERM. Allocation-free.
bool poll_signals(const RunOptions& options, const Scheduler& scheduler) {
  if (options.stats_request != nullptr && *options.stats_request != 0) {
    *options.stats_request = 0;
    scheduler.print_stats(STDERR_FILENO);
  }
  return options.stop_request != nullptr && *options.stop_request != 0;
}

void call_hook(const RunHooks* hooks, void (*RunHooks::*which)(void*)) {
  if (hooks != nullptr && hooks->*which != nullptr) (hooks->*which)(hooks->ctx);
}

}  // namespace

RunSummary Runtime::run(const RunOptions& options, const RunHooks* hooks) {
  Parts& p = *parts_;
  RunSummary summary;
  const core::TimeNs tick = p.scheduler.base_tick();
  const core::TimeNs duration = core::from_seconds(options.duration_s);
  const core::TimeNs progress_period = core::from_seconds(config_.params.progress_period_s);

  if (p.realtime) {
    ErrorText error;
    const RealtimeOptions rt{config_.params.lock_memory, config_.params.sched_fifo};
    if (!p.scheduler.start_realtime(p.host_clock, rt, error)) {
      core::log(core::LogLevel::kError, "%s", error.text);
      summary.stopped_early = true;
      return summary;
    }
  }
  // Start barrier: from here on the arenas refuse every request.
  for (core::Arena* a : p.arenas) a->seal();
  call_hook(hooks, &RunHooks::on_start);
  const core::TimeNs wall0 = p.host_clock.now();
  core::TimeNs next_progress = progress_period;

  if (p.realtime) {
    p.scheduler.release(p.host_clock);
    core::TimeNs elapsed = 0;
    while (elapsed < duration) {
      p.host_clock.sleep_until(p.host_clock.now() +
                               std::min(core::from_ms(100), duration - elapsed));
      elapsed = p.host_clock.now() - wall0;
      if (poll_signals(options, p.scheduler)) {
        summary.stopped_early = true;
        break;
      }
      if (options.progress && elapsed >= next_progress && elapsed < duration) {
        next_progress += progress_period;
        write_progress(core::to_seconds(elapsed), options.duration_s, core::to_seconds(elapsed));
      }
    }
    // End of the steady state; joining the threads (teardown) frees their thread state.
    call_hook(hooks, &RunHooks::on_stop);
    p.scheduler.stop();
    const core::TimeNs ran = p.host_clock.now() - wall0;
    summary.sim_time_s = core::to_seconds(ran);
    summary.ticks = static_cast<std::uint64_t>(ran / tick);
  } else {
    const auto total_ticks = static_cast<std::uint64_t>(duration / tick);
    const std::uint64_t ticks_per_slice = std::max<std::uint64_t>(1, core::kNsPerS / tick / 10);
    std::uint64_t done = 0;
    while (done < total_ticks) {
      const std::uint64_t n = std::min(ticks_per_slice, total_ticks - done);
      p.scheduler.run_lockstep(p.clock, p.host_clock, n);
      done += n;
      if (poll_signals(options, p.scheduler)) {
        summary.stopped_early = true;
        break;
      }
      const core::TimeNs sim = static_cast<core::TimeNs>(done) * tick;
      if (options.progress && sim >= next_progress && done < total_ticks) {
        next_progress += progress_period;
        write_progress(core::to_seconds(sim), options.duration_s,
                       core::to_seconds(p.host_clock.now() - wall0));
      }
    }
    call_hook(hooks, &RunHooks::on_stop);
    summary.ticks = done;
    summary.sim_time_s = core::to_seconds(static_cast<core::TimeNs>(done) * tick);
  }
  summary.wall_time_s = core::to_seconds(p.host_clock.now() - wall0);
  summary.realtime_factor =
      summary.wall_time_s > 0.0 ? summary.sim_time_s / summary.wall_time_s : 0.0;
  return summary;
}

}  // namespace strider::app
