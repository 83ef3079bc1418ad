#pragma once
// The CARMEN log parser and, for logs it accepts, the SLAM estimator on their scans: no crash,
// no sanitizer report, never a non-finite pose.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "carmen_log.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::fuzz {

inline void run_carmen(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  app::CarmenLog log;
  std::string why;
  if (!app::parse_carmen(text, log, why)) {
    if (why.empty()) std::abort();  // every refusal says why
    return;
  }
  if (log.scans.size() > 64) return;
  perception::SlamParams p;
  p.submap_cells = 128;
  p.scans_per_submap = 4;
  p.max_nodes = log.scans.size() + 2;
  p.max_points = 512;
  p.submap_bytes = 1u << 20;
  p.precomputed_cells = 200 * 200;
  p.precomputed_slots = 1;
  p.loop_stride = 1;
  p.loop_batch = 1;
  p.optimize_every = 1;
  auto slam = std::make_unique<perception::Slam2D>();
  if (!slam->init(p)) std::abort();
  for (const app::CarmenScan& s : log.scans) {
    const perception::LaserScan scan = app::to_laser_scan(s);
    const perception::ScanResult r = slam->add_scan(scan);
    (void)slam->run_background(false);
    if (!perception::finite(r.global)) std::abort();
  }
  (void)slam->run_background(true);
}

}  // namespace strider::fuzz
