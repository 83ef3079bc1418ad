#include "stair_task.hpp"

#include <cmath>

namespace strider::app {

bool StairFrameRing::init(core::Arena& arena, std::size_t slots, std::size_t pixels) {
  slots_ = arena.allocate<StairFrameSlot>(slots);
  if (slots_ == nullptr || slots == 0) return false;
  for (std::size_t i = 0; i < slots; ++i) {
    StairFrameSlot* s = new (&slots_[i]) StairFrameSlot();
    if (!s->color.init(arena, pixels * 3) || !s->color.resize(pixels * 3) ||
        !s->depth.init(arena, pixels) || !s->depth.resize(pixels)) {
      return false;
    }
  }
  count_ = slots;
  return true;
}

StairFrameSlot* StairFrameRing::begin_write() {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= count_) return nullptr;
  return &slots_[head % count_];
}

void StairFrameRing::commit() {
  head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  pushed_.fetch_add(1, std::memory_order_relaxed);
}

void StairFrameRing::drop() {
  dropped_.fetch_add(1, std::memory_order_relaxed);
}

StairFrameSlot* StairFrameRing::front() {
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return nullptr;
  return &slots_[tail % count_];
}

void StairFrameRing::pop() {
  tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}

bool StairVisionTask::init(core::Arena& arena, const hal::CameraIntrinsics& k,
                           const std::string& model, const perception::StairVisionParams& p,
                           std::string* error) {
  if (!classifier.load(arena, model, error)) return false;
  // The model's features depend on the pipeline it was trained with: the configured
  // pipeline must be that one.
  std::string values;
  if (const char* key = perception::pipeline_difference(p, classifier.pipeline(), &values)) {
    if (error != nullptr) {
      *error = std::string("perception.stair_vision.") + key + ": expected the value " + model +
               " was trained with (configured vs model: " + values + "); retrain the model";
    }
    return false;
  }
  perception::StairVisionParams vp = p;
  vp.features = classifier.features();
  if (!vision.init(arena, k, vp) || !detections.init(arena, 64)) {
    if (error != nullptr) *error = "stair vision buffers: the arena is too small";
    return false;
  }
  return true;
}

void StairVisionTask::run(core::TimeNs /*now*/) {
  StairFrameSlot* slot = ring->front();
  if (slot == nullptr) return;
  ++frames;
  if (!slot->has_pose) {
    ++no_pose;
    ring->pop();
    return;
  }
  hal::RgbdFrame frame;
  frame.color = {slot->color.data(), slot->color.size()};
  frame.depth = {slot->depth.data(), slot->depth.size()};
  frame.color_stamp = frame.depth_stamp = slot->stamp;
  vision.process(frame, perception::tilt_of(slot->camera));
  // The frame's best stair group, if any.
  double best = -1e300;
  std::size_t best_g = vision.group_count();
  for (std::size_t g = 0; g < vision.group_count(); ++g) {
    double score = 0.0;
    if (classifier.is_stair(vision.feature(g), &score) && score > best) {
      best = score;
      best_g = g;
    }
  }
  if (best_g < vision.group_count()) {
    ++stair_frames;
    perception::Stairs s;
    if (!perception::project_stairs(vision, vision.groups()[best_g], slot->depth.data(),
                                    slot->camera, best, s)) {
      ++unprojected;
    } else if (s.rise < min_rise || s.rise > max_rise || s.run < min_run || s.run > max_run) {
      ++implausible;  // no flight a robot meets: a step this tall or this deep
    } else if (!detections.try_push(s)) {
      ++handoff_drops;
    } else {
      marks[mark_count++ % kMarks] = CameraStairMark{s.x, s.y, s.yaw, s.width};
    }
  }
  ring->pop();
}

}  // namespace strider::app
