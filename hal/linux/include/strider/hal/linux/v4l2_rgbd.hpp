#pragma once
// An RGB-D camera from V4L2 capture nodes: a colour node (YUYV, converted to BGR8) and, when
// given, a depth node (Z16 or Y16, 16-bit units of the intrinsics' depth_scale), paired by their
// timestamps within a tolerance. A frame waits at most for its partner's next frame; an older
// unmatched one is released and counted. Written into the consumer's buffers; nothing allocates
// after init. (MJPG colour needs a decoder that works in fixed memory: not yet.)
#include <cstdint>

#include "strider/hal/clock.hpp"
#include "strider/hal/linux/v4l2_capture.hpp"
#include "strider/hal/rgbd_camera.hpp"

namespace strider::hal::linux_backend {

// BT.601 limited-range YUYV (Y0 U Y1 V) to BGR8, `stride` bytes per source line.
void yuyv_to_bgr(const std::uint8_t* src, std::uint32_t width, std::uint32_t height,
                 std::uint32_t stride, std::uint8_t* dst);

struct V4l2RgbdConfig {
  V4l2Config color{};
  V4l2Config depth{};  // device empty: colour only (depth reads 0, no depth)
  CameraIntrinsics intrinsics{};
  core::TimeNs pair_tolerance = core::from_ms(10);
};

struct V4l2RgbdCounters {
  std::uint64_t pairs = 0;
  std::uint64_t unpaired_color = 0;
  std::uint64_t unpaired_depth = 0;
};

class V4l2RgbdCamera final : public RgbdCamera {
 public:
  V4l2RgbdCamera(const V4l2RgbdConfig& cfg, const Clock& clock);
  [[nodiscard]] core::Status init();
  [[nodiscard]] const CameraIntrinsics& intrinsics() const override { return cfg_.intrinsics; }
  [[nodiscard]] core::Status read_frame(RgbdFrame& frame) override;
  [[nodiscard]] const V4l2Capture& color() const { return color_; }
  [[nodiscard]] const V4l2Capture& depth() const { return depth_; }
  [[nodiscard]] const V4l2RgbdCounters& counters() const { return counters_; }

 private:
  void deliver(RgbdFrame& out);
  V4l2RgbdConfig cfg_;
  V4l2Capture color_;
  V4l2Capture depth_;
  bool has_depth_ = false;
  V4l2Frame held_color_{}, held_depth_{};
  bool have_color_ = false, have_depth_ = false;
  std::uint32_t sequence_ = 0;
  V4l2RgbdCounters counters_;
};

}  // namespace strider::hal::linux_backend
