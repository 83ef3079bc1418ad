#pragma once
// The streaming LIDAR architecture in one place: the point ring, the static voxel array over
// it, the rolling voxel array and the chunker. Registered points come in with ingest(); the
// robot's position with update(), which moves the rolling grid to a new chunk when one is due.
// Everything is sized by init(); nothing allocates afterwards. Single writer: one thread calls
// ingest() and update().
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/time.hpp"
#include "strider/perception/chunker.hpp"
#include "strider/perception/params.hpp"
#include "strider/perception/point_ring.hpp"
#include "strider/perception/rolling_grid.hpp"
#include "strider/perception/scan_projector.hpp"
#include "strider/perception/static_grid.hpp"

namespace strider::perception {

struct StreamCounters {
  std::uint64_t offered = 0;
  std::uint64_t stored = 0;
  std::uint64_t outside = 0;     // beyond the static grid's extent (or not finite): dropped
  std::uint64_t pool_drops = 0;  // static-grid node pool empty: dropped
  std::uint64_t evicted = 0;     // overwritten by the ring
  std::uint64_t page_skips = 0;  // time-base pages closed early by a gap in time
};

struct ChunkInfo {
  std::uint64_t sequence = 0;  // 1 for the first chunk
  double cx = 0, cy = 0;       // chunk centre, world frame
  core::TimeNs stamp = 0;
  std::uint32_t entered_cells = 0;  // cells of R_new
  std::uint64_t refill_added = 0;   // points copied (as indices) from the static grid
  std::uint32_t fits = 0;           // voxel fits this chunk needed
  std::uint32_t occupied = 0;       // occupied voxels of the rolling grid
  std::uint32_t steps = 0;          // update() calls the chunk took (refill and fit steps)
  bool rebuilt = false;             // built from scratch (first chunk, jump, exhaustion)
  bool degraded = false;            // the rolling grid ran out of nodes
};

class StreamMap {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const StreamingParams& params);

  // Stores points in the ring and both grids; returns how many were kept.
  std::size_t ingest(const WorldPoint* points, std::size_t n);
  // Chunking from the robot position, called once per cycle. A due chunk is built in bounded
  // steps over the next calls (params.chunk_step); true on the call that completes it (see
  // last_chunk()).
  bool update(double x, double y, core::TimeNs now);
  [[nodiscard]] bool chunk_in_progress() const { return phase_ != Phase::kIdle; }
  // No chunk being built and none queued: everything scanned so far has been chunked (a robot
  // standing still gets there after params.flush_after_still).
  [[nodiscard]] bool drained() const { return phase_ == Phase::kIdle && chunker_.size() == 0; }

  [[nodiscard]] const PointRing& ring() const { return ring_; }
  PointRing& ring() { return ring_; }
  [[nodiscard]] const StaticGrid& static_grid() const { return static_; }
  [[nodiscard]] const RollingGrid& rolling() const { return rolling_; }
  RollingGrid& rolling() { return rolling_; }
  [[nodiscard]] const Chunker& chunker() const { return chunker_; }
  [[nodiscard]] const StreamCounters& counters() const { return counters_; }
  [[nodiscard]] const ChunkInfo& last_chunk() const { return last_; }
  // Chunks built early because the robot stood still.
  [[nodiscard]] std::uint64_t flushed_chunks() const { return flushed_; }
  [[nodiscard]] const StreamingParams& params() const { return params_; }
  // The slot that will be overwritten next (the oldest point once the ring has wrapped).
  [[nodiscard]] std::uint32_t oldest_slot() const { return wrapped_ ? head_ : 0; }
  [[nodiscard]] std::uint64_t size() const { return counters_.stored - counters_.evicted; }
  // Bytes of everything init() reserved (what the memory table reports).
  [[nodiscard]] std::size_t bytes() const { return bytes_; }

 private:
  bool add_point(const WorldPoint& p);
  void evict(std::uint32_t slot);

  StreamingParams params_{};
  PointRing ring_;
  StaticGrid static_;
  RollingGrid rolling_;
  Chunker chunker_;
  enum class Phase : std::uint8_t { kIdle, kRefill, kFit };
  StreamCounters counters_;
  ChunkInfo last_;
  ChunkInfo next_;
  Phase phase_ = Phase::kIdle;
  RollingCounters before_{};
  bool was_active_ = false;
  double still_x_ = 0, still_y_ = 0;  // where the robot was when it last moved
  core::TimeNs moved_at_ = -1;
  std::uint64_t flushed_ = 0;
  std::uint32_t head_ = 0;
  bool wrapped_ = false;
  std::size_t bytes_ = 0;
};

}  // namespace strider::perception
