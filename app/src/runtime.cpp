#include "strider/app/runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include "drive_setup.hpp"
#include "map_io.hpp"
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

namespace {

// The plant's step hook: the fault schedule, and the ground-truth "robot at rest" marker
// that the report times safe stops with.
struct StepHook {
  static void run(void* ctx, core::TimeNs now) {
    auto& p = *static_cast<Runtime::Parts*>(ctx);
    p.faults.step(now);
    if (p.wire.active()) p.wire.step(now);  // the simulated devices' bytes onto their wires
    const hal::sim::BodyState b = p.body.state();
    const bool moving = std::fabs(b.speed) > 0.02 || std::fabs(b.yaw_rate) > 0.05;
    if (p.was_moving && !moving) p.events.record(now, EventKind::kRobotAtRest);
    p.was_moving = moving;
  }
};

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
  hal::sim::SpecError spec_error;
  if (!p.world.init(p.hal_arena, wc.spec, &spec_error)) {
    error.set("init: world %s: %s %s", wc.file.c_str(), spec_error.key.c_str(),
              spec_error.what.c_str());
    return false;
  }
  p.body.set_pose(wc.start);
  if (!p.events.init(p.app_arena, 4096)) {
    error.set("init: event log");
    return false;
  }

  // The map picture's point counts: the world's extent at 5 cm, obstacles between 0.1 and 2 m.
  if (!p.map.init(p.perception_arena, p.world.min_x(), p.world.min_y(), p.world.max_x(),
                  p.world.max_y(), 0.05, 0.1F, 2.0F)) {
    error.set("init: map grid");
    return false;
  }

  // A real device has no place in a simulated world: refused by name, never simulated instead.
  {
    const char* real = nullptr;
    if (rc.coronal_lidar && rc.coronal_lidar->backend == "linux") real = "coronal_lidar";
    if (rc.horizontal_lidar && rc.horizontal_lidar->backend == "linux") real = "horizontal_lidar";
    if (rc.spinning_lidar && rc.spinning_lidar->backend == "linux") real = "spinning_lidar";
    if (rc.rgbd && rc.rgbd->backend == "linux") real = "rgbd";
    if (rc.imu.backend == "linux") real = "imu";
    if (real != nullptr) {
      error.set(
          "init: %s: sensors.%s: backend linux reads the real device; a simulated mission runs "
          "sim or wire (check the device with `strider sensor-check robot --robot %s --sensor %s`)",
          rc.file.c_str(), real, rc.file.c_str(), real);
      return false;
    }
  }

