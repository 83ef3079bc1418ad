#include "strider/app/runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "drive_setup.hpp"
#include "drive_stack.hpp"
#include "linux_backend.hpp"
#include "map_io.hpp"
#include "runtime_parts.hpp"
#include "sim_backend.hpp"
#include "strider/core/log.hpp"

namespace strider::app {

namespace {
constexpr std::int64_t kImuPeriodUs = task_row("imu").period_us;  // checked at compile time
constexpr std::size_t kOperatorGoals = 256;  // goals `strider ctl` may add during a run
}  // namespace

Runtime::Runtime(MissionConfig config) : config_(std::move(config)) {}
Runtime::~Runtime() = default;

const Scheduler& Runtime::scheduler() const {
  return parts_->scheduler;
}
Scheduler& Runtime::scheduler() {
  return parts_->scheduler;
}

// ---------------------------------------------------------------------------- task binders
// One per row of kTaskTable (task_table.hpp); an empty TaskFn leaves the row out.

TaskFn bind_imu(Runtime::Parts& p) {
  return bind_task<ImuTask, &ImuTask::run>(p.imu_task);
}
TaskFn bind_estop(Runtime::Parts& p) {
  return bind_task<EstopTask, &EstopTask::run>(p.estop_task);
}
TaskFn bind_navigate(Runtime::Parts& p) {
  return bind_task<NavTask, &NavTask::run>(p.nav_task);
}
TaskFn bind_drive(Runtime::Parts& p) {
  return bind_task<DriveTask, &DriveTask::run>(*p.drive_task);
}
TaskFn bind_can_io(Runtime::Parts& p) {
  return bind_task<CanTask, &CanTask::run>(p.can_task);
}
TaskFn bind_pose_history(Runtime::Parts& p) {
  return bind_task<PoseFeedTask, &PoseFeedTask::run>(p.pose_feed_task);
}
TaskFn bind_scan_ingest(Runtime::Parts& p) {
  return p.scan_task.count == 0 ? TaskFn{} : bind_task<ScanTask, &ScanTask::run>(p.scan_task);
}
TaskFn bind_rgbd(Runtime::Parts& p) {
  return p.camera_task.camera == nullptr ? TaskFn{}
                                         : bind_task<CameraTask, &CameraTask::run>(p.camera_task);
}
TaskFn bind_lidar_ingest(Runtime::Parts& p) {
  return p.lidar_task.device == nullptr ? TaskFn{}
                                        : bind_task<LidarTask, &LidarTask::run>(p.lidar_task);
}
TaskFn bind_chunking(Runtime::Parts& p) {
  return bind_task<ChunkTask, &ChunkTask::run>(p.chunk_task);
}
TaskFn bind_health(Runtime::Parts& p) {
  return bind_task<HealthTask, &HealthTask::run>(p.health_task);
}
TaskFn bind_mapping(Runtime::Parts& p) {
  return !p.goals_mode ? TaskFn{}
                       : bind_task<PlanningTask, &PlanningTask::run_mapping>(p.planning_task);
}
TaskFn bind_local_plan(Runtime::Parts& p) {
  return !p.goals_mode ? TaskFn{}
                       : bind_task<PlanningTask, &PlanningTask::run_navigation>(p.planning_task);
}
TaskFn bind_stair_vision(Runtime::Parts& p) {
  return p.stair_task.ring == nullptr
             ? TaskFn{}
             : bind_task<StairVisionTask, &StairVisionTask::run>(p.stair_task);
}

TaskFn bind_localize(Runtime::Parts& p) {
  return !p.slam_on ? TaskFn{}
                    : bind_task<LocalizationTask, &LocalizationTask::run>(p.localization_task);
}
TaskFn bind_loop_closure(Runtime::Parts& p) {
  // On a prior map the slot carries the global search, whatever loop_closure says.
  const LocalizationTask& lt = p.localization_task;
  return !p.slam_on || (!lt.slam_params().loop_closure && !lt.on_prior)
             ? TaskFn{}
             : bind_task<LocalizationTask, &LocalizationTask::run_background>(p.localization_task);
}

// ---------------------------------------------------------------------------- assembly

bool Runtime::init(std::uint64_t seed, RunMode mode, ErrorText& error) {
  parts_ = std::make_unique<Parts>();
  Parts& p = *parts_;
  const RobotConfig& rc = config_.robot;
  // No world: the real robot, always in real time.
  p.real_devices = !config_.has_world;
  p.realtime = mode == RunMode::kRealtime || p.real_devices;
  if (p.real_devices) {
    p.backend = std::make_unique<LinuxBackend>(config_, stderr);
  } else {
    p.backend = std::make_unique<SimBackend>(config_, seed, p.realtime);
  }
  // The operator's socket first: a path that cannot be created stops start-up before any
  // device is touched.
  if (!rc.control.socket.empty()) {
    if (!p.control_server.open(rc.control.socket, rc.control.group, error)) return false;
    p.control_open = true;
  }
  if (!p.backend->open(p.hal_arena, error)) return false;
  const RobotDevices& dev = p.dev();
  hal::Clock& dev_clock = *dev.clock;
  if (!p.events.init(p.app_arena, 4096)) {
    error.set("init: event log");
    return false;
  }
  // The map picture's point counts: the mapped area at 5 cm, obstacles between 0.1 and 2 m.
  if (!p.map.init(p.perception_arena, dev.min_x, dev.min_y, dev.max_x, dev.max_y, 0.05, 0.1F,
                  2.0F)) {
    error.set("init: map grid");
    return false;
  }
  // The drive task first: its odometry is the pose where the backend has no estimator.
  p.drive_task.emplace(rc.base.limits);
  DriveTask& d = *p.drive_task;
  hal::PoseSource* pose_ptr = nullptr;
  if (!init_localization(pose_ptr, error)) return false;
  hal::PoseSource& pose_source = *pose_ptr;

  // Sensors, each registered by its own stamps through the pose history.
  for (std::size_t i = 0; i < dev.scanner_count; ++i) {
    const ScannerDevice& s = dev.scanners[i];
    if (!p.scan_task.add(p.perception_arena, *s.device, s.mount, static_cast<std::uint16_t>(i),
                         s.name)) {
      error.set("init: %s buffers", s.name);
      return false;
    }
  }
  std::size_t scan_points = 0;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    scan_points += p.scan_task.slots[i].device->info().steps;
  }
  if (!p.scan_task.projector.init(p.perception_arena, scan_points == 0 ? 1 : scan_points)) {
    error.set("init: scan projector");
    return false;
  }
  // The streaming architecture (point ring, static and rolling voxel arrays, chunking) and the
  // pose history that registers every point at its own time: 2 s at the perception rate.
  if (!p.stream.init(p.perception_arena, config_.params.streaming)) {
    error.set("init: %s: perception: the streaming buffers do not fit (%zu bytes reserved)",
              config_.params.file.c_str(), p.perception_arena.bytes());
    return false;
  }
  if (!p.pose_history.init(p.perception_arena, 80)) {
    error.set("init: pose history");
    return false;
  }
  p.pose_feed_task.pose.source = &pose_source;
  p.pose_feed_task.history = &p.pose_history;
  // Door and stair detection on each chunk, and the world-frame list of what it found.
  const perception::RollingGrid& rg = p.stream.rolling();
  if (!p.detector.init(p.perception_arena, config_.params.structures, rg.nx(), rg.ny(), rg.nz(),
                       rg.voxel(), rg.z_min()) ||
      !p.structures.init(p.perception_arena, config_.params.structures) ||
      !p.labeler.init(p.perception_arena, 2 * perception::StructureDetector::kMaxCandidates)) {
    error.set("init: %s: perception.structures: the detector's buffers do not fit",
              config_.params.file.c_str());
    return false;
  }
  p.chunk_task.pipeline.bind(
      {&p.stream, &p.pose_history, &p.detector, &p.structures, &p.labeler, &p.host_clock});
  p.chunk_task.structures = &p.structures;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    p.scan_task.slots[i].gate.configure(config_.params.streaming.scanner_gate);
  }
  p.scan_task.history = &p.pose_history;
  p.scan_task.stream = &p.stream;
  p.scan_task.map = &p.map;
  p.scan_task.events = &p.events;

  if (dev.lidar != nullptr) {
    if (!p.lidar_task.init(p.perception_arena, *dev.lidar, dev.lidar_mount)) {
      error.set("init: spinning lidar buffers");
      return false;
    }
    p.lidar_task.history = &p.pose_history;
    p.lidar_task.stream = &p.stream;
    p.lidar_task.gate.configure(config_.params.streaming.lidar_gate);
    p.lidar_task.map = &p.map;
    p.lidar_task.events = &p.events;
  }

  if (dev.rgbd != nullptr) {
    if (!p.camera_task.init(p.perception_arena, *dev.rgbd)) {
      error.set("init: camera buffers");
      return false;
    }
    const StairVisionConfig& sv = config_.params.stair_vision;
    if (sv.enabled) {
      const hal::CameraIntrinsics& k = dev.rgbd->intrinsics();
      std::string why;
      if (!p.stair_ring.init(p.perception_arena, sv.ring_frames,
                             static_cast<std::size_t>(k.width) * k.height) ||
          !p.stair_task.init(p.perception_arena, k, sv.model, sv.vision, &why)) {
        error.set("init: stair vision: %s", why.empty() ? "arena too small" : why.c_str());
        return false;
      }
      if (sv.rule_set) p.stair_task.classifier.set_rule(sv.rule, sv.margin);
      p.camera_task.stairs = &p.stair_ring;
      p.camera_task.stair_gate.configure(sv.min_motion, core::from_seconds(sv.refresh_s));
      p.stair_task.ring = &p.stair_ring;
      p.chunk_task.pipeline.set_camera_stairs(&p.stair_task.detections);
      p.perception_out.camera_confirm_frames = sv.confirm_frames;
    }
  }

  if (!p.imu_task.init(p.app_arena, *dev.imu, rc.imu.rate_hz, core::from_us(kImuPeriodUs))) {
    error.set("init: imu buffers");
    return false;
  }
  p.imu_task.mount = rc.imu.mount.pose();

  // The drive side: the same wiring as `strider drive-test` (drive_stack.hpp).
  if (!wire_drive_stack(rc, *dev.can, *dev.estop, *dev.motor_enable, dev_clock, p.scheduler,
                        {p.estop_task, p.can_task, d, p.masters, p.events}, error))
    return false;
  d.health = &p.health_task;
  d.imu_yaw = &p.imu_task.yaw_out;
  // A simulated mission's start is its operator's enable; a real robot waits for one.
  d.enable_at_start = !p.real_devices;

  const WorldConfig& wc = config_.world;
  nav::FollowerParams fp;
  fp.speed = config_.speed;
  fp.max_yaw_rate = std::min(0.8, rc.base.limits.max_angular);
  std::vector<nav::Waypoint> route;
  for (const auto& w : wc.route) route.push_back({w[0], w[1]});
  if (!p.nav_task.follower.init(p.nav_arena, route.size(), fp) ||
      !p.nav_task.follower.set_route({dev.start.x, dev.start.y}, route.data(), route.size())) {
    error.set("init: route follower");
    return false;
  }
  p.nav_task.pose.source = &pose_source;
  p.nav_task.drive = &d;
  p.nav_task.events = &p.events;
  p.goals_mode = config_.navigate == MissionConfig::Navigate::kGoals;
  if (p.goals_mode && !init_navigation(rc, pose_source, error)) return false;

  AssemblyTargets targets;
  targets.events = &p.events;
  targets.nav = &p.nav_task;
  PoseMailbox* pose_box =
      p.slam_on && p.localization_task.on_prior ? &p.localization_task.pose_requests : nullptr;
  targets.pose = pose_box;
  targets.drive = &d;
  targets.drives = p.can_task.drives;
  if (!p.backend->connect(targets, error)) return false;

  // Operator control: goals and cancels through a ring the planning group drains.
  if (!p.control.init(p.app_arena, 64)) {
    error.set("init: control ring");
    return false;
  }
  p.control.drive = &d;
  p.control.drive_status = &d.status_out;
  p.control.sensor_status = &p.health_task.status_out;
  p.control.goal_status = p.goals_mode ? &p.planning_task.goal_out : nullptr;
  p.control.pose = pose_box;
  p.control.mission = config_.name.c_str();
  p.control.backend = p.backend->name();
  if (p.goals_mode) p.planning_task.requests = &p.control.goals;
  if (pose_box != nullptr) p.planning_task.pose_in_doubt = &p.localization_task.pose_in_doubt;

  // Task table: each row's binder hands over its task; rows for absent parts are left out.
  for (std::size_t g = 0; g < std::size(kGroupTable); ++g) {
    const GroupConfig* gc = nullptr;
    for (const GroupConfig& c : config_.params.groups) {
      if (c.name == kGroupTable[g].name) gc = &c;
    }
    p.groups[g] = RateGroupSpec{kGroupTable[g].name, core::from_us(kGroupTable[g].period_us),
                                gc != nullptr ? gc->priority : 1, gc != nullptr ? gc->cpu : -1};
  }
  for (const TaskRow& row : kTaskTable) {
    const TaskFn fn = row.bind(p);
    if (fn.fn == nullptr) continue;
    p.tasks[p.task_count++] =
        TaskSpec{row.name,  row.group, core::from_us(row.period_us), core::from_us(row.budget_us),
                 row.order, fn};
  }

  // Staleness watches: a sensor is stale when its newest data is older than three periods.
  p.health_task.events = &p.events;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    const ScannerSlot& s = p.scan_task.slots[i];
    p.health_task.watch(s.name, &s.last_stamp,
                        3 * s.device->info().scan_period + core::from_ms(25));
  }
  if (p.lidar_task.device != nullptr) {
    p.health_task.watch("spinning_lidar", &p.lidar_task.last_stamp,
                        core::from_seconds(3.0 / rc.spinning_lidar->rate_hz) + core::from_ms(100));
  }
  if (p.camera_task.camera != nullptr) {
    p.health_task.watch("rgbd", &p.camera_task.last_stamp,
                        core::from_seconds(3.0 / rc.rgbd->rate_hz) + core::from_ms(25));
  }
  p.health_task.watch("imu", &p.imu_task.last_stamp,
                      core::from_seconds(5.0 / rc.imu.rate_hz) + core::from_ms(10));
  if (p.slam_on && p.localization_task.on_prior) {
    p.health_task.watch("localization", &p.localization_task.localized_stamp,
                        LocalizationTask::kLostAfter);
  }

  return p.scheduler.configure(core::from_us(config_.params.base_tick_us), p.groups,
                               {p.tasks, p.task_count}, error);
}

