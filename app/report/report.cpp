// The run report, DIR/report.json (documented in docs/report.md).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "drive_report.hpp"
#include "json_writer.hpp"
#include "nav_report.hpp"
#include "runtime_parts.hpp"
#include "sim_backend.hpp"
#include "strider/app/trajectory_eval.hpp"
#include "strider/core/log.hpp"
#include "version.hpp"

namespace strider::app {

namespace {

constexpr double kGoalTolerance = 0.5;  // m: a goal is reached when the true path passes this close

const char* surface_name(hal::sim::Surface k) {
  switch (k) {
    case hal::sim::Surface::kWall:
    case hal::sim::Surface::kDoorFrame:
      return "wall";
    case hal::sim::Surface::kRecess:
      return "recess";
    case hal::sim::Surface::kStair:
      return "stairs";
    case hal::sim::Surface::kBox:
      return "box";
    default:
      return "other";
  }
}

using Parts = Runtime::Parts;
const core::FixedVector<hal::sim::CollisionEvent> kNoCollisions;
const core::FixedVector<hal::sim::TrajectoryPoint> kNoTrajectory;

double seconds(const Parts& p, core::TimeNs t) {
  return core::to_seconds(t - p.mission_t0);
}

// The first event of `kind` at or after `from` (raw device time) matching `pred`, or nullptr.
template <typename Pred>
const EventRecord* first_event(const EventLog& log, EventKind kind, core::TimeNs from, Pred pred) {
  for (std::size_t i = 0; i < log.size(); ++i) {
    const EventRecord& e = log[i];
    if (e.kind == kind && e.at >= from && pred(e)) return &e;
  }
  return nullptr;
}

const EventRecord* first_event(const EventLog& log, EventKind kind, core::TimeNs from) {
  return first_event(log, kind, from, [](const EventRecord&) { return true; });
}

void write_faults(JsonWriter& j, const Parts& p) {
  j.begin_array("faults");
  if (p.backend->sim() == nullptr) {  // faults are injected into simulated devices only
    j.end_array();
    return;
  }
  for (const FaultRecord& r : p.backend->sim()->faults().records()) {
    const FaultConfig& f = r.config;
    j.begin_object();
    j.field("kind", fault_name(f.kind));
    if (!f.sensor.empty()) j.field("sensor", f.sensor);
    if (f.kind == FaultKind::kHeartbeatLoss) j.field("node", static_cast<unsigned>(f.node));
    j.field("at_s", f.at);
    j.field("duration_s", f.duration);
    j.field("injected", r.began >= 0);
    if (r.began < 0) {
      j.field("reaction", "not reached: the run ended before the fault was due");
      j.end_object();
      continue;
    }
    const core::TimeNs began = p.mission_t0 + r.began;
    const core::TimeNs ended = p.mission_t0 + (r.ended >= 0 ? r.ended : r.began);
    const EventRecord* detected = nullptr;
    std::string what;
    const EventLog& log = p.events;
    auto same_sensor = [&](const EventRecord& e) { return f.sensor == e.subject; };
    switch (f.kind) {
      case FaultKind::kSensorDropout:
        detected = first_event(log, EventKind::kSensorStale, began, same_sensor);
        what = "health monitor flagged " + f.sensor + " stale";
        break;
      case FaultKind::kNanRanges:
        detected = first_event(log, EventKind::kMalformedScan, began, same_sensor);
        what = "scans with impossible ranges dropped and counted; " + f.sensor +
               " stale while they lasted";
        break;
      case FaultKind::kPoseJump:
        detected = first_event(log, EventKind::kPoseJump, began);
        what = !p.slam_on
                   ? "pose estimate disagreed with wheel odometry; route follower re-targeted"
                   : "wheel odometry jumped; the localizer did not follow it, the scan match "
                     "kept the pose";
        break;
      case FaultKind::kKidnap: {
        // On a prior map: a check's global search finds the robot elsewhere (its scans fit a
        // look-alike place less well), or no scan fits any more and the health monitor's
        // localization watch stops the robot until the search has found it.
        const EventRecord* lost = first_event(
            log, EventKind::kSensorStale, began,
            [](const EventRecord& e) { return std::string_view(e.subject) == "localization"; });
        const EventRecord* found = first_event(log, EventKind::kRelocalised, began);
        detected = lost != nullptr && (found == nullptr || lost->at < found->at) ? lost : found;
        what = !p.localization_task.on_prior
                   ? "not detectable without a prior map (SLAM maps on where it is)"
               : detected == lost ? "lost on the prior map: stopped until it was found again"
                                  : "the check's whole-map search found the robot elsewhere: "
                                    "relocalised";
        break;
      }
      case FaultKind::kSetPose:
        // The operator's pose: taken when the scan fitted near it.
        detected = first_event(log, EventKind::kRelocalised, began, [](const EventRecord& e) {
          return std::string_view(e.subject) == "operator";
        });
        what = !p.localization_task.on_prior
                   ? "no prior map: refused (SLAM maps from where it started)"
               : detected != nullptr ? "the scan fitted near the operator's pose: relocalised there"
                                     : "the scan did not fit near the operator's pose: not taken";
        break;
      case FaultKind::kCanBusOff:
        detected = first_event(log, EventKind::kBusOff, began);
        what = "bus-off seen; drives lost their host heartbeat and stopped, reconfigured after";
        break;
      case FaultKind::kHeartbeatLoss:
        detected = first_event(log, EventKind::kDriveLost, began,
                               [&](const EventRecord& e) { return e.value == f.node; });
        what = "drive " + std::to_string(f.node) + " declared lost (heartbeat timeout)";
        break;
      case FaultKind::kEstopPress:
        detected = first_event(log, EventKind::kEstopPressed, began);
        what = "e-stop read pressed; motor enable dropped (safe torque off)";
        break;
      case FaultKind::kEstopRelease:
        detected = first_event(log, EventKind::kEstopReleased, began);
        what = "e-stop read released; motion stays stopped until an explicit enable";
        break;
      case FaultKind::kCommandSilence:
        detected = first_event(log, EventKind::kSoftStop, began, [](const EventRecord& e) {
          return std::string_view(e.subject) ==
                 nav::stop_cause_name(nav::StopCause::kCommandTimeout);
        });
        what = "no fresh velocity command: command timeout, decelerated to a stop";
        break;
      case FaultKind::kReenable: {
        const EventRecord* ok = first_event(log, EventKind::kMotionEnabled, began);
        const EventRecord* no = first_event(log, EventKind::kEnableRefused, began);
        const bool accepted = ok != nullptr && ok->at <= began + core::from_ms(100);
        detected =
            accepted ? ok : (no != nullptr && no->at <= began + core::from_ms(100) ? no : nullptr);
        what = accepted ? std::string("enable accepted: motion resumed")
                        : "enable refused: " + std::string(no != nullptr ? no->subject : "?") +
                              " still present";
        break;
      }
    }
    j.field("detected", detected != nullptr);
    if (detected != nullptr) j.field("detected_s", seconds(p, detected->at));
    if (f.kind == FaultKind::kKidnap) {
      const EventRecord* found = first_event(log, EventKind::kRelocalised, began);
      j.field("relocalised", found != nullptr);
      if (found != nullptr) {
        j.field("relocalised_s", seconds(p, found->at));
        j.field("relocalised_by", found->subject);
        j.field("relocalised_m", found->value);
      }
    }
    // The stop it caused: a latched safe stop (quick stop, resumed by an explicit enable) or a
    // soft stop (deceleration, resumed when the cause cleared).
    bool latched = false;
    const EventRecord* stop = nullptr;
    if (f.kind != FaultKind::kPoseJump && f.kind != FaultKind::kEstopRelease &&
        f.kind != FaultKind::kReenable) {
      const EventRecord* hard = first_event(log, EventKind::kSafeStop, began);
      const EventRecord* soft = first_event(log, EventKind::kSoftStop, began);
      const core::TimeNs limit = ended + core::from_seconds(2.0);
      if (hard != nullptr && hard->at <= limit && (soft == nullptr || hard->at <= soft->at)) {
        stop = hard;
        latched = true;
      } else if (soft != nullptr && soft->at <= limit) {
        stop = soft;
      }
    }
    if (stop != nullptr) {
      j.field(latched ? "safe_stop_s" : "soft_stop_s", seconds(p, stop->at));
      j.field("stop_cause", stop->subject);
      const EventRecord* rest = first_event(log, EventKind::kRobotAtRest, stop->at);
      if (rest != nullptr) j.field("at_rest_s", seconds(p, rest->at));
      what += latched ? "; safe stop (quick stop on every drive)" : "; soft stop (decelerated)";
      const EventRecord* resume =
          first_event(log, latched ? EventKind::kMotionEnabled : EventKind::kResume, ended);
      if (resume != nullptr) j.field("resumed_s", seconds(p, resume->at));
    }
    j.field("reaction", detected != nullptr ? what : "not detected");
    j.end_object();
  }
  j.end_array();
}

// The drive stack: the bus, the protocol's counters, every axis, the safety chain.
void write_drive(JsonWriter& j, const Parts& p) {
  const hal::WheelDrives& m = *p.can_task.drives;
  j.begin_object("can");
  j.field("protocol", m.protocol());
  j.field("bus_off_events", p.can_task.bus_off_events);
  j.field("rx_overruns", p.dev().can->counters().rx_overruns);
  j.field("tx_dropped", p.dev().can->counters().tx_dropped);
  if (p.backend->sim() != nullptr) j.field("frames_on_bus", p.backend->sim()->frames_on_bus());
  write_protocol_counters(j, p.masters, m);
  j.begin_array("drives");
  for (std::size_t i = 0; i < m.drive_count(); ++i) {
    const hal::AxisStatus a = m.axis(i);
    j.begin_object();
    j.field("node", static_cast<unsigned>(m.node_id(i)));
    j.field("side", p.drive_task->left[i] ? "left" : "right");
    j.field("phase", hal::axis_phase_name(a.phase));
    if (&m == &p.masters.cia402) {
      const hal::canopen::DriveStatus& st = p.masters.cia402.status(i);
      j.field("power_state", hal::canopen::power_state_name(st.power));
      if (st.last_abort != 0) j.field("last_sdo_abort", hal::canopen::abort_text(st.last_abort));
    }
    j.field("wheel_turns", a.position / (2.0 * M_PI));
    j.field("fault_code", static_cast<std::uint64_t>(a.fault_code));
    j.end_object();
  }
  j.end_array();
  j.end_object();

  const DriveTask& d = *p.drive_task;
  j.begin_object("safety");
  write_chain_counters(j, d.chain);
  j.field("estop_pressed", p.estop_task.pressed.load());
  j.field("estop_presses", p.estop_task.presses.load());
  j.field("estop_read_failures", p.estop_task.read_failures);
  j.field("drive_stopped_cycles", d.stopped_cycles);
  j.field("motor_enable", p.dev().motor_enable->last_written());
  j.field("odometry_imu_cycles", d.odometry_imu_cycles);
  j.field("odometry_wheel_cycles", d.odometry_wheel_cycles);
  j.field("odometry_slips", d.odom_filter().counters().slips);
  j.field("odometry_rejected", d.odom_filter().counters().rejected_input);
  j.field("gyro_bias_rad_s", d.odom_filter().bias());
  j.field("pose_jumps", p.nav_task.pose_jumps);
  j.field("odometry_updates", d.odometry.updates());
  j.field("odometry_distance_m", d.odometry_distance);
  j.end_object();
}

void write_trajectory_error(JsonWriter& j, const char* name, const TrajectoryError& e) {
  j.begin_object(name);
  j.field("samples", static_cast<std::uint64_t>(e.samples));
  j.field("ate_rmse_m", e.ate_rmse_m);
  j.field("ate_mean_m", e.ate_mean_m);
  j.field("ate_max_m", e.ate_max_m);
  j.field("yaw_rmse_deg", e.yaw_rmse_deg);
  j.field("yaw_max_deg", e.yaw_max_deg);
  j.field("rpe_pairs", static_cast<std::uint64_t>(e.rpe_pairs));
  j.field("rpe_1m_trans_m", e.rpe_trans_m);
  j.field("rpe_1m_rot_deg", e.rpe_rot_deg);
  j.end_object();
}

// The pose estimate: what the localizer did and, in simulation, how far it was from the truth.
void write_localization(JsonWriter& j, const Parts& p, const MissionConfig& config) {
  const LocalizationConfig::Source src = config.params.localization.source;
  j.begin_object("localization");
  j.field("source", src == LocalizationConfig::Source::kSlam       ? "slam"
                    : src == LocalizationConfig::Source::kOdometry ? "odometry"
                                                                   : "simulator");
  const LocalizationTask& lt = p.localization_task;
  const LocalizationTask::Counters& k = lt.counters;
  // The task's own figures, either localizer.
  auto task_fields = [&] {
    j.field("queue_full", lt.queue_full.load());
    j.field("no_odometry", k.no_odometry);
    j.field("still_skipped", k.still_skipped);
    j.field("behind_skipped", k.behind_skipped);
    j.field("rate_skipped", k.rate_skipped);
    j.field("ms_per_scan", k.processed > 0 ? k.busy_ms / static_cast<double>(k.processed) : 0.0);
    j.field("max_ms_per_scan", k.max_scan_ms);
  };
  if (p.slam_on && lt.on_prior) {
    // On the prior map (`--map`): scan-to-map tracking, the global search when lost.
    const perception::LocalizerCounters& c = lt.prior.counters();
    j.field("prior_map", config.map_file);
    j.field("scans", c.scans);
    j.field("matched", c.tracked);
    j.field("match_rate", c.scans > 0 ? static_cast<double>(c.tracked) / c.scans : 0.0);
    j.field("bad_fits", c.bad_fits);
    j.field("global_searches", c.global_searches);
    j.field("relocalisations", c.relocalisations);
    j.field("checks", c.verifications);
    j.field("check_corrections", c.corrections);
    j.field("unconfirmed_checks", c.unconfirmed);
    j.field("failed_searches", c.failed_searches);
    j.field("ambiguous_searches", c.ambiguous_searches);
    j.field("operator_poses", c.operator_poses);
    j.field("refused_poses", c.refused_hints);
    j.field("lost_scans", c.lost_scans);
    j.field("odometry_jumps", c.odom_jumps);
    j.field("odometry_glitches_between_scans", lt.pose.glitches());
    j.field("empty_scans", c.empty_scans);
    j.field("localized", lt.prior.localized());
    task_fields();
    j.field("search_slices", k.background_slices);
    j.field("max_search_slice_ms", k.max_background_ms);
    j.field("memory_bytes", static_cast<std::uint64_t>(lt.localizer_bytes() + lt.arena.bytes()));
  } else if (p.slam_on) {
    const perception::SlamCounters& c = lt.slam.counters();
    j.field("scans", c.scans);
    j.field("matched", c.matched);
    j.field("match_rate", c.scans > 0 ? static_cast<double>(c.matched) / c.scans : 0.0);
    j.field("rejected_matches", c.rejected_matches);
    j.field("recovery_searches", c.recovery_searches);
    j.field("odometry_disagreements", c.odometry_disagreements);
    j.field("odometry_jumps", c.odom_jumps);
    j.field("odometry_catch_ups", c.odom_catch_ups);
    j.field("odometry_glitches_between_scans", lt.pose.glitches());
    j.field("gated_still", c.gated_still);
    j.field("empty_scans", c.empty_scans);
    j.field("time_backwards", c.time_backwards);
    j.field("nodes", c.nodes);
    j.field("submaps", c.submaps);
    j.field("recycled_submaps", c.recycled_submaps);
    j.field("loop_searches", c.loop_searches);
    j.field("loop_closures", c.loop_closures);
    j.field("optimisations", c.optimisations);
    j.field("optimiser_factor_peak", c.factor_peak);
    j.field("optimiser_factor_full", c.factor_full);
    task_fields();
    j.field("background_ms_per_scan",
            k.processed > 0 ? k.background_ms / static_cast<double>(k.processed) : 0.0);
    j.field("max_background_ms", k.max_background_ms);
    j.field("memory_bytes", static_cast<std::uint64_t>(lt.localizer_bytes() + lt.arena.bytes()));
  }
  const SimBackend* sim = p.backend->sim();
  if (sim != nullptr && p.slam_on) {
    // Scoring only: the truth never reaches the robot.
    std::vector<StampedPose> truth, est, odom;
    for (const hal::sim::TrajectoryPoint& t : sim->plant().truth_samples()) {
      truth.push_back({t.at, t.pose});
    }
    for (const LocalizationSample& s : lt.samples) {
      est.push_back({s.stamp, s.estimate});
      odom.push_back({s.stamp, s.odometry});
    }
    write_trajectory_error(j, "error", trajectory_error(est, truth));
    write_trajectory_error(j, "odometry_error", trajectory_error(odom, truth));
    j.field("samples_dropped", lt.samples_dropped);
  }
  j.end_object();
}

// The streaming architecture: what the ring holds and dropped, the grids' pools, the chunks.
void write_stream(JsonWriter& j, const Parts& p) {
  const perception::StreamMap& m = p.stream;
  const perception::StreamCounters& c = m.counters();
  j.begin_object("perception");
  j.field("memory_bytes", static_cast<std::uint64_t>(m.bytes()));
  j.begin_object("point_ring");
  j.field("capacity", static_cast<std::uint64_t>(m.ring().capacity()));
  j.field("points", m.size());
  j.field("offered", c.offered);
  j.field("stored", c.stored);
  j.field("evicted", c.evicted);
  j.field("outside_extent", c.outside);
  j.field("pool_drops", c.pool_drops);
  j.field("page_skips", c.page_skips);
  j.end_object();
  const perception::StaticGrid& sg = m.static_grid();
  j.begin_object("static_grid");
  j.field("cells", static_cast<std::uint64_t>(sg.cells()));
  j.field("pool", static_cast<std::uint64_t>(sg.pool_size()));
  j.field("nodes_used", static_cast<std::uint64_t>(sg.nodes_used()));
  j.field("nodes_peak", static_cast<std::uint64_t>(sg.nodes_peak()));
  j.field("pool_exhausted", sg.pool_exhausted());
  j.end_object();
  const perception::RollingGrid& rg = m.rolling();
  const perception::RollingCounters& rc = rg.counters();
  j.begin_object("rolling_grid");
  j.field("inventory", static_cast<std::uint64_t>(rg.inventory()));
  j.field("nodes_used", static_cast<std::uint64_t>(rg.nodes_used()));
  j.field("nodes_peak", static_cast<std::uint64_t>(rg.nodes_peak()));
  j.field("inventory_exhausted", rc.inventory_exhausted);
  j.field("remove_misses", rc.remove_misses);
  j.field("rolls_x", rc.rolls_x);
  j.field("rolls_y", rc.rolls_y);
  j.field("rebuilds", rc.resets);
  j.field("clamped_moves", rc.clamped_moves);
  j.field("slices_invalidated", rc.slices_invalidated);
  j.field("refill_visited", rc.refill_visited);
  j.field("refill_added", rc.refill_added);
  j.field("fits", rc.fits);
  j.end_object();
  j.begin_object("chunks");
  j.field("count", m.last_chunk().sequence);
  j.field("queue", static_cast<std::uint64_t>(m.chunker().size()));
  j.field("path_jumps", m.chunker().jumps());
  j.field("flushed", m.flushed_chunks());
  if (m.last_chunk().sequence > 0) {
    const perception::ChunkInfo& last = m.last_chunk();
    j.begin_object("last");
    j.field("x", last.cx);
    j.field("y", last.cy);
    j.field("t", core::to_seconds(last.stamp - p.mission_t0));
    j.field("occupied_voxels", static_cast<std::uint64_t>(last.occupied));
    j.field("fits", static_cast<std::uint64_t>(last.fits));
    j.field("refill_added", last.refill_added);
    j.field("steps", static_cast<std::uint64_t>(last.steps));
    j.field("degraded", last.degraded);
    j.end_object();
  }
  j.end_object();
  {
    // Door and stair detection (docs/perception.md); the structures themselves are in
    // detections[].
    const perception::DetectorCounters& dc = p.detector.counters();
    j.begin_object("structures");
    j.field("memory_bytes", static_cast<std::uint64_t>(p.detector.bytes()));
    j.field("chunks_searched", dc.chunks);
    j.field("doors", static_cast<std::uint64_t>(p.structures.door_count()));
    j.field("stairs", static_cast<std::uint64_t>(p.structures.stair_count()));
    j.field("wall_angle_deg", p.detector.wall_angle() * 180.0 / M_PI);
    j.field("door_candidates", dc.door_candidates);
    j.field("stair_groups", dc.stair_components);
    j.field("stair_candidates", dc.stair_candidates);
    j.field("stair_few_steps", dc.stair_few_steps);
    j.field("stair_irregular", dc.stair_irregular);
    j.field("stair_narrow", dc.stair_narrow);
    j.field("stairs_refuted", p.structures.refuted());
    j.field("candidates_dropped", dc.candidates_dropped);
    j.field("list_full", p.structures.full_drops());
    j.field("labelled_points", p.labeler.labelled());
    j.field("label_visits", p.labeler.visited());
    j.field("label_jobs_dropped", p.labeler.dropped());
    j.end_object();
  }
  if (p.stair_task.ring != nullptr) {
    // The RGB-D stair detector (docs/perception.md, "RGB-D stairs").
    const StairVisionTask& t = p.stair_task;
    const perception::ChunkCounters cm = p.chunk_task.pipeline.counters();
    j.begin_object("stair_vision");
    j.field("variant", perception::to_string(t.classifier.variant()));
    j.field("rule", perception::to_string(t.classifier.rule()));
    j.field("margin", t.classifier.margin());
    j.field("memory_bytes", static_cast<std::uint64_t>(t.vision.bytes()));
    j.field("frames_queued", p.stair_ring.pushed());
    j.field("frames_dropped", p.stair_ring.dropped());
    j.field("frames_standing", p.camera_task.still_frames);  // the camera had not moved
    j.field("frames", t.frames);
    j.field("stair_frames", t.stair_frames);
    j.field("no_pose", t.no_pose);
    j.field("unprojected", t.unprojected);
    j.field("implausible", t.implausible);
    j.field("handoff_drops", t.handoff_drops);
    j.field("merged", cm.camera_merged);
    j.field("new_stairs", cm.camera_new_stairs);
    j.field("list_full", cm.camera_list_full);
    j.field("refuted_by_lidar", p.structures.camera_refuted());
    j.field("groups_depth_rejected", t.vision.depth_rejected());
    j.end_object();
  }
  j.begin_object("pose_history");
  j.field("extrapolated", p.pose_history.extrapolated());
  j.field("clamped", p.pose_history.clamped());
  j.end_object();
  j.end_object();
}

void write_events(JsonWriter& j, const Parts& p) {
  j.field("events_dropped", p.events.dropped());
  j.begin_array("events");
  for (std::size_t i = 0; i < p.events.size(); ++i) {
    const EventRecord& e = p.events[i];
    j.begin_object();
    j.field("t", seconds(p, e.at));
    j.field("event", event_name(e.kind));
    if (e.subject[0] != '\0') j.field("subject", e.subject);
    if (e.value != 0.0) j.field("value", e.value);
    j.end_object();
  }
  j.end_array();
}

}  // namespace

namespace {
// The tasks whose driver reads run the simulated sensors' rendering (task_table.hpp).
struct RenderReader {
  const char* task;
  hal::sim::SimCost::Part part;
};
constexpr RenderReader kRenderReaders[] = {{"scan_ingest", hal::sim::SimCost::kScanners},
                                           {"lidar_ingest", hal::sim::SimCost::kSpinningLidar},
                                           {"rgbd", hal::sim::SimCost::kRgbd}};
}  // namespace

double Runtime::task_rendering_ns(std::size_t task) const {
  const Parts& p = *parts_;
  const SimBackend* sim = p.backend->sim();
  if (sim == nullptr) return 0.0;
  for (const RenderReader& r : kRenderReaders) {
    if (std::strcmp(p.scheduler.task(task).name, r.task) == 0)
      return static_cast<double>(sim->cost().ns[r.part].load(std::memory_order_relaxed));
  }
  return 0.0;
}

Runtime::Cost Runtime::cost(double sim_time_s) const {
  const Parts& p = *parts_;
  Cost c;
  if (!(sim_time_s > 0.0)) return c;
  const double to_ms_per_s = 1e-6 / sim_time_s;  // ns -> ms per simulated second
  const Scheduler& s = p.scheduler;
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    const TaskStats ts = s.task_stats(t);
    c.tasks_ms_per_s += static_cast<double>(ts.total) * to_ms_per_s;
    c.overruns += ts.overruns;
    const double own =
        std::max(0.0, static_cast<double>(ts.total) - task_rendering_ns(t)) * to_ms_per_s;
    if (own > c.worst_task_ms_per_s) {
      c.worst_task_ms_per_s = own;
      c.worst_task = s.task(t).name;
    }
  }
  for (std::size_t g = 0; g < s.group_count(); ++g) c.overruns += s.group_stats(g).cycle_overruns;
  c.robot_ms_per_s = c.tasks_ms_per_s;
  if (const SimBackend* sim = p.backend->sim(); sim != nullptr) {
    const hal::sim::SimCost& sc = sim->cost();
    auto part = [&](hal::sim::SimCost::Part k) {
      return static_cast<double>(sc.ns[k].load(std::memory_order_relaxed)) * to_ms_per_s;
    };
    c.scanners_ms_per_s = part(hal::sim::SimCost::kScanners);
    c.spinning_lidar_ms_per_s = part(hal::sim::SimCost::kSpinningLidar);
    c.rgbd_ms_per_s = part(hal::sim::SimCost::kRgbd);
    c.plant_ms_per_s = part(hal::sim::SimCost::kPlant);
    const double rendering = c.scanners_ms_per_s + c.spinning_lidar_ms_per_s + c.rgbd_ms_per_s;
    c.robot_ms_per_s = std::max(0.0, c.tasks_ms_per_s - rendering);
    c.simulator_ms_per_s = rendering + c.plant_ms_per_s;
  }
  return c;
}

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
  j.field("backend", p.backend->name());
  const SimBackend* sim = p.backend->sim();
  // Goals reached: by the true trajectory in simulation (scoring), by the navigator's own
  // judgement on real devices.
  std::size_t goals_reached = 0;
  if (sim != nullptr) {
    for (const auto& g : config_.world.goals) {
      for (const hal::sim::TrajectoryPoint& t : sim->plant().trajectory()) {
        if (std::hypot(t.pose.x - g[0], t.pose.y - g[1]) <= kGoalTolerance) {
          ++goals_reached;
          break;
        }
      }
    }
  } else if (p.goals_mode) {
    for (std::size_t i = 0; i < p.navigator.goal_count(); ++i) {
      if (p.navigator.goal(i).outcome == nav::GoalOutcome::kReached) ++goals_reached;
    }
  }
  j.field("completed", summary.route_done && !summary.stopped_early);
  j.field("stopped_by_signal", summary.stopped_early);
  j.field("duration_s", summary.sim_time_s);
  j.field("requested_duration_s", options.duration_s);
  j.field("distance_m", sim != nullptr ? sim->plant().distance() : p.drive_task->odometry_distance);
  j.field("route_length_m", p.nav_task.follower.route_length());
  j.field("route_progress", p.nav_task.follower.progress());
  j.field("collisions", sim != nullptr ? sim->plant().collisions() : 0);
  j.field("goals_reached", goals_reached);
  j.field("goals_total", p.goals_mode ? p.navigator.goal_count() : config_.world.goals.size());
  if (summary.startup_failed) j.field("startup_failure", summary.failure);
  j.end_object();
  j.begin_object("robot");
  j.field("name", config_.robot.name);
  j.field("file", config_.robot.file);
  j.end_object();
  const hal::sim::WorldSpec& ws = config_.world.spec;
  if (sim != nullptr) {
    j.begin_object("world");
    j.field("name", ws.name);
    j.field("file", config_.world.file);
    j.field("walls", ws.walls.size());
    j.field("doors", ws.doors.size());
    j.field("recesses", ws.recesses.size());
    j.field("stairs", ws.stairs.size());
    j.field("boxes", ws.boxes.size());
    j.field("solids", sim->world().solid_count());
    j.end_object();
  }
  j.field("wall_time_s", summary.wall_time_s);
  j.field("realtime_factor", summary.realtime_factor);

  const Scheduler& s = p.scheduler;
  j.begin_object("scheduler");
  j.field("mode", p.realtime ? "realtime" : "lockstep");
  j.field("backend", p.backend->name());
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
  const Cost run_cost = cost(summary.sim_time_s);
  j.begin_object("cost");
  j.field("robot_ms_per_s", run_cost.robot_ms_per_s);
  j.field("tasks_ms_per_s", run_cost.tasks_ms_per_s);
  j.field("simulator_ms_per_s", run_cost.simulator_ms_per_s);
  j.begin_object("simulator");
  j.field("scanners_ms_per_s", run_cost.scanners_ms_per_s);
  j.field("spinning_lidar_ms_per_s", run_cost.spinning_lidar_ms_per_s);
  j.field("rgbd_ms_per_s", run_cost.rgbd_ms_per_s);
  j.field("plant_ms_per_s", run_cost.plant_ms_per_s);
  j.end_object();
  j.field("overruns", run_cost.overruns);
  j.field("worst_task", run_cost.worst_task);
  j.field("worst_task_ms_per_s", run_cost.worst_task_ms_per_s);
  j.end_object();
  const double per_s = summary.sim_time_s > 0.0 ? 1.0 / summary.sim_time_s : 0.0;
  j.begin_array("tasks");
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    const TaskSpec& spec = s.task(t);
    const TaskStats ts = s.task_stats(t);
    j.begin_object();
    j.field("name", spec.name);
    j.field("ms_per_s", core::to_seconds(ts.total) * 1000.0 * per_s);
    j.field("robot_ms_per_s",
            std::max(0.0, static_cast<double>(ts.total) - task_rendering_ns(t)) * 1e-6 * per_s);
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
  j.field("heap_allocations_after_start", summary.steady_allocations);
  j.end_object();

  write_stream(j, p);

  j.begin_object("sensors");
  for (std::size_t i = 0; i < p.scan_task.count; ++i) {
    const ScannerSlot& sl = p.scan_task.slots[i];
    j.begin_object(sl.name);
    j.field("scans", sl.scans);
    j.field("points", sl.points);
    j.field("malformed_scans", sl.malformed.count);
    j.field("kept_scans", sl.gate.accepted());
    j.field("still_scans", sl.gate.rejected());
    j.field("kept_points", sl.kept_points);
    j.end_object();
  }
  j.field("scan_no_pose", p.scan_task.no_pose);
  j.field("scan_invalid_returns", p.scan_task.projector.invalid_returns());
  j.field("scan_read_errors", p.scan_task.read_errors);
  if (p.lidar_task.device != nullptr) {
    j.begin_object("spinning_lidar");
    j.field("batches", p.lidar_task.batches);
    j.field("sweeps", p.lidar_task.sweeps);
    j.field("points", p.lidar_task.points);
    j.field("malformed_batches", p.lidar_task.malformed.count);
    j.field("kept_sweeps", p.lidar_task.gate.accepted());
    j.field("still_sweeps", p.lidar_task.gate.rejected());
    j.field("kept_points", p.lidar_task.kept_points);
    j.field("no_pose", p.lidar_task.no_pose);
    j.end_object();
  }
  if (p.camera_task.camera != nullptr) {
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
  j.field("imu_gaps", p.imu_task.gaps);
  p.backend->write_report(j);  // the Linux drivers' own counters (wire or real devices)
  j.begin_object("stale_checks");
  for (std::size_t i = 0; i < p.health_task.count; ++i) {
    j.field(p.health_task.watches[i].name, p.health_task.watches[i].stale_checks);
  }
  j.end_object();
  j.end_object();

  write_drive(j, p);
  write_localization(j, p, config_);
  write_navigation(j, p, config_);

  write_faults(j, p);
  write_events(j, p);

  j.begin_array("collisions");
  for (const hal::sim::CollisionEvent& c :
       sim != nullptr ? sim->plant().collision_events() : kNoCollisions) {
    j.begin_object();
    j.field("t", core::to_seconds(c.at - p.mission_t0));
    j.field("x", c.x);
    j.field("y", c.y);
    j.field("with", surface_name(c.kind));
    j.field("item", static_cast<unsigned>(c.item));
    j.end_object();
  }
  j.end_array();

  j.begin_object("detections");
  for (int cls = 0; cls < 2; ++cls) {
    j.begin_array(cls == 0 ? "doors" : "stairs");
    for (const Detection& d : cls == 0 ? p.door_detections : p.stair_detections) {
      j.begin_object();
      j.field("x", d.x);
      j.field("y", d.y);
      j.field("yaw", d.yaw);
      if (cls == 0) {
        j.field("width", d.size);
      } else {
        j.field("steps", static_cast<std::int64_t>(std::lround(d.size)));
        j.begin_array("sensors");
        if ((d.sensors & perception::kSeenByLidar) != 0) j.field(nullptr, "lidar");
        if ((d.sensors & perception::kSeenByCamera) != 0) j.field(nullptr, "camera");
        j.end_array();
        j.field("camera_frames", static_cast<std::uint64_t>(d.camera_frames));
      }
      j.field("score", d.score);
      j.end_object();
    }
    j.end_array();
  }
  j.end_object();

  // The true trajectory (simulation only: scoring).
  j.field("trajectory_dropped", sim != nullptr ? sim->plant().trajectory_dropped() : 0);
  j.begin_array("trajectory");
  for (const hal::sim::TrajectoryPoint& t :
       sim != nullptr ? sim->plant().trajectory() : kNoTrajectory) {
    const double v[3] = {t.pose.x, t.pose.y, t.pose.yaw};
    j.numbers(v, 3);
  }
  j.end_array();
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
