// RGB-D stair detection speed on one core: 640 x 480 frames rendered from the simulated
// stairwell and steps worlds (stairs and hard negatives alike), each run through the whole
// pipeline and the shipped classifier. Prints the median time of every stage and the frame
// rate:
//   stairs-vision-bench frames=N fps=F total_ms=T gray_ms=.. dilate_ms=.. canny_ms=..
//   depth_edges_ms=.. hough_ms=.. group_ms=.. classify_ms=..
// (depth_edges_ms is 0 with a model trained without depth edges)
// Usage: strider_bench_stairs [--frames N] [--repeat R] [--model MODEL.yml]
#include <sched.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "stair_dataset.hpp"
#include "strider/app/config.hpp"
#include "strider/perception/stair_classifier.hpp"
#include "strider/perception/stair_vision.hpp"

using namespace strider;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 40, repeat = 5;
  std::string model = std::string(STRIDER_SOURCE_DIR) + "/config/models/stairs_geometric.yml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::max(4, std::atoi(argv[++i]));
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--model" && i + 1 < argc) {
      model = argv[++i];
    } else {
      std::fprintf(stderr, "usage: strider_bench_stairs [--frames N] [--repeat R] [--model M]\n");
      return 2;
    }
  }
  // One core: the figure the issue asks for.
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  if (sched_setaffinity(0, sizeof one, &one) != 0) std::perror("sched_setaffinity");

  const std::string dir = "/tmp/strider_bench_stairs_" + std::to_string(::getpid());
  app::DatasetOptions opt;
  opt.worlds = {std::string(STRIDER_SOURCE_DIR) + "/config/worlds/stairwell.yaml",
                std::string(STRIDER_SOURCE_DIR) + "/config/worlds/steps.yaml"};
  opt.out = dir;
  opt.frames = static_cast<std::uint32_t>(frames);
  opt.seed = 99;
  const app::RobotConfig rc =
      app::load_robot(std::string(STRIDER_SOURCE_DIR) + "/config/robot/p3at_sim.yaml");
  const hal::CameraIntrinsics k = rc.rgbd->intrinsics();
  std::string error;
  app::StairDataset d;
  if (!app::write_stair_dataset(opt, k, &error, nullptr) ||
      !app::read_stair_dataset(dir, d, &error)) {
    std::fprintf(stderr, "bench: %s\n", error.c_str());
    return 1;
  }
  core::Arena arena("bench");
  perception::StairClassifier clf;
  if (!clf.load(arena, model, &error)) {
    std::fprintf(stderr, "bench: %s\n", error.c_str());
    return 1;
  }
  perception::StairVision vision;
  if (!vision.init(arena, k, clf.pipeline())) {
    std::fprintf(stderr, "bench: pipeline init failed\n");
    return 1;
  }
  std::vector<std::vector<std::uint8_t>> colour(d.labels.size());
  std::vector<std::vector<std::uint16_t>> depth(d.labels.size());
  for (std::size_t i = 0; i < d.labels.size(); ++i) {
    if (!app::load_stair_frame(d, d.labels[i].frame, colour[i], depth[i], &error)) {
      std::fprintf(stderr, "bench: %s\n", error.c_str());
      return 1;
    }
  }
  std::vector<double> gray, dil, canny, depth_edges, hough, group, classify, total;
  std::size_t positives = 0;
  for (int r = 0; r < repeat; ++r) {
    for (std::size_t i = 0; i < d.labels.size(); ++i) {
      hal::RgbdFrame f;
      f.color = colour[i];
      f.depth = depth[i];
      perception::StairVisionTimes t;
      const auto t0 = std::chrono::steady_clock::now();
      const app::StairFrameLabel& l = d.labels[i];
      vision.process(f, {l.pitch_deg * M_PI / 180.0, l.roll_deg * M_PI / 180.0, l.height_m}, &t);
      const auto t1 = std::chrono::steady_clock::now();
      bool stair = false;
      for (std::size_t g = 0; g < vision.group_count(); ++g)
        stair = clf.is_stair(vision.feature(g)) || stair;
      const auto t2 = std::chrono::steady_clock::now();
      positives += stair ? 1 : 0;
      gray.push_back(t.gray_ms);
      dil.push_back(t.dilate_ms);
      canny.push_back(t.canny_ms);
      depth_edges.push_back(t.depth_edges_ms);
      hough.push_back(t.hough_ms);
      group.push_back(t.group_ms);
      classify.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      total.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    }
  }
  double sum = 0;
  for (const double v : total) sum += v;
  std::printf(
      "stairs-vision-bench frames=%zu fps=%.1f total_ms=%.3f gray_ms=%.3f dilate_ms=%.3f "
      "canny_ms=%.3f depth_edges_ms=%.3f hough_ms=%.3f group_ms=%.3f classify_ms=%.3f "
      "width=%u height=%u stair_calls=%zu\n",
      total.size(), 1000.0 * static_cast<double>(total.size()) / sum, median(total), median(gray),
      median(dil), median(canny), median(depth_edges), median(hough), median(group),
      median(classify), k.width, k.height, positives);
  std::filesystem::remove_all(dir);
  return 0;
}
