#pragma once
// A top-view counter grid of registered points between two heights: what the map picture
// shows of the lidar data until occupancy mapping arrives. Fixed size, allocated at init.
#include <cmath>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"

namespace strider::perception {

class HitGrid {
 public:
  [[nodiscard]] bool init(core::Arena& arena, double x0, double y0, double x1, double y1,
                          double resolution, float z_lo, float z_hi) {
    x0_ = x0;
    y0_ = y0;
    res_ = resolution;
    z_lo_ = z_lo;
    z_hi_ = z_hi;
    nx_ = static_cast<int>(std::ceil((x1 - x0) / resolution));
    ny_ = static_cast<int>(std::ceil((y1 - y0) / resolution));
    const auto n = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    return nx_ > 0 && ny_ > 0 && cells_.init(arena, n) && cells_.resize(n);
  }
  void add(float x, float y, float z) {
    if (z < z_lo_ || z > z_hi_) return;
    const int i = static_cast<int>(std::floor((x - x0_) / res_));
    const int j = static_cast<int>(std::floor((y - y0_) / res_));
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) {
      ++outside_;
      return;
    }
    std::uint16_t& c = cells_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                              static_cast<std::size_t>(i)];
    if (c < 0xFFFF) ++c;
  }
  [[nodiscard]] int nx() const { return nx_; }
  [[nodiscard]] int ny() const { return ny_; }
  [[nodiscard]] double x0() const { return x0_; }
  [[nodiscard]] double y0() const { return y0_; }
  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] std::uint16_t at(int i, int j) const {
    return cells_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                  static_cast<std::size_t>(i)];
  }
  [[nodiscard]] std::uint64_t outside() const { return outside_; }

 private:
  core::FixedVector<std::uint16_t> cells_;
  double x0_ = 0, y0_ = 0, res_ = 0.05;
  float z_lo_ = 0.1F, z_hi_ = 2.0F;
  int nx_ = 0, ny_ = 0;
  std::uint64_t outside_ = 0;
};

}  // namespace strider::perception
