#pragma once
// The streaming architecture's per-chunk pipeline: chunking (the rolling grid follows the
// robot's path), then, once a chunk is complete, door and stair detection on it (next cycle) and
// the labelling of the points of what it found (the cycles after, a bounded share each), so no
// cycle does all three. The camera's stair flights are merged into the same structure map. One
// step() per perception cycle; nothing allocates after init (every part is sized before).
#include <cstddef>
#include <cstdint>

#include "strider/core/spsc_ring.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/clock.hpp"
#include "strider/perception/pose_history.hpp"
#include "strider/perception/stream_map.hpp"
#include "strider/perception/structures.hpp"

namespace strider::perception {

// Host time one chunk took: building it (refill and fit steps), detection, labelling.
struct ChunkTiming {
  core::TimeNs build_ns = 0, detect_ns = 0, label_ns = 0;
  std::uint32_t fits = 0;
};

// Flights the RGB-D stair detector found, merged into the structure map.
struct CameraStairMerge {
  core::SpscRing<Stairs>* detections = nullptr;
  std::uint64_t merged = 0, new_stairs = 0, list_full = 0;
  // Returns true when the map changed.
  bool drain(StructureMap& map, core::TimeNs now);
};

struct ChunkCounters {
  std::uint64_t detections = 0;  // chunks the detector ran on
  std::uint64_t camera_merged = 0, camera_new_stairs = 0, camera_list_full = 0;
};

class ChunkPipeline {
 public:
  static constexpr std::size_t kTimings = 512;  // the last chunks' host times (the benchmark's)
  struct Parts {
    StreamMap* stream = nullptr;
    PoseHistory* history = nullptr;
    StructureDetector* detector = nullptr;  // nullptr: chunking alone
    StructureMap* structures = nullptr;
    StructureLabeler* labeler = nullptr;
    const hal::Clock* cpu_clock = nullptr;  // host time, for the per-chunk work figures
  };
  struct Step {
    bool changed = false;    // the structure map changed: republish it
    std::size_t queued = 0;  // chunks left behind and waiting, plus the one in hand
    bool have_pose = false;  // nothing ran before the first pose
  };
  void bind(const Parts& parts) { p_ = parts; }
  void set_camera_stairs(core::SpscRing<Stairs>* detections) { camera_.detections = detections; }
  Step step(core::TimeNs now);

  [[nodiscard]] bool idle() const { return stage_ == Stage::kChunking && p_.stream->drained(); }
  [[nodiscard]] ChunkCounters counters() const {
    return {detections_, camera_.merged, camera_.new_stairs, camera_.list_full};
  }
  [[nodiscard]] std::size_t timing_count() const { return timing_count_; }  // chunks timed
  [[nodiscard]] const ChunkTiming& timing(std::size_t i) const { return timings_[i % kTimings]; }

 private:
  enum class Stage : std::uint8_t { kChunking, kDetect, kLabel };
  Parts p_{};
  CameraStairMerge camera_;
  Stage stage_ = Stage::kChunking;
  std::uint64_t detections_ = 0;
  ChunkTiming timings_[kTimings] = {};
  std::size_t timing_count_ = 0;
  ChunkTiming current_{};
};

}  // namespace strider::perception
