#include "run_cli.hpp"
#include "strider/core/alloc_counter.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include "ctl.hpp"
#include "drive_test.hpp"
#include "sensor_cli.hpp"
#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"
#include "version.hpp"

namespace strider::app {

namespace {

constexpr const char* kRunUsage =
    "usage: strider run --config MISSION.yaml --out DIR [--world WORLD.yaml] [--map MAP.yaml]\n"
    "                   [--duration SECONDS] [--seed N] [--realtime] [--quiet]\n"
    "\n"
    "Loads the mission and the robot, parameter and world files it names (every key is\n"
    "validated; a bad file stops start-up with exit code 2), prints the memory table, drives\n"
    "the simulated robot to the world's goals (or along its route, mission.navigate) with the\n"
    "static scheduler and writes DIR/report.json, DIR/map.png and the occupancy map\n"
    "DIR/occupancy.pgm / .yaml / .png (see docs/report.md, docs/navigation.md).\n"
    "\n"
    "  --config FILE      mission file, e.g. config/missions/office.yaml\n"
    "  --out DIR          output folder, created if missing\n"
    "  --world FILE       run in this world instead of the mission's (docs/worlds.md)\n"
    "  --map FILE         a map_server map (e.g. a previous run's occupancy.yaml) as the\n"
    "                     static layer's prior (cells the robot maps itself replace it)\n"
    "                     and the map the robot localizes on instead of building its own\n"
    "  --duration SECONDS simulated time at most (default: the mission's duration); the run\n"
    "                     ends earlier when every goal is settled (or the route is done)\n"
    "  --seed N           random seed; the same seed gives a bit-identical run (default: the\n"
    "                     mission's seed)\n"
    "  --realtime         run the rate groups as real-time threads on the host clock\n"
    "                     (SCHED_FIFO, CPU affinity and mlockall when permitted) instead of\n"
    "                     lockstep on the simulated clock; --duration is then wall time\n"
    "  --quiet            no progress lines\n"
    "SIGUSR1 prints the scheduler statistics; SIGINT / SIGTERM stop the run and still write\n"
    "the report.\n";

constexpr const char* kVersionUsage =
    "usage: strider version\n\nPrints version, git revision, build type and target.\n";

}  // namespace

bool is_help(std::string_view a) {
  return a == "--help" || a == "-h";
}

int usage_error(std::FILE* err, const char* cmd, const std::string& what) {
  std::fprintf(err, "strider %s: %s (see `strider %s --help`)\n", cmd, what.c_str(), cmd);
  return 2;
}

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s, &end);
  return errno == 0 && end != s && *end == '\0';
}

bool parse_u64(const char* s, std::uint64_t& out) {
  if (*s == '-' || *s == '\0') return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoull(s, &end, 10);
  return errno == 0 && *end == '\0';
}

