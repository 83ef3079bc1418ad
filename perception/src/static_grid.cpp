#include "strider/perception/static_grid.hpp"

#include <algorithm>
#include <cmath>

namespace strider::perception {

bool StaticGrid::cell_range(const Box3& box, std::uint32_t lo[3], std::uint32_t hi[3]) const {
  for (int a = 0; a < 3; ++a) {
    const double v = codec_.voxel();
    const double f0 = std::floor((box.min[a] - codec_.origin(a)) / v);
    const double f1 = std::floor((box.max[a] - codec_.origin(a)) / v);
    const double n = codec_.cells(a);
    if (!(f1 >= 0.0) || !(f0 < n) || box.max[a] < box.min[a]) return false;
    lo[a] = static_cast<std::uint32_t>(std::max(f0, 0.0));
    hi[a] = static_cast<std::uint32_t>(std::min(f1, n - 1.0));
  }
  return true;
}

bool StaticGrid::check_invariants(const PointRing& ring, std::uint32_t oldest_slot,
                                  std::uint64_t* linked_out) const {
  const std::uint32_t cap = ring.capacity();
  const std::uint32_t* link = ring.links();
  std::uint64_t linked = 0;
  std::uint32_t nodes = 0;
  for (std::uint32_t c = 0; c < cells_; ++c) {
    const std::uint32_t n = heads_[c];
    if (n == kNone) continue;
    if (n >= pool_size_) return false;
    ++nodes;
    const Node& node = nodes_[n];
    if (node.count == 0) return false;
    std::uint32_t s = node.head;
    std::uint32_t prev_age = 0;
    for (std::uint32_t k = 0; k < node.count; ++k) {
      if (s >= cap || !ring.occupied(s) || codec_.cell(ring.packed(s)) != c) return false;
      const std::uint32_t age = (s + cap - oldest_slot) % cap;
      if (k > 0 && age <= prev_age) return false;  // oldest first, strictly
      prev_age = age;
      if (k + 1 == node.count && (s != node.tail || link[s] != kNone)) return false;
      s = link[s];
    }
    linked += node.count;
  }
  std::uint64_t occupied = 0;
  for (std::uint32_t s = 0; s < cap; ++s) occupied += ring.occupied(s) ? 1 : 0;
  std::uint32_t free_count = 0;
  for (std::uint32_t f = free_; f != kNone && free_count <= pool_size_; f = nodes_[f].tail) {
    ++free_count;
  }
  if (linked_out != nullptr) *linked_out = linked;
  return linked == occupied && nodes == used_ && free_count + used_ == pool_size_;
}

}  // namespace strider::perception
