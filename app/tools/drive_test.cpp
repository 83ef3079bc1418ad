#include "drive_test.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "drive_report.hpp"
#include "drive_setup.hpp"
#include "drive_stack.hpp"
#include "json_writer.hpp"
#include "linux_backend.hpp"
#include "strider/app/config.hpp"
#include "strider/app/scheduler.hpp"
#include "strider/hal/linux/gpiod_lines.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/socket_can.hpp"
#include "strider/hal/linux/thread_priority.hpp"
#include "strider/hal/sim/sim_cia402.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_odrive.hpp"
#include "task_table.hpp"
#include "tasks.hpp"

namespace strider::app {

namespace {

constexpr const char* kDriveTestUsage =
    "usage: strider drive-test --robot ROBOT.yaml --out DIR [--duration SECONDS]\n"
    "                          [--speed M_PER_S] [--period SECONDS] [--reenable-every SECONDS]\n"
    "                          [--interface NAME]\n"
    "\n"
    "Runs the drive stack alone on the robot's real interfaces (can.backend socketcan; the\n"
    "e-stop and motor-enable lines on libgpiod, or sim for a bench without them), wheels off\n"
    "the ground: the static scheduler's e-stop, drive and CAN tasks in real time, commanded\n"
    "forward and back at --speed (default 0.2 m/s), reversing every --period (default 2 s).\n"
    "Motion starts once every drive is up and the e-stop released. After a safe stop motion\n"
    "resumes only on an enable; --reenable-every asks for one that often while stopped (the\n"
    "operator of a test stand), else the run stays stopped. Writes DIR/drive_report.json:\n"
    "protocol and bus counters, safety events and every e-stop press with its kernel edge\n"
    "time and the time the stop frames went out (docs/drive.md). SIGINT / SIGTERM end it.\n"
    "  --interface NAME   CAN interface instead of the robot file's\n";

constexpr const char* kSimDrivesUsage =
    "usage: strider sim-drives --robot ROBOT.yaml [--interface NAME] [--duration SECONDS]\n"
    "                          [--rt-priority N]\n"
    "\n"
    "Simulates the robot file's motor controllers (CiA 402 or ODrive, one per wheel node id)\n"
    "on a SocketCAN interface, stepping their motors at 1 kHz: a peer for drive-test without\n"
    "motors (the target test bed runs one on vcan0). Runs until SIGINT / SIGTERM or\n"
    "--duration, then prints its frame counters. --rt-priority runs it SCHED_FIFO N (above the\n"
    "robot's rate groups, as controllers are separate hardware).\n";

bool is_help(std::string_view a) {
  return a == "--help" || a == "-h";
}

int usage(std::FILE* err, const char* cmd, const std::string& what) {
  std::fprintf(err, "strider %s: %s (see `strider %s --help`)\n", cmd, what.c_str(), cmd);
  return 2;
}

// Prints the usage when any argument asks for help.
bool help_asked(int argc, const char* const* argv, const char* usage_text, std::FILE* out) {
  for (int i = 0; i < argc; ++i) {
    if (is_help(argv[i])) {
      std::fputs(usage_text, out);
      return true;
    }
  }
  return false;
}

// The robot file, with the interface overridden when given; false after printing the error.
bool load_robot_file(const char* cmd, const std::string& file, const std::string& iface,
                     std::FILE* err, RobotConfig& rc) {
  try {
    rc = load_robot(file);
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider %s: %s\n", cmd, e.what());
    return false;
  }
  if (!iface.empty()) rc.can.interface_name = iface;
  return true;
}

bool number(const char* s, double lo, double hi, double& out) {
  if (s == nullptr) return false;
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

core::TimeNs realtime_minus_monotonic() {
  timespec r{}, m{};
  clock_gettime(CLOCK_REALTIME, &r);
  clock_gettime(CLOCK_MONOTONIC, &m);
  return (static_cast<core::TimeNs>(r.tv_sec) - m.tv_sec) * core::kNsPerS + (r.tv_nsec - m.tv_nsec);
}

// The bench's stand-in for the navigator: forward and back, and the operator's enables.
struct ProfileTask {
  DriveTask* drive = nullptr;
  double speed = 0.2;
  core::TimeNs period = core::from_seconds(2.0);
  core::TimeNs reenable_every = -1;
  core::TimeNs t0 = -1, last_enable = -1;
  void run(core::TimeNs now) {
    if (t0 < 0) t0 = now;
    const bool back = ((now - t0) / period) % 2 == 1;
    drive->limiter.set_target({back ? -speed : speed, 0.0}, now);
    if (reenable_every > 0 && drive->chain.state() == nav::SafetyState::kSafeStop &&
        (last_enable < 0 || now - last_enable >= reenable_every)) {
      last_enable = now;
      drive->request_enable();
    }
  }
};

// Everything drive-test owns, built in place once.
struct Bench {
  core::Arena arena{"drive-test"};
  hal::linux_backend::LinuxClock clock;
  LinuxDriveDevices devices;  // the Linux backend's CAN interface and lines
  DriveMasters masters;
  EventLog events;
  EstopTask estop_task;
  CanTask can_task;
  std::optional<DriveTask> drive_task;
  ProfileTask profile;
  Scheduler scheduler;
  int readback_running = -1, readback_after = -1;  // motor enable read back; -1: not a line
};

bool write_report(const std::string& path, Bench& b, const RobotConfig& rc, core::TimeNs t0,
                  core::TimeNs clock_offset, std::FILE* err) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(err, "strider drive-test: cannot write %s\n", path.c_str());
    return false;
  }
  JsonWriter j(f);
  const hal::WheelDrives& m = *b.can_task.drives;
  const DriveTask& d = *b.drive_task;
  j.begin_object();
  j.field("robot", rc.file);
  j.field("protocol", m.protocol());
  j.field("interface", rc.can.interface_name);
  // CLOCK_REALTIME - CLOCK_MONOTONIC at start: kernel CAN timestamps (candump) are realtime,
  // the stamps here monotonic.
  j.field("realtime_minus_monotonic_ns", static_cast<std::int64_t>(clock_offset));
  j.field("start_monotonic_ns", static_cast<std::int64_t>(t0));
  write_socketcan_counters(j, b.devices.can().detailed());
  write_protocol_counters(j, b.masters, m);
  j.begin_array("drives");
  for (std::size_t i = 0; i < m.drive_count(); ++i) {
    const hal::AxisStatus a = m.axis(i);
    j.begin_object();
    j.field("node", static_cast<unsigned>(m.node_id(i)));
    j.field("phase", hal::axis_phase_name(a.phase));
    j.field("wheel_turns", a.position / (2.0 * M_PI));
    j.field("fault_code", static_cast<std::uint64_t>(a.fault_code));
    j.end_object();
  }
  j.end_array();
  j.begin_object("safety");
  write_chain_counters(j, d.chain);
  j.field("estop_presses", b.estop_task.presses.load());
  j.field("estop_read_failures", b.estop_task.read_failures);
  j.field("estop_edge_hook", b.estop_task.hooked);
  j.field("estop_thread_realtime", b.devices.estop_realtime());
  j.field("can_thread_realtime", b.devices.can().realtime());
  j.field("motor_enable_readback_running", b.readback_running);
  j.field("motor_enable_readback_after", b.readback_after);
  j.field("odometry_distance_m", d.odometry_distance);
  j.end_object();
  j.begin_array("estop");
  const std::size_t n = std::min(b.estop_task.press_count.load(), EstopTask::kMaxPresses);
  for (std::size_t i = 0; i < n; ++i) {
    const EstopTask::Press& p = b.estop_task.press_log[i];
    j.begin_object();
    j.field("edge_ns", static_cast<std::int64_t>(p.edge));
    j.field("sent_ns", static_cast<std::int64_t>(p.sent));
    j.end_object();
  }
  j.end_array();
  j.begin_array("events");
  for (std::size_t i = 0; i < b.events.size(); ++i) {
    const EventRecord& e = b.events[i];
    j.begin_object();
    j.field("t", core::to_seconds(e.at - t0));
    j.field("event", event_name(e.kind));
    if (e.subject[0] != '\0') j.field("subject", e.subject);
    if (e.value != 0.0) j.field("value", e.value);
    j.end_object();
  }
  j.end_array();
  j.end_object();
  j.finish();
  const bool ok = std::ferror(f) == 0;
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int cmd_drive_test(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals) {
  std::string robot_file, out_dir, iface;
  double duration = 1e6, speed = 0.2, period = 2.0, reenable = -1.0;
  if (help_asked(argc, argv, kDriveTestUsage, out)) return 0;
  for (int i = 0; i < argc; i += 2) {  // every option takes a value
    const std::string_view a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--robot" && v != nullptr) {
      robot_file = v;
    } else if (a == "--out" && v != nullptr) {
      out_dir = v;
    } else if (a == "--interface" && v != nullptr) {
      iface = v;
    } else if (a == "--duration") {
      if (!number(v, 0.1, 1e6, duration))
        return usage(err, "drive-test", "--duration needs seconds");
    } else if (a == "--speed") {
      if (!number(v, 0.0, 5.0, speed))
        return usage(err, "drive-test", "--speed needs m/s in [0, 5]");
    } else if (a == "--period") {
      if (!number(v, 0.1, 1e4, period)) return usage(err, "drive-test", "--period needs seconds");
    } else if (a == "--reenable-every") {
      if (!number(v, 0.05, 1e4, reenable)) {
        return usage(err, "drive-test", "--reenable-every needs seconds");
      }
    } else {
      return usage(err, "drive-test", "unknown or incomplete option '" + std::string(a) + "'");
    }
  }
  if (robot_file.empty() || out_dir.empty()) {
    return usage(err, "drive-test", "--robot ROBOT.yaml and --out DIR are required");
  }
  RobotConfig rc;
  if (!load_robot_file("drive-test", robot_file, iface, err, rc)) return 2;
  if (rc.can.backend != "socketcan") {
    std::fprintf(err, "strider drive-test: %s: robot.can.backend: expected socketcan, got '%s'\n",
                 robot_file.c_str(), rc.can.backend.c_str());
    return 2;
  }
  if (speed > rc.base.limits.max_linear) {
    return usage(err, "drive-test", "--speed above the robot's max_speed");
  }