int cmd_run(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
            const CliSignals& signals) {
  std::string config, out_dir, world, map_file;
  double duration = -1.0;
  std::uint64_t seed = 0;
  bool have_seed = false, quiet = false, realtime = false;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (is_help(a)) {
      std::fputs(kRunUsage, out);
      return 0;
    } else if (a == "--config") {
      const char* v = value();
      if (v == nullptr) return usage_error(err, "run", "--config needs a file");
      config = v;
    } else if (a == "--out") {
      const char* v = value();
      if (v == nullptr) return usage_error(err, "run", "--out needs a folder");
      out_dir = v;
    } else if (a == "--world") {
      const char* v = value();
      if (v == nullptr) return usage_error(err, "run", "--world needs a file");
      world = v;
    } else if (a == "--map") {
      const char* v = value();
      if (v == nullptr) return usage_error(err, "run", "--map needs a map_server YAML file");
      map_file = v;
    } else if (a == "--duration") {
      const char* v = value();
      if (v == nullptr || !parse_double(v, duration) || !(duration > 0.0) || duration > 1e6) {
        return usage_error(err, "run", "--duration needs a number of seconds in (0, 1e6]");
      }
    } else if (a == "--seed") {
      const char* v = value();
      if (v == nullptr || !parse_u64(v, seed)) {
        return usage_error(err, "run", "--seed needs a non-negative integer");
      }
      have_seed = true;
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      return usage_error(err, "run", "unknown option '" + std::string(a) + "'");
    }
  }
  if (config.empty()) return usage_error(err, "run", "--config MISSION.yaml is required");
  if (out_dir.empty()) return usage_error(err, "run", "--out DIR is required");

  MissionConfig mission;
  try {
    mission = load_mission(config, world);
    if (!map_file.empty()) mission.map_file = map_file;
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider: config error: %s\n", e.what());
    return 2;
  }
  RunOptions options;
  options.duration_s = duration > 0.0 ? duration : mission.duration_s;
  options.seed = have_seed ? seed : mission.seed;
  options.progress = !quiet;
  options.stats_request = signals.stats_request;
  options.stop_request = signals.stop_request;
  options.lidar_capture = (std::filesystem::path(out_dir) / "lidar.pcap").string();

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(err, "strider: cannot create output folder %s: %s\n", out_dir.c_str(),
                 ec.message().c_str());
    return 1;
  }

  const bool real_robot = !mission.has_world;
  Runtime runtime(std::move(mission));
  ErrorText error;
  if (!runtime.init(options.seed, realtime ? RunMode::kRealtime : RunMode::kLockstep, error)) {
    std::fprintf(err, "strider: start-up failed: %s\n", error.text);
    return real_robot ? 1 : 2;  // a device that is not there is not a bad file
  }
  if (!quiet) runtime.print_memory_table(out);
  std::fflush(out);
  // The steady state's heap allocations, counted where the executable links the counting
  // allocator (between the start barrier and the end of the loop; none are expected).
  struct Count {
    const CliSignals* s;
    std::uint64_t at_start = 0, at_stop = 0;
  } count{&signals};
  RunHooks hooks;
  hooks.ctx = &count;
  hooks.on_start = [](void* c) {
    auto& k = *static_cast<Count*>(c);
    k.at_start = k.s->allocations->load();
    k.s->count_allocations->store(true);
  };
  hooks.on_stop = [](void* c) {
    auto& k = *static_cast<Count*>(c);
    k.s->count_allocations->store(false);
    k.at_stop = k.s->allocations->load();
  };
  const bool counted = signals.count_allocations != nullptr && signals.allocations != nullptr;
  RunSummary summary = runtime.run(options, counted ? &hooks : nullptr);
  summary.steady_allocations =
      counted ? static_cast<std::int64_t>(count.at_stop - count.at_start) : -1;
  const std::string report = (std::filesystem::path(out_dir) / "report.json").string();
  if (!runtime.write_report(report, options, summary, error)) {
    std::fprintf(err, "strider: %s\n", error.text);
    return 1;
  }
  if (summary.startup_failed) {
    std::fprintf(err, "strider: start-up failed: %s; the drives were never enabled\n",
                 summary.failure);
    return 1;
  }
  const std::string map = (std::filesystem::path(out_dir) / "map.png").string();
  if (!runtime.write_map(map, error) || !runtime.write_occupancy(out_dir, error)) {
    std::fprintf(err, "strider: %s\n", error.text);
    return 1;
  }
  std::fprintf(out, "strider: ran %.1f s simulated in %.2f s (real-time factor %.1f)%s%s\n",
               summary.sim_time_s, summary.wall_time_s, summary.realtime_factor,
               summary.route_done ? ", mission done" : ", mission not finished",
               summary.stopped_early ? ", stopped early" : "");
  std::fprintf(out, "strider: report: %s\n", report.c_str());
  std::fprintf(out, "strider: map: %s\n", map.c_str());
  return 0;
}

int cmd_version(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  if (argc > 0 && is_help(argv[0])) {
    std::fputs(kVersionUsage, out);
    return 0;
  }
  if (argc > 0) return usage_error(err, "version", "takes no arguments");
  std::fprintf(out, "strider %s (git %s, %s, %s, %s)\n", kVersion, kGitSha, kBuildType, kTargetArch,
               kCompiler);
  return 0;
}

int robot_command(const std::string_view cmd, int argc, const char* const* argv, std::FILE* out,
                  std::FILE* err, const CliSignals& signals, bool& handled) {
  handled = true;
  if (cmd == "run") return cmd_run(argc, argv, out, err, signals);
  if (cmd == "version" || cmd == "--version") return cmd_version(argc, argv, out, err);
  if (cmd == "ctl") return cmd_ctl(argc, argv, out, err);
  if (cmd == "drive-test") return cmd_drive_test(argc, argv, out, err, signals);
  if (cmd == "sim-drives") return cmd_sim_drives(argc, argv, out, err, signals);
  if (cmd == "sensor-check") return cmd_sensor_check(argc, argv, out, err, signals);
  if (cmd == "sim-sensor") return cmd_sim_sensor(argc, argv, out, err, signals);
  handled = false;
  return 2;
}

}  // namespace strider::app
