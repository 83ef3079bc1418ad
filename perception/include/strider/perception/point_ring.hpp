#pragma once
// The point ring P: the only place registered points live. Positions are packed into 64 bits on
// the static grid's lattice, so a point's coarse voxel is read from its bits and never stored.
// Parallel arrays hold the metadata: M0 (the link in the voxel's list), M1 (structure label),
// timestamp, intensity and sensor id. Timestamps are 16-bit offsets from a per-page base, so
// the default 3-minute ring fits the memory budget at any robot uptime.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/time.hpp"
#include "strider/perception/params.hpp"

namespace strider::perception {

// Fixed-point world coordinates on the static grid: each axis holds the coarse cell index in
// its high bits and 2^frac_bits steps inside the cell in its low bits.
class PointCodec {
 public:
  static constexpr std::uint64_t kEmpty = 1ULL << 63;  // a slot without a point
  static constexpr int kMinFracBits = 9;               // the quantum stays <= voxel / 512

  // False when the extent needs more than 63 bits at kMinFracBits per axis.
  [[nodiscard]] bool init(const GridExtent& g) {
    int cell_bits = 0;
    for (int a = 0; a < 3; ++a) {
      n_[a] = static_cast<std::uint32_t>(g.cells(a));
      cb_[a] = bits_for(n_[a]);
      cell_bits += cb_[a];
      min_[a] = g.min[a];
    }
    frac_ = (63 - cell_bits) / 3;
    if (frac_ < kMinFracBits) return false;
    if (frac_ > 20) frac_ = 20;
    voxel_ = g.voxel;
    quantum_ = g.voxel / static_cast<double>(1ULL << frac_);
    inv_quantum_ = 1.0 / quantum_;
    shift_y_ = cb_[0] + frac_;
    shift_z_ = shift_y_ + cb_[1] + frac_;
    return true;
  }

  // Packs a point; false when it lies outside the extent (or is not finite).
  [[nodiscard]] bool encode(double x, double y, double z, std::uint64_t& out) const {
    const double fx = (x - min_[0]) * inv_quantum_;
    const double fy = (y - min_[1]) * inv_quantum_;
    const double fz = (z - min_[2]) * inv_quantum_;
    // The comparisons are false for NaN, so non-finite points are refused too.
    if (!(fx >= 0.0 && fy >= 0.0 && fz >= 0.0 && fx < limit(0) && fy < limit(1) && fz < limit(2))) {
      return false;
    }
    // Through int64: the values fit, and the signed conversion is one instruction.
    out = static_cast<std::uint64_t>(static_cast<std::int64_t>(fx)) |
          (static_cast<std::uint64_t>(static_cast<std::int64_t>(fy)) << shift_y_) |
          (static_cast<std::uint64_t>(static_cast<std::int64_t>(fz)) << shift_z_);
    return true;
  }
  [[nodiscard]] std::uint64_t qx(std::uint64_t p) const { return p & mask(shift_y_); }
  [[nodiscard]] std::uint64_t qy(std::uint64_t p) const {
    return (p >> shift_y_) & mask(shift_z_ - shift_y_);
  }
  [[nodiscard]] std::uint64_t qz(std::uint64_t p) const { return p >> shift_z_; }
  [[nodiscard]] double x(std::uint64_t p) const { return coord(0, qx(p)); }
  [[nodiscard]] double y(std::uint64_t p) const { return coord(1, qy(p)); }
  [[nodiscard]] double z(std::uint64_t p) const { return coord(2, qz(p)); }

  // Linear index of the point's static-grid cell (z fastest, then x, then y).
  [[nodiscard]] std::uint32_t cell(std::uint64_t p) const {
    return cell_index(static_cast<std::uint32_t>(qx(p) >> frac_),
                      static_cast<std::uint32_t>(qy(p) >> frac_),
                      static_cast<std::uint32_t>(qz(p) >> frac_));
  }
  [[nodiscard]] std::uint32_t cell_index(std::uint32_t cx, std::uint32_t cy,
                                         std::uint32_t cz) const {
    return (cy * n_[0] + cx) * n_[2] + cz;
  }
  [[nodiscard]] std::uint32_t cells(int axis) const { return n_[axis]; }
  [[nodiscard]] double origin(int axis) const { return min_[axis]; }
  [[nodiscard]] double voxel() const { return voxel_; }
  [[nodiscard]] double quantum() const { return quantum_; }
  [[nodiscard]] int frac_bits() const { return frac_; }