  // Sensors. Each gets its own noise stream derived from the mission seed.
  const hal::sim::RangeNoise range_noise{rc.sim.range_sigma_near, rc.sim.range_sigma_far,
                                         rc.sim.range_near_limit, rc.sim.grazing_deg};
  std::uint16_t sensor_id = 0;
  std::string wire_error;  // why a `backend: wire` sensor could not be set up
  auto scanner = [&](std::optional<hal::sim::SimLaserScanner>& slot, const ScannerConfig& c,
                     const char* name) {
    hal::sim::SimScannerConfig sc;
    sc.info = scanner_info(c);
    sc.mount = c.mount.pose();
    sc.noise = range_noise;
    sc.seed = seed * 1000 + sensor_id;
    slot.emplace(sc, dev_clock, p.world, p.body);
    if (!slot->init(p.hal_arena)) return false;
    hal::LaserScanner* device = &*slot;
    if (c.backend == "wire") {
      device = p.wire.add_scanner(p.hal_arena, dev_clock, *slot, p.body, sc.info, name, wire_error);
      if (device == nullptr) return false;
    }
    return p.scan_task.add(p.perception_arena, *device, sc.mount, sensor_id++, name);
  };
  auto wire_failed = [&](const char* what) {
    if (!wire_error.empty()) {
      error.set("init: %s: %s", rc.file.c_str(), wire_error.c_str());
    } else {
      error.set("init: %s buffers", what);
    }
    return false;
  };
  if (rc.coronal_lidar && !scanner(p.coronal, *rc.coronal_lidar, "coronal_lidar")) {
    return wire_failed("coronal lidar");
  }
  if (rc.horizontal_lidar && !scanner(p.horizontal, *rc.horizontal_lidar, "horizontal_lidar")) {
    return wire_failed("horizontal lidar");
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
  hal::PoseSource& pose_source = p.plant.pose_source();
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
  p.chunk_task.stream = &p.stream;
  p.chunk_task.history = &p.pose_history;
  p.chunk_task.detector = &p.detector;
  p.chunk_task.structures = &p.structures;
  p.chunk_task.labeler = &p.labeler;
  p.chunk_task.cpu_clock = &p.host_clock;
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    p.scan_task.slots[i].gate.configure(config_.params.streaming.scanner_gate);
  }
  p.scan_task.history = &p.pose_history;
  p.scan_task.stream = &p.stream;
  p.scan_task.map = &p.map;
  p.scan_task.events = &p.events;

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
    lc.noise = range_noise;
    lc.seed = seed * 1000 + 10;
    lc.clockwise = c.backend == "wire";  // the wire's packets come in the sensors' own order
    p.lidar.emplace(lc, dev_clock, p.world, p.body);
    if (!p.lidar->init(p.hal_arena)) return wire_failed("spinning lidar");
    hal::SpinningLidar* device = &*p.lidar;
    if (c.backend == "wire") {
      // The simulated lidar's channels, evenly from fov_min to fov_max, in firing order.
      std::vector<float> elevations(c.channels);
      for (std::size_t ch = 0; ch < c.channels; ++ch) {
        elevations[ch] = static_cast<float>(
            c.channels > 1
                ? c.fov_min_deg + (c.fov_max_deg - c.fov_min_deg) * static_cast<double>(ch) /
                                      static_cast<double>(c.channels - 1)
                : c.fov_min_deg);
      }
      device = p.wire.add_lidar(p.hal_arena, dev_clock, *p.lidar, c.model, elevations,
                                lc.azimuth_step_deg, lc.range_min, lc.range_max, wire_error);
      if (device == nullptr) return wire_failed("spinning lidar");
    }
    if (!p.lidar_task.init(p.perception_arena, *device, lc.mount))
      return wire_failed("spinning lidar");
    p.lidar_task.history = &p.pose_history;
    p.lidar_task.stream = &p.stream;
    p.lidar_task.gate.configure(config_.params.streaming.lidar_gate);
    p.lidar_task.map = &p.map;
    p.lidar_task.events = &p.events;
  }

  if (rc.rgbd) {
    const RgbdConfig& c = *rc.rgbd;
    hal::sim::SimRgbdConfig cc;
    cc.intrinsics = c.intrinsics();
    cc.rate_hz = static_cast<float>(c.rate_hz);
    cc.range_max = static_cast<float>(c.range_max);
    cc.mount = c.mount.pose();
    cc.depth_noise_k = rc.sim.depth_noise_k;
    cc.seed = seed * 1000 + 20;
    p.rgbd.emplace(cc, dev_clock, p.world, p.body);
    if (!p.rgbd->init(p.hal_arena) || !p.camera_task.init(p.perception_arena, *p.rgbd)) {
      error.set("init: camera buffers");
      return false;
    }
    const StairVisionConfig& sv = config_.params.stair_vision;
    if (sv.enabled) {
      const hal::CameraIntrinsics& k = p.rgbd->intrinsics();
      std::string why;
      if (!p.stair_ring.init(p.perception_arena, sv.ring_frames,
                             static_cast<std::size_t>(k.width) * k.height) ||
          !p.stair_task.init(p.perception_arena, k, sv.model, sv.vision, &why)) {
        error.set("init: stair vision: %s", why.empty() ? "arena too small" : why.c_str());
        return false;
      }
      if (sv.rule_set) p.stair_task.classifier.set_rule(sv.rule, sv.margin);
      p.camera_task.stairs = &p.stair_ring;
      p.stair_task.ring = &p.stair_ring;
      p.chunk_task.camera_stairs.detections = &p.stair_task.detections;
      p.perception_out.camera_confirm_frames = sv.confirm_frames;
    }
  }

  hal::sim::SimImuConfig ic;
  ic.rate_hz = static_cast<float>(rc.imu.rate_hz);
  ic.seed = seed * 1000 + 30;
  p.imu.emplace(ic, dev_clock, p.body);
  hal::Imu* imu_device = &*p.imu;
  if (rc.imu.backend == "wire") {
    imu_device = p.wire.add_imu(p.hal_arena, dev_clock, *p.imu, p.body, wire_error);
    if (imu_device == nullptr) return wire_failed("imu");
  }
  if (!p.imu_task.init(p.app_arena, *imu_device, rc.imu.rate_hz, core::from_us(kImuPeriodUs))) {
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
  p.estop_task.events = &p.events;

  // The simulated mission runs the drive stack against simulated controllers on a simulated
  // bus; the Linux backends drive real hardware through `strider drive-test` instead.
  if (rc.can.backend != "sim" || rc.estop.backend != "sim" || rc.motor_enable.backend != "sim") {
    error.set(
        "init: %s: a simulated mission needs can.backend and the gpio backends 'sim' "
        "(use `strider drive-test` for SocketCAN / libgpiod)",
        rc.file.c_str());
    return false;
  }
  // CAN: the host endpoint and one simulated controller per wheel on the same bus.
  p.can_net.emplace(dev_clock);
  p.can = p.can_net->attach(p.hal_arena, rc.can.rx_queue);
  if (p.can == nullptr) {
    error.set("init: CAN endpoint");
    return false;
  }
  const DriveLayout layout = drive_layout(rc);
  hal::sim::PlantWheel wheels[hal::sim::SimPlant::kMaxWheels];
  const std::size_t n_wheels = layout.count;
  for (std::size_t i = 0; i < n_wheels; ++i) {
    hal::sim::PlantWheel& w = wheels[i];
    w.drive.node_id = layout.axes[i].node_id;
    w.drive.time_constant = rc.sim.drive_time_constant;
    w.odrive = layout.odrive;
    w.counts_per_rad = layout.native_per_rad;
    w.direction = layout.axes[i].direction;
    w.left = layout.left[i];
  }
  hal::sim::PlantConfig pc;
  pc.wheel_radius = rc.base.wheel_radius;
  pc.effective_track = rc.base.track_width * rc.base.skid_multiplier;
  pc.half_length = 0.5 * rc.base.length;
  pc.half_width = 0.5 * rc.base.width;
  pc.collision_height = rc.sim.collision_height;
  pc.odometry = {rc.sim.odometry_scale_error, rc.sim.odometry_yaw_drift, rc.sim.pose_xy_noise,
                 rc.sim.pose_yaw_noise};
  pc.seed = seed * 1000 + 40;
  // One true pose per 0.2 m or 0.25 rad, for the longest the mission may run.
  pc.trajectory_capacity =
      static_cast<std::size_t>(config_.duration_s * (rc.base.limits.max_linear / 0.2 +
                                                     rc.base.limits.max_angular / 0.25)) +
      64;
  if (!p.plant.init(p.hal_arena, pc, wheels, n_wheels, p.world, p.body, *p.can_net, 64,
                    p.motor_enable)) {
    error.set("init: simulated drives");
    return false;
  }
  p.can_task.bus = p.can;
  p.can_task.events = &p.events;
  p.can_task.drives = init_drive_master(p.masters, *p.can, rc, layout, error);
  if (p.can_task.drives == nullptr) return false;

  p.drive_task.emplace(rc.base.limits);
  DriveTask& d = *p.drive_task;
  d.kinematics = {rc.base.wheel_radius, rc.base.track_width * rc.base.skid_multiplier,
                  1.2 * rc.base.limits.max_linear / rc.base.wheel_radius};
  std::copy(layout.left, layout.left + n_wheels, d.left);
  d.can = &p.can_task;
  d.estop = &p.estop_task;
  d.health = &p.health_task;
  d.motor_enable = &p.motor_enable;
  d.events = &p.events;
  d.slip_limit = rc.safety.control_slip_limit;
  d.quick_stop_time = core::from_seconds(rc.safety.quick_stop_time);
  d.control_slips = &p.scheduler.group_slips(kControl);
  p.estop_task.drives = p.can_task.drives;
  p.estop_task.clock = &dev_clock;

  nav::FollowerParams fp;
  fp.speed = config_.speed;
  fp.max_yaw_rate = std::min(0.8, rc.base.limits.max_angular);
  std::vector<nav::Waypoint> route;
  for (const auto& w : wc.route) route.push_back({w[0], w[1]});
  if (!p.nav_task.follower.init(p.nav_arena, route.size(), fp) ||
      !p.nav_task.follower.set_route({wc.start.x, wc.start.y}, route.data(), route.size())) {
    error.set("init: route follower");
    return false;
  }
  p.nav_task.pose.source = &pose_source;
  p.nav_task.drive = &d;
  p.nav_task.events = &p.events;
  p.goals_mode = config_.navigate == MissionConfig::Navigate::kGoals;
  if (p.goals_mode && !init_navigation(rc, wc, pose_source, error)) return false;

  // Faults: resolve each target once.
  std::vector<FaultRecord> records;
  for (const FaultConfig& f : config_.faults) {
    FaultRecord r;
    r.config = f;
    r.start = core::from_seconds(f.at);
    r.end = core::from_seconds(f.at + f.duration);
    if (f.kind == FaultKind::kSensorDropout || f.kind == FaultKind::kNanRanges) {
      if (f.sensor == "coronal_lidar" && p.coronal) r.sensor = &p.coronal->faults();
      if (f.sensor == "horizontal_lidar" && p.horizontal) r.sensor = &p.horizontal->faults();
      if (f.sensor == "spinning_lidar" && p.lidar) r.sensor = &p.lidar->faults();
      if (f.sensor == "rgbd" && p.rgbd) r.sensor = &p.rgbd->faults();
      if (f.sensor == "imu") r.sensor = &p.imu->faults();
      if (r.sensor == nullptr) {
        error.set("init: fault on absent sensor '%s'", f.sensor.c_str());
        return false;
      }
      // A wire sensor's faults belong to its simulated device (a silent or garbled line), which
      // the fault schedule does not drive yet: refused rather than silently ignored.
      const bool wire = (f.sensor == "coronal_lidar" && rc.coronal_lidar &&
                         rc.coronal_lidar->backend == "wire") ||
                        (f.sensor == "horizontal_lidar" && rc.horizontal_lidar &&
                         rc.horizontal_lidar->backend == "wire") ||
                        (f.sensor == "spinning_lidar" && rc.spinning_lidar &&
                         rc.spinning_lidar->backend == "wire") ||
                        (f.sensor == "imu" && rc.imu.backend == "wire");
      if (wire) {
        error.set("init: %s: fault on '%s': sensor faults are not supported with backend: wire",
                  config_.file.c_str(), f.sensor.c_str());
        return false;
      }
    }
    if (f.kind == FaultKind::kHeartbeatLoss) r.drive = p.plant.drive_index(f.node);
    records.push_back(r);
  }
  FaultInjector::Targets targets{&*p.can_net, &p.plant, &*p.estop_line};
  targets.command_silence = &p.nav_task.silenced;
  targets.reenable = [](void* ctx) { static_cast<DriveTask*>(ctx)->request_enable(); };
  targets.reenable_context = &d;
  p.faults.init(std::move(records), targets, 0);
  p.plant.set_step_hook(&StepHook::run, &p);
  if (!p.realtime) p.clock.set_stepper(&p.plant, core::from_ms(1));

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
    else if (n == "navigate")
      fn = bind_task<NavTask, &NavTask::run>(p.nav_task);
    else if (n == "can_io")
      fn = bind_task<CanTask, &CanTask::run>(p.can_task);
    else if (n == "drive")
      fn = bind_task<DriveTask, &DriveTask::run>(*p.drive_task);
    else if (n == "pose_history")
      fn = bind_task<PoseFeedTask, &PoseFeedTask::run>(p.pose_feed_task);
    else if (n == "chunking")
      fn = bind_task<ChunkTask, &ChunkTask::run>(p.chunk_task);
    else if (n == "scan_ingest") {
      if (p.scan_task.count == 0) continue;
      fn = bind_task<ScanTask, &ScanTask::run>(p.scan_task);
    } else if (n == "rgbd") {
      if (!p.rgbd) continue;
      fn = bind_task<CameraTask, &CameraTask::run>(p.camera_task);
    } else if (n == "stair_vision") {
      if (p.stair_task.ring == nullptr) continue;
      fn = bind_task<StairVisionTask, &StairVisionTask::run>(p.stair_task);
    } else if (n == "lidar_ingest") {
      if (!p.lidar) continue;
      fn = bind_task<LidarTask, &LidarTask::run>(p.lidar_task);
    } else if (n == "health") {
      fn = bind_task<HealthTask, &HealthTask::run>(p.health_task);
    } else if (n == "mapping") {
      if (!p.goals_mode) continue;
      fn = bind_task<PlanningTask, &PlanningTask::run_mapping>(p.planning_task);
    } else if (n == "local_plan") {
      if (!p.goals_mode) continue;
      fn = bind_task<PlanningTask, &PlanningTask::run_navigation>(p.planning_task);
    }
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
  if (p.lidar) {
    p.health_task.watch("spinning_lidar", &p.lidar_task.last_stamp,
                        core::from_seconds(3.0 / rc.spinning_lidar->rate_hz) + core::from_ms(100));
  }
  if (p.rgbd) {
    p.health_task.watch("rgbd", &p.camera_task.last_stamp,
                        core::from_seconds(3.0 / rc.rgbd->rate_hz) + core::from_ms(25));
  }
  p.health_task.watch("imu", &p.imu_task.last_stamp,
                      core::from_seconds(5.0 / rc.imu.rate_hz) + core::from_ms(10));

  return p.scheduler.configure(core::from_us(config_.params.base_tick_us), p.groups,
                               {p.tasks, p.task_count}, error);
}

