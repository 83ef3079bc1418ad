#include "strider/hal/linux/v4l2_rgbd.hpp"

#include <algorithm>
#include <cstring>

namespace strider::hal::linux_backend {

namespace {

std::uint8_t clamp8(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

}  // namespace

void yuyv_to_bgr(const std::uint8_t* src, std::uint32_t width, std::uint32_t height,
                 std::uint32_t stride, std::uint8_t* dst) {
  // Fixed point (x 256): 1.164 (Y - 16), 1.596 V, 0.813 V, 0.391 U, 2.018 U.
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* s = src + static_cast<std::size_t>(y) * stride;
    std::uint8_t* d = dst + static_cast<std::size_t>(y) * width * 3;
    for (std::uint32_t x = 0; x < width; x += 2) {
      const int u = s[1] - 128, v = s[3] - 128;
      const int rv = 409 * v, guv = -100 * u - 208 * v, bu = 516 * u;
      for (std::size_t k = 0; k < 2 && x + k < width; ++k) {
        const int c = 298 * (s[k * 2] - 16) + 128;
        d[0] = clamp8((c + bu) >> 8);
        d[1] = clamp8((c + guv) >> 8);
        d[2] = clamp8((c + rv) >> 8);
        d += 3;
      }
      s += 4;
    }
  }
}

V4l2RgbdCamera::V4l2RgbdCamera(const V4l2RgbdConfig& cfg, const Clock& clock)
    : cfg_(cfg),
      clock_(clock),
      color_(cfg.color, clock),
      depth_(cfg.depth, clock),
      has_depth_(!cfg.depth.device.empty()) {}

core::Status V4l2RgbdCamera::init(core::Arena& arena) {
  bool mjpg = false;
  for (const std::uint32_t f : cfg_.color.formats) {
    if (f == 0) break;
    if (f != kFourccYuyv && f != kFourccMjpg) {
      return {core::StatusCode::kInvalidArgument, "rgbd: colour formats are YUYV and MJPG"};
    }
    mjpg = mjpg || f == kFourccMjpg;
  }
  if (cfg_.color.formats[0] == 0) {
    return {core::StatusCode::kInvalidArgument, "rgbd: no colour format"};
  }
  if (mjpg && !jpeg_.init(arena, cfg_.intrinsics.width, cfg_.intrinsics.height)) {
    return {core::StatusCode::kCapacityExceeded, "rgbd: JPEG decoder memory"};
  }
  if (cfg_.color.width != cfg_.intrinsics.width || cfg_.color.height != cfg_.intrinsics.height ||
      (has_depth_ && (cfg_.depth.width != cfg_.intrinsics.width ||
                      cfg_.depth.height != cfg_.intrinsics.height))) {
    return {core::StatusCode::kInvalidArgument, "rgbd: node sizes differ from the intrinsics"};
  }
  if (const core::Status s = color_.open(); !s.is_ok()) return s;
  if (has_depth_) {
    if (const core::Status s = depth_.open(); !s.is_ok()) return s;
  }
  return core::Status::ok();
}

bool V4l2RgbdCamera::deliver(RgbdFrame& out) {
  const std::uint32_t w = cfg_.intrinsics.width, h = cfg_.intrinsics.height;
  const std::size_t px = static_cast<std::size_t>(w) * h;
  if (out.color.size() >= px * 3) {
    if (color_.format() == kFourccMjpg) {
      const jpeg::JpegError e = jpeg_.decode(held_color_.data, held_color_.bytes, out.color.data(),
                                             w, h, static_cast<std::size_t>(w) * 3);
      if (e != jpeg::JpegError::kNone) {
        ++counters_.jpeg_errors;
        ++counters_.jpeg_error_kinds[static_cast<std::size_t>(e)];
        jpeg_detail_ = jpeg_.detail();
        color_.release(held_color_);
        have_color_ = false;
        return false;
      }
    } else {
      yuyv_to_bgr(held_color_.data, w, h, color_.stride(), out.color.data());
    }
  }
  out.color_stamp = held_color_.stamp;
  if (has_depth_ && out.depth.size() >= px) {
    const std::uint32_t stride = depth_.stride();
    for (std::uint32_t y = 0; y < h; ++y) {
      std::memcpy(out.depth.data() + static_cast<std::size_t>(y) * w,
                  held_depth_.data + static_cast<std::size_t>(y) * stride,
                  static_cast<std::size_t>(w) * 2);
    }
    out.depth_stamp = held_depth_.stamp;
  } else {
    std::fill(out.depth.begin(), out.depth.end(), std::uint16_t{0});
    out.depth_stamp = held_color_.stamp;
  }
  out.sequence = sequence_++;
  last_handoff_ = clock_.now() - (has_depth_ ? std::max(held_color_.dequeued, held_depth_.dequeued)
                                             : held_color_.dequeued);
  color_.release(held_color_);
  have_color_ = false;
  if (has_depth_) {
    depth_.release(held_depth_);
    have_depth_ = false;
  }
  ++counters_.pairs;
  return true;
}

core::Status V4l2RgbdCamera::read_frame(RgbdFrame& frame) {
  for (int round = 0; round < 8; ++round) {
    if (!have_color_) {
      const core::Status s = color_.next(held_color_, 0);
      have_color_ = s.is_ok();
      if (s.code() == core::StatusCode::kNotConnected) return s;
    }
    if (has_depth_ && !have_depth_) {
      const core::Status s = depth_.next(held_depth_, 0);
      have_depth_ = s.is_ok();
      if (s.code() == core::StatusCode::kNotConnected) return s;
    }
    if (!have_color_ || (has_depth_ && !have_depth_)) return core::Status::no_data();
    if (!has_depth_) {
      if (deliver(frame)) return core::Status::ok();
      continue;  // a colour frame that did not decode: the next one
    }
    const core::TimeNs dt = held_color_.stamp - held_depth_.stamp;
    if (dt <= cfg_.pair_tolerance && dt >= -cfg_.pair_tolerance) {
      if (deliver(frame)) return core::Status::ok();
      continue;  // the depth frame waits for the next colour frame
    }
    // The older one has no partner coming: let it go and look at its stream's next frame.
    if (dt > 0) {
      depth_.release(held_depth_);
      have_depth_ = false;
      ++counters_.unpaired_depth;
    } else {
      color_.release(held_color_);
      have_color_ = false;
      ++counters_.unpaired_color;
    }
  }
  return core::Status::no_data();
}

}  // namespace strider::hal::linux_backend