  auto bench = std::make_unique<Bench>();
  Bench& b = *bench;
  ErrorText error;
  if (!b.events.init(b.arena, 4096)) {
    std::fprintf(err, "strider drive-test: event log allocation failed\n");
    return 1;
  }
  // The same devices and wiring as a mission on the real robot: the lines, the drive stack
  // (master, e-stop, CAN and drive tasks), then the CAN interface with the master's filters.
  if (!b.devices.open_lines(b.arena, rc, b.clock, err, error)) {
    std::fprintf(err, "strider drive-test: %s\n", error.text);
    return 1;
  }
  b.drive_task.emplace(rc.base.limits);
  DriveTask& d = *b.drive_task;
  if (!wire_drive_stack(rc, b.devices.can(), *b.devices.estop(), *b.devices.motor_enable(), b.clock,
                        b.scheduler, {b.estop_task, b.can_task, d, b.masters, b.events}, error) ||
      !b.devices.open_can(b.arena, rc, *b.can_task.drives, error)) {
    std::fprintf(err, "strider drive-test: %s\n", error.text);
    return 1;
  }
  const DriveLayout layout = drive_layout(rc);
  b.profile.drive = &d;
  b.profile.speed = speed;
  b.profile.period = core::from_seconds(period);
  b.profile.reenable_every = reenable > 0 ? core::from_seconds(reenable) : -1;

