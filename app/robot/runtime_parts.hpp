#pragma once
// Private: what the Runtime owns, shared by the assembly (runtime.cpp), the report and map.png.
// Backend-neutral: the devices are reached through `backend->devices()` (HAL interfaces only);
// the simulator, where there is one, only through `backend->sim()`, for scoring.
#include <atomic>
#include <memory>
#include <optional>

#include "backend.hpp"
#include "control.hpp"
#include "drive_setup.hpp"
#include "event_log.hpp"
#include "localization.hpp"
#include "planning.hpp"
#include "stair_task.hpp"
#include "strider/app/eval.hpp"
#include "strider/app/runtime.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/perception/hit_grid.hpp"
#include "task_table.hpp"
#include "tasks.hpp"

namespace strider::app {

// Everything the robot program owns, constructed in place once at init.
struct Runtime::Parts {
  core::Arena hal_arena{"hal"};
  core::Arena perception_arena{"perception"};
  core::Arena nav_arena{"nav"};
  core::Arena app_arena{"app"};

  // The CPU's own time: task budgets, wall time, the real-time rate groups' sleeps.
  hal::linux_backend::LinuxClock host_clock;
  std::unique_ptr<Backend> backend;
  bool realtime = false;        // rate-group threads instead of lockstep on a simulated clock
  bool real_devices = false;    // the linux backend: bring-up checks, operator enable
  core::TimeNs mission_t0 = 0;  // device-clock time the mission started at

  EventLog events;
  // Structures found by perception.
  std::vector<Detection> door_detections;
  std::vector<Detection> stair_detections;
  perception::HitGrid map;
  perception::StreamMap stream;
  perception::StructureDetector detector;
  perception::StructureMap structures;
  perception::StructureLabeler labeler;
  perception::PoseHistory pose_history;
  PoseFeedTask pose_feed_task;
  ChunkTask chunk_task;
  ImuTask imu_task;
  EstopTask estop_task;
  ScanTask scan_task;
  LidarTask lidar_task;
  CameraTask camera_task;
  StairFrameRing stair_ring;
  StairVisionTask stair_task;
  DriveMasters masters;
  CanTask can_task;
  std::optional<DriveTask> drive_task;
  NavTask nav_task;
  HealthTask health_task;
  // The pose every task reads (localization.source): the localizer's, or the simulator's.
  LocalizationTask localization_task;
  bool slam_on = false;
  hal::PoseSource* robot_pose = nullptr;
  // Goal navigation (the planning group).
  bool goals_mode = false;
  perception::OccupancyMapper mapper;
  nav::Costmap global_costmap;
  nav::Costmap local_costmap;
  nav::GlobalPlanner planner;
  nav::DwaPlanner dwa;
  nav::Navigator navigator;
  perception::MapFeed map_feed;
  PerceptionOut perception_out;
  PlanningTask planning_task;
  // Operator control (robot file control.socket).
  ControlPort control;
  ControlServer control_server;
  bool control_open = false;

  Scheduler scheduler;
  RateGroupSpec groups[std::size(kGroupTable)];
  TaskSpec tasks[std::size(kTaskTable)];
  std::size_t task_count = 0;

  core::Arena* arenas[4] = {&hal_arena, &perception_arena, &nav_arena, &app_arena};

  [[nodiscard]] const RobotDevices& dev() const { return backend->devices(); }
};

}  // namespace strider::app
