#pragma once
// Operator control: a Unix domain socket served by its own ordinary (non-real-time) thread.
// Requests reach the robot through a preallocated single-producer ring (goals, cancel, read by
// the planning group) and the drive task's atomic request counters (enable, stop); what
// `status` prints comes from sequence locks the tasks publish. The server never blocks a
// rate group and a rate group never waits for it.
//
// Protocol: one request line per connection, one reply (lines ending in "\n", the last one
// "ok" or "error: WHY"):
//   status | enable | stop | goal X Y YAW | cancel | pose X Y YAW
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "strider/app/scheduler.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/core/spsc_ring.hpp"

namespace strider::app {

struct DriveTask;

struct GoalRequest {
  double x = 0, y = 0, yaw = 0;
  std::uint8_t cancel = 0;  // 1: cancel every goal instead
};

// The operator's pose for the robot on its prior map (`strider ctl pose`, a mission's
// set_pose): the newest one wins. Any thread may post (a second writer at the same moment is
// refused, not waited for); the localization task takes it.
struct PoseRequest {
  double x = 0, y = 0, yaw = 0;
  std::uint64_t id = 0;  // 0: none yet
};
class PoseMailbox {
 public:
  [[nodiscard]] bool post(double x, double y, double yaw) {
    if (writing_.test_and_set(std::memory_order_acquire)) return false;
    slot_.store(PoseRequest{x, y, yaw, next_id_++});
    writing_.clear(std::memory_order_release);
    return true;
  }
  // The localization task only: true with a request newer than the last one taken.
  [[nodiscard]] bool take(PoseRequest& out) {
    const PoseRequest r = slot_.load();
    if (r.id == 0 || r.id == taken_) return false;
    taken_ = r.id;
    out = r;
    return true;
  }

 private:
  core::SeqLock<PoseRequest> slot_;
  std::atomic_flag writing_ = ATOMIC_FLAG_INIT;
  std::uint64_t next_id_ = 1;  // under writing_
  std::uint64_t taken_ = 0;    // the taker's
};

// The drive side of the robot, as the control cycle last saw it.
struct DriveStatus {
  static constexpr std::size_t kMaxAxes = 8;
  std::uint8_t safety_state = 0;  // nav::SafetyState
  std::uint8_t cause = 0;         // nav::StopCause latched
  std::uint8_t soft_cause = 0;
  std::uint8_t estop = 1;  // pressed or unreadable
  std::uint8_t bus_state = 0;
  std::uint8_t axes = 0;
  std::uint8_t node[kMaxAxes] = {};
  std::uint8_t phase[kMaxAxes] = {};  // hal::AxisPhase
  std::uint8_t motor_enable = 0;
  std::uint64_t enables = 0, refused = 0;
  double x = 0, y = 0, yaw = 0;  // the pose the robot drives on
  double linear = 0, angular = 0;
};

struct SensorStatus {
  static constexpr std::size_t kMax = 8;
  std::uint32_t count = 0;
  const char* name[kMax] = {};
  double age_s[kMax] = {};  // since the newest data; < 0: none yet
  std::uint8_t stale[kMax] = {};
};

struct GoalStatus {
  std::uint32_t total = 0, settled = 0, current = 0, refused = 0;
  std::uint8_t active = 0;
  double x = 0, y = 0;  // the goal in progress
  double share = 0.0;   // of the goal in progress: 1 - path still to go / its first plan's length
};

// The robot's end of the control socket, built at init.
struct ControlPort {
  core::SpscRing<GoalRequest> goals;  // control thread -> planning group
  DriveTask* drive = nullptr;
  const core::SeqLock<DriveStatus>* drive_status = nullptr;
  const core::SeqLock<SensorStatus>* sensor_status = nullptr;
  const core::SeqLock<GoalStatus>* goal_status = nullptr;  // nullptr: route mode
  PoseMailbox* pose = nullptr;  // nullptr: no prior map (SLAM maps from where it started)
  const char* mission = "";
  const char* backend = "";
  std::atomic<std::uint64_t> requests{0}, refused{0}, malformed{0};
  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity) {
    return goals.init(arena, capacity);
  }
};

// Acts on one request line and writes the reply into `out` (always ending in "ok\n" or
// "error: ...\n"); returns its length. Fixed buffers: the server allocates nothing after start.
// Separate from the socket so it is tested without one.
std::size_t handle_request(ControlPort& port, const char* line, std::size_t len, char* out,
                           std::size_t cap);
inline constexpr std::size_t kControlReplyMax = 4096;

class ControlServer {
 public:
  ControlServer() = default;
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Creates the socket at `path` (mode 0660; group `group` when named), listening. Fails
  // with the path and the reason (an existing socket another process serves is not taken).
  [[nodiscard]] bool open(const std::string& path, const std::string& group, ErrorText& error);
  void start(ControlPort& port);  // the serving thread
  void stop();                    // joins it, removes the socket file
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  void serve();
  void answer(int fd);
  ControlPort* port_ = nullptr;
  int listen_fd_ = -1;
  std::string path_;
  unsigned group_id_ = 0;
  bool has_group_ = false;
  std::thread thread_;
  std::atomic<bool> run_{false};
};

}  // namespace strider::app
