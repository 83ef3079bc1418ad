#include "strider/hal/linux/v4l2_capture.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "strider/core/log.hpp"

namespace strider::hal::linux_backend {

namespace {

// ioctl with EINTR retried.
int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

}  // namespace

void fourcc_text(std::uint32_t f, char out[5]) {
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xFF);
    out[i] = c >= 0x20 && c < 0x7F ? c : '?';
  }
  out[4] = '\0';
}

V4l2Capture::~V4l2Capture() {
  close();
}

core::Status V4l2Capture::fail(core::StatusCode code, const std::string& what, int err) {
  error_ = cfg_.device + ": " + what + (err != 0 ? ": " + core::errno_string(err) : std::string());
  close();
  return {code, "v4l2 capture"};
}

void V4l2Capture::close() {
  if (fd_ >= 0) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (maps_[i] != nullptr && maps_[i] != MAP_FAILED) ::munmap(maps_[i], lengths_[i]);
    maps_[i] = nullptr;
  }
  count_ = 0;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

core::Status V4l2Capture::open() {
  close();
  ++counters_.opens;
  fd_ = ::open(cfg_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return fail(core::StatusCode::kNotConnected, "cannot be opened", errno);
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0)
    return fail(core::StatusCode::kInvalidArgument, "not a V4L2 device", errno);
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  driver_ = reinterpret_cast<const char*>(cap.driver);
  card_ = reinterpret_cast<const char*>(cap.card);
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    return fail(core::StatusCode::kInvalidArgument,
                "not a streaming video capture device (" + driver_ + ")", 0);
  }
  // What the device offers, for the refusal message and the choice.
  std::uint32_t offered[32];
  std::size_t n_offered = 0;
  std::string offered_text;
  for (std::uint32_t i = 0; n_offered < 32; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_ENUM_FMT, &d) != 0) break;
    offered[n_offered++] = d.pixelformat;
    char t[5];
    fourcc_text(d.pixelformat, t);
    offered_text += (offered_text.empty() ? "" : ", ") + std::string(t);
  }
  std::uint32_t want = 0;
  for (const std::uint32_t f : cfg_.formats) {
    if (f == 0) break;
    if (std::find(offered, offered + n_offered, f) != offered + n_offered) {
      want = f;
      break;
    }
  }
  if (want == 0) {
    std::string asked;
    for (const std::uint32_t f : cfg_.formats) {
      if (f == 0) break;
      char t[5];
      fourcc_text(f, t);
      asked += (asked.empty() ? "" : ", ") + std::string(t);
    }
    return fail(core::StatusCode::kInvalidArgument,
                "offers none of the formats asked for (" + asked + "); it offers " +
                    (offered_text.empty() ? std::string("none") : offered_text),
                0);
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = cfg_.width;
  fmt.fmt.pix.height = cfg_.height;
  fmt.fmt.pix.pixelformat = want;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0)
    return fail(core::StatusCode::kInvalidArgument, "S_FMT refused", errno);
  // The driver may adjust: what it granted must be what the consumers were sized for.
  if (fmt.fmt.pix.pixelformat != want || fmt.fmt.pix.width != cfg_.width ||
      fmt.fmt.pix.height != cfg_.height) {
    char got[5];
    fourcc_text(fmt.fmt.pix.pixelformat, got);
    return fail(core::StatusCode::kInvalidArgument,
                "granted " + std::string(got) + " " + std::to_string(fmt.fmt.pix.width) + "x" +
                    std::to_string(fmt.fmt.pix.height) + " instead of " +
                    std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height),
                0);
  }
  format_ = want;
  width_ = fmt.fmt.pix.width;
  height_ = fmt.fmt.pix.height;
  frame_bytes_ = fmt.fmt.pix.sizeimage;
  stride_ = fmt.fmt.pix.bytesperline;
  compressed_ = want == kFourccMjpg;
  v4l2_requestbuffers req{};
  req.count = std::min(cfg_.buffers, kMaxBuffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0)
    return fail(core::StatusCode::kUnavailable, "REQBUFS refused", errno);
  if (req.count < 2) return fail(core::StatusCode::kUnavailable, "granted fewer than 2 buffers", 0);
  count_ = std::min(req.count, kMaxBuffers);
  for (std::uint32_t i = 0; i < count_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0)
      return fail(core::StatusCode::kUnavailable, "QUERYBUF failed", errno);
    lengths_[i] = b.length;
    maps_[i] = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (maps_[i] == MAP_FAILED) return fail(core::StatusCode::kUnavailable, "mmap failed", errno);
    if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      ++counters_.clock_not_monotonic;
    }
    if (xioctl(fd_, VIDIOC_QBUF, &b) != 0)
      return fail(core::StatusCode::kUnavailable, "QBUF failed", errno);
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0)
    return fail(core::StatusCode::kUnavailable, "STREAMON failed", errno);
  have_sequence_ = false;
  backoff_ = cfg_.backoff_min;
  error_.clear();
  return core::Status::ok();
}

