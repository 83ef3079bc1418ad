// Door and stair detection figures (issue 5): the office mission end to end, in lockstep on one
// core, with the host time of every chunk's work taken by the chunk task itself:
//   * post-feature work: histograms, Radon transform, matched filters, fusion, NMS, the
//     world-frame list and the point labels (target <= 2 ms per chunk on the 80 x 80 grid);
//   * the chunk in all: its refill and plane-fit steps (the voxel features) plus the above.
//   build/host/tests/bench/strider_bench_structures [--seed N]
// The last line is machine-readable.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"

namespace {

using namespace strider;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: strider_bench_structures [--seed N]\n");
      return 2;
    }
  }
  app::MissionConfig mission =
      app::load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
  app::Runtime runtime(std::move(mission));
  app::ErrorText err;
  if (!runtime.init(seed, app::RunMode::kLockstep, err)) {
    std::fprintf(stderr, "%s\n", err.text);
    return 1;
  }
  app::RunOptions options;
  options.duration_s = 300.0;
  options.seed = seed;
  options.progress = false;
  const app::RunSummary summary = runtime.run(options);
  const std::vector<app::Runtime::ChunkWork> work = runtime.chunk_work();
  std::vector<double> post, total, build, fits, detect, label;
  for (const auto& w : work) {
    detect.push_back(w.detect_us);
    label.push_back(w.label_us);
    post.push_back(w.detect_us + w.label_us);
    total.push_back(w.build_us + w.detect_us + w.label_us);
    build.push_back(w.build_us);
    fits.push_back(w.fits);
  }
  std::printf(
      "# office mission, seed %llu: %.1f s simulated, route %s, %zu chunks, "
      "%zu doors and %zu flights found\n",
      static_cast<unsigned long long>(seed), summary.sim_time_s,
      summary.route_done ? "done" : "not done", work.size(), runtime.doors_found(),
      runtime.stairs_found());
  std::printf("# per chunk (us)          median      p90      max\n");
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("# %-22s %8.0f %8.0f %8.0f\n", name, percentile(v, 0.5), percentile(v, 0.9),
                percentile(v, 1.0));
  };
  row("  detection", detect);
  row("  labelling", label);
  row("post-feature work", post);
  row("chunk build (features)", build);
  row("chunk total", total);
  std::printf("# voxel fits per chunk: median %.0f, max %.0f\n", percentile(fits, 0.5),
              percentile(fits, 1.0));
  std::printf(
      "structures chunks=%zu post_feature_us_median=%.0f post_feature_us_max=%.0f "
      "chunk_total_us_median=%.0f chunk_total_us_max=%.0f\n",
      work.size(), percentile(post, 0.5), percentile(post, 1.0), percentile(total, 0.5),
      percentile(total, 1.0));
  return work.empty() ? 1 : 0;
}
