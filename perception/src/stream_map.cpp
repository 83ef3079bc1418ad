#include "strider/perception/stream_map.hpp"

#include <algorithm>
#include <cmath>

#include "strider/core/check.hpp"

namespace strider::perception {

namespace {
constexpr double kStillRadius = 0.02;  // m: closer than this to where it stopped is standing still
}  // namespace

bool StreamMap::init(core::Arena& arena, const StreamingParams& params) {
  params_ = params;
  const std::size_t before = arena.bytes();
  const GridExtent& rg = params.rolling_grid;
  const double size = std::max(rg.max[0] - rg.min[0], rg.max[1] - rg.min[1]);
  if (!ring_.init(arena, params.point_ring.capacity()) ||
      !static_.init(arena, params.static_grid, params.static_nodes) ||
      !rolling_.init(arena, rg, params.rolling_nodes, params.alpha, params.planes) ||
      !chunker_.init(arena, 32, params.chunk_overlap, size * std::sqrt(2.0) / 2.0)) {
    return false;
  }
  bytes_ = arena.bytes() - before;
  return true;
}

void StreamMap::evict(std::uint32_t slot) {
  std::uint64_t* pos = ring_.pos();
  const std::uint64_t old = pos[slot];
  if (old == PointCodec::kEmpty) return;
  const PointCodec& codec = static_.codec();
  static_.erase_oldest(slot, codec.cell(old), ring_.links());
  const double ox = codec.x(old), oy = codec.y(old), oz = codec.z(old);
  if (rolling_.may_contain(ox, oy, oz)) {
    rolling_.remove(ox, oy, oz, static_cast<std::uint32_t>(codec.qx(old) >> codec.frac_bits()),
                    static_cast<std::uint32_t>(codec.qy(old) >> codec.frac_bits()));
  }
  pos[slot] = PointCodec::kEmpty;
  ++counters_.evicted;
}

inline bool StreamMap::add_point(const WorldPoint& p) {
  ++counters_.offered;
  const PointCodec& codec = static_.codec();
  std::uint64_t packed = 0;
  if (!codec.encode(p.x, p.y, p.z, packed)) {
    ++counters_.outside;
    return false;
  }
  std::uint32_t s = head_;
  const std::uint32_t cap = ring_.capacity();
  std::uint32_t page = s / PointRing::kPage;
  if (s % PointRing::kPage == 0) ring_.set_page_base(page, p.stamp);
  // Arithmetic shift: floor division, so the stored stamp is within half a unit.
  core::TimeNs off = (p.stamp - ring_.page_base(page)) >> PointRing::kStampShift;
  if (off < -32768 || off > 32767) {
    // A gap in time (the robot stood still): close this page and start the next one.
    const std::uint32_t end = (page + 1) * PointRing::kPage;
    for (std::uint32_t k = s; k < end; ++k) evict(k);
    ++counters_.page_skips;
    s = end == cap ? 0 : end;
    if (end == cap) wrapped_ = true;
    page = s / PointRing::kPage;
    ring_.set_page_base(page, p.stamp);
    off = 0;
  }
  evict(s);
  if (!static_.insert(s, codec.cell(packed), ring_.links())) {
    ++counters_.pool_drops;
    head_ = s;  // the slot stays empty and takes the next point
    return false;
  }
  ring_.pos()[s] = packed;
  // Intensities are non-negative: truncating x + 0.5 rounds them (lround is a libm call).
  const float in = std::clamp(p.intensity, 0.0F, 65535.0F) + 0.5F;
  ring_.write_meta(s, static_cast<std::int16_t>(off),
                   static_cast<std::uint16_t>(static_cast<std::int32_t>(in)),
                   static_cast<std::uint8_t>(p.sensor));
  const double px = codec.x(packed), py = codec.y(packed), pz = codec.z(packed);
  if (rolling_.may_contain(px, py, pz)) {
    rolling_.add(px, py, pz, static_cast<std::uint32_t>(codec.qx(packed) >> codec.frac_bits()),
                 static_cast<std::uint32_t>(codec.qy(packed) >> codec.frac_bits()));
  }
  ++counters_.stored;
  if (++s == cap) {
    s = 0;
    wrapped_ = true;
  }
  head_ = s;
  return true;
}

std::size_t StreamMap::ingest(const WorldPoint* points, std::size_t n) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) kept += add_point(points[i]) ? 1 : 0;
  return kept;
}

bool StreamMap::update(double x, double y, core::TimeNs now) {
  if (moved_at_ < 0 || std::hypot(x - still_x_, y - still_y_) > kStillRadius) {
    still_x_ = x;
    still_y_ = y;
    moved_at_ = now;
  }
  if (phase_ == Phase::kIdle) {
    double cx = 0, cy = 0;
    if (!chunker_.update(x, y, cx, cy)) {
      if (core::to_seconds(now - moved_at_) < params_.flush_after_still ||
          !chunker_.release(cx, cy)) {
        return false;
      }
      ++flushed_;
    }
    before_ = rolling_.counters();
    was_active_ = rolling_.active();
    next_ = ChunkInfo{};
    next_.sequence = last_.sequence + 1;
    next_.cx = cx;
    next_.cy = cy;
    next_.entered_cells = rolling_.begin_move(cx, cy, static_);
    phase_ = Phase::kRefill;
  }
  ++next_.steps;
  if (phase_ == Phase::kRefill) {
    if (!rolling_.refill_step(static_, ring_, params_.chunk_step.max_refill_points)) return false;
    rolling_.begin_fits();
    phase_ = Phase::kFit;
    return false;  // the fits start next cycle: one cycle holds at most one step's worth
  }
  std::uint32_t fitted = 0;
  const bool done = rolling_.fit_step(params_.chunk_step.max_fits, fitted);
  next_.fits += fitted;
  if (!done) return false;
  const RollingCounters& after = rolling_.counters();
  next_.stamp = now;
  next_.refill_added = after.refill_added - before_.refill_added;
  next_.rebuilt = !was_active_ || after.resets != before_.resets;
  next_.degraded = rolling_.degraded();
  next_.occupied = rolling_.nodes_used();
  last_ = next_;
  phase_ = Phase::kIdle;
  // Debug and sanitizer builds check the rolling grid's lists at every chunk (O(grid)); the
  // static grid checks each eviction against its list head (STRIDER_BOUNDS_CHECK).
  STRIDER_BOUNDS_CHECK(rolling_.check_invariants());
  return true;
}

}  // namespace strider::perception
