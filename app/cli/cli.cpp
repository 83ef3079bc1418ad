#include "strider/app/cli.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <vector>

#include "ctl.hpp"
#include "drive_test.hpp"
#include "lidar_cli.hpp"
#include "map_cli.hpp"
#include "sensor_cli.hpp"
#include "stairs_cli.hpp"
#include "strider/app/config.hpp"
#include "strider/app/eval.hpp"
#include "strider/app/runtime.hpp"
#include "version.hpp"

namespace strider::app {

namespace {

constexpr const char* kUsage =
    "usage: strider <command> [options]\n"
    "\n"
    "commands:\n"
    "  run         run a mission: a simulated world, or the real robot (docs/robot.md)\n"
    "  ctl         talk to a running robot through its control socket\n"
    "  eval        score a run's detections against a world's ground truth\n"
    "  eval stairs score the RGB-D stair classifier on a dataset (sensitivity, specificity, fps)\n"
    "  dataset stairs  render labelled RGB-D frames of a world's stairs and hard negatives\n"
    "  train stairs    train the RGB-D stair classifier on datasets\n"
    "  drive-test  the drive stack alone on real SocketCAN / GPIO, wheels off the ground\n"
    "  sim-drives  simulated motor controllers on a real CAN interface (a drive-test peer)\n"
    "  map         build an occupancy map from a keyframe file (poses + map points)\n"
    "  lidar       decode a spinning-lidar capture (pcap) into points as CSV\n"
    "  sensor-check  read a real Hokuyo, IMU or spinning lidar for a few seconds and report\n"
    "  sim-sensor  a simulated Hokuyo / flight controller / lidar on a real pty, tty or UDP\n"
    "  version     print the version and build\n"
    "\n"
    "`strider <command> --help` describes each command.\n";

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
    "                     static layer's prior; cells the robot maps itself replace it\n"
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

constexpr const char* kEvalUsage =
    "usage: strider eval --world WORLD.yaml --report REPORT.json\n"
    "\n"
    "Prints one line per class, doors then stairs:\n"
    "  doors precision=P recall=R tp=.. fp=.. fn=..\n"
    "A door detection matches an unmatched door whose centre is within 0.6 m, a stair\n"
    "detection an unmatched flight whose footprint grown by 0.5 m holds it; ground truth\n"
    "counts only where the report's true trajectory passed within 4 m. Recesses are never\n"
    "ground truth. Exit code 2 when a file cannot be read.\n";

constexpr const char* kVersionUsage =
    "usage: strider version\n\nPrints version, git revision, build type and target.\n";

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
  const RunSummary summary = runtime.run(options);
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

std::vector<Detection> read_detections(const YAML::Node& list, const char* size_key) {
  std::vector<Detection> out;
  if (!list || !list.IsSequence()) throw std::runtime_error("detections list missing");
  for (const YAML::Node& d : list) {
    Detection det;
    det.x = d["x"].as<double>();
    det.y = d["y"].as<double>();
    det.yaw = d["yaw"].as<double>();
    det.size = d[size_key].as<double>();
    det.score = d["score"].as<double>();
    out.push_back(det);
  }
  return out;
}

int cmd_eval(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string world_file, report_file;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kEvalUsage, out);
      return 0;
    }
    if ((a == "--world" || a == "--report") && i + 1 < argc) {
      (a == "--world" ? world_file : report_file) = argv[++i];
    } else {
      return usage_error(err, "eval", "unknown or incomplete option '" + std::string(a) + "'");
    }
  }
  if (world_file.empty() || report_file.empty()) {
    return usage_error(err, "eval", "--world WORLD.yaml and --report REPORT.json are required");
  }
  WorldConfig world;
  try {
    world = load_world(world_file);
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider eval: %s\n", e.what());
    return 2;
  }
  std::vector<XY> trajectory;
  std::vector<Detection> doors, stairs;
  try {
    const YAML::Node r = YAML::LoadFile(report_file);  // JSON is YAML
    const YAML::Node t = r["trajectory"];
    if (!t || !t.IsSequence()) throw std::runtime_error("trajectory missing");
    for (const YAML::Node& p : t) trajectory.push_back({p[0].as<double>(), p[1].as<double>()});
    doors = read_detections(r["detections"]["doors"], "width");
    stairs = read_detections(r["detections"]["stairs"], "steps");
  } catch (const std::exception& e) {
    std::fprintf(err, "strider eval: %s: not a Strider report (%s)\n", report_file.c_str(),
                 e.what());
    return 2;
  }
  const EvalResult res = evaluate(world.spec, trajectory, std::move(doors), std::move(stairs));
  const ClassScore* classes[2] = {&res.doors, &res.stairs};
  const char* names[2] = {"doors", "stairs"};
  for (int c = 0; c < 2; ++c) {
    const ClassScore& s = *classes[c];
    std::fprintf(out, "%s precision=%.3f recall=%.3f tp=%zu fp=%zu fn=%zu\n", names[c],
                 s.precision(), s.recall(), s.tp, s.fp, s.fn);
  }
  return 0;
}

}  // namespace

int cli_main(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
             const CliSignals& signals) {
  if (argc < 2) {
    std::fputs(kUsage, err);
    return 2;
  }
  const std::string_view cmd = argv[1];
  if (is_help(cmd)) {
    std::fputs(kUsage, out);
    return 0;
  }
  if (cmd == "run") return cmd_run(argc - 2, argv + 2, out, err, signals);
  if (cmd == "version" || cmd == "--version") return cmd_version(argc - 2, argv + 2, out, err);
  if (cmd == "eval" && argc >= 3 && std::string_view(argv[2]) == "stairs") {
    return cmd_eval_stairs(argc - 3, argv + 3, out, err);
  }
  if (cmd == "eval") return cmd_eval(argc - 2, argv + 2, out, err);
  if (cmd == "dataset") return cmd_dataset(argc - 2, argv + 2, out, err);
  if (cmd == "train") return cmd_train(argc - 2, argv + 2, out, err);
  if (cmd == "ctl") return cmd_ctl(argc - 2, argv + 2, out, err);
  if (cmd == "drive-test") return cmd_drive_test(argc - 2, argv + 2, out, err, signals);
  if (cmd == "sim-drives") return cmd_sim_drives(argc - 2, argv + 2, out, err, signals);
  if (cmd == "map") return cmd_map(argc - 2, argv + 2, out, err);
  if (cmd == "lidar") return cmd_lidar(argc - 2, argv + 2, out, err);
  if (cmd == "sensor-check") return cmd_sensor_check(argc - 2, argv + 2, out, err, signals);
  if (cmd == "sim-sensor") return cmd_sim_sensor(argc - 2, argv + 2, out, err, signals);
  std::fprintf(err, "strider: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}

}  // namespace strider::app
