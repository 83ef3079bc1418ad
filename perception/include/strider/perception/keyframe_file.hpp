#pragma once
// Keyframe files: poses with map points, as a visual SLAM system exports them, and the
// corrected poses of its loop closures (docs/navigation.md has the format). Text, one record
// per line, '#' starts a comment:
//   keyframe ID X Y Z QW QX QY QZ     the world-from-keyframe pose (metres, unit quaternion)
//   point X Y Z [NX NY NZ]            a map point in that keyframe's frame, optional normal
//   correction ID X Y Z QW QX QY QZ   a corrected pose; consecutive corrections are one batch
// Offline input (strider map): parsing allocates. Fuzzed (tests/fuzz/fuzz_keyframes.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include "strider/core/geometry.hpp"
#include "strider/perception/occupancy_map.hpp"

namespace strider::perception {

struct KeyframeRecord {
  std::uint32_t id = 0;
  core::Pose3 pose{};
  std::vector<KeyframePoint> points;
};

// What the file holds, in file order: keyframes, and after some of them a batch of corrections.
struct KeyframeFile {
  struct Step {
    bool is_batch = false;
    std::size_t keyframe = 0;               // index into keyframes
    std::vector<KeyframePose> corrections;  // a batch
  };
  std::vector<KeyframeRecord> keyframes;
  std::vector<Step> steps;
  std::size_t points = 0;
};

// Parses `text` (named `file` in errors). On a bad line returns false with
// "FILE:LINE: what was expected".
[[nodiscard]] bool parse_keyframes(const std::string& text, const std::string& file,
                                   KeyframeFile& out, std::string& error);
// A pose from a position and a quaternion (normalised; a zero quaternion is refused).
[[nodiscard]] bool pose_from_quaternion(double x, double y, double z, double qw, double qx,
                                        double qy, double qz, core::Pose3& out);

}  // namespace strider::perception
