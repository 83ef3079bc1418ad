// After the start barrier the steady-state loop allocates nothing: the default mission runs in
// simulation for more than 1,000 scheduler cycles with every module in the task table, under
// counting replacements of malloc / free / operator new / operator delete.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "counting_allocator.hpp"
#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"
#include "strider/perception/odom_filter.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::app {
namespace {

using test::g_allocations;
using test::g_count_allocations;
using test::g_frees;

void start_counting(void*) {
  g_allocations = 0;
  g_frees = 0;
  g_count_allocations = true;
}
void stop_counting(void*) {
  g_count_allocations = false;
}

TEST(ZeroAllocation, CounterSeesAllocations) {
  // The check must be able to fail: an allocation inside the window is counted.
  start_counting(nullptr);
  int* volatile p = new int(7);
  delete p;
  void* volatile q = std::malloc(64);
  std::free(q);
  std::string s(100, 'x');  // beyond the small-string buffer
  stop_counting(nullptr);
  EXPECT_GE(g_allocations.load(), 3U);
  EXPECT_GE(g_frees.load(), 2U);
}

TEST(ZeroAllocation, SteadyStateLoopOfTheDefaultMissionAllocatesNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
  mission.params.progress_period_s = 1.0;  // exercise the progress line inside the loop
  Runtime runtime(std::move(mission));
  ErrorText err;
  ASSERT_TRUE(runtime.init(1, RunMode::kLockstep, err)) << err.text;

  volatile std::sig_atomic_t stats_request = 1;  // and the SIGUSR1 statistics printout
  RunOptions options;
  options.duration_s = 6.0;  // 1,200 base ticks of 5 ms
  options.seed = 1;
  options.progress = true;
  options.stats_request = &stats_request;
  RunHooks hooks{&start_counting, &stop_counting, nullptr};
  const RunSummary summary = runtime.run(options, &hooks);

  EXPECT_GE(summary.ticks, 1000U);
  EXPECT_EQ(stats_request, 0);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
  // Every task of the table ran inside the counted window.
  const Scheduler& s = runtime.scheduler();
  ASSERT_GE(s.task_count(), 9U);
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    EXPECT_GT(s.task_stats(t).runs, 0U) << s.task(t).name;
  }
}

// The wire-level mission: the Linux drivers (SCIP over a pty, UDP lidar with recvmmsg, MAVLink
// over a pty) and the simulated devices feeding them.
TEST(ZeroAllocation, WireLevelMissionAllocatesNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office-wire.yaml");
  Runtime runtime(std::move(mission));
  ErrorText err;
  ASSERT_TRUE(runtime.init(1, RunMode::kLockstep, err)) << err.text;
  RunOptions options;
  options.duration_s = 6.0;
  options.seed = 1;
  options.progress = false;
  RunHooks hooks{&start_counting, &stop_counting, nullptr};
  const RunSummary summary = runtime.run(options, &hooks);
  EXPECT_GE(summary.ticks, 1000U);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
}

// The fault paths too: every kind of fault is injected, detected, logged and recovered from
// (safe stops, drive loss and re-configuration over CANopen, malformed scans) without a single
// allocation.
TEST(ZeroAllocation, FaultScheduleAndRecoveryAllocateNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office_faults.yaml");
  Runtime runtime(std::move(mission));
  ErrorText err;
  ASSERT_TRUE(runtime.init(7, RunMode::kLockstep, err)) << err.text;
  RunOptions options;
  options.duration_s = 46.0;  // past the last scheduled fault (44 s)
  options.seed = 7;
  options.progress = false;
  RunHooks hooks{&start_counting, &stop_counting, nullptr};
  const RunSummary summary = runtime.run(options, &hooks);
  EXPECT_DOUBLE_EQ(summary.sim_time_s, 46.0);
  // The streaming grids moved to new chunks (rolls, refills, refits) inside the window.
  EXPECT_GE(runtime.chunks_completed(), 2U);
  // ... and the structure detector searched them, found doors and labelled their points.
  EXPECT_GE(runtime.structure_searches(), 2U);
  EXPECT_GE(runtime.doors_found(), 1U);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
}

}  // namespace
}  // namespace strider::app