// The pose every task reads (perception.localization.source in the parameter file).
bool Runtime::init_localization(hal::PoseSource*& pose, ErrorText& error) {
  Parts& p = *parts_;
  const RobotConfig& rc = config_.robot;
  const RobotDevices& dev = p.dev();
  const LocalizationConfig& lc = config_.params.localization;
  DriveTask& d = *p.drive_task;
  LocalizationTask& lt = p.localization_task;
  // Twice the robot's limits: faster than that between two readings is an odometry glitch.
  lt.pose.bind(&d.odometry, dev.start, 2.0 * rc.base.limits.max_linear + 0.5,
               2.0 * rc.base.limits.max_angular + 0.5);
  lt.pose_start = dev.start;
  switch (lc.source) {
    case LocalizationConfig::Source::kSimulator:
      if (dev.pose_source == nullptr) {
        error.set(
            "init: %s: perception.localization.source: 'simulator' is the simulator's pose; "
            "a robot without a world needs 'slam' or 'odometry'",
            config_.params.file.c_str());
        return false;
      }
      pose = dev.pose_source;
      break;
    case LocalizationConfig::Source::kOdometry:
      pose = &lt.pose;  // no scans: the fused odometry from the start
      break;
    case LocalizationConfig::Source::kSlam: {
      std::size_t slot = dev.scanner_count;
      for (std::size_t i = 0; i < dev.scanner_count; ++i) {
        if (std::strcmp(dev.scanners[i].name, "horizontal_lidar") == 0) slot = i;
      }
      if (slot == dev.scanner_count) {
        error.set(
            "init: %s: perception.localization.source: 'slam' needs sensors.horizontal_lidar "
            "in %s (or source 'odometry')",
            config_.params.file.c_str(), rc.file.c_str());
        return false;
      }
      const ScannerDevice& sd = dev.scanners[slot];
      // One sample per scan for the report, for the longest the mission may run.
      const double rate = 1e9 / static_cast<double>(std::max<core::TimeNs>(
                                    sd.device->info().scan_period, core::from_ms(1)));
      const auto samples = static_cast<std::size_t>(
          std::min(config_.duration_s * rate + 64.0, static_cast<double>(1u << 18)));
      // The SLAM's odometry-jump gate from this robot's limits (its default suits any robot on
      // a log): an encoder catching up after a bus outage moves the odometry faster than the
      // robot can, and the scan match, not that step, must decide the pose.
      perception::SlamParams sp = lc.slam;
      sp.max_speed = std::min(sp.max_speed, 1.5 * rc.base.limits.max_linear);
      sp.max_turn_rate = std::min(sp.max_turn_rate, 1.5 * rc.base.limits.max_angular);
      // A prior map: localize on it instead of building submaps (the static layer takes it
      // too, init_navigation). The codes are for init only: the localizer copies them.
      std::vector<std::uint8_t> codes;
      perception::GridView view{};
      if (!config_.map_file.empty()) {
        LoadedMap loaded;
        if (!load_map_server(config_.map_file, loaded, error)) return false;
        codes.resize(loaded.cells.size());
        perception::trinary_to_codes(loaded.cells.data(), loaded.nx, loaded.ny,
                                     perception::kMapOccupied, perception::kMapFree,
                                     loaded.resolution, perception::LocalizerParams{}.field_sigma,
                                     codes.data());
        view = {codes.data(),      loaded.nx,       loaded.ny,
                loaded.resolution, loaded.origin_x, loaded.origin_y};
      }
      if (!lt.init(sp, lc.scan_queue, samples, sd.device->info(), sd.mount, sd.name,
                   codes.empty() ? nullptr : &view, error)) {
        return false;
      }
      lt.odometry = &d.odometry;
      lt.cpu_clock = &p.host_clock;
      lt.searches_per_cycle = lc.loop_searches_per_cycle;
      // A little under the period, so that a scan arriving a bit early is not skipped.
      lt.min_interval = static_cast<core::TimeNs>(0.9e9 / lc.max_rate_hz);
      lt.events = &p.events;
      p.scan_task.localizer = &lt;
      p.scan_task.localizer_slot = slot;
      p.slam_on = true;
      pose = &lt.pose;
      break;
    }
  }
  p.robot_pose = pose;
  return true;
}

