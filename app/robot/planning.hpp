#pragma once
// The planning rate group: occupancy mapping, the global and local costmaps, and the navigator
// (global plan, DWA, recovery). It runs on its own low-priority thread; sensor points reach it
// through a preallocated ring filled by the perception group, the detected structures and the
// chunk queue through a sequence lock and an atomic, and its velocity command leaves through a
// sequence lock that the control group's navigate task reads. Nothing here allocates after init.
#include <atomic>
#include <cstdint>

#include "control.hpp"
#include "event_log.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/messages.hpp"
#include "strider/nav/navigator.hpp"
#include "strider/perception/map_feed.hpp"
#include "strider/perception/occupancy_map.hpp"
#include "strider/perception/pose_history.hpp"
#include "strider/perception/scan_projector.hpp"
#include "strider/perception/structures.hpp"

namespace strider::app {

// What the perception group hands the planning group besides points: its doors and stairs
// as the navigation stack's semantic snapshot (the one place that knows both types).
struct PerceptionOut {
  core::SeqLock<nav::SemanticSnapshot> semantic;
  std::atomic<std::uint32_t> queued_chunks{0};
  std::uint32_t camera_confirm_frames = 3;  // set at init (perception.stair_vision)
  void publish(const perception::StructureMap& structures, std::uint32_t version);
};

struct PlanningConfig {
  float obstacle_min_height = 0.05F, obstacle_max_height = 1.6F;
  double obstacle_range = 4.0, raytrace_range = 5.0;
  bool climbs_stairs = false;
  std::uint32_t backpressure_chunks = 2;
  double backpressure_speed = 0.5;
  std::size_t max_samples_per_cycle = 65536;
};

// Mapping and costmaps (task "mapping"), then the navigator (task "local_plan").
struct PlanningTask {
  PlanningConfig config{};
  perception::MapFeed* feed = nullptr;
  PerceptionOut* perception = nullptr;
  perception::OccupancyMapper* mapper = nullptr;
  nav::Costmap* global = nullptr;
  nav::Costmap* local = nullptr;
  nav::Navigator* navigator = nullptr;
  hal::PoseSource* pose_source = nullptr;
  const core::SeqLock<nav::VelocityCommand>* velocity = nullptr;  // the drive's output
  const hal::Clock* cpu_clock = nullptr;                          // host time: the planner's budget
  EventLog* events = nullptr;
  // A loaded map (mission.map) on the mapper's lattice: the static layer where the robot has
  // not decided a cell itself. Empty: none.
  core::FixedVector<std::uint8_t> prior;
  core::SeqLock<nav::PlanCommand> out;
  std::atomic<bool> done{false};  // every goal settled (reached or infeasible)
  // The operator's goals and cancels (strider ctl), taken at the start of each cycle.
  core::SpscRing<GoalRequest>* requests = nullptr;
  std::uint32_t goals_refused = 0;  // the navigator's goal list was full
  core::SeqLock<GoalStatus> goal_out;

  // Counters for the report.
  std::uint64_t samples = 0;
  std::uint64_t sweeps = 0;
  std::uint64_t global_updates = 0;
  std::uint64_t semantic_updates = 0;
  std::uint64_t backpressure_events = 0;  // times the robot was slowed
  core::TimeNs backpressure_time = 0;     // total time slowed
  std::uint32_t max_queued = 0;
  bool slowed = false;
  // On a prior map: the localizer checks its pose after its fit dropped; the robot slows to
  // backpressure_speed meanwhile (it may be driving on a look-alike place's pose).
  const std::atomic<bool>* pose_in_doubt = nullptr;
  bool doubted = false;
  std::uint64_t doubt_events = 0;  // times the robot slowed for a check
  core::TimeNs doubt_time = 0;     // total time slowed for checks
  // Goals whose outcome was logged (written here, read by the progress line's thread).
  std::atomic<std::size_t> goals_settled{0};
  std::uint64_t prior_cells = 0;  // cells the loaded map decided

  void run_mapping(core::TimeNs now);
  void run_navigation(core::TimeNs now);

 private:
  [[nodiscard]] std::uint8_t ternary(int i, int j) const {
    const std::uint8_t t = mapper->at(i, j);
    if (t != perception::kMapUnknown || prior.empty()) return t;
    return prior[static_cast<std::size_t>(j) * static_cast<std::size_t>(mapper->nx()) +
                 static_cast<std::size_t>(i)];
  }
  void sync_local();
  hal::PoseEstimate pose_{};
  bool have_pose_ = false;
  bool sweep_open_ = false;
  bool global_changed_ = false;
  std::size_t share_goal_ = static_cast<std::size_t>(-1);  // the goal goal_share_ is of
  double goal_share_ = 0.0;
  std::uint32_t semantic_version_ = 0;
  core::TimeNs last_run_ = -1;
};

}  // namespace strider::app
