#pragma once
// Scoring detections against a world's ground truth (strider eval, docs/report.md).
//
// A door detection matches the nearest unmatched ground-truth door whose centre is within
// 0.6 m; a stair detection matches an unmatched flight whose footprint, grown by 0.5 m, holds
// its (x, y). Detections are taken in order of falling score; each ground truth is matched at
// most once and extra detections are false positives. Ground truth counts only if the true
// trajectory passed within 4 m of it: a detection matching uncounted ground truth is neither a
// true nor a false positive. Recesses are never ground truth. With no detections precision is
// 1; with no counted ground truth recall is 1.
#include <cstddef>
#include <string_view>
#include <vector>

#include "strider/hal/sim/world_spec.hpp"

namespace strider::app {

struct Detection {
  double x = 0, y = 0, yaw = 0;
  double size = 0;  // door width (m) or stair step count
  double score = 0;
  std::uint8_t sensors = 0;  // stairs: perception::kSeenByLidar | kSeenByCamera
  std::uint32_t camera_frames = 0;
};

struct ClassScore {
  std::size_t tp = 0, fp = 0, fn = 0, ignored = 0;
  [[nodiscard]] double precision() const {
    return tp + fp == 0 ? 1.0 : double(tp) / double(tp + fp);
  }
  [[nodiscard]] double recall() const { return tp + fn == 0 ? 1.0 : double(tp) / double(tp + fn); }
};

struct EvalResult {
  ClassScore doors, stairs;
};

inline constexpr double kDoorMatchRadius = 0.6;
inline constexpr double kStairFootprintMargin = 0.5;
inline constexpr double kVisitedRadius = 4.0;

struct XY {
  double x = 0, y = 0;
};

// What eval reads of a run's report.json: the true trajectory and the detections. The report
// writes a NaN or an infinity as JSON's null: a null trajectory point is left out, a detection
// with a null coordinate matches nothing (a false positive), a null score ranks last.
struct ReportDetections {
  std::vector<XY> trajectory;
  std::vector<Detection> doors, stairs;
};

// Parses report.json's text with a JSON library; throws std::runtime_error naming the key
// that is missing or of the wrong type, or where the JSON is malformed.
[[nodiscard]] ReportDetections read_report_json(std::string_view text);

[[nodiscard]] EvalResult evaluate(const hal::sim::WorldSpec& world,
                                  const std::vector<XY>& trajectory, std::vector<Detection> doors,
                                  std::vector<Detection> stairs);

}  // namespace strider::app