bool Runtime::init_navigation(const RobotConfig& rc, hal::PoseSource& pose_source,
                              ErrorText& error) {
  Parts& p = *parts_;
  const RobotDevices& dev = p.dev();
  const WorldConfig& wc = config_.world;
  const NavigationConfig& nc = config_.params.navigation;
  // The map covers the world with a margin; the costmaps share its lattice.
  perception::OccupancyParams mp = nc.mapping;
  mp.origin_x = dev.min_x - nc.map_margin;
  mp.origin_y = dev.min_y - nc.map_margin;
  mp.nx = static_cast<int>(std::ceil((dev.max_x - dev.min_x + 2 * nc.map_margin) / mp.resolution));
  mp.ny = static_cast<int>(std::ceil((dev.max_y - dev.min_y + 2 * nc.map_margin) / mp.resolution));
  if (!p.mapper.init(p.perception_arena, mp)) {
    error.set("init: %s: navigation.mapping: the occupancy grid (%d x %d) does not fit",
              config_.params.file.c_str(), mp.nx, mp.ny);
    return false;
  }
  const double hl = 0.5 * rc.base.length, hw = 0.5 * rc.base.width;
  nav::CostmapParams gp;
  gp.resolution = mp.resolution;
  gp.origin_x = mp.origin_x;
  gp.origin_y = mp.origin_y;
  gp.nx = mp.nx;
  gp.ny = mp.ny;
  gp.inflation = nc.inflation;
  gp.inflation.inscribed_radius = std::min(hl, hw);
  gp.inflation.inflation_radius = std::max(nc.inflation.inflation_radius, std::min(hl, hw));
  gp.inflation.distance_cap = std::max(gp.inflation.inflation_radius, nc.dwa.switch_distance + 0.1);
  nav::CostmapParams lp = gp;
  lp.rolling = true;
  lp.unknown_is_free = true;
  lp.nx = lp.ny = static_cast<int>(std::ceil(nc.local_size / mp.resolution));
  nav::PlannerParams pp = nc.planner;
  pp.footprint_radius = std::hypot(hl, hw);
  nav::DwaParams dp = nc.dwa;
  dp.half_length = hl;
  dp.half_width = hw;
  dp.max_speed = config_.speed;
  dp.max_yaw_rate = std::min(1.0, rc.base.limits.max_angular);
  dp.accel = rc.base.limits.max_linear_accel;
  dp.yaw_accel = rc.base.limits.max_angular_accel;
  dp.period = core::to_seconds(core::from_us(task_row("local_plan").period_us));
  dp.field_cells =
      std::min(lp.nx, static_cast<int>(std::ceil(2.0 * (dp.lookahead + 1.0) / mp.resolution)));
  if (!p.global_costmap.init(p.nav_arena, gp) || !p.local_costmap.init(p.nav_arena, lp) ||
      !p.planner.init(p.nav_arena, p.global_costmap, pp) || !p.dwa.init(p.nav_arena, dp) ||
      !p.navigator.init(p.nav_arena, wc.goals.size() + kOperatorGoals, nc.navigator, p.planner,
                        p.dwa)) {
    error.set("init: %s: navigation: the costmaps and planners do not fit",
              config_.params.file.c_str());
    return false;
  }
  for (const auto& g : wc.goals) {
    if (!p.navigator.add_goal(g[0], g[1])) {
      error.set("init: navigation goals");
      return false;
    }
  }
  // Two perception cycles of both scanners and a camera frame fit the ring.
  std::size_t per_cycle = 0;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    per_cycle += p.scan_task.slots[i].device->info().steps;
  }
  if (dev.rgbd != nullptr) {
    per_cycle += static_cast<std::size_t>(rc.rgbd->width / nc.depth_stride + 1) *
                 static_cast<std::size_t>(rc.rgbd->height / nc.depth_stride + 1);
  }
  if (!p.map_feed.init(p.perception_arena, 8 * per_cycle + 1024)) {
    error.set("init: map feed ring");
    return false;
  }
  p.scan_task.feed = &p.map_feed;
  if (dev.rgbd != nullptr) {
    p.camera_task.feed = &p.map_feed;
    p.camera_task.history = &p.pose_history;
    p.camera_task.mount = rc.rgbd->mount.pose();
    p.camera_task.depth_stride = nc.depth_stride;
    p.camera_task.max_range = static_cast<float>(std::min(rc.rgbd->range_max, nc.obstacle_range));
  }
  p.chunk_task.out = &p.perception_out;
  PlanningTask& t = p.planning_task;
  t.config.obstacle_min_height = static_cast<float>(nc.obstacle_min_height);
  t.config.obstacle_max_height = static_cast<float>(nc.obstacle_max_height);
  t.config.obstacle_range = nc.obstacle_range;
  t.config.raytrace_range = nc.raytrace_range;
  t.config.climbs_stairs = rc.base.climbs_stairs;
  t.config.backpressure_chunks = nc.backpressure_chunks;
  t.config.backpressure_speed = nc.backpressure_speed;
  t.config.max_samples_per_cycle = 8 * per_cycle + 1024;
  t.feed = &p.map_feed;
  t.perception = &p.perception_out;
  t.mapper = &p.mapper;
  t.global = &p.global_costmap;
  t.local = &p.local_costmap;
  t.navigator = &p.navigator;
  t.pose_source = &pose_source;
  t.velocity = &p.drive_task->velocity_out;
  t.cpu_clock = &p.host_clock;
  t.events = &p.events;
  p.nav_task.plan = &t.out;
  if (!config_.map_file.empty()) {
    // The prior: each mapper cell takes the loaded map's cell under its centre.
    LoadedMap loaded;
    if (!load_map_server(config_.map_file, loaded, error)) return false;
    const std::size_t n = static_cast<std::size_t>(mp.nx) * static_cast<std::size_t>(mp.ny);
    if (!t.prior.init(p.perception_arena, n) || !t.prior.resize(n)) {
      error.set("init: map prior");
      return false;
    }
    for (int j = 0; j < mp.ny; ++j) {
      for (int i = 0; i < mp.nx; ++i) {
        const double x = mp.origin_x + (i + 0.5) * mp.resolution;
        const double y = mp.origin_y + (j + 0.5) * mp.resolution;
        const int li = static_cast<int>(std::floor((x - loaded.origin_x) / loaded.resolution));
        const int lj = static_cast<int>(std::floor((y - loaded.origin_y) / loaded.resolution));
        const bool inside = li >= 0 && lj >= 0 && li < loaded.nx && lj < loaded.ny;
        const std::uint8_t v = inside ? loaded.at(li, lj) : perception::kMapUnknown;
        t.prior[static_cast<std::size_t>(j) * static_cast<std::size_t>(mp.nx) +
                static_cast<std::size_t>(i)] = v;
        if (v != perception::kMapUnknown) ++t.prior_cells;
        p.global_costmap.set_static(i, j,
                                    v == perception::kMapOccupied ? nav::kCostLethal
                                    : v == perception::kMapFree   ? nav::kCostFree
                                                                  : nav::kCostUnknown);
      }
    }
    (void)p.global_costmap.update_all();
  }
  return true;
}