void V4l2Capture::lose(const char* why) {
  ++counters_.disconnects;
  error_ = cfg_.device + ": " + why;
  close();
  next_open_ = clock_.now() + backoff_;
  backoff_ = std::min(std::max(backoff_, cfg_.backoff_min) * 2, cfg_.backoff_max);
}

core::Status V4l2Capture::next(V4l2Frame& frame, int timeout_ms) {
  if (fd_ < 0) {
    if (clock_.now() < next_open_) return {core::StatusCode::kNotConnected, "v4l2 device closed"};
    if (!open().is_ok()) {
      ++counters_.open_failures;
      next_open_ = clock_.now() + backoff_;
      backoff_ = std::min(std::max(backoff_, cfg_.backoff_min) * 2, cfg_.backoff_max);
      return {core::StatusCode::kNotConnected, "v4l2 device cannot be opened"};
    }
  }
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r < 0) {
    if (errno == EINTR) ++counters_.eintr;
    return core::Status::no_data();
  }
  if (r == 0) return core::Status::no_data();
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
    lose("POLLERR: the device is gone");
    return {core::StatusCode::kNotConnected, "v4l2 device disconnected"};
  }
  for (int attempt = 0; attempt < static_cast<int>(count_) + 1; ++attempt) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (::ioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
      const int e = errno;
      if (e == EAGAIN) {
        ++counters_.eagain;
        return core::Status::no_data();
      }
      if (e == EINTR) {
        ++counters_.eintr;
        continue;
      }
      if (e == ENODEV || e == EPIPE) {
        lose("ENODEV: the device is gone");
        return {core::StatusCode::kNotConnected, "v4l2 device disconnected"};
      }
      ++counters_.eio;  // EIO: a serious error or lost signal; the buffer index is not trusted
      return {core::StatusCode::kIoError, "v4l2 DQBUF failed"};
    }
    if (b.index >= count_) {
      ++counters_.eio;
      continue;
    }
    if (have_sequence_ && b.sequence != last_sequence_ + 1) {
      counters_.sequence_gaps += b.sequence - last_sequence_ - 1;
    }
    have_sequence_ = true;
    last_sequence_ = b.sequence;
    const bool size_bad = b.bytesused == 0 || b.bytesused > lengths_[b.index] ||
                          (!compressed_ && b.bytesused < frame_bytes_);
    if ((b.flags & V4L2_BUF_FLAG_ERROR) != 0 || size_bad) {
      if ((b.flags & V4L2_BUF_FLAG_ERROR) != 0) {
        ++counters_.error_frames;
      } else {
        ++counters_.bad_size;
      }
      (void)xioctl(fd_, VIDIOC_QBUF, &b);  // straight back to the driver
      continue;
    }
    frame.data = static_cast<const std::uint8_t*>(maps_[b.index]);
    frame.bytes = b.bytesused;
    frame.sequence = b.sequence;
    frame.stamp = static_cast<core::TimeNs>(b.timestamp.tv_sec) * core::kNsPerS +
                  static_cast<core::TimeNs>(b.timestamp.tv_usec) * core::kNsPerUs;
    frame.index = static_cast<int>(b.index);
    frame.dequeued = clock_.now();
    ++counters_.frames;
    return core::Status::ok();
  }
  return core::Status::no_data();
}

void V4l2Capture::release(const V4l2Frame& frame) {
  if (fd_ < 0 || frame.index < 0 || static_cast<std::uint32_t>(frame.index) >= count_) return;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = static_cast<std::uint32_t>(frame.index);
  if (xioctl(fd_, VIDIOC_QBUF, &b) != 0 && errno == ENODEV) lose("ENODEV on QBUF");
}

bool V4l2Capture::set_control(const char* name, std::int32_t value) {
  if (fd_ < 0) return false;
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (xioctl(fd_, VIDIOC_QUERYCTRL, &q) == 0) {
    if (std::strncmp(reinterpret_cast<const char*>(q.name), name, sizeof q.name) == 0) {
      v4l2_control c{};
      c.id = q.id;
      c.value = value;
      return xioctl(fd_, VIDIOC_S_CTRL, &c) == 0;
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return false;
}

}  // namespace strider::hal::linux_backend
