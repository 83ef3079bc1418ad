#pragma once
// One fuzz input for the keyframe-file parser and the mapper behind it: the bytes are parsed
// as a keyframe file; what parses is integrated into a small occupancy map, corrections and
// all, so the parser's output is exercised too. Nothing may crash, hang or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>

#include "strider/core/arena.hpp"
#include "strider/perception/keyframe_file.hpp"
#include "strider/perception/occupancy_map.hpp"

namespace strider::fuzz {

inline void run_keyframes(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  perception::KeyframeFile kf;
  std::string error;
  if (!perception::parse_keyframes(text, "fuzz", kf, error)) return;
  core::Arena arena("fuzz");
  perception::OccupancyParams p;
  p.resolution = 0.25;
  p.origin_x = p.origin_y = -20.0;
  p.nx = p.ny = 160;
  p.max_keyframes = kf.keyframes.size();
  p.max_keyframe_points = kf.points;
  perception::OccupancyMapper m;
  if (!m.init(arena, p)) return;
  for (const perception::KeyframeFile::Step& s : kf.steps) {
    if (s.is_batch) {
      (void)m.correct_keyframes(s.corrections.data(), s.corrections.size());
      continue;
    }
    const perception::KeyframeRecord& k = kf.keyframes[s.keyframe];
    (void)m.add_keyframe(k.id, k.pose, k.points.data(), k.points.size());
  }
  (void)m.compute(true);
}

}  // namespace strider::fuzz
