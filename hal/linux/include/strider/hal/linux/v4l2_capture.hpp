#pragma once
// One V4L2 video capture node (a camera's colour or depth stream), streaming with mmap:
// open by path (/dev/video0, /dev/v4l/by-id/...), negotiate a pixel format from a preference
// list (refused with the formats the device offers named), REQBUFS / QUERYBUF / mmap / QBUF /
// STREAMON, then poll + DQBUF / QBUF. Frames the kernel flags V4L2_BUF_FLAG_ERROR, frames with
// a bad size and sequence gaps are counted (the bad ones requeued at once); EAGAIN and EINTR are
// retried; EIO is counted; a disconnect (ENODEV, POLLERR) closes the node and it is reopened
// with back-off. Buffers are the kernel's (mmap), mapped at open: nothing is allocated per frame.
//
// The RGB-D camera on top (MJPG decoding, colour / depth pairing) and libusb discovery are the
// next steps (docs/sensors.md).
#include <cstdint>
#include <string>

#include "strider/core/status.hpp"
#include "strider/hal/clock.hpp"

namespace strider::hal::linux_backend {

[[nodiscard]] constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(a) | static_cast<std::uint32_t>(b) << 8 |
         static_cast<std::uint32_t>(c) << 16 | static_cast<std::uint32_t>(d) << 24;
}
inline constexpr std::uint32_t kFourccYuyv = fourcc('Y', 'U', 'Y', 'V');
inline constexpr std::uint32_t kFourccMjpg = fourcc('M', 'J', 'P', 'G');
inline constexpr std::uint32_t kFourccZ16 = fourcc('Z', '1', '6', ' ');
inline constexpr std::uint32_t kFourccY16 = fourcc('Y', '1', '6', ' ');
// "YUYV" from a fourcc.
void fourcc_text(std::uint32_t f, char out[5]);

struct V4l2Config {
  std::string device;
  std::uint32_t width = 640, height = 480;
  std::uint32_t formats[4] = {kFourccYuyv, kFourccMjpg, 0, 0};  // preference order, 0 ends
  std::uint32_t buffers = 4;
  core::TimeNs backoff_min = core::from_ms(200);
  core::TimeNs backoff_max = core::from_seconds(5.0);
};

struct V4l2Frame {
  const std::uint8_t* data = nullptr;
  std::uint32_t bytes = 0;
  std::uint32_t sequence = 0;
  core::TimeNs stamp = 0;     // the driver's (CLOCK_MONOTONIC when the device says so)
  core::TimeNs dequeued = 0;  // when DQBUF handed it to user space (the Clock's time)
  int index = -1;
};

struct V4l2Counters {
  std::uint64_t frames = 0;
  std::uint64_t error_frames = 0;   // V4L2_BUF_FLAG_ERROR: requeued, not delivered
  std::uint64_t bad_size = 0;       // bytesused 0, short of an uncompressed frame, or too large
  std::uint64_t sequence_gaps = 0;  // frames the kernel never delivered
  std::uint64_t eagain = 0, eintr = 0, eio = 0;
  std::uint64_t disconnects = 0;  // ENODEV / POLLERR: closed, to be reopened
  std::uint64_t opens = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t clock_not_monotonic = 0;  // timestamps not CLOCK_MONOTONIC
};

class V4l2Capture {
 public:
  static constexpr std::uint32_t kMaxBuffers = 8;
  V4l2Capture(const V4l2Config& cfg, const Clock& clock) : cfg_(cfg), clock_(clock) {}
  ~V4l2Capture();
  V4l2Capture(const V4l2Capture&) = delete;
  V4l2Capture& operator=(const V4l2Capture&) = delete;

  // Opens and starts streaming; the error (error()) names the device and the cause.
  [[nodiscard]] core::Status open();
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  // Waits up to timeout_ms for a good frame; kNoData when none came, kNotConnected after a
  // disconnect (the next call reopens, with back-off). The frame stays valid until release().
  [[nodiscard]] core::Status next(V4l2Frame& frame, int timeout_ms);
  void release(const V4l2Frame& frame);
  // A control by its name (vivid's error injection: "Inject V4L2_BUF_FLAG_ERROR", "Disconnect",
  // "Percentage of Dropped Buffers"); false when the device has none such.
  [[nodiscard]] bool set_control(const char* name, std::int32_t value);

  [[nodiscard]] const V4l2Counters& counters() const { return counters_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const std::string& driver() const { return driver_; }
  [[nodiscard]] const std::string& card() const { return card_; }
  [[nodiscard]] std::uint32_t format() const { return format_; }
  [[nodiscard]] std::uint32_t width() const { return width_; }
  [[nodiscard]] std::uint32_t height() const { return height_; }
  [[nodiscard]] std::uint32_t buffer_count() const { return count_; }
  [[nodiscard]] std::uint32_t stride() const { return stride_; }  // bytes per line

 private:
  [[nodiscard]] core::Status fail(core::StatusCode code, const std::string& what, int err);
  void lose(const char* why);

  V4l2Config cfg_;
  const Clock& clock_;
  int fd_ = -1;
  void* maps_[kMaxBuffers] = {};
  std::uint32_t lengths_[kMaxBuffers] = {};
  std::uint32_t count_ = 0;
  std::uint32_t format_ = 0, width_ = 0, height_ = 0, frame_bytes_ = 0, stride_ = 0;
  bool compressed_ = false;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  core::TimeNs next_open_ = 0;
  core::TimeNs backoff_ = 0;
  std::string error_, driver_, card_;
  V4l2Counters counters_;
};

}  // namespace strider::hal::linux_backend
