#include "strider/hal/linux/gpiod_lines.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "strider/hal/linux/thread_priority.hpp"

namespace strider::hal::linux_backend {

namespace {

core::TimeNs monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<core::TimeNs>(ts.tv_sec) * core::kNsPerS + ts.tv_nsec;
}

// Opens the chip and finds the line; the status names what is missing.
core::Status find_line(const GpiodLineConfig& c, gpiod_chip*& chip, gpiod_line*& line) {
  chip = gpiod_chip_open_lookup(c.chip);
  if (chip == nullptr) return {core::StatusCode::kUnavailable, "GPIO chip not found"};
  line = c.line_name != nullptr && c.line_name[0] != '\0' ? gpiod_chip_find_line(chip, c.line_name)
                                                          : gpiod_chip_get_line(chip, c.offset);
  if (line == nullptr) {
    gpiod_chip_close(chip);
    chip = nullptr;
    return {core::StatusCode::kUnavailable, "GPIO line not found on the chip"};
  }
  return core::Status::ok();
}

core::Status request_failure(gpiod_chip*& chip) {
  const int err = errno;
  gpiod_chip_close(chip);
  chip = nullptr;
  return {core::StatusCode::kUnavailable,
          err == EBUSY ? "GPIO line busy (requested elsewhere)" : "GPIO line request refused"};
}

}  // namespace

core::Status GpiodInput::open(core::Arena& arena, const GpiodLineConfig& config,
                              core::TimeNs debounce, std::size_t edge_capacity) {
  if (running_.load()) return {core::StatusCode::kInvalidArgument, "GPIO input already open"};
  if (ring_.capacity() == 0 && !ring_.init(arena, edge_capacity)) {
    return {core::StatusCode::kCapacityExceeded, "arena too small for the GPIO edge ring"};
  }
  const core::Status found = find_line(config, chip_, line_);
  if (!found.is_ok()) return found;
  gpiod_line_request_config req{};
  req.consumer = config.consumer;
  req.request_type = GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
  req.flags = config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request(line_, &req, 0) < 0) return request_failure(chip_);
  debounce_ = debounce;
  const int v = gpiod_line_get_value(line_);
  level_ = v == 1;
  failed_.store(v < 0);
  running_.store(true);
  thread_ = std::thread([this] { event_loop(); });
  realtime_ = set_fifo(thread_, config.rt_priority);
  return core::Status::ok();
}

void GpiodInput::close() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
  if (chip_ != nullptr) gpiod_chip_close(chip_);  // releases the line too
  chip_ = nullptr;
  line_ = nullptr;
}

core::Status GpiodInput::read_level(bool& active) {
  if (line_ == nullptr || failed_.load(std::memory_order_relaxed)) {
    return {core::StatusCode::kIoError, "GPIO line unreadable"};
  }
  const int v = gpiod_line_get_value(line_);
  if (v < 0) {
    read_errors_.fetch_add(1, std::memory_order_relaxed);
    return {core::StatusCode::kIoError, "GPIO line unreadable"};
  }
  active = v == 1;
  return core::Status::ok();
}

core::Status GpiodInput::read_edge(GpioEdge& edge) {
  return ring_.try_pop(edge) ? core::Status::ok() : core::Status::no_data();
}

core::Status GpiodInput::set_edge_hook(EdgeHook hook, void* context) {
  hook_context_.store(context, std::memory_order_relaxed);
  hook_.store(hook, std::memory_order_release);
  return core::Status::ok();
}

void GpiodInput::accept(const GpioEdge& e) {
  level_ = e.rising;
  last_accepted_ = e.stamp;
  edges_.fetch_add(1, std::memory_order_relaxed);
  const EdgeHook hook = hook_.load(std::memory_order_acquire);
  if (hook != nullptr) hook(hook_context_.load(std::memory_order_relaxed), e);
  if (!ring_.try_push(e)) ring_full_.fetch_add(1, std::memory_order_relaxed);
}

void GpiodInput::event_loop() {
  bool settling = false;  // edges were swallowed: check the level when the window closes
  while (running_.load(std::memory_order_relaxed)) {
    if (failed_.load(std::memory_order_relaxed)) {
      timespec pause{0, 50'000'000};
      nanosleep(&pause, nullptr);
      continue;
    }
    core::TimeNs wait = 100 * core::kNsPerMs;
    if (settling) {
      const core::TimeNs left = last_accepted_ + debounce_ - monotonic_ns();
      wait = left < 0 ? 0 : (left < wait ? left : wait);
    }
    const timespec timeout{static_cast<time_t>(wait / core::kNsPerS),
                           static_cast<long>(wait % core::kNsPerS)};
    const int r = gpiod_line_event_wait(line_, &timeout);
    if (r < 0) {
      // The chip vanished or the request broke: fail safe, as if the line were active.
      read_errors_.fetch_add(1, std::memory_order_relaxed);
      failed_.store(true, std::memory_order_relaxed);
      accept(GpioEdge{monotonic_ns(), true});
      continue;
    }
    if (r == 0) {
      if (settling && monotonic_ns() - last_accepted_ >= debounce_) {
        settling = false;
        const int v = gpiod_line_get_value(line_);
        if (v >= 0 && (v == 1) != level_) accept(GpioEdge{monotonic_ns(), v == 1});
      }
      continue;
    }
    gpiod_line_event ev{};
    if (gpiod_line_event_read(line_, &ev) < 0) {
      read_errors_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const GpioEdge e{static_cast<core::TimeNs>(ev.ts.tv_sec) * core::kNsPerS + ev.ts.tv_nsec,
                     ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE};
    if (e.rising == level_ || (last_accepted_ >= 0 && e.stamp - last_accepted_ < debounce_)) {
      bounces_.fetch_add(1, std::memory_order_relaxed);
      settling = true;
      continue;
    }
    accept(e);
  }
}

GpiodInputCounters GpiodInput::counters() const {
  return {edges_.load(std::memory_order_relaxed), bounces_.load(std::memory_order_relaxed),
          ring_full_.load(std::memory_order_relaxed), read_errors_.load(std::memory_order_relaxed)};
}

core::Status GpiodOutput::open(const GpiodLineConfig& config, bool initial) {
  if (line_ != nullptr) return {core::StatusCode::kInvalidArgument, "GPIO output already open"};
  const core::Status found = find_line(config, chip_, line_);
  if (!found.is_ok()) return found;
  gpiod_line_request_config req{};
  req.consumer = config.consumer;
  req.request_type = GPIOD_LINE_REQUEST_DIRECTION_OUTPUT;
  req.flags = config.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request(line_, &req, initial ? 1 : 0) < 0) {
    line_ = nullptr;
    return request_failure(chip_);
  }
  last_ = initial;
  return core::Status::ok();
}

void GpiodOutput::close() {
  if (chip_ != nullptr) gpiod_chip_close(chip_);
  chip_ = nullptr;
  line_ = nullptr;
}

core::Status GpiodOutput::write(bool active) {
  if (line_ == nullptr || gpiod_line_set_value(line_, active ? 1 : 0) < 0) {
    return {core::StatusCode::kIoError, "GPIO output write failed"};
  }
  last_ = active;
  return core::Status::ok();
}

core::Status GpiodOutput::read_back(bool& active) const {
  const int v = line_ == nullptr ? -1 : gpiod_line_get_value(line_);
  if (v < 0) return {core::StatusCode::kIoError, "GPIO output read-back failed"};
  active = v == 1;
  return core::Status::ok();
}

}  // namespace strider::hal::linux_backend
