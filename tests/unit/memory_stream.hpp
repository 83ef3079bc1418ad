#pragma once
// An in-memory ByteStream for driver tests: the test plays the device, writing what the driver
// will read (`feed`) and reading what the driver sent (`sent`); it can refuse to open, fail a
// read (an unplugged device), split what it hands over into small reads, or run a hook at
// the start of a read (the driver's thread preempted just before it: time passes, bytes come).
#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "strider/hal/byte_stream.hpp"

namespace strider::test {

class MemoryStream final : public hal::ByteStream {
 public:
  core::Status open() override {
    ++opens;
    if (refuse_open) return {core::StatusCode::kNotConnected, "refused"};
    open_ = true;
    return core::Status::ok();
  }
  void close() override {
    open_ = false;
    ++closes;
  }
  [[nodiscard]] bool is_open() const override { return open_; }
  core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override {
    n = 0;
    if (!open_) return {core::StatusCode::kNotConnected, "closed"};
    if (fail_next_read) {
      fail_next_read = false;
      return {core::StatusCode::kIoError, "unplugged"};
    }
    if (before_read) std::exchange(before_read, nullptr)();  // once
    const std::size_t take = std::min({buf.size(), to_driver.size(), max_read});
    for (std::size_t i = 0; i < take; ++i) {
      buf[i] = to_driver.front();
      to_driver.pop_front();
    }
    n = take;
    return core::Status::ok();
  }
  core::Status write(std::span<const std::uint8_t> bytes) override {
    if (!open_) return {core::StatusCode::kNotConnected, "closed"};
    sent.insert(sent.end(), bytes.begin(), bytes.end());
    return core::Status::ok();
  }
  void flush() override { ++flushes; }

  void feed(std::span<const std::uint8_t> bytes) {
    to_driver.insert(to_driver.end(), bytes.begin(), bytes.end());
  }
  void feed(const std::string& text) {
    to_driver.insert(to_driver.end(), text.begin(), text.end());
  }
  std::string take_sent() {
    std::string s(sent.begin(), sent.end());
    sent.clear();
    return s;
  }

  std::deque<std::uint8_t> to_driver;
  std::vector<std::uint8_t> sent;
  std::size_t max_read = 1 << 20;
  bool refuse_open = false;
  bool fail_next_read = false;
  std::function<void()> before_read;
  int opens = 0, closes = 0, flushes = 0;

 private:
  bool open_ = false;
};

}  // namespace strider::test
