#pragma once
// Colour + depth camera. Images are written into consumer-owned buffers sized from intrinsics().
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct CameraIntrinsics {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  float fx = 0.0F, fy = 0.0F, cx = 0.0F, cy = 0.0F;
  float depth_scale = 0.001F;  // metres per depth unit
};

struct RgbdFrame {
  core::TimeNs color_stamp = 0;
  core::TimeNs depth_stamp = 0;
  std::uint32_t sequence = 0;
  std::span<std::uint8_t> color;   // BGR8, width * height * 3
  std::span<std::uint16_t> depth;  // width * height, aligned to colour; 0 = no depth
};

class RgbdCamera {
 public:
  virtual ~RgbdCamera() = default;
  [[nodiscard]] virtual const CameraIntrinsics& intrinsics() const = 0;
  [[nodiscard]] virtual core::Status read_frame(RgbdFrame& frame) = 0;
};

}  // namespace strider::hal
