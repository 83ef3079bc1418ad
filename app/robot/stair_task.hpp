#pragma once
// The RGB-D stair detector in the mission: the camera task hands frames to it through a fixed
// FIFO of frame slots (in order; a frame that finds the FIFO full is dropped and counted,
// nothing queues without bound), and the detector task runs the pipeline and the classifier
// on the oldest frame each cycle. A stair frame's best group is projected into the world and
// handed (through a second ring) to the perception group, which owns the structure map and
// merges it into the stairs there, tagged as seen by the camera.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/core/time.hpp"
#include "strider/perception/stair_classifier.hpp"
#include "strider/perception/stair_vision.hpp"
#include "strider/perception/structures.hpp"

namespace strider::app {

struct StairFrameSlot {
  core::FixedVector<std::uint8_t> color;
  core::FixedVector<std::uint16_t> depth;
  core::TimeNs stamp = 0;
  std::uint32_t sequence = 0;
  core::Pose3 camera{};  // camera body frame in the world at the frame's time
  bool has_pose = false;
};

// Single producer (the camera task), single consumer (the detector task); the slots are
// written and read in place, so a hand-off copies nothing.
class StairFrameRing {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t slots, std::size_t pixels);
  // Producer: the slot to fill next, or nullptr when every slot is still queued.
  [[nodiscard]] StairFrameSlot* begin_write();
  void commit();  // producer: the slot from begin_write() is queued
  void drop();    // producer: a frame that found the FIFO full
  // Consumer: the oldest queued slot, or nullptr; pop() hands it back.
  [[nodiscard]] StairFrameSlot* front();
  void pop();
  [[nodiscard]] std::uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::size_t capacity() const { return count_; }

 private:
  StairFrameSlot* slots_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::atomic<std::uint64_t> pushed_{0}, dropped_{0};
};

// A camera detection in the world, for map.png.
struct CameraStairMark {
  double x = 0, y = 0, yaw = 0, width = 0;
};

struct StairVisionTask {
  StairFrameRing* ring = nullptr;
  perception::StairVision vision;
  perception::StairClassifier classifier;
  core::SpscRing<perception::Stairs> detections;  // world-frame flights, to the perception group
  std::uint64_t frames = 0, stair_frames = 0, unprojected = 0, implausible = 0, no_pose = 0,
                handoff_drops = 0;
  // The projected flight's rise and run per edge must lie within these (m); an edge is a
  // nosing or a riser's foot, so half a step is the low end.
  double min_rise = 0.05, max_rise = 0.25, min_run = 0.08, max_run = 0.45;
  static constexpr std::size_t kMarks = 256;
  CameraStairMark marks[kMarks] = {};
  std::size_t mark_count = 0;  // detections handed over in all (the last kMarks are kept)

  [[nodiscard]] bool init(core::Arena& arena, const hal::CameraIntrinsics& k,
                          const std::string& model, const perception::StairVisionParams& p,
                          std::string* error);
  void run(core::TimeNs now);
};

}  // namespace strider::app
