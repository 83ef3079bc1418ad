#pragma once
// Private: what the Runtime owns, shared by runtime.cpp and report.cpp.
#include <atomic>
#include <optional>
#include <thread>

#include "drive_setup.hpp"
#include "event_log.hpp"
#include "faults.hpp"
#include "planning.hpp"
#include "stair_task.hpp"
#include "strider/app/eval.hpp"
#include "strider/app/runtime.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_plant.hpp"
#include "strider/hal/sim/sim_sensors.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "strider/perception/hit_grid.hpp"
#include "task_table.hpp"
#include "tasks.hpp"
#include "wire_sim.hpp"

namespace strider::app {

// Everything the robot program owns, constructed in place once at init.
struct Runtime::Parts {
  core::Arena hal_arena{"hal.sim"};
  core::Arena perception_arena{"perception"};
  core::Arena nav_arena{"nav"};
  core::Arena app_arena{"app"};

  // Simulation HAL (the only backend set in this build).
  hal::sim::SimClock clock;
  hal::linux_backend::LinuxClock host_clock;
  hal::sim::SimWorld world;
  hal::sim::SimBody body;
  bool realtime = false;  // rate-group threads on the host clock instead of lockstep
  std::optional<hal::sim::SimCanNetwork> can_net;
  hal::sim::SimCanBus* can = nullptr;
  hal::sim::SimPlant plant;
  std::optional<hal::sim::SimLaserScanner> coronal;
  std::optional<hal::sim::SimLaserScanner> horizontal;
  std::optional<hal::sim::SimSpinningLidar> lidar;
  std::optional<hal::sim::SimRgbdCamera> rgbd;
  std::optional<hal::sim::SimImu> imu;
  std::optional<hal::sim::SimGpioInput> estop_line;
  hal::sim::SimGpioOutput motor_enable;
  // Sensors with `backend: wire`: Linux drivers against the simulated devices.
  WireSim wire;
  FaultInjector faults;
  // Real-time mode: the plant steps on its own thread, like hardware that runs regardless.
  std::thread plant_thread;
  std::atomic<bool> plant_run{false};
  core::TimeNs mission_t0 = 0;  // device-clock time the mission started at
  bool was_moving = false;

  EventLog events;
  // Structures found by perception (the structure-detection issue fills these; empty before).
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
  // Goal navigation (the planning group).
  bool goals_mode = false;
  perception::OccupancyMapper mapper;
  nav::Costmap global_costmap;
  nav::Costmap local_costmap;
  nav::GlobalPlanner planner;
  nav::DwaPlanner dwa;
  nav::Navigator navigator;
  MapFeed map_feed;
  PerceptionOut perception_out;
  PlanningTask planning_task;

  Scheduler scheduler;
  RateGroupSpec groups[std::size(kGroupTable)];
  TaskSpec tasks[std::size(kTaskTable)];
  std::size_t task_count = 0;

  core::Arena* arenas[4] = {&hal_arena, &perception_arena, &nav_arena, &app_arena};
};

}  // namespace strider::app
