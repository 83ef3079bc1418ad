// Simulation HAL figures (issue 3): a coronal and a horizontal UTM-30LX scan, a 16-channel
// sweep and a 640x480 RGB-D frame in the office world, each on one core; and the whole office
// mission with every module on, reported as its real-time factor.
//   build/host/tests/bench/strider_bench_sim
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_sensors.hpp"

namespace {

using namespace strider;

const char* kMission = STRIDER_SOURCE_DIR "/config/missions/office.yaml";

struct Office {
  core::Arena arena{"bench"};
  app::MissionConfig mission = app::load_mission(kMission);
  hal::sim::SimWorld world;
  hal::sim::SimClock clock;
  hal::sim::SimBody body{core::Pose2{6.0, 0.0, 0.1}};  // mid-corridor, looking at the corner
  Office() {
    if (!world.init(arena, mission.world.spec)) std::abort();
  }
};

hal::LaserScannerInfo utm30() {
  hal::LaserScannerInfo in;
  in.steps = 1081;
  in.angle_min = static_cast<float>(-135.0 * M_PI / 180.0);
  in.angle_increment = static_cast<float>(0.25 * M_PI / 180.0);
  in.range_min = 0.023F;
  in.range_max = 30.0F;
  in.scan_period = 25'000'000;
  return in;
}

void scan_bench(benchmark::State& state, const app::MountConfig& mount) {
  Office o;
  hal::sim::SimScannerConfig c;
  c.info = utm30();
  c.mount = mount.pose();
  hal::sim::SimLaserScanner s(c, o.clock, o.world, o.body);
  if (!s.init(o.arena)) std::abort();
  std::vector<float> r(1081), in(1081);
  double x = 2.0;
  for (auto _ : state) {
    s.simulate({x, 0.0, 0.05}, r.data(), in.data(), true);  // a new pose every scan
    benchmark::DoNotOptimize(r.data());
    x = x > 12.0 ? 2.0 : x + 0.0075;
  }
  state.counters["vertical_fan"] = s.vertical_fan() ? 1 : 0;
}

void BM_CoronalScan(benchmark::State& state) {
  Office o;
  scan_bench(state, o.mission.robot.coronal_lidar->mount);
}
BENCHMARK(BM_CoronalScan)->Unit(benchmark::kMicrosecond);

void BM_HorizontalScan(benchmark::State& state) {
  Office o;
  scan_bench(state, o.mission.robot.horizontal_lidar->mount);
}
BENCHMARK(BM_HorizontalScan)->Unit(benchmark::kMicrosecond);

void BM_SpinningLidarSweep(benchmark::State& state) {
  Office o;
  const app::SpinningLidarConfig& lc = *o.mission.robot.spinning_lidar;
  hal::sim::SimSpinningLidarConfig c;
  c.mount = lc.mount.pose();
  hal::sim::SimSpinningLidar lidar(c, o.clock, o.world, o.body);
  if (!lidar.init(o.arena)) std::abort();
  std::vector<hal::LidarPoint> pts(c.max_points_per_batch);
  std::size_t points = 0;
  for (auto _ : state) {
    o.clock.advance(100'000'000);  // one revolution
    hal::LidarBatch b;
    b.points = pts;
    while (lidar.read(b).is_ok()) points += b.count;
  }
  state.counters["points_per_sweep"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SpinningLidarSweep)->Unit(benchmark::kMicrosecond);

void BM_RgbdFrame(benchmark::State& state) {
  Office o;
  const app::RgbdConfig& rc = *o.mission.robot.rgbd;
  hal::sim::SimRgbdConfig c;
  c.intrinsics = {rc.width,
                  rc.height,
                  static_cast<float>(rc.fx),
                  static_cast<float>(rc.fy),
                  static_cast<float>(rc.cx),
                  static_cast<float>(rc.cy)};
  c.mount = rc.mount.pose();
  hal::sim::SimRgbdCamera cam(c, o.clock, o.world, o.body);
  if (!cam.init(o.arena)) std::abort();
  std::vector<std::uint8_t> colour(rc.width * rc.height * 3);
  std::vector<std::uint16_t> depth(rc.width * rc.height);
  hal::RgbdFrame f;
  f.color = colour;
  f.depth = depth;
  double x = 2.0;
  for (auto _ : state) {
    cam.render({x, 0.0, 0.05}, f);
    benchmark::DoNotOptimize(depth.data());
    x = x > 12.0 ? 2.0 : x + 0.01;
  }
}
BENCHMARK(BM_RgbdFrame)->Unit(benchmark::kMicrosecond);

// The whole default mission, lockstep on one core, every module on, until the route is done.
void BM_OfficeMission(benchmark::State& state) {
  double rtf = 0.0, sim = 0.0;
  for (auto _ : state) {
    app::Runtime rt(app::load_mission(kMission));
    app::ErrorText err;
    if (!rt.init(1, app::RunMode::kLockstep, err)) std::abort();
    app::RunOptions opt;
    opt.duration_s = 180.0;
    opt.progress = false;
    const app::RunSummary s = rt.run(opt);
    rtf = s.realtime_factor;
    sim = s.sim_time_s;
  }
  state.counters["realtime_factor"] = rtf;
  state.counters["simulated_s"] = sim;
}
BENCHMARK(BM_OfficeMission)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
