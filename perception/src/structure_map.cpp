#include "strider/perception/structures.hpp"

#include <algorithm>
#include <cmath>

#include "strider/perception/stream_map.hpp"
#include "structure_angles.hpp"

// The structure map (doors and flights fused over chunks and the camera) and the labeller.
namespace strider::perception {

using detail::axis_diff;
using detail::kPi;
using detail::wrap_pi;

// ---------------------------------------------------------------------------------------------
// StructureMap

namespace {
// A structure's points are labelled again only when its estimate moved this much (m): the
// labelling walks every stored point of the region.
constexpr double kRelabelMove = 0.1;
// A point in a flight's footprint (a known flight or a candidate) grown by half a metre.
template <class Flight>
bool in_footprint(const Flight& f, double x, double y) {
  const double cs = std::cos(f.yaw), sn = std::sin(f.yaw);
  const double u = cs * (x - f.x) + sn * (y - f.y), v = -sn * (x - f.x) + cs * (y - f.y);
  return std::fabs(u) <= 0.5 * f.length + 0.5 && std::fabs(v) <= 0.5 * f.width + 0.5;
}
}  // namespace

bool StructureMap::init(core::Arena& arena, const StructureParams& params) {
  p_ = params;
  doors_ = arena.allocate<Door>(params.max_doors);
  stairs_ = arena.allocate<Stairs>(params.max_stairs);
  return doors_ != nullptr && stairs_ != nullptr;
}

std::size_t StructureMap::update(const StructureDetector& d, core::TimeNs now) {
  n_changed_d_ = 0;
  n_changed_s_ = 0;
  for (std::size_t i = 0; i < d.door_count(); ++i) {
    const DoorCandidate& c = d.doors()[i];
    std::size_t hit = n_doors_;
    double best = p_.merge_radius;
    for (std::size_t j = 0; j < n_doors_; ++j) {
      const double dist = std::hypot(doors_[j].x - c.x, doors_[j].y - c.y);
      if (dist <= best && axis_diff(doors_[j].yaw, c.yaw) < 25.0 * kPi / 180.0) {
        best = dist;
        hit = j;
      }
    }
    bool relabel = true;
    if (hit == n_doors_) {
      if (n_doors_ == p_.max_doors) {
        ++full_drops_;
        continue;
      }
      Door& n = doors_[n_doors_++];
      n = Door{c.x, c.y, c.yaw, c.width, c.score, now, now, 1, c.score};
    } else {
      // Score-weighted running mean: a clear view moves the estimate more than a glimpse.
      Door& o = doors_[hit];
      const double w = o.weight + c.score;
      const double x = (o.x * o.weight + c.x * c.score) / w;
      const double y = (o.y * o.weight + c.y * c.score) / w;
      const double width = (o.width * o.weight + c.width * c.score) / w;
      relabel =
          std::hypot(x - o.x, y - o.y) > kRelabelMove || std::fabs(width - o.width) > kRelabelMove;
      o.x = x;
      o.y = y;
      o.width = width;
      o.weight = w;
      o.score = std::max(o.score, c.score);
      o.last_seen = now;
      ++o.chunks;
    }
    if (relabel) changed_d_[n_changed_d_++] = static_cast<std::uint32_t>(hit);
  }
  // A flight known only from views that ended at the chunk's edge is dropped when a later view
  // shows the same place ending too soon.
  for (std::size_t i = 0; i < d.refuted_count(); ++i) {
    const StairCandidate& c = d.refuted()[i];
    for (std::size_t j = 0; j < n_stairs_;) {
      if (stairs_[j].open_only && in_footprint(stairs_[j], c.x, c.y)) {
        stairs_[j] = stairs_[--n_stairs_];
        ++refuted_;
      } else {
        ++j;
      }
    }
  }
  for (std::size_t i = 0; i < d.stair_count(); ++i) {
    const StairCandidate& c = d.stairs()[i];
    std::size_t hit = n_stairs_;
    for (std::size_t j = 0; j < n_stairs_ && hit == n_stairs_; ++j) {
      const Stairs& s = stairs_[j];
      // Same flight: either centre inside the other's footprint grown by half a metre.
      if ((in_footprint(s, c.x, c.y) || in_footprint(c, s.x, s.y)) &&
          std::fabs(wrap_pi(s.yaw - c.yaw)) < 30.0 * kPi / 180.0) {
        hit = j;
      }
    }
    bool relabel = true;
    if (hit == n_stairs_) {
      if (n_stairs_ == p_.max_stairs) {
        ++full_drops_;
        continue;
      }
      stairs_[n_stairs_++] =
          Stairs{c.x,     c.y, c.yaw, c.steps, c.rise, c.run,        c.width, c.length,
                 c.score, now, now,   1,       c.open, kSeenByLidar, 0};
    } else {
      // The view that saw more of the flight describes it (a camera-only entry yields to any).
      Stairs& o = stairs_[hit];
      relabel = (o.sensors & kSeenByLidar) == 0 || c.steps > o.steps ||
                (c.steps == o.steps && c.length * c.width > o.length * o.width);
      o.sensors |= kSeenByLidar;
      if (relabel) {
        o.x = c.x;
        o.y = c.y;
        o.yaw = c.yaw;
        o.steps = c.steps;
        o.rise = c.rise;
        o.run = c.run;
        o.width = c.width;
        o.length = c.length;
      }
      o.score = std::max(o.score, c.score);
      o.last_seen = now;
      o.open_only = o.open_only && c.open;
      ++o.chunks;
    }
    if (relabel) changed_s_[n_changed_s_++] = static_cast<std::uint32_t>(hit);
  }
  // A flight the camera found first (with a rough heading) and the lidar has now measured is
  // one flight: the camera-only entry inside a lidar flight's footprint joins it.
  for (std::size_t j = 0; j < n_stairs_;) {
    Stairs& cam = stairs_[j];
    std::size_t into = n_stairs_;
    for (std::size_t k = 0; k < n_stairs_ && cam.sensors == kSeenByCamera && into == n_stairs_;
         ++k) {
      if ((stairs_[k].sensors & kSeenByLidar) != 0 && in_footprint(stairs_[k], cam.x, cam.y)) {
        into = k;
      }
    }
    if (into == n_stairs_) {
      ++j;
      continue;
    }
    stairs_[into].sensors |= kSeenByCamera;
    stairs_[into].camera_frames += cam.camera_frames;
    // The last entry moves into j; the changed list follows it.
    const std::size_t last = --n_stairs_;
    for (std::size_t c = 0; c < n_changed_s_; ++c) {
      if (changed_s_[c] == last) changed_s_[c] = static_cast<std::uint32_t>(j);
    }
    if (j != last) stairs_[j] = stairs_[last];
  }
  return n_changed_d_ + n_changed_s_;
}

std::size_t StructureMap::refute_camera_only(const Box3& searched, double margin) {
  std::size_t gone = 0;
  for (std::size_t j = 0; j < n_stairs_;) {
    const Stairs& s = stairs_[j];
    const bool inside = s.x >= searched.min[0] + margin && s.x <= searched.max[0] - margin &&
                        s.y >= searched.min[1] + margin && s.y <= searched.max[1] - margin;
    if (s.sensors == kSeenByCamera && inside) {
      stairs_[j] = stairs_[--n_stairs_];
      ++gone;
    } else {
      ++j;
    }
  }
  camera_refuted_ += gone;
  return gone;
}

int StructureMap::merge(const Stairs& c, std::uint8_t sensor, core::TimeNs now) {
  for (std::size_t j = 0; j < n_stairs_; ++j) {
    Stairs& o = stairs_[j];
    // A detection centred on a known flight is that flight whatever its heading (an oblique
    // view's edges give a rough one); otherwise the lidar's rule.
    const bool same =
        in_footprint(o, c.x, c.y) ||
        (in_footprint(c, o.x, o.y) && std::fabs(wrap_pi(o.yaw - c.yaw)) < 30.0 * kPi / 180.0);
    if (!same) continue;
    o.sensors |= sensor;
    o.last_seen = now;
    if (sensor == kSeenByCamera) ++o.camera_frames;
    if ((o.sensors & kSeenByLidar) == 0) {
      const double w = 1.0 / static_cast<double>(std::max<std::uint32_t>(o.camera_frames, 1));
      o.x += w * (c.x - o.x);
      o.y += w * (c.y - o.y);
      o.yaw += w * wrap_pi(c.yaw - o.yaw);
      o.width += w * (c.width - o.width);
      o.length += w * (c.length - o.length);
      o.rise += w * (c.rise - o.rise);
      o.run += w * (c.run - o.run);
      o.steps = std::max(o.steps, c.steps);
      o.score = std::max(o.score, c.score);
    }
    return static_cast<int>(j);
  }
  if (n_stairs_ == p_.max_stairs) {
    ++full_drops_;
    return -1;
  }
  Stairs& n = stairs_[n_stairs_++];
  n = c;
  n.first_seen = n.last_seen = now;
  n.sensors = sensor;
  n.camera_frames = sensor == kSeenByCamera ? 1 : 0;
  n.chunks = 0;
  return static_cast<int>(n_stairs_ - 1);
}

// ---------------------------------------------------------------------------------------------
// Labels

namespace {
constexpr double kDoorBand = 0.25;    // m either side of the wall line
constexpr double kDoorTop = 2.0;      // m
constexpr double kStairFloor = 0.03;  // m: points below are the floor in front of the flight
}  // namespace

LabelRegion LabelRegion::of(const Door& d) {
  LabelRegion r;
  r.x = d.x;
  r.y = d.y;
  r.c = std::cos(d.yaw);
  r.s = std::sin(d.yaw);
  r.along = 0.5 * d.width;
  r.across = kDoorBand;
  r.z_lo = -0.1;
  r.z_hi = kDoorTop;
  r.label = kLabelDoor;
  return r;
}

LabelRegion LabelRegion::of(const Stairs& f) {
  LabelRegion r;
  r.x = f.x;
  r.y = f.y;
  r.c = std::cos(f.yaw);
  r.s = std::sin(f.yaw);
  r.along = 0.5 * f.length;
  r.across = 0.5 * f.width;
  r.z_lo = kStairFloor;
  r.z_hi = (f.steps + 1) * f.rise + 0.1;
  r.label = kLabelStairs;
  return r;
}

Box3 LabelRegion::bounds() const {
  const double ac = std::fabs(c), as = std::fabs(s);
  const double hx = ac * along + as * across, hy = as * along + ac * across;
  return Box3{{x - hx, y - hy, z_lo}, {x + hx, y + hy, z_hi}};
}

bool inside_door(const Door& d, double x, double y, double z) {
  return LabelRegion::of(d).contains(x, y, z);
}

bool inside_stairs(const Stairs& s, double x, double y, double z) {
  return LabelRegion::of(s).contains(x, y, z);
}

bool StructureLabeler::init(core::Arena& arena, std::size_t max_jobs) {
  jobs_ = arena.allocate<Job>(max_jobs);
  cap_ = max_jobs;
  return jobs_ != nullptr && max_jobs > 0;
}

void StructureLabeler::push(const LabelRegion& r, const StaticGrid& sg) {
  if (count_ == cap_) {
    ++dropped_;
    return;
  }
  Job& j = jobs_[(first_ + count_) % cap_];
  j.region = r;
  if (!sg.cell_range(r.bounds(), j.lo, j.hi)) return;  // outside the static grid: nothing stored
  j.cx = j.lo[0];
  j.cy = j.lo[1];
  ++count_;
}

void StructureLabeler::enqueue(const StructureMap& map, const StaticGrid& sg) {
  for (std::size_t i = 0; i < map.changed_door_count(); ++i) {
    push(LabelRegion::of(map.doors()[map.changed_doors()[i]]), sg);
  }
  for (std::size_t i = 0; i < map.changed_stair_count(); ++i) {
    push(LabelRegion::of(map.stairs()[map.changed_stairs()[i]]), sg);
  }
}

bool StructureLabeler::step(StreamMap& stream, std::uint64_t max_visits) {
  PointRing& ring = stream.ring();
  const StaticGrid& sg = stream.static_grid();
  const PointCodec& codec = sg.codec();
  const std::uint64_t* pos = ring.pos();
  const double cell = codec.voxel();
  std::uint64_t visits = 0;
  while (count_ > 0 && visits < max_visits) {
    Job& j = jobs_[first_];
    const LabelRegion& r = j.region;
    // One static-grid column of the region per pass: a resumable unit of bounded size.
    const double x0 = codec.origin(0) + j.cx * cell, y0 = codec.origin(1) + j.cy * cell;
    const Box3 column{{x0 + 0.25 * cell, y0 + 0.25 * cell, r.z_lo},
                      {x0 + 0.75 * cell, y0 + 0.75 * cell, r.z_hi}};
    sg.for_each_in_box(column, ring.links(), [&](std::uint32_t slot) {
      ++visits;
      const std::uint64_t p = pos[slot];
      if (r.contains(codec.x(p), codec.y(p), codec.z(p))) {
        ring.set_label(slot, r.label);
        ++labelled_;
      }
    });
    if (++j.cx > j.hi[0]) {
      j.cx = j.lo[0];
      if (++j.cy > j.hi[1]) {
        first_ = (first_ + 1) % cap_;
        --count_;
      }
    }
  }
  visited_ += visits;
  return count_ == 0;
}

}  // namespace strider::perception
