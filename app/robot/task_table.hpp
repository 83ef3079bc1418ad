#pragma once
// The one table of every task Strider runs: rate group, period, budget and order. The rate
// groups' periods live here too; their thread priority and CPU come from the parameter file.
#include <cstdint>

#include "strider/app/runtime.hpp"
#include "strider/app/scheduler.hpp"

namespace strider::app {

// Each row's binder hands the scheduler its task object in the robot assembly, or nothing
// when the robot has no use for it (no such sensor, route mode): the row is then left out.
using TaskBinder = TaskFn (*)(Runtime::Parts& parts);
TaskFn bind_imu(Runtime::Parts& p);
TaskFn bind_estop(Runtime::Parts& p);
TaskFn bind_navigate(Runtime::Parts& p);
TaskFn bind_drive(Runtime::Parts& p);
TaskFn bind_can_io(Runtime::Parts& p);
TaskFn bind_pose_history(Runtime::Parts& p);
TaskFn bind_scan_ingest(Runtime::Parts& p);
TaskFn bind_rgbd(Runtime::Parts& p);
TaskFn bind_lidar_ingest(Runtime::Parts& p);
TaskFn bind_chunking(Runtime::Parts& p);
TaskFn bind_health(Runtime::Parts& p);
TaskFn bind_mapping(Runtime::Parts& p);
TaskFn bind_local_plan(Runtime::Parts& p);
TaskFn bind_stair_vision(Runtime::Parts& p);
TaskFn bind_localize(Runtime::Parts& p);
TaskFn bind_loop_closure(Runtime::Parts& p);

enum GroupId : std::uint8_t {
  kFast = 0,
  kControl = 1,
  kPerception = 2,
  kSlow = 3,
  kPlanning = 4,
  kVision = 5,
  kLocalization = 6
};

struct GroupRow {
  const char* name;
  std::int64_t period_us;
};

struct TaskRow {
  const char* name;
  GroupId group;
  std::int64_t period_us;
  std::int64_t budget_us;
  std::uint8_t order;
  TaskBinder bind;
};

// clang-format off
inline constexpr GroupRow kGroupTable[] = {
  {"fast",        5'000},
  {"control",    20'000},
  {"perception", 25'000},
  {"slow",      100'000},
  {"planning",  100'000},
  {"vision",     30'000},  // faster than the camera's 30 frames/s, so the FIFO drains
  {"localization", 25'000},  // the horizontal lidar's 40 Hz
};

// Budgets are the measured worst case on the development machine with margin; the report's
// max_us column against budget_us is how they are re-measured (simulated sensors do their ray
// casting inside the reading task, so sim budgets include it).
inline constexpr TaskRow kTaskTable[] = {
  // name            group         period_us  budget_us  order  binder
  {"imu",            kFast,            5'000,       200,     0, bind_imu},
  {"estop",          kFast,            5'000,       100,     1, bind_estop},
  {"navigate",       kControl,        20'000,       300,     0, bind_navigate},
  {"drive",          kControl,        20'000,       300,     1, bind_drive},
  {"can_io",         kControl,        20'000,       600,     2, bind_can_io},
  {"pose_history",   kPerception,     25'000,        50,     0, bind_pose_history},
  {"scan_ingest",    kPerception,     25'000,     2'000,     1, bind_scan_ingest},
  {"rgbd",           kPerception,     25'000,     3'000,     2, bind_rgbd},
  {"lidar_ingest",   kPerception,    100'000,     7'000,     3, bind_lidar_ingest},
  {"chunking",       kPerception,     25'000,     8'000,     4, bind_chunking},
  {"health",         kSlow,          100'000,       200,     0, bind_health},
  {"mapping",        kPlanning,      100'000,    20'000,     0, bind_mapping},
  {"local_plan",     kPlanning,      100'000,    40'000,     1, bind_local_plan},
  {"stair_vision",   kVision,         30'000,    12'000,     0, bind_stair_vision},
  {"localize",       kLocalization,   25'000,     4'000,     0, bind_localize},
  {"loop_closure",   kLocalization,  100'000,    15'000,     1, bind_loop_closure},
};
// clang-format on

// The row of a task by name (the table is the one place periods are written down).
constexpr const TaskRow& task_row(const char* name) {
  for (const TaskRow& row : kTaskTable) {
    const char* a = row.name;
    const char* b = name;
    while (*a != '\0' && *a == *b) ++a, ++b;
    if (*a == *b) return row;
  }
  throw "no such task in kTaskTable";  // a compile-time error when evaluated as constexpr
}

}  // namespace strider::app