namespace strider::app {
namespace {

TEST(ZeroAllocation, RealtimeRateGroupThreadsAllocateNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
  mission.params.sched_fifo = false;  // the test runs beside others; priorities do not matter
  mission.params.lock_memory = false;
  mission.params.progress_period_s = 0.5;
  Runtime runtime(std::move(mission));
  ErrorText err;
  ASSERT_TRUE(runtime.init(1, RunMode::kRealtime, err)) << err.text;
  volatile std::sig_atomic_t stats_request = 1;
  RunOptions options;
  options.duration_s = 1.5;  // wall seconds: 300 cycles of the fast group
  options.progress = true;
  options.stats_request = &stats_request;
  RunHooks hooks{&start_counting, &stop_counting, nullptr};
  const RunSummary summary = runtime.run(options, &hooks);
  EXPECT_GE(summary.wall_time_s, 1.5);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
  EXPECT_GT(runtime.scheduler().task_stats(0).runs, 100U);
}

// A 4-simulated-second lockstep run of the mission with the counting window from the start
// barrier on; ASSERTs inside, so the caller checks HasFatalFailure().
void run_counted_lockstep(Runtime& runtime, RunSummary& summary, double duration_s = 4.0,
                          RunOptions* used = nullptr) {
  ErrorText err;
  ASSERT_TRUE(runtime.init(1, RunMode::kLockstep, err)) << err.text;
  RunOptions local;
  RunOptions& options = used != nullptr ? *used : local;
  options.duration_s = duration_s;
  options.seed = 1;
  RunHooks hooks{&start_counting, &stop_counting, nullptr};
  summary = runtime.run(options, &hooks);
}

// Runs of the named task in the scheduler's table (0 when there is none).
std::uint64_t runs_of(const Scheduler& s, std::string_view name) {
  for (std::size_t t = 0; t < s.task_count(); ++t) {
    if (std::string_view(s.task(t).name) == name) return s.task_stats(t).runs;
  }
  return 0;
}

// Localization on a prior map (`--map`): every scan tracked against the shipped office map
// inside the counted window.
TEST(ZeroAllocation, LocalizationOnAPriorMapAllocatesNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
  mission.map_file = std::string(STRIDER_SOURCE_DIR) + "/config/maps/office.yaml";
  Runtime runtime(std::move(mission));
  RunSummary summary;
  run_counted_lockstep(runtime, summary);
  if (HasFatalFailure()) return;
  EXPECT_GE(summary.ticks, 700U);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
  EXPECT_GT(runs_of(runtime.scheduler(), "localize"), 100U);
}

// A kidnapped robot on the prior map, found again by a check; kidnapped again into a look-alike
// place, lost and stopped, found by the operator's pose: the searches' background slices, the
// health watch, the mailbox and the events all inside the counted window.
TEST(ZeroAllocation, KidnapAndTheOperatorsPoseAllocateNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office_lookalike.yaml");
  FaultConfig first = mission.faults[0];
  first.at = 1.0;
  first.jump[0] = 12.0;  // the shipped office_kidnap's: the scans still fit, worse
  first.jump[1] = 6.0;
  first.jump[2] = 1.5708;
  mission.faults[0].at = 3.5;  // the look-alike place
  mission.faults[1].at = 5.5;  // the operator's pose: the robot has turned on the spot by then
  mission.faults[1].jump[0] = 8.2;
  mission.faults[1].jump[1] = -0.3;
  mission.faults[1].jump[2] = 0.6;
  mission.faults.insert(mission.faults.begin(), first);
  Runtime runtime(std::move(mission));
  RunSummary summary;
  RunOptions options;
  run_counted_lockstep(runtime, summary, 6.5, &options);
  if (HasFatalFailure()) return;
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
  const std::string path =
      (std::filesystem::temp_directory_path() / "strider_zero_alloc_kidnap.json").string();
  ErrorText err;
  ASSERT_TRUE(runtime.write_report(path, options, summary, err)) << err.text;
  const nlohmann::json r = nlohmann::json::parse(std::ifstream(path));
  std::filesystem::remove(path);
  const nlohmann::json& loc = r["localization"];
  EXPECT_GE(loc["check_corrections"].get<int>(), 1) << loc.dump();
  EXPECT_GE(loc["ambiguous_searches"].get<int>(), 1) << loc.dump();
  EXPECT_EQ(loc["operator_poses"].get<int>(), 1) << loc.dump();
  EXPECT_TRUE(loc["localized"].get<bool>());
}

// The RGB-D stair detector's whole path inside the counted window: frames through the FIFO,
// the pipeline and the classifier, stair frames projected and handed over, and the merge into
// the structure map, with a flight in front of the camera from the start.
TEST(ZeroAllocation, CameraStairDetectionAllocatesNothing) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml",
                   std::string(STRIDER_SOURCE_DIR) + "/config/worlds/stairwell.yaml");
  mission.world.start = core::Pose2{14.0, 2.5, 0.0};  // flight B rises 2.6 m ahead
  Runtime runtime(std::move(mission));
  RunSummary summary;
  run_counted_lockstep(runtime, summary);
  if (HasFatalFailure()) return;
  EXPECT_GE(summary.ticks, 700U);
  EXPECT_EQ(g_allocations.load(), 0U) << "heap allocations after the start barrier";
  EXPECT_EQ(g_frees.load(), 0U) << "heap frees after the start barrier";
  EXPECT_GE(runtime.stairs_found(), 1U) << "the camera's flight was merged";
  EXPECT_GT(runs_of(runtime.scheduler(), "stair_vision"), 100U);
}

