#pragma once
// Probability grids of 2D SLAM. An active submap keeps 16-bit probabilities for the hit / miss
// updates of every inserted scan and an 8-bit mirror that the scan matchers read; a finished
// submap keeps only the 8-bit cells, cropped to what was seen. 0 means unknown in both; the
// others map linearly onto [kMinProbability, kMaxProbability].
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/perception/slam_types.hpp"

namespace strider::perception {

inline constexpr float kMinProbability = 0.1F;
inline constexpr float kMaxProbability = 0.9F;

// What a matcher reads: 8-bit cells, row-major, cell (0, 0)'s lower-left corner at origin.
struct GridView {
  const std::uint8_t* cells = nullptr;
  int width = 0, height = 0;
  double resolution = 0.05;
  double origin_x = 0.0, origin_y = 0.0;
  [[nodiscard]] bool empty() const { return cells == nullptr || width <= 0 || height <= 0; }
  [[nodiscard]] std::uint8_t at(int ix, int iy) const {
    return (ix < 0 || iy < 0 || ix >= width || iy >= height)
               ? 0
               : cells[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width) +
                       static_cast<std::size_t>(ix)];
  }
};

// 8-bit cell -> probability (unknown reads as the minimum: unseen space does not attract).
struct MatchTable {
  float prob[256];
  MatchTable();
};
[[nodiscard]] const MatchTable& match_table();

// 8-bit code of a probability (for maps read from files).
[[nodiscard]] std::uint8_t probability_code(float p);

struct GridUpdateParams {
  float hit_probability = 0.55F;
  float miss_probability = 0.49F;
};

// The 16-bit update tables, built once at init.
class GridTables {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const GridUpdateParams& p);
  [[nodiscard]] const std::uint16_t* hit() const { return hit_; }
  [[nodiscard]] const std::uint16_t* miss() const { return miss_; }

 private:
  std::uint16_t* hit_ = nullptr;
  std::uint16_t* miss_ = nullptr;
};

// One active submap's grid, square, fixed size; recentred on reset().
class SubmapGrid {
 public:
  [[nodiscard]] bool init(core::Arena& arena, int cells_per_side, double resolution,
                          std::size_t max_updates);
  void reset(double centre_x, double centre_y);
  // Hits at points (local frame), misses along each ray from origin; misses_only rays end
  // without a hit (no return): free space up to their end point.
  void insert(double origin_x, double origin_y, const Point2f* hits, std::size_t hit_count,
              const Point2f* miss_ends, std::size_t miss_count, const GridTables& tables);
  [[nodiscard]] GridView view() const;
  // The bounding box of every cell ever updated since reset() (inclusive); false when none.
  [[nodiscard]] bool bounds(int& x0, int& y0, int& x1, int& y1) const;
  [[nodiscard]] std::uint64_t dropped_points() const { return dropped_; }

 private:
  void update(std::size_t idx, const std::uint16_t* table);
  void ray(int x0, int y0, int x1, int y1, const std::uint16_t* table);
  std::uint16_t* cells16_ = nullptr;
  std::uint8_t* cells8_ = nullptr;
  std::uint32_t* updated_ = nullptr;
  std::size_t max_updates_ = 0, update_count_ = 0;
  int side_ = 0;
  double resolution_ = 0.05, origin_x_ = 0.0, origin_y_ = 0.0;
  int bx0_ = 0, by0_ = 0, bx1_ = -1, by1_ = -1;
  std::uint64_t dropped_ = 0;
};

}  // namespace strider::perception
