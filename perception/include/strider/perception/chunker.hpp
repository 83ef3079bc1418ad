#pragma once
// Path-driven chunking: a queue of future chunk centres sampled from the robot's path every
// t_olap metres. The front becomes the next chunk once the robot is more than t_min from it, so
// a chunk trails the robot and all of it has been scanned. A robot standing still makes none.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"

namespace strider::perception {

class Chunker {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity, double t_olap, double t_min) {
    xs_ = arena.allocate<double>(capacity);
    ys_ = arena.allocate<double>(capacity);
    cap_ = capacity;
    t_olap_ = t_olap;
    t_min_ = t_min;
    return capacity >= 2 && xs_ != nullptr && ys_ != nullptr && t_olap > 0 && t_min > 0;
  }

  // Feeds the robot position; true, with the centre, when a chunk is due.
  bool update(double x, double y, double& cx, double& cy) {
    if (size_ == 0) {
      push(x, y);
      return false;
    }
    double bx = xs_[idx(size_ - 1)], by = ys_[idx(size_ - 1)];
    double d = std::hypot(x - bx, y - by);
    if (d > t_olap_ * static_cast<double>(cap_)) {  // a jump: the path in between is unknown
      ++jumps_;
      size_ = 0;
      push(x, y);
      return false;
    }
    // Sample the path at exactly t_olap, so consecutive chunks move by t_olap at most.
    while (d > t_olap_ && size_ < cap_) {
      const double u = t_olap_ / d;
      bx += (x - bx) * u;
      by += (y - by) * u;
      push(bx, by);
      d = std::hypot(x - bx, y - by);
    }
    const double fx = xs_[first_], fy = ys_[first_];
    if (std::hypot(x - fx, y - fy) <= t_min_) return false;
    cx = fx;
    cy = fy;
    first_ = idx(1);
    --size_;
    ++produced_;
    return true;
  }

  // The front chunk now, however near the robot is (a robot that stopped for good).
  bool release(double& cx, double& cy) {
    if (size_ == 0) return false;
    cx = xs_[first_];
    cy = ys_[first_];
    first_ = idx(1);
    --size_;
    ++produced_;
    return true;
  }

  [[nodiscard]] std::size_t size() const { return size_; }
  // Chunks already due at (x, y) (the robot is beyond t_min of them) and not yet handed out:
  // how far chunk processing trails the robot.
  [[nodiscard]] std::size_t due(double x, double y) const {
    std::size_t n = 0;
    while (n < size_ && std::hypot(x - xs_[idx(n)], y - ys_[idx(n)]) > t_min_) ++n;
    return n;
  }
  [[nodiscard]] std::uint64_t produced() const { return produced_; }
  [[nodiscard]] std::uint64_t jumps() const { return jumps_; }

 private:
  [[nodiscard]] std::size_t idx(std::size_t k) const { return (first_ + k) % cap_; }
  void push(double x, double y) {
    xs_[idx(size_)] = x;
    ys_[idx(size_)] = y;
    ++size_;
  }
  double* xs_ = nullptr;
  double* ys_ = nullptr;
  std::size_t cap_ = 0, first_ = 0, size_ = 0;
  double t_olap_ = 2.0, t_min_ = 5.66;
  std::uint64_t produced_ = 0, jumps_ = 0;
};

}  // namespace strider::perception