// The estimators' real-time paths after their init: SLAM's add_scan (matching, insertion,
// submap turnover) and the odometry EKF.
TEST(ZeroAllocation, SlamRealtimePathAndOptimiserAllocateNothing) {
  perception::SlamParams p;
  p.submap_cells = 400;
  p.scans_per_submap = 10;
  p.max_nodes = 400;
  p.max_points = 400;
  p.submap_bytes = 8u << 20;
  p.precomputed_cells = std::size_t{500} * 500;
  auto slam = std::make_unique<perception::Slam2D>();
  ASSERT_TRUE(slam->init(p));
  // A 10 m x 6 m box seen from a robot driving a circle.
  std::vector<float> r(361);
  auto scan_at = [&](const core::Pose2& at, core::TimeNs t) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double a = at.yaw - 1.5707963 + static_cast<double>(i) * 3.14159265 / 360.0;
      const double dx = std::cos(a), dy = std::sin(a);
      const double tx = dx > 0 ? (5.0 - at.x) / dx : dx < 0 ? (-5.0 - at.x) / dx : 1e9;
      const double ty = dy > 0 ? (3.0 - at.y) / dy : dy < 0 ? (-3.0 - at.y) / dy : 1e9;
      r[i] = static_cast<float>(std::min(tx, ty) + (i % 40 == 0 ? 0.3 : 0.0));  // a few bumps
    }
    perception::LaserScan s;
    s.stamp = t;
    s.ranges = r.data();
    s.count = r.size();
    s.angle_min = -1.5707963;
    s.angle_increment = 3.14159265 / 360.0;
    s.odom = at;
    s.has_odom = true;
    return s;
  };
  core::Pose2 at{0.0, -2.0, 0.0};
  for (int k = 0; k < 30; ++k) {  // the first submaps and their growth, outside the window
    at = perception::compose(at, core::Pose2{0.1, 0.0, 0.05});
    (void)slam->add_scan(scan_at(at, (k + 1) * 100'000'000LL));
  }
  perception::OdomFilter odom;
  start_counting(nullptr);
  // Two turns of the circle: the background's loop-closure searches and the pose-graph
  // optimisations run inside the window too.
  for (int k = 30; k < 260; ++k) {
    at = perception::compose(at, core::Pose2{0.1, 0.0, 0.05});
    (void)slam->add_scan(scan_at(at, (k + 1) * 100'000'000LL));
    (void)odom.step({0.02, 0.002, 0.001, true, 0.001});
    if (k % 10 == 0) (void)slam->run_background(false);
  }
  (void)slam->run_background(true);
  stop_counting(nullptr);
  EXPECT_EQ(g_allocations.load(), 0U);
  EXPECT_GT(slam->counters().submaps, 5U);  // submaps were finished and started in the window
  EXPECT_GT(slam->counters().matched, 200U);
  EXPECT_GT(slam->counters().loop_closures, 0U);
  EXPECT_GT(slam->counters().optimisations, 0U);
  EXPECT_EQ(slam->counters().factor_full, 0U);
}

}  // namespace
}  // namespace strider::app