std::vector<MemoryRow> Runtime::memory_rows() const {
  const Parts& p = *parts_;
  const std::size_t scheduler = sizeof(p.scheduler);
  const std::size_t hal = p.hal_arena.bytes() + p.backend->object_bytes();
  const std::size_t perception = p.perception_arena.bytes() + sizeof(p.scan_task) +
                                 sizeof(p.lidar_task) + sizeof(p.camera_task) + sizeof(p.map) +
                                 sizeof(p.stream) + sizeof(p.pose_history) +
                                 sizeof(p.pose_feed_task) + sizeof(p.chunk_task);
  const std::size_t nav = p.nav_arena.bytes() + sizeof(p.drive_task) + sizeof(p.nav_task) +
                          sizeof(p.can_task) + sizeof(p.global_costmap) + sizeof(p.local_costmap) +
                          sizeof(p.planner) + sizeof(p.dwa) + sizeof(p.navigator) +
                          sizeof(p.planning_task);
  const LocalizationTask& lt = p.localization_task;
  const std::size_t localization =
      sizeof(lt) + lt.arena.bytes() + (p.slam_on ? lt.localizer_bytes() : 0);
  const std::size_t app = p.app_arena.bytes() + sizeof(Parts) - scheduler -
                          (perception - p.perception_arena.bytes()) - (nav - p.nav_arena.bytes()) -
                          sizeof(lt);
  return {{"scheduler", scheduler},
          {p.real_devices ? "hal.linux" : "hal.sim", hal},
          {"perception", perception},
          {"localization", localization},
          {"nav", nav},
          {"app", app}};
}

