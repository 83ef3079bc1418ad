#include "sim_backend.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "drive_setup.hpp"
#include "sensor_info.hpp"
#include "tasks.hpp"

namespace strider::app {

SimBackend::SimBackend(const MissionConfig& config, std::uint64_t seed, bool realtime)
    : config_(config), seed_(seed), realtime_(realtime) {}

SimBackend::~SimBackend() {
  stop();
}

bool SimBackend::at_rest() const {
  const hal::sim::BodyState b = body_.state();
  return std::fabs(b.speed) < 0.01 && std::fabs(b.yaw_rate) < 0.02;
}

// The plant's step hook: the fault schedule, the wire's bytes, and the ground-truth "robot at
// rest" marker that the report times safe stops with.
void SimBackend::step_hook(void* ctx, core::TimeNs now) {
  auto& s = *static_cast<SimBackend*>(ctx);
  s.faults_.step(now);
  if (s.wire_.active()) s.wire_.step(now);
  const hal::sim::BodyState b = s.body_.state();
  const bool moving = std::fabs(b.speed) > 0.02 || std::fabs(b.yaw_rate) > 0.05;
  if (s.was_moving_ && !moving && s.events_ != nullptr) {
    s.events_->record(now, EventKind::kRobotAtRest);
  }
  s.was_moving_ = moving;
}

bool SimBackend::open(core::Arena& arena, ErrorText& error) {
  const RobotConfig& rc = config_.robot;
  const WorldConfig& wc = config_.world;
  hal::sim::SpecError spec_error;
  if (!world_.init(arena, wc.spec, &spec_error)) {
    error.set("init: world %s: %s %s", wc.file.c_str(), spec_error.key.c_str(),
              spec_error.what.c_str());
    return false;
  }
  body_.set_pose(wc.start);
  devices_.clock = realtime_ ? static_cast<hal::Clock*>(&host_clock_) : &clock_;
  devices_.start = wc.start;
  devices_.min_x = world_.min_x();
  devices_.min_y = world_.min_y();
  devices_.max_x = world_.max_x();
  devices_.max_y = world_.max_y();

  // A real device has no place in a simulated world: refused by name, never simulated instead.
  const char* real = nullptr;
  if (rc.coronal_lidar && rc.coronal_lidar->backend == "linux") real = "coronal_lidar";
  if (rc.horizontal_lidar && rc.horizontal_lidar->backend == "linux") real = "horizontal_lidar";
  if (rc.spinning_lidar && rc.spinning_lidar->backend == "linux") real = "spinning_lidar";
  if (rc.rgbd && rc.rgbd->backend == "linux") real = "rgbd";
  if (rc.imu.backend == "linux") real = "imu";
  if (real != nullptr) {
    error.set(
        "init: %s: sensors.%s: backend linux reads the real device; a simulated mission runs "
        "sim or wire (a mission without a world runs the real robot, docs/robot.md)",
        rc.file.c_str(), real);
    return false;
  }
  if (rc.can.backend != "sim" || rc.estop.backend != "sim" || rc.motor_enable.backend != "sim") {
    error.set(
        "init: %s: a simulated mission needs can.backend and the gpio backends 'sim' "
        "(a mission without a world drives SocketCAN / libgpiod, docs/robot.md)",
        rc.file.c_str());
    return false;
  }
  return open_sensors(arena, error) && open_drives(arena, error);
}

bool SimBackend::open_sensors(core::Arena& arena, ErrorText& error) {
  const RobotConfig& rc = config_.robot;
  hal::Clock& dev_clock = *devices_.clock;
  const hal::sim::RangeNoise range_noise{rc.sim.range_sigma_near, rc.sim.range_sigma_far,
                                         rc.sim.range_near_limit, rc.sim.grazing_deg};
  std::string wire_error;  // why a `backend: wire` sensor could not be set up
  auto failed = [&](const char* what) {
    if (!wire_error.empty()) {
      error.set("init: %s: %s", rc.file.c_str(), wire_error.c_str());
    } else {
      error.set("init: %s buffers", what);
    }
    return false;
  };
  const std::optional<ScannerConfig>* scanner_configs[2] = {&rc.coronal_lidar,
                                                            &rc.horizontal_lidar};
  const char* scanner_names[2] = {"coronal_lidar", "horizontal_lidar"};
  for (int k = 0; k < 2; ++k) {
    if (!*scanner_configs[k]) continue;
    const ScannerConfig& c = **scanner_configs[k];
    const std::size_t id = devices_.scanner_count;
    hal::sim::SimScannerConfig sc;
    sc.info = scanner_info(c);
    sc.mount = c.mount.pose();
    sc.noise = range_noise;
    sc.seed = seed_ * 1000 + id;
    std::optional<hal::sim::SimLaserScanner>& slot = scanners_[id];
    slot.emplace(sc, dev_clock, world_, body_);
    if (!slot->init(arena)) return failed(scanner_names[k]);
    slot->set_cost(&cost_);
    hal::LaserScanner* device = &*slot;
    if (c.backend == "wire") {
      device =
          wire_.add_scanner(arena, dev_clock, *slot, body_, sc.info, scanner_names[k], wire_error);
      if (device == nullptr) return failed(scanner_names[k]);
    }
    devices_.scanners[devices_.scanner_count++] = {device, sc.mount, scanner_names[k]};
  }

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
    lc.seed = seed_ * 1000 + 10;
    lc.clockwise = c.backend == "wire";  // the wire's packets come in the sensors' own order
    lidar_.emplace(lc, dev_clock, world_, body_);
    lidar_->set_cost(&cost_);
    if (!lidar_->init(arena)) return failed("spinning lidar");
    hal::SpinningLidar* device = &*lidar_;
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
      device = wire_.add_lidar(arena, dev_clock, *lidar_, c.model, elevations, lc.azimuth_step_deg,
                               lc.range_min, lc.range_max, wire_error);
      if (device == nullptr) return failed("spinning lidar");
    }
    devices_.lidar = device;
    devices_.lidar_mount = lc.mount;
  }

  if (rc.rgbd) {
    const RgbdConfig& c = *rc.rgbd;
    hal::sim::SimRgbdConfig cc;
    cc.intrinsics = c.intrinsics();
    cc.rate_hz = static_cast<float>(c.rate_hz);
    cc.range_max = static_cast<float>(c.range_max);
    cc.mount = c.mount.pose();
    cc.depth_noise_k = rc.sim.depth_noise_k;
    cc.seed = seed_ * 1000 + 20;
    rgbd_.emplace(cc, dev_clock, world_, body_);
    rgbd_->set_cost(&cost_);
    if (!rgbd_->init(arena)) {
      error.set("init: camera buffers");
      return false;
    }
    devices_.rgbd = &*rgbd_;
  }

  hal::sim::SimImuConfig ic;
  ic.rate_hz = static_cast<float>(rc.imu.rate_hz);
  ic.seed = seed_ * 1000 + 30;
  imu_.emplace(ic, dev_clock, body_);
  devices_.imu = &*imu_;
  if (rc.imu.backend == "wire") {
    devices_.imu = wire_.add_imu(arena, dev_clock, *imu_, body_, wire_error);
    if (devices_.imu == nullptr) return failed("imu");
  }

  // Safety lines: the simulated e-stop starts released (a real line is read, never assumed).
  estop_.emplace(dev_clock, false);
  if (!estop_->init(arena, 64)) {
    error.set("init: e-stop edge ring");
    return false;
  }
  devices_.estop = &*estop_;
  devices_.motor_enable = &motor_enable_;
  return true;
}