bool Runtime::init_navigation(const RobotConfig& rc, const WorldConfig& wc,
                              hal::PoseSource& pose_source, ErrorText& error) {
  Parts& p = *parts_;
  const NavigationConfig& nc = config_.params.navigation;
  // The map covers the world with a margin; the costmaps share its lattice.
  perception::OccupancyParams mp = nc.mapping;
  mp.origin_x = p.world.min_x() - nc.map_margin;
  mp.origin_y = p.world.min_y() - nc.map_margin;
  mp.nx = static_cast<int>(
      std::ceil((p.world.max_x() - p.world.min_x() + 2 * nc.map_margin) / mp.resolution));
  mp.ny = static_cast<int>(
      std::ceil((p.world.max_y() - p.world.min_y() + 2 * nc.map_margin) / mp.resolution));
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
      !p.navigator.init(p.nav_arena, wc.goals.size(), nc.navigator, p.planner, p.dwa)) {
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
  if (rc.rgbd) {
    per_cycle += static_cast<std::size_t>(rc.rgbd->width / nc.depth_stride + 1) *
                 static_cast<std::size_t>(rc.rgbd->height / nc.depth_stride + 1);
  }
  if (!p.map_feed.init(p.perception_arena, 8 * per_cycle + 1024)) {
    error.set("init: map feed ring");
    return false;
  }
  p.scan_task.feed = &p.map_feed;
  if (rc.rgbd) {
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
  const std::size_t hal = p.hal_arena.bytes() + sizeof(p.clock) + sizeof(p.world) + sizeof(p.body) +
                          sizeof(p.can_net) + sizeof(p.coronal) + sizeof(p.horizontal) +
                          sizeof(p.lidar) + sizeof(p.rgbd) + sizeof(p.imu) + sizeof(p.estop_line) +
                          sizeof(p.motor_enable) + sizeof(p.plant);
  const std::size_t perception = p.perception_arena.bytes() + sizeof(p.scan_task) +
                                 sizeof(p.lidar_task) + sizeof(p.camera_task) + sizeof(p.map) +
                                 sizeof(p.stream) + sizeof(p.pose_history) +
                                 sizeof(p.pose_feed_task) + sizeof(p.chunk_task);
  const std::size_t nav = p.nav_arena.bytes() + sizeof(p.drive_task) + sizeof(p.nav_task) +
                          sizeof(p.can_task) + sizeof(p.global_costmap) + sizeof(p.local_costmap) +
                          sizeof(p.planner) + sizeof(p.dwa) + sizeof(p.navigator) +
                          sizeof(p.planning_task);
  const std::size_t app = p.app_arena.bytes() + sizeof(Parts) -
                          (scheduler + hal - p.hal_arena.bytes()) -
                          (perception - p.perception_arena.bytes()) - (nav - p.nav_arena.bytes());
  return {{"scheduler", scheduler},
          {"hal.sim", hal},
          {"perception", perception},
          {"nav", nav},
          {"app", app}};
}

std::uint64_t Runtime::chunks_completed() const {
  return parts_->stream.last_chunk().sequence;
}

std::vector<Runtime::ChunkWork> Runtime::chunk_work() const {
  const ChunkTask& t = parts_->chunk_task;
  std::vector<ChunkWork> out;
  const std::size_t n = std::min(t.timing_count, ChunkTask::kTimings);
  for (std::size_t i = t.timing_count - n; i < t.timing_count; ++i) {
    const ChunkTiming& c = t.timings[i % ChunkTask::kTimings];
    out.push_back({static_cast<double>(c.build_ns) * 1e-3, static_cast<double>(c.detect_ns) * 1e-3,
                   static_cast<double>(c.label_ns) * 1e-3, c.fits});
  }
  return out;
}

std::uint64_t Runtime::structure_searches() const {
  return parts_->chunk_task.detections;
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
  // The mission ends early once the route is done and the robot has come to rest (or a few
  // seconds after the route is done, whatever the robot does).
  const core::TimeNs settle = core::from_seconds(3.0);
  const core::TimeNs drain_limit =
      core::from_seconds(3.0 + config_.params.streaming.flush_after_still + 5.0);
  core::TimeNs done_at = -1;
  auto mission_done = [&] {
    return p.goals_mode ? p.planning_task.done.load(std::memory_order_acquire)
                        : p.nav_task.follower.done();
  };
  auto finished = [&](core::TimeNs t) {
    if (!options.stop_when_done || !mission_done()) return false;
    if (done_at < 0) done_at = t;
    const hal::sim::BodyState b = p.body.state();
    const bool at_rest = std::fabs(b.speed) < 0.01 && std::fabs(b.yaw_rate) < 0.02;
    // A robot at rest flushes its chunk queue (flush_after_still); the run waits for the
    // last chunks' structure detection, within a bound.
    const bool settled = (at_rest && t - done_at > core::from_ms(200)) || t - done_at > settle;
    return (settled && p.chunk_task.idle()) || t - done_at > drain_limit;
  };
  auto progress = [&](core::TimeNs sim, core::TimeNs wall) {
    const double share =
        p.goals_mode ? static_cast<double>(p.planning_task.goals_settled.load()) /
                           static_cast<double>(std::max<std::size_t>(1, p.navigator.goal_count()))
                     : p.nav_task.follower.progress();
    write_progress(core::to_seconds(sim), options.duration_s, p.plant.distance(), share,
                   core::to_seconds(wall));
  };

  if (!options.lidar_capture.empty()) {
    std::string why;
    if (!p.wire.capture_lidar(options.lidar_capture, 2.0, why)) {
      core::log(core::LogLevel::kWarn, "lidar capture: %s", why.c_str());
    }
  }
  if (p.realtime) {
    ErrorText error;
    const RealtimeOptions rt{config_.params.lock_memory, config_.params.sched_fifo};
    if (!p.scheduler.start_realtime(p.host_clock, rt, error)) {
      core::log(core::LogLevel::kError, "%s", error.text);
      summary.stopped_early = true;
      return summary;
    }
    p.mission_t0 = p.host_clock.now();
    p.faults.set_origin(p.mission_t0);
    p.plant_run.store(true);
    p.plant_thread = std::thread([&p] {
      // The simulated world runs at 1 kHz on the host clock, like hardware that does not wait.
      core::TimeNs next = p.host_clock.now();
      while (p.plant_run.load(std::memory_order_relaxed)) {
        p.plant.step(p.host_clock.now());
        next += core::from_ms(1);
        p.host_clock.sleep_until(next);
      }
    });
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
      if (finished(elapsed)) break;
      if (options.progress && elapsed >= next_progress && elapsed < duration) {
        next_progress += progress_period;
        progress(elapsed, elapsed);
      }
    }
    // End of the steady state; joining the threads (teardown) frees their thread state.
    call_hook(hooks, &RunHooks::on_stop);
    p.scheduler.stop();
    p.plant_run.store(false);
    p.plant_thread.join();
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
      if (finished(sim)) break;
      if (options.progress && sim >= next_progress && done < total_ticks) {
        next_progress += progress_period;
        progress(sim, p.host_clock.now() - wall0);
      }
    }
    call_hook(hooks, &RunHooks::on_stop);
    summary.ticks = done;
    summary.sim_time_s = core::to_seconds(static_cast<core::TimeNs>(done) * tick);
  }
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

}  // namespace strider::app