std::uint64_t Runtime::chunks_completed() const {
  return parts_->stream.last_chunk().sequence;
}

std::vector<Runtime::ChunkWork> Runtime::chunk_work() const {
  const perception::ChunkPipeline& t = parts_->chunk_task.pipeline;
  std::vector<ChunkWork> out;
  const std::size_t n = std::min(t.timing_count(), perception::ChunkPipeline::kTimings);
  for (std::size_t i = t.timing_count() - n; i < t.timing_count(); ++i) {
    const perception::ChunkTiming& c = t.timing(i);
    out.push_back({static_cast<double>(c.build_ns) * 1e-3, static_cast<double>(c.detect_ns) * 1e-3,
                   static_cast<double>(c.label_ns) * 1e-3, c.fits});
  }
  return out;
}

std::uint64_t Runtime::structure_searches() const {
  return parts_->chunk_task.pipeline.counters().detections;
}

std::size_t Runtime::doors_found() const {
  return parts_->structures.door_count();
}
std::size_t Runtime::stairs_found() const {
  return parts_->structures.stair_count();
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

void write_progress(double sim, double total, double distance, double route, double wall) {
  char line[200];
  const int len = std::snprintf(
      line, sizeof line,
      "strider: %.1f / %.1f s, %.1f m driven, progress %.0f%%, real-time factor %.1f\n", sim, total,
      distance, 100.0 * route, wall > 0.0 ? sim / wall : 0.0);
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
  // A simulated mission ends early once the route is done and the robot has come to rest (or
  // a few seconds after the route is done, whatever the robot does). A real robot runs until
  // it is told to stop: new goals may come at any time.
  const bool stop_when_done = options.stop_when_done && !p.real_devices;
  const core::TimeNs settle = core::from_seconds(3.0);
  const core::TimeNs drain_limit =
      core::from_seconds(3.0 + config_.params.streaming.flush_after_still + 5.0);
  core::TimeNs done_at = -1;
  SimBackend* sim = dynamic_cast<SimBackend*>(p.backend.get());
  auto mission_done = [&] {
    return p.goals_mode ? p.planning_task.done.load(std::memory_order_acquire)
                        : p.nav_task.follower.done();
  };
  auto finished = [&](core::TimeNs t) {
    if (!stop_when_done || !mission_done()) return false;
    if (done_at < 0) done_at = t;
    // The simulated mission's end is the simulator's to judge (the true body at rest).
    const bool at_rest = sim != nullptr && sim->at_rest();
    // A robot at rest flushes its chunk queue (flush_after_still); the run waits for the
    // last chunks' structure detection, within a bound.
    const bool settled = (at_rest && t - done_at > core::from_ms(200)) || t - done_at > settle;
    return (settled && p.chunk_task.idle()) || t - done_at > drain_limit;
  };
  auto distance = [&] {
    return sim != nullptr ? sim->plant().distance() : p.drive_task->odometry_distance;
  };
  auto progress = [&](core::TimeNs t, core::TimeNs wall) {
    double share = p.nav_task.follower.progress();
    if (p.goals_mode) {  // settled goals plus the share of the one in progress
      const GoalStatus gs = p.planning_task.goal_out.load();
      share = (static_cast<double>(gs.settled) + (gs.active != 0 ? gs.share : 0.0)) /
              static_cast<double>(std::max<std::uint32_t>(1, gs.total));
    }
    write_progress(core::to_seconds(t), options.duration_s, distance(), share,
                   core::to_seconds(wall));
  };

  if (sim != nullptr && !options.lidar_capture.empty()) {
    std::string why;
    if (!sim->capture_lidar(options.lidar_capture, 2.0, why)) {
      core::log(core::LogLevel::kWarn, "lidar capture: %s", why.c_str());
    }
  }
  hal::Clock& dev_clock = *p.dev().clock;
  if (p.realtime) {
    ErrorText error;
    const RealtimeOptions rt{config_.params.lock_memory, config_.params.sched_fifo};
    if (!p.scheduler.start_realtime(dev_clock, rt, error)) {
      core::log(core::LogLevel::kError, "%s", error.text);
      summary.stopped_early = true;
      return summary;
    }
    p.mission_t0 = dev_clock.now();
    p.backend->start(p.mission_t0);
  }
  if (p.control_open) p.control_server.start(p.control);
  // Start barrier: from here on the arenas refuse every request.
  for (core::Arena* a : p.arenas) a->seal();
  call_hook(hooks, &RunHooks::on_start);
  const core::TimeNs wall0 = p.host_clock.now();
  core::TimeNs next_progress = progress_period;

  if (p.realtime) {
    p.scheduler.release(dev_clock);
    core::TimeNs elapsed = 0;
    const core::TimeNs startup = core::from_seconds(config_.robot.control.startup_timeout);
    bool up = !p.real_devices;
    while (elapsed < duration) {
      dev_clock.sleep_until(dev_clock.now() + std::min(core::from_ms(100), duration - elapsed));
      elapsed = p.host_clock.now() - wall0;
      if (poll_signals(options, p.scheduler)) {
        summary.stopped_early = true;
        break;
      }
      if (!up) {
        // Bring-up: every device delivers and every drive comes up within the timeout.
        up = devices_up(nullptr, 0);
        if (up) {
          std::fprintf(stdout, "strider: every device up after %.1f s; %s\n",
                       core::to_seconds(elapsed),
                       config_.robot.control.socket.empty()
                           ? "no control socket: motion stays disabled"
                           : "motion waits for an enable (strider ctl SOCKET enable)");
          std::fflush(stdout);
        } else if (elapsed > startup) {
          summary.startup_failed = true;
          (void)devices_up(summary.failure, sizeof summary.failure);
          break;
        }
      }
      if (finished(elapsed)) break;
      if (options.progress && elapsed >= next_progress && elapsed < duration) {
        next_progress += progress_period;
        progress(elapsed, elapsed);
      }
    }
    call_hook(hooks, &RunHooks::on_stop);
    if (p.real_devices) shut_down();
    // End of the steady state; joining the threads (teardown) frees their thread state.
    p.scheduler.stop();
    if (p.real_devices) {
      // Leave the drives without torque and quiet (CiA 402 disable voltage and NMT
      // pre-operational; ODrive idle), and the motor enable line low.
      p.can_task.drives->release();
      (void)p.dev().motor_enable->write(false);
    }
    p.backend->stop();
    const core::TimeNs ran = p.host_clock.now() - wall0;
    summary.sim_time_s = core::to_seconds(ran);
    summary.ticks = static_cast<std::uint64_t>(ran / tick);
  } else {
    hal::Clock& clock = *p.backend->lockstep_clock();
    const auto total_ticks = static_cast<std::uint64_t>(duration / tick);
    const std::uint64_t ticks_per_slice = std::max<std::uint64_t>(1, core::kNsPerS / tick / 10);
    std::uint64_t done = 0;
    while (done < total_ticks) {
      const std::uint64_t n = std::min(ticks_per_slice, total_ticks - done);
      p.scheduler.run_lockstep(clock, p.host_clock, n);
      done += n;
      if (poll_signals(options, p.scheduler)) {
        summary.stopped_early = true;
        break;
      }
      const core::TimeNs t = static_cast<core::TimeNs>(done) * tick;
      if (finished(t)) break;
      if (options.progress && t >= next_progress && done < total_ticks) {
        next_progress += progress_period;
        progress(t, p.host_clock.now() - wall0);
      }
    }
    call_hook(hooks, &RunHooks::on_stop);
    summary.ticks = done;
    summary.sim_time_s = core::to_seconds(static_cast<core::TimeNs>(done) * tick);
  }
  if (p.control_open) p.control_server.stop();
  // What perception found, for the report and the map (after the steady state).
  p.door_detections.clear();
  p.stair_detections.clear();
  for (std::size_t i = 0; i < p.structures.door_count(); ++i) {
    const perception::Door& d = p.structures.doors()[i];
    p.door_detections.push_back({d.x, d.y, d.yaw, d.width, d.score});
  }
  for (std::size_t i = 0; i < p.structures.stair_count(); ++i) {
    const perception::Stairs& s = p.structures.stairs()[i];
    if (!perception::confirmed(s, p.perception_out.camera_confirm_frames)) continue;
    p.stair_detections.push_back(
        {s.x, s.y, s.yaw, static_cast<double>(s.steps), s.score, s.sensors, s.camera_frames});
  }
  summary.route_done = mission_done();
  summary.wall_time_s = core::to_seconds(p.host_clock.now() - wall0);
  summary.realtime_factor =
      summary.wall_time_s > 0.0 ? summary.sim_time_s / summary.wall_time_s : 0.0;
  return summary;
}

bool Runtime::devices_up(char* why, std::size_t size) const {
  const Parts& p = *parts_;
  bool up = true;
  std::size_t len = 0;
  auto say = [&](const char* piece) {
    up = false;
    if (why == nullptr || len + 1 >= size) return;
    const int n = std::snprintf(why + len, size - len, "%s%s", len > 0 ? "; " : "", piece);
    if (n > 0) len = std::min(size - 1, len + static_cast<std::size_t>(n));
  };
  char detail[256];
  char piece[512];
  for (std::size_t i = 0; i < p.health_task.count; ++i) {
    const HealthTask::Watch& w = p.health_task.watches[i];
    if (*w.last_stamp >= 0) continue;
    p.backend->describe(w.name, detail, sizeof detail);
    std::snprintf(piece, sizeof piece, "%s sent nothing within %.1f s (%s)", w.name,
                  config_.robot.control.startup_timeout, detail);
    say(piece);
  }
  const hal::WheelDrives& m = *p.can_task.drives;
  const core::TimeNs now = p.dev().clock->now();
  if (!m.all_ready(now, false)) {
    for (std::size_t i = 0; i < m.drive_count(); ++i) {
      const hal::AxisStatus a = m.axis(i);
      if (a.phase == hal::AxisPhase::kOperational) continue;
      std::snprintf(piece, sizeof piece,
                    "drive node %u on %s is %s (no heartbeat or configuration answer)",
                    static_cast<unsigned>(m.node_id(i)), config_.robot.can.interface_name.c_str(),
                    hal::axis_phase_name(a.phase));
      say(piece);
    }
  }
  return up;
}

void Runtime::shut_down() {
  Parts& p = *parts_;
  // Decelerate to a stop at the limits, then the caller disables the drives.
  hal::Clock& clock = *p.dev().clock;
  p.events.record(clock.now(), EventKind::kShutdown);
  p.drive_task->request_shutdown();
  const core::TimeNs deadline =
      clock.now() + core::from_seconds(2.0 * config_.robot.safety.quick_stop_time + 0.5);
  while (!p.drive_task->shutdown_done() && clock.now() < deadline) {
    clock.sleep_until(clock.now() + core::from_ms(20));
  }
}

}  // namespace strider::app
