// The run report, DIR/report.json (documented in docs/report.md).
#include <cerrno>
#include <cstring>

#include "json_writer.hpp"
#include "runtime_parts.hpp"
#include "strider/core/log.hpp"
#include "version.hpp"

namespace strider::app {

bool Runtime::write_report(const std::string& path, const RunOptions& options,
                           const RunSummary& summary, ErrorText& error) const {
  const Parts& p = *parts_;
  char ebuf[64];
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    error.set("cannot write %s: %s", path.c_str(), core::errno_text(errno, ebuf, sizeof ebuf));
    return false;
  }
  JsonWriter j(f);
  j.begin_object();
  j.field("format", 1);
  j.begin_object("strider");
  j.field("version", kVersion);
  j.field("git", kGitSha);
  j.field("build_type", kBuildType);
  j.field("arch", kTargetArch);
  j.end_object();

  j.begin_object("mission");
  j.field("name", config_.name);
  j.field("file", config_.file);
  j.field("seed", options.seed);
  j.field("completed", !summary.stopped_early);
  j.field("duration_s", summary.sim_time_s);
  j.field("requested_duration_s", options.duration_s);
  j.end_object();
  j.begin_object("robot");
  j.field("name", config_.robot.name);
  j.field("file", config_.robot.file);
  j.end_object();
  j.begin_object("world");
  j.field("name", config_.world.name);
  j.field("file", config_.world.file);
  j.field("walls", config_.world.walls.size());
  j.end_object();
  j.field("wall_time_s", summary.wall_time_s);
  j.field("realtime_factor", summary.realtime_factor);

  const Scheduler& s = p.scheduler;
  j.begin_object("scheduler");
  j.field("mode", p.realtime ? "realtime" : "lockstep");
  j.field("base_tick_us", core::to_us(s.base_tick()));
  j.field("ticks", summary.ticks);
  j.begin_array("groups");
  for (std::size_t g = 0; g < s.group_count(); ++g) {
    const GroupStats gs = s.group_stats(g);
    j.begin_object();
    j.field("name", s.group(g).name);
    j.field("period_us", core::to_us(s.group(g).period));
    j.field("priority", s.group(g).priority);
    j.field("cpu", s.group(g).cpu);
    j.field("cycles", gs.cycles);
    j.field("slips", gs.slips);
    j.field("cycle_overruns", gs.cycle_overruns);
    j.field("cycle_max_us", core::to_us(gs.cycle_max));
    j.field("latency_max_us", core::to_us(gs.latency_max));
    j.end_object();
  }
  j.end_array();
  j.begin_array("tasks");
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    const TaskSpec& spec = s.task(t);
    const TaskStats ts = s.task_stats(t);
    j.begin_object();
    j.field("name", spec.name);
    j.field("group", s.group(spec.group).name);
    j.field("rate_hz", 1e9 / static_cast<double>(spec.period));
    j.field("budget_us", core::to_us(spec.budget));
    j.field("runs", ts.runs);
    j.field("min_us", core::to_us(ts.min));
    j.field("avg_us", ts.avg_us());
    j.field("max_us", core::to_us(ts.max));
    j.field("overruns", ts.overruns);
    j.field("slips", ts.slips);
    j.end_object();
  }
  j.end_array();
  j.end_object();

  j.begin_object("memory");
  j.field("total_bytes", total_bytes());
  j.begin_object("modules");
  for (const MemoryRow& r : memory_rows()) j.field(r.name, r.bytes);
  j.end_object();
  std::uint64_t refused = 0;
  for (const core::Arena* a : p.arenas) refused += a->refused();
  j.field("refused_after_start", refused);
  j.end_object();

  j.begin_object("sensors");
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    const ScannerSlot& sl = p.scan_task.slots[i];
    j.begin_object(sl.name);
    j.field("scans", sl.scans);
    j.field("points", sl.points);
    j.end_object();
  }
  j.field("scan_invalid_returns", p.scan_task.projector.invalid_returns());
  j.field("scan_read_errors", p.scan_task.read_errors);
  if (p.lidar) {
    j.begin_object("spinning_lidar");
    j.field("batches", p.lidar_task.batches);
    j.field("sweeps", p.lidar_task.sweeps);
    j.field("points", p.lidar_task.points);
    j.end_object();
  }
  if (p.rgbd) {
    j.begin_object("rgbd");
    j.field("frames", p.camera_task.frames);
    j.field("last_nearest_center_m", static_cast<double>(p.camera_task.last.nearest_center_m));
    j.field("last_valid_fraction", static_cast<double>(p.camera_task.last.valid_fraction));
    j.end_object();
  }
  j.begin_object("imu");
  j.field("samples", p.imu_task.samples);
  j.field("overflows", p.imu_task.overflows);
  j.end_object();
  j.begin_object("stale_checks");
  for (std::size_t i = 0; i < p.health_task.count; ++i) {
    j.field(p.health_task.watches[i].name, p.health_task.watches[i].stale_checks);
  }
  j.end_object();
  j.end_object();

  j.begin_object("can");
  j.field("frames_received", p.can_task.frames);
  j.field("bus_off_events", p.can_task.bus_off_events);
  j.field("rx_overruns", p.can->counters().rx_overruns);
  j.end_object();

  j.begin_object("safety");
  j.field("estop_pressed", p.estop_task.pressed);
  j.field("estop_presses", p.estop_task.presses);
  j.field("estop_read_failures", p.estop_task.read_failures);
  j.field("drive_stopped_cycles", p.drive_task->stopped_cycles);
  j.field("motor_enable", p.motor_enable.last_written());
  j.end_object();
  j.end_object();
  j.finish();
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    error.set("cannot write %s: %s", path.c_str(), core::errno_text(errno, ebuf, sizeof ebuf));
    return false;
  }
  return true;
}

}  // namespace strider::app
