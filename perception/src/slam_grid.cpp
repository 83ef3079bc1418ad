#include "strider/perception/slam_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "strider/core/grid_line.hpp"

namespace strider::perception {

namespace {

constexpr std::uint16_t kUpdated = 0x8000;
constexpr int kMax16 = 32767;

float decode16(std::uint16_t v) {
  return kMinProbability + (kMaxProbability - kMinProbability) * static_cast<float>(v - 1) /
                               static_cast<float>(kMax16 - 1);
}
std::uint16_t encode16(float p) {
  p = std::clamp(p, kMinProbability, kMaxProbability);
  return static_cast<std::uint16_t>(
      1 + std::lround((p - kMinProbability) / (kMaxProbability - kMinProbability) * (kMax16 - 1)));
}
std::uint8_t code8_of16(std::uint16_t v) {
  return v == 0 ? 0
                : static_cast<std::uint8_t>(1 + ((v - 1) * 254 + (kMax16 - 1) / 2) / (kMax16 - 1));
}

void build_table(std::uint16_t* t, float p_update) {
  const float odds_update = p_update / (1.0F - p_update);
  t[0] = static_cast<std::uint16_t>(encode16(p_update) | kUpdated);
  for (int v = 1; v <= kMax16; ++v) {
    const float p = decode16(static_cast<std::uint16_t>(v));
    const float odds = p / (1.0F - p) * odds_update;
    t[v] = static_cast<std::uint16_t>(encode16(odds / (1.0F + odds)) | kUpdated);
  }
}

}  // namespace

MatchTable::MatchTable() {
  prob[0] = kMinProbability;
  for (int v = 1; v < 256; ++v) {
    prob[v] =
        kMinProbability + (kMaxProbability - kMinProbability) * static_cast<float>(v - 1) / 254.0F;
  }
}

const MatchTable& match_table() {
  static const MatchTable kTable;  // immutable after its one construction
  return kTable;
}

std::uint8_t probability_code(float p) {
  p = std::clamp(p, kMinProbability, kMaxProbability);
  return static_cast<std::uint8_t>(
      1 + std::lround((p - kMinProbability) / (kMaxProbability - kMinProbability) * 254.0F));
}

bool GridTables::init(core::Arena& arena, const GridUpdateParams& p) {
  hit_ = arena.allocate<std::uint16_t>(kMax16 + 1);
  miss_ = arena.allocate<std::uint16_t>(kMax16 + 1);
  if (hit_ == nullptr || miss_ == nullptr) return false;
  build_table(hit_, p.hit_probability);
  build_table(miss_, p.miss_probability);
  return true;
}

bool SubmapGrid::init(core::Arena& arena, int cells_per_side, double resolution,
                      std::size_t max_updates) {
  side_ = cells_per_side;
  resolution_ = resolution;
  max_updates_ = max_updates;
  const std::size_t n = static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_);
  cells16_ = arena.allocate<std::uint16_t>(n);
  cells8_ = arena.allocate<std::uint8_t>(n);
  updated_ = arena.allocate<std::uint32_t>(max_updates);
  if (cells16_ == nullptr || cells8_ == nullptr || updated_ == nullptr || side_ < 8) return false;
  std::fill(cells16_, cells16_ + n, 0);
  std::fill(cells8_, cells8_ + n, 0);
  return true;
}

void SubmapGrid::reset(double centre_x, double centre_y) {
  if (bx1_ >= bx0_) {  // clear only what was touched
    for (int y = by0_; y <= by1_; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(side_);
      std::fill(cells16_ + row + bx0_, cells16_ + row + bx1_ + 1, 0);
      std::fill(cells8_ + row + bx0_, cells8_ + row + bx1_ + 1, 0);
    }
  }
  // Whole cells from the centre, so every submap's cells line up with the local frame's lattice.
  const double half = 0.5 * side_ * resolution_;
  origin_x_ = std::floor((centre_x - half) / resolution_) * resolution_;
  origin_y_ = std::floor((centre_y - half) / resolution_) * resolution_;
  bx0_ = by0_ = side_;
  bx1_ = by1_ = -1;
}

void SubmapGrid::update(std::size_t idx, const std::uint16_t* table) {
  const std::uint16_t v = cells16_[idx];
  if ((v & kUpdated) != 0) return;
  if (update_count_ == max_updates_) {
    ++dropped_;
    return;
  }
  cells16_[idx] = table[v];
  updated_[update_count_++] = static_cast<std::uint32_t>(idx);
  const int x = static_cast<int>(idx % static_cast<std::size_t>(side_));
  const int y = static_cast<int>(idx / static_cast<std::size_t>(side_));
  bx0_ = std::min(bx0_, x);
  by0_ = std::min(by0_, y);
  bx1_ = std::max(bx1_, x);
  by1_ = std::max(by1_, y);
}

void SubmapGrid::ray(int x0, int y0, int x1, int y1, const std::uint16_t* table) {
  // From the sensor's cell to the end cell, the end excluded; cells off the grid are skipped.
  core::trace_grid_line(x0, y0, x1, y1, [&](int x, int y, bool end) {
    if (end || x < 0 || y < 0 || x >= side_ || y >= side_) return;
    update(
        static_cast<std::size_t>(y) * static_cast<std::size_t>(side_) + static_cast<std::size_t>(x),
        table);
  });
}

void SubmapGrid::insert(double origin_x, double origin_y, const Point2f* hits,
                        std::size_t hit_count, const Point2f* miss_ends, std::size_t miss_count,
                        const GridTables& tables) {
  update_count_ = 0;
  const double inv = 1.0 / resolution_;
  const int ox = static_cast<int>(std::floor((origin_x - origin_x_) * inv));
  const int oy = static_cast<int>(std::floor((origin_y - origin_y_) * inv));
  // Hits first, so a ray through another beam's hit cell does not clear it in the same scan.
  for (std::size_t i = 0; i < hit_count; ++i) {
    const int x = static_cast<int>(std::floor((hits[i].x - origin_x_) * inv));
    const int y = static_cast<int>(std::floor((hits[i].y - origin_y_) * inv));
    if (x < 0 || y < 0 || x >= side_ || y >= side_) {
      ++dropped_;
      continue;
    }
    update(
        static_cast<std::size_t>(y) * static_cast<std::size_t>(side_) + static_cast<std::size_t>(x),
        tables.hit());
  }
  for (std::size_t i = 0; i < hit_count; ++i) {
    ray(ox, oy, static_cast<int>(std::floor((hits[i].x - origin_x_) * inv)),
        static_cast<int>(std::floor((hits[i].y - origin_y_) * inv)), tables.miss());
  }
  for (std::size_t i = 0; i < miss_count; ++i) {
    ray(ox, oy, static_cast<int>(std::floor((miss_ends[i].x - origin_x_) * inv)),
        static_cast<int>(std::floor((miss_ends[i].y - origin_y_) * inv)), tables.miss());
  }
  for (std::size_t i = 0; i < update_count_; ++i) {
    const std::uint32_t idx = updated_[i];
    const auto v = static_cast<std::uint16_t>(cells16_[idx] & ~kUpdated);
    cells16_[idx] = v;
    cells8_[idx] = code8_of16(v);
  }
}

GridView SubmapGrid::view() const {
  return {cells8_, side_, side_, resolution_, origin_x_, origin_y_};
}

bool SubmapGrid::bounds(int& x0, int& y0, int& x1, int& y1) const {
  if (bx1_ < bx0_) return false;
  x0 = bx0_;
  y0 = by0_;
  x1 = bx1_;
  y1 = by1_;
  return true;
}

}  // namespace strider::perception
