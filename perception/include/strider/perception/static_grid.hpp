#pragma once
// The static voxel array (VArray): a dense, coarse grid of node indices over the whole working
// area. A node comes from a fixed pool when its cell receives its first point and goes back
// when the cell's last point leaves the ring. A node's points form a list through the ring's
// link array (M0), oldest first; the node keeps both ends. Because the ring evicts in insertion
// order, the point leaving is always the oldest of its voxel, so one link per point gives O(1)
// append and O(1) removal, and removal touches only the leaving slot's own link.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/check.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/perception/point_ring.hpp"

namespace strider::perception {

struct Box3 {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
};

class StaticGrid {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFU;

  [[nodiscard]] bool init(core::Arena& arena, const GridExtent& g, std::uint32_t max_nodes) {
    if (!codec_.init(g) || max_nodes == 0) return false;
    cells_ = static_cast<std::uint32_t>(g.total_cells());
    heads_ = arena.allocate<std::uint32_t>(cells_);
    nodes_ = arena.allocate<Node>(max_nodes);
    if (heads_ == nullptr || nodes_ == nullptr) return false;
    for (std::uint32_t c = 0; c < cells_; ++c) heads_[c] = kNone;
    pool_size_ = max_nodes;
    // The free list threads through the nodes' tail field.
    for (std::uint32_t n = 0; n < max_nodes; ++n) {
      nodes_[n] = {kNone, n + 1 < max_nodes ? n + 1 : kNone, 0};
    }
    free_ = 0;
    return true;
  }

  // Links ring slot `slot` (whose packed position lies in `cell`); false when the pool is empty.
  [[nodiscard]] bool insert(std::uint32_t slot, std::uint32_t cell, std::uint32_t* link) {
    std::uint32_t n = heads_[cell];
    if (n == kNone) {
      if (free_ == kNone) {
        ++pool_exhausted_;
        return false;
      }
      n = free_;
      free_ = nodes_[n].tail;
      heads_[cell] = n;
      nodes_[n] = {slot, slot, 1};
      link[slot] = kNone;
      if (++used_ > peak_) peak_ = used_;
      return true;
    }
    Node& node = nodes_[n];
    link[slot] = kNone;
    link[node.tail] = slot;  // the previous newest was written recently: in cache
    node.tail = slot;
    ++node.count;
    return true;
  }

  // Unlinks the oldest point of `cell`, which must be `slot`.
  void erase_oldest(std::uint32_t slot, std::uint32_t cell, std::uint32_t* link) {
    const std::uint32_t n = heads_[cell];
    STRIDER_BOUNDS_CHECK(n != kNone);
    Node& node = nodes_[n];
    STRIDER_BOUNDS_CHECK(node.head == slot);
    if (--node.count == 0) {
      heads_[cell] = kNone;
      node.tail = free_;
      free_ = n;
      --used_;
      return;
    }
    node.head = link[slot];
  }

  // Calls fn(slot) for every point in the cells overlapping `box` (a superset of the points
  // inside it). Order is unspecified: several voxel lists are walked in lock step, because a
  // list is a chain of dependent loads scattered over the ring and one chain at a time leaves
  // the memory system idle.
  template <class Fn>
  void for_each_in_box(const Box3& box, const std::uint32_t* link, Fn&& fn) const {
    std::uint32_t lo[3], hi[3];
    if (!cell_range(box, lo, hi)) return;
    constexpr int kLanes = 8;
    std::uint32_t lane[kLanes];
    int active = 0;
    for (std::uint32_t cy = lo[1]; cy <= hi[1]; ++cy) {
      for (std::uint32_t cx = lo[0]; cx <= hi[0]; ++cx) {
        for (std::uint32_t cz = lo[2]; cz <= hi[2]; ++cz) {
          const std::uint32_t n = heads_[codec_.cell_index(cx, cy, cz)];
          if (n == kNone) continue;
          lane[active++] = nodes_[n].head;
          while (active == kLanes) active = advance(lane, active, link, fn);
        }
      }
    }
    while (active > 0) active = advance(lane, active, link, fn);
  }

  // One step of every lane: visit its point, follow its link; returns the lanes still going.
  template <class Fn>
  static int advance(std::uint32_t* lane, int active, const std::uint32_t* link, Fn& fn) {
    for (int j = 0; j < active; ++j) {
      const std::uint32_t s = lane[j];
      lane[j] = link[s];
      fn(s);
    }
    int k = 0;
    for (int j = 0; j < active; ++j) {
      if (lane[j] != kNone) lane[k++] = lane[j];
    }
    return k;
  }

  // The index list of a box query. False (with the list truncated at its capacity) when the
  // buffer is too small; `out` holds what fitted.
  [[nodiscard]] bool query_box(const Box3& box, const std::uint32_t* link,
                               core::FixedVector<std::uint32_t>& out) const {
    out.clear();
    bool complete = true;
    for_each_in_box(box, link, [&](std::uint32_t s) {
      if (!out.push_back(s)) complete = false;
    });
    return complete;
  }

  // Debug-time invariant check: every list runs oldest to newest, ends at the node's tail, holds
  // exactly the points whose position lies in its cell, and the node counts add up. O(ring) work.
  [[nodiscard]] bool check_invariants(const PointRing& ring, std::uint32_t oldest_slot,
                                      std::uint64_t* linked_out = nullptr) const;

  [[nodiscard]] const PointCodec& codec() const { return codec_; }
  [[nodiscard]] std::uint32_t cells() const { return cells_; }
  [[nodiscard]] std::uint32_t pool_size() const { return pool_size_; }
  [[nodiscard]] std::uint32_t nodes_used() const { return used_; }
  [[nodiscard]] std::uint32_t nodes_peak() const { return peak_; }
  [[nodiscard]] std::uint64_t pool_exhausted() const { return pool_exhausted_; }
  [[nodiscard]] std::size_t bytes() const {
    return static_cast<std::size_t>(cells_) * sizeof(std::uint32_t) +
           static_cast<std::size_t>(pool_size_) * sizeof(Node);
  }

  // Inclusive cell ranges of a box clamped to the extent; false when they do not meet.
  [[nodiscard]] bool cell_range(const Box3& box, std::uint32_t lo[3], std::uint32_t hi[3]) const;

 private:
  struct Node {
    std::uint32_t head;  // oldest point
    std::uint32_t tail;  // newest point; the free-list link while the node is free
    std::uint32_t count;
  };

  PointCodec codec_;
  std::uint32_t cells_ = 0;
  std::uint32_t* heads_ = nullptr;
  Node* nodes_ = nullptr;
  std::uint32_t pool_size_ = 0;
  std::uint32_t free_ = kNone;
  std::uint32_t used_ = 0;
  std::uint32_t peak_ = 0;
  std::uint64_t pool_exhausted_ = 0;
};

}  // namespace strider::perception