bool SimBackend::open_drives(core::Arena& arena, ErrorText& error) {
  const RobotConfig& rc = config_.robot;
  // CAN: the host endpoint and one simulated controller per wheel on the same bus.
  can_net_.emplace(*devices_.clock);
  devices_.can = can_net_->attach(arena, rc.can.rx_queue);
  if (devices_.can == nullptr) {
    error.set("init: CAN endpoint");
    return false;
  }
  const DriveLayout layout = drive_layout(rc);
  hal::sim::PlantWheel wheels[hal::sim::SimPlant::kMaxWheels];
  for (std::size_t i = 0; i < layout.count; ++i) {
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
  pc.seed = seed_ * 1000 + 40;
  // One true pose per 0.2 m or 0.25 rad, for the longest the mission may run.
  pc.trajectory_capacity =
      static_cast<std::size_t>(config_.duration_s * (rc.base.limits.max_linear / 0.2 +
                                                     rc.base.limits.max_angular / 0.25)) +
      64;
  pc.truth_capacity = static_cast<std::size_t>(config_.duration_s /
                                               core::to_seconds(hal::sim::SimPlant::kTruthPeriod)) +
                      64;
  if (!plant_.init(arena, pc, wheels, layout.count, world_, body_, *can_net_, 64, motor_enable_)) {
    error.set("init: simulated drives");
    return false;
  }
  plant_.set_cost(&cost_);
  // The simulated pose estimator (true pose plus the robot file's odometry errors), offered
  // for `localization.source: simulator` only (comparisons); missions run on the estimator.
  devices_.pose_source = &plant_.pose_source();
  return true;
}

bool SimBackend::connect(const AssemblyTargets& targets, ErrorText& error) {
  const RobotConfig& rc = config_.robot;
  events_ = targets.events;
  // Faults: resolve each target once.
  std::vector<FaultRecord> records;
  for (const FaultConfig& f : config_.faults) {
    FaultRecord r;
    r.config = f;
    r.start = core::from_seconds(f.at);
    r.end = core::from_seconds(f.at + f.duration);
    if (f.kind == FaultKind::kSensorDropout || f.kind == FaultKind::kNanRanges) {
      for (std::size_t i = 0; i < devices_.scanner_count; ++i) {
        if (f.sensor == devices_.scanners[i].name) r.sensor = &scanners_[i]->faults();
      }
      if (f.sensor == "spinning_lidar" && lidar_) r.sensor = &lidar_->faults();
      if (f.sensor == "rgbd" && rgbd_) r.sensor = &rgbd_->faults();
      if (f.sensor == "imu") r.sensor = &imu_->faults();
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
    if (f.kind == FaultKind::kHeartbeatLoss) r.drive = plant_.drive_index(f.node);
    records.push_back(r);
  }
  FaultInjector::Targets t{&*can_net_, &plant_, &*estop_};
  t.command_silence = &targets.nav->silenced;
  t.reenable = [](void* ctx) { static_cast<DriveTask*>(ctx)->request_enable(); };
  t.reenable_context = targets.drive;
  t.pose = targets.pose;
  // pose_jump: the simulator's pose jumps where the robot runs on it; else the wheel odometry
  // glitches, which the localizer must not follow.
  if (config_.params.localization.source != LocalizationConfig::Source::kSimulator) {
    t.odometry_jump = [](void* ctx, double dx, double dy, double dyaw) {
      static_cast<DriveTask*>(ctx)->request_odometry_jump(dx, dy, dyaw);
    };
  }
  faults_.init(std::move(records), t, 0);
  plant_.set_step_hook(&SimBackend::step_hook, this);
  if (!realtime_) clock_.set_stepper(&plant_, core::from_ms(1));
  return true;
}

void SimBackend::start(core::TimeNs mission_t0) {
  if (!realtime_) return;
  faults_.set_origin(mission_t0);
  plant_run_.store(true);
  plant_thread_ = std::thread([this] {
    // The simulated world runs at 1 kHz on the host clock, like hardware that does not wait.
    core::TimeNs next = host_clock_.now();
    while (plant_run_.load(std::memory_order_relaxed)) {
      plant_.step(host_clock_.now());
      next += core::from_ms(1);
      host_clock_.sleep_until(next);
    }
  });
}

void SimBackend::stop() {
  plant_run_.store(false);
  if (plant_thread_.joinable()) plant_thread_.join();
}

void SimBackend::write_report(JsonWriter& j) const {
  if (wire_.active()) wire_.write_report(j);  // the Linux drivers' own counters
}

}  // namespace strider::app
