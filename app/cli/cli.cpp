#include "strider/app/cli.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lidar_cli.hpp"
#include "map_cli.hpp"
#include "run_cli.hpp"
#include "slam_cli.hpp"
#include "stairs_cli.hpp"
#include "strider/app/config.hpp"
#include "strider/app/eval.hpp"
#include "strider/app/runtime.hpp"
#include "strider/core/log.hpp"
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
    "  eval slam   score a SLAM trajectory against benchmark relations (Freiburg metric)\n"
    "  slam        2D SLAM of a CARMEN laser log: trajectory and map (docs/localization.md)\n"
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

constexpr const char* kEvalUsage =
    "usage: strider eval --world WORLD.yaml --report REPORT.json\n"
    "\n"
    "Prints one line per class, doors then stairs:\n"
    "  doors precision=P recall=R tp=.. fp=.. fn=..\n"
    "A door detection matches an unmatched door whose centre is within 0.6 m, a stair\n"
    "detection an unmatched flight whose footprint grown by 0.5 m holds it; ground truth\n"
    "counts only where the report's true trajectory passed within 4 m. Recesses are never\n"
    "ground truth. Exit code 2 when a file cannot be read.\n";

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
  ReportDetections run;
  try {
    std::ifstream in(report_file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open: " + core::errno_string(errno));
    std::ostringstream text;
    text << in.rdbuf();
    run = read_report_json(text.str());
  } catch (const std::exception& e) {
    std::fprintf(err, "strider eval: %s: not a Strider report (%s)\n", report_file.c_str(),
                 e.what());
    return 2;
  }
  const EvalResult res =
      evaluate(world.spec, run.trajectory, std::move(run.doors), std::move(run.stairs));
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
  bool handled = false;
  const int rc = robot_command(cmd, argc - 2, argv + 2, out, err, signals, handled);
  if (handled) return rc;
  if (cmd == "eval" && argc >= 3 && std::string_view(argv[2]) == "stairs") {
    return cmd_eval_stairs(argc - 3, argv + 3, out, err);
  }
  if (cmd == "eval" && argc >= 3 && std::string_view(argv[2]) == "slam") {
    return cmd_eval_slam(argc - 3, argv + 3, out, err);
  }
  if (cmd == "eval") return cmd_eval(argc - 2, argv + 2, out, err);
  if (cmd == "slam") return cmd_slam(argc - 2, argv + 2, out, err);
  if (cmd == "dataset") return cmd_dataset(argc - 2, argv + 2, out, err);
  if (cmd == "train") return cmd_train(argc - 2, argv + 2, out, err);
  if (cmd == "map") return cmd_map(argc - 2, argv + 2, out, err);
  if (cmd == "lidar") return cmd_lidar(argc - 2, argv + 2, out, err);
  std::fprintf(err, "strider: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}

}  // namespace strider::app
