#pragma once
// The one table of every task Strider runs: rate group, period, budget and order. The rate
// groups' periods live here too; their thread priority and CPU come from the parameter file.
#include <cstdint>

namespace strider::app {

enum GroupId : std::uint8_t {
  kFast = 0,
  kControl = 1,
  kPerception = 2,
  kSlow = 3,
  kPlanning = 4,
  kVision = 5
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
};

// clang-format off
inline constexpr GroupRow kGroupTable[] = {
  {"fast",        5'000},
  {"control",    20'000},
  {"perception", 25'000},
  {"slow",      100'000},
  {"planning",  100'000},
  {"vision",     30'000},  // faster than the camera's 30 frames/s, so the FIFO drains
};

// Budgets are the measured worst case on the development machine with margin; the report's
// max_us column against budget_us is how they are re-measured (simulated sensors do their ray
// casting inside the reading task, so sim budgets include it).
inline constexpr TaskRow kTaskTable[] = {
  // name            group         period_us  budget_us  order
  {"imu",            kFast,            5'000,       200,     0},
  {"estop",          kFast,            5'000,       100,     1},
  {"navigate",       kControl,        20'000,       300,     0},
  {"drive",          kControl,        20'000,       300,     1},
  {"can_io",         kControl,        20'000,       600,     2},
  {"pose_history",   kPerception,     25'000,        50,     0},
  {"scan_ingest",    kPerception,     25'000,     2'000,     1},
  {"rgbd",           kPerception,     25'000,     3'000,     2},
  {"lidar_ingest",   kPerception,    100'000,     7'000,     3},
  {"chunking",       kPerception,     25'000,     8'000,     4},
  {"health",         kSlow,          100'000,       200,     0},
  {"mapping",        kPlanning,      100'000,    20'000,     0},
  {"local_plan",     kPlanning,      100'000,    40'000,     1},
  {"stair_vision",   kVision,         30'000,    12'000,     0},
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