 private:
  static int bits_for(std::uint32_t n) {
    int b = 0;
    while ((1ULL << b) < n) ++b;
    return b;
  }
  static std::uint64_t mask(int bits) { return (1ULL << bits) - 1; }
  [[nodiscard]] double limit(int a) const { return static_cast<double>(n_[a]) * (1ULL << frac_); }
  [[nodiscard]] double coord(int a, std::uint64_t q) const {
    return min_[a] + (static_cast<double>(q) + 0.5) * quantum_;
  }

  double min_[3] = {0, 0, 0};
  std::uint32_t n_[3] = {0, 0, 0};
  int cb_[3] = {0, 0, 0};
  int frac_ = 0;
  int shift_y_ = 0, shift_z_ = 0;
  double voxel_ = 0, quantum_ = 0, inv_quantum_ = 0;
};

class PointRing {
 public:
  static constexpr std::uint32_t kPage = 1024;  // slots sharing a time base
  static constexpr int kStampShift = 14;        // offsets in 2^14 ns (16.4 us)
  static constexpr core::TimeNs kStampUnit = core::TimeNs{1} << kStampShift;
  static constexpr std::uint32_t kMaxCapacity = 0xFFFF0000U;  // indices stay below the markers

  // Capacity is rounded up to whole pages.
  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity) {
    if (capacity == 0 || capacity > kMaxCapacity) return false;
    capacity_ = static_cast<std::uint32_t>((capacity + kPage - 1) / kPage * kPage);
    pos_ = arena.allocate<std::uint64_t>(capacity_);
    link_ = arena.allocate<std::uint32_t>(capacity_);
    dt_ = arena.allocate<std::int16_t>(capacity_);
    intensity_ = arena.allocate<std::uint16_t>(capacity_);
    label_ = arena.allocate<std::uint8_t>(capacity_);
    sensor_ = arena.allocate<std::uint8_t>(capacity_);
    page_base_ = arena.allocate<core::TimeNs>(capacity_ / kPage);
    if (pos_ == nullptr || link_ == nullptr || dt_ == nullptr || intensity_ == nullptr ||
        label_ == nullptr || sensor_ == nullptr || page_base_ == nullptr) {
      return false;
    }
    // Only the position array needs a defined value: it says whether a slot holds a point.
    for (std::uint32_t i = 0; i < capacity_; ++i) pos_[i] = PointCodec::kEmpty;
    return true;
  }

  [[nodiscard]] std::uint32_t capacity() const { return capacity_; }
  [[nodiscard]] bool occupied(std::uint32_t i) const { return pos_[i] != PointCodec::kEmpty; }
  [[nodiscard]] std::uint64_t packed(std::uint32_t i) const { return pos_[i]; }
  [[nodiscard]] core::TimeNs stamp(std::uint32_t i) const {
    return page_base_[i / kPage] + static_cast<core::TimeNs>(dt_[i]) * kStampUnit + kStampUnit / 2;
  }
  [[nodiscard]] std::uint16_t intensity(std::uint32_t i) const { return intensity_[i]; }
  [[nodiscard]] std::uint8_t label(std::uint32_t i) const { return label_[i]; }
  void set_label(std::uint32_t i, std::uint8_t l) { label_[i] = l; }
  [[nodiscard]] std::uint8_t sensor(std::uint32_t i) const { return sensor_[i]; }
  [[nodiscard]] std::uint32_t link(std::uint32_t i) const { return link_[i]; }

  // Writer side, used by StreamMap (which keeps the voxel lists consistent).
  std::uint64_t* pos() { return pos_; }
  std::uint32_t* links() { return link_; }
  [[nodiscard]] const std::uint32_t* links() const { return link_; }
  void write_meta(std::uint32_t i, std::int16_t dt, std::uint16_t intensity, std::uint8_t sensor) {
    dt_[i] = dt;
    intensity_[i] = intensity;
    label_[i] = 0;
    sensor_[i] = sensor;
  }
  void set_page_base(std::uint32_t page, core::TimeNs base) { page_base_[page] = base; }
  [[nodiscard]] core::TimeNs page_base(std::uint32_t page) const { return page_base_[page]; }

 private:
  std::uint32_t capacity_ = 0;
  std::uint64_t* pos_ = nullptr;
  std::uint32_t* link_ = nullptr;
  std::int16_t* dt_ = nullptr;
  std::uint16_t* intensity_ = nullptr;
  std::uint8_t* label_ = nullptr;
  std::uint8_t* sensor_ = nullptr;
  core::TimeNs* page_base_ = nullptr;
};

}  // namespace strider::perception
