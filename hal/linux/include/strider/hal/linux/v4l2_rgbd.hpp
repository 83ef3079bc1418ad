#pragma once
// An RGB-D camera from V4L2 capture nodes: a colour node (YUYV converted, or MJPG decoded, to
// BGR8) and, when given, a depth node (Z16 or Y16, 16-bit units of the intrinsics'
// depth_scale), paired by their timestamps within a tolerance. A frame waits at most for its
// partner's next frame; an older unmatched one is released and counted. A colour frame that
// does not decode is released, counted by kind and never delivered. Written into the
// consumer's buffers; nothing allocates after init (the JPEG decoder's rows come from the
// arena).
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/jpeg/jpeg.hpp"
#include "strider/hal/linux/v4l2_capture.hpp"
#include "strider/hal/rgbd_camera.hpp"

namespace strider::hal::linux_backend {

// BT.601 limited-range YUYV (Y0 U Y1 V) to BGR8, `stride` bytes per source line.
void yuyv_to_bgr(const std::uint8_t* src, std::uint32_t width, std::uint32_t height,
                 std::uint32_t stride, std::uint8_t* dst);

struct V4l2RgbdConfig {
  V4l2Config color{};  // formats: YUYV and / or MJPG, in preference order
  V4l2Config depth{};  // device empty: colour only (depth reads 0, no depth)
  CameraIntrinsics intrinsics{};
  core::TimeNs pair_tolerance = core::from_ms(10);
};

struct V4l2RgbdCounters {
  std::uint64_t pairs = 0;
  std::uint64_t unpaired_color = 0;
  std::uint64_t unpaired_depth = 0;
  std::uint64_t jpeg_errors = 0;  // colour frames that did not decode (by kind below)
  std::uint64_t jpeg_error_kinds[static_cast<std::size_t>(jpeg::JpegError::kCount)] = {};
};

class V4l2RgbdCamera final : public RgbdCamera {
 public:
  V4l2RgbdCamera(const V4l2RgbdConfig& cfg, const Clock& clock);
  // Opens both nodes; refuses colour formats other than YUYV and MJPG.
  [[nodiscard]] core::Status init(core::Arena& arena);
  [[nodiscard]] const CameraIntrinsics& intrinsics() const override { return cfg_.intrinsics; }
  [[nodiscard]] core::Status read_frame(RgbdFrame& frame) override;
  [[nodiscard]] const V4l2Capture& color() const { return color_; }
  [[nodiscard]] const V4l2Capture& depth() const { return depth_; }
  [[nodiscard]] const V4l2RgbdCounters& counters() const { return counters_; }
  // The last delivered frame's hand-off time: from DQBUF of the later of its two frames to the
  // images written into the consumer's buffers (conversion or decoding, pairing, copy).
  [[nodiscard]] core::TimeNs last_handoff() const { return last_handoff_; }
  // Why the last colour frame failed to decode ("" when none has).
  [[nodiscard]] const char* jpeg_detail() const { return jpeg_detail_; }

 private:
  [[nodiscard]] bool deliver(RgbdFrame& out);
  V4l2RgbdConfig cfg_;
  const Clock& clock_;
  V4l2Capture color_;
  V4l2Capture depth_;
  jpeg::JpegDecoder jpeg_;
  bool has_depth_ = false;
  V4l2Frame held_color_{}, held_depth_{};
  bool have_color_ = false, have_depth_ = false;
  std::uint32_t sequence_ = 0;
  V4l2RgbdCounters counters_;
  const char* jpeg_detail_ = "";
  core::TimeNs last_handoff_ = 0;
};

}  // namespace strider::hal::linux_backend