  // The task table's rows for these tasks; the navigator's row runs the profile.
  RateGroupSpec groups[2] = {
      {kGroupTable[kFast].name, core::from_us(kGroupTable[kFast].period_us), 80, -1},
      {kGroupTable[kControl].name, core::from_us(kGroupTable[kControl].period_us), 70, -1}};
  auto spec = [](const char* name, TaskFn fn) {
    const TaskRow& r = task_row(name);
    return TaskSpec{r.name,  r.group, core::from_us(r.period_us), core::from_us(r.budget_us),
                    r.order, fn};
  };
  const TaskSpec tasks[4] = {
      spec("estop", bind_task<EstopTask, &EstopTask::run>(b.estop_task)),
      spec("navigate", bind_task<ProfileTask, &ProfileTask::run>(b.profile)),
      spec("drive", bind_task<DriveTask, &DriveTask::run>(d)),
      spec("can_io", bind_task<CanTask, &CanTask::run>(b.can_task)),
  };
  if (!b.scheduler.configure(core::from_us(5000), groups, tasks, error) ||
      !b.scheduler.start_realtime(b.clock, RealtimeOptions{true, true}, error)) {
    std::fprintf(err, "strider drive-test: scheduler: %s\n", error.text);
    return 1;
  }
  const core::TimeNs offset = realtime_minus_monotonic();
  const core::TimeNs t0 = b.clock.now();
  std::fprintf(out, "strider drive-test: %s on %s, %zu %s axes; running\n", robot_file.c_str(),
               rc.can.interface_name.c_str(), layout.count, b.can_task.drives->protocol());
  std::fflush(out);
  b.arena.seal();
  b.scheduler.release(b.clock);
  while (b.clock.now() - t0 < core::from_seconds(duration)) {
    b.clock.sleep_until(b.clock.now() + core::from_ms(50));
    if (signals.stop_request != nullptr && *signals.stop_request != 0) break;
  }
  b.scheduler.stop();
  // The motor-enable line as the kernel has it, while the run held it and after releasing it.
  b.readback_running = b.devices.read_back_enable();
  // Leave the drives without torque and quiet.
  b.can_task.drives->release();
  (void)b.devices.motor_enable()->write(false);
  b.readback_after = b.devices.read_back_enable();
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const std::string path = out_dir + "/drive_report.json";
  if (!write_report(path, b, rc, t0, offset, err)) return 1;
  std::fprintf(out,
               "strider drive-test: %" PRIu64 " e-stop presses, %" PRIu64 " enables; report %s\n",
               b.estop_task.presses.load(), d.chain.enables(), path.c_str());
  b.devices.close();
  return 0;
}

int cmd_sim_drives(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals) {
  std::string robot_file, iface;
  double duration = 1e6, priority = 0;
  if (help_asked(argc, argv, kSimDrivesUsage, out)) return 0;
  for (int i = 0; i < argc; i += 2) {  // every option takes a value
    const std::string_view a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--robot" && v != nullptr) {
      robot_file = v;
    } else if (a == "--interface" && v != nullptr) {
      iface = v;
    } else if (a == "--duration") {
      if (!number(v, 0.1, 1e6, duration))
        return usage(err, "sim-drives", "--duration needs seconds");
    } else if (a == "--rt-priority") {
      if (!number(v, 1, 99, priority)) return usage(err, "sim-drives", "--rt-priority needs 1..99");
    } else {
      return usage(err, "sim-drives", "unknown or incomplete option '" + std::string(a) + "'");
    }
  }
  if (robot_file.empty()) return usage(err, "sim-drives", "--robot ROBOT.yaml is required");
  // Controllers are hardware that runs whatever the host's load: above its rate groups.
  if (priority > 0 && !hal::linux_backend::set_fifo_self(static_cast<int>(priority))) {
    std::fprintf(err, "strider sim-drives: warning: SCHED_FIFO %d refused; normal scheduling\n",
                 static_cast<int>(priority));
  }
  RobotConfig rc;
  if (!load_robot_file("sim-drives", robot_file, iface, err, rc)) return 2;
  const DriveLayout layout = drive_layout(rc);
  core::Arena arena("sim-drives");
  hal::linux_backend::LinuxClock clock;
  auto can = std::make_unique<hal::linux_backend::SocketCanBus>();
  hal::linux_backend::SocketCanConfig cc;
  cc.interface_name = rc.can.interface_name.c_str();
  cc.rx_capacity = 1024;
  const core::Status s = can->open(arena, cc);
  if (!s.is_ok()) {
    std::fprintf(err, "strider sim-drives: CAN interface %s: %s\n", cc.interface_name, s.message());
    return 1;
  }
  // Each simulated controller sees every frame: one shared receive, fanned out per step.
  struct Fanout final : hal::CanBus {
    hal::CanBus* bus = nullptr;
    core::RingBuffer<hal::CanFrame> rx;
    core::Status send(const hal::CanFrame& f) override { return bus->send(f); }
    core::Status receive(hal::CanFrame& f) override {
      return rx.try_pop(f) ? core::Status::ok() : core::Status::no_data();
    }
    [[nodiscard]] hal::CanBusState state() const override { return bus->state(); }
    [[nodiscard]] hal::CanErrorCounters counters() const override { return bus->counters(); }
  };
  auto ports = std::make_unique<Fanout[]>(layout.count);
  auto cia = std::make_unique<hal::sim::SimCia402Drive[]>(layout.count);
  auto od = std::make_unique<hal::sim::SimOdriveAxis[]>(layout.count);
  hal::sim::SimMotorController* motors[DriveLayout::kMax] = {};
  for (std::size_t i = 0; i < layout.count; ++i) {
    ports[i].bus = can.get();
    if (!ports[i].rx.init(arena, 512)) return 1;
    if (layout.odrive) {
      hal::sim::SimOdriveConfig c;
      c.node_id = layout.axes[i].node_id;
      c.time_constant = rc.sim.drive_time_constant;
      od[i].attach(c, &ports[i]);
      motors[i] = &od[i];
    } else {
      hal::sim::SimDriveConfig c;
      c.node_id = layout.axes[i].node_id;
      c.time_constant = rc.sim.drive_time_constant;
      cia[i].attach(c, &ports[i]);
      motors[i] = &cia[i];
    }
  }
  const core::TimeNs t0 = clock.now();
  for (std::size_t i = 0; i < layout.count; ++i) motors[i]->power_on(t0);
  std::fprintf(out, "strider sim-drives: %zu simulated %s controllers on %s\n", layout.count,
               layout.odrive ? "ODrive" : "CiA 402", cc.interface_name);
  std::fflush(out);
  core::TimeNs next = t0, last = t0;
  std::uint64_t frames = 0;
  while (next - t0 < core::from_seconds(duration)) {
    if (signals.stop_request != nullptr && *signals.stop_request != 0) break;
    next += core::from_ms(1);
    clock.sleep_until(next);
    const core::TimeNs now = clock.now();
    hal::CanFrame f;
    while (can->receive(f).is_ok()) {
      ++frames;
      for (std::size_t i = 0; i < layout.count; ++i) (void)ports[i].rx.try_push(f);
    }
    const double dt = core::to_seconds(now - last);
    last = now;
    for (std::size_t i = 0; i < layout.count; ++i) motors[i]->step(now, dt, true);
  }
  const hal::linux_backend::SocketCanCounters c = can->detailed();
  std::fprintf(out,
               "strider sim-drives: received %" PRIu64 " frames, sent %" PRIu64
               ", send failures %" PRIu64 "\n",
               frames, c.tx_frames, c.tx_would_block + c.tx_no_buffers + c.tx_errors);
  can->close();
  return 0;
}

}  // namespace strider::app
