#include "strider/hal/sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace strider::hal::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kOnWallSlack = 0.02;    // m beyond half the thickness
constexpr double kParallelSin = 0.0523;  // sin(3 degrees)
constexpr double kPocketShell = 0.05;    // m, back and jambs of a recess deeper than its wall
constexpr double kGridCell = 1.0;        // m  // m  // m  // m              // m
constexpr std::size_t kMaxCells = 1U << 20;

struct WallFrame {
  double ax, ay, ex, ey, nx, ny, len;
};

WallFrame frame_of(const WallSpec& w) {
  const double dx = w.b[0] - w.a[0], dy = w.b[1] - w.a[1];
  const double len = std::hypot(dx, dy);
  return {w.a[0], w.a[1], dx / len, dy / len, -dy / len, dx / len, len};
}

// Position of a point in a wall's frame: u along a->b, v along the left normal.
void to_wall(const WallFrame& f, const double p[2], double& u, double& v) {
  const double qx = p[0] - f.ax, qy = p[1] - f.ay;
  u = qx * f.ex + qy * f.ey;
  v = qx * f.nx + qy * f.ny;
}

bool opening_on_wall(const WallSpec& w, const double c[2], double yaw, double width) {
  const WallFrame f = frame_of(w);
  double u = 0, v = 0;
  to_wall(f, c, u, v);
  const double cross = std::fabs(f.ex * std::sin(yaw) - f.ey * std::cos(yaw));
  return std::fabs(v) <= 0.5 * w.thickness + kOnWallSlack && cross <= kParallelSin &&
         u - 0.5 * width >= -1e-9 && u + 0.5 * width <= f.len + 1e-9;
}

// An opening (door or recess) where it cuts one wall, in the wall's frame.
struct Cut {
  double u0, u1, height;
  bool recess;
  double depth;
  double sigma;  // +1 when the recess opens on the wall's left side, -1 on its right
  std::uint16_t item;
  [[nodiscard]] std::string key() const {
    return (recess ? "recesses[" : "doors[") + std::to_string(item) + "]";
  }
};

// Every door and recess on wall wi, sorted along it.
std::vector<Cut> cuts_on_wall(const WorldSpec& spec, std::size_t wi) {
  const WallSpec& w = spec.walls[wi];
  const WallFrame f = frame_of(w);
  std::vector<Cut> cuts;
  for (std::size_t i = 0; i < spec.doors.size(); ++i) {
    const DoorSpec& d = spec.doors[i];
    if (!opening_on_wall(w, d.center, d.yaw, d.width)) continue;
    double u = 0, v = 0;
    to_wall(f, d.center, u, v);
    cuts.push_back({u - 0.5 * d.width, u + 0.5 * d.width, d.height, false, 0.0, 1.0,
                    static_cast<std::uint16_t>(i)});
  }
  for (std::size_t i = 0; i < spec.recesses.size(); ++i) {
    const RecessSpec& r = spec.recesses[i];
    if (!opening_on_wall(w, r.center, r.yaw, r.width)) continue;
    double u = 0, v = 0;
    to_wall(f, r.center, u, v);
    // The recess's left normal against the wall's: which face the pocket opens on.
    const double side = -std::sin(r.yaw) * f.nx + std::cos(r.yaw) * f.ny;
    cuts.push_back({u - 0.5 * r.width, u + 0.5 * r.width, r.height, true, r.depth,
                    side >= 0.0 ? 1.0 : -1.0, static_cast<std::uint16_t>(i)});
  }
  std::sort(cuts.begin(), cuts.end(), [](const Cut& a, const Cut& b) { return a.u0 < b.u0; });
  return cuts;
}

// Whether an opening lies on some wall.
bool on_some_wall(const WorldSpec& spec, const double center[2], double yaw, double width) {
  for (const WallSpec& w : spec.walls) {
    if (opening_on_wall(w, center, yaw, width)) return true;
  }
  return false;
}

void add_local(std::vector<Solid>& out, const WallFrame& f, double u0, double u1, double v0,
               double v1, double z0, double z1, Surface kind, std::uint16_t item) {
  if (u1 - u0 < 1e-6 || v1 - v0 < 1e-6 || z1 - z0 < 1e-6) return;
  const double uc = 0.5 * (u0 + u1), vc = 0.5 * (v0 + v1);
  Solid s;
  s.cx = f.ax + f.ex * uc + f.nx * vc;
  s.cy = f.ay + f.ey * uc + f.ny * vc;
  s.c = f.ex;
  s.s = f.ey;
  s.hx = 0.5 * (u1 - u0);
  s.hy = 0.5 * (v1 - v0);
  s.z0 = z0;
  s.z1 = z1;
  s.kind = kind;
  s.item = item;
  out.push_back(s);
}

void build_wall(const WorldSpec& spec, std::size_t wi, std::vector<Solid>& out) {
  const WallSpec& w = spec.walls[wi];
  const WallFrame f = frame_of(w);
  const double t2 = 0.5 * w.thickness, h = w.height;
  const auto item = static_cast<std::uint16_t>(wi);
  const std::vector<Cut> cuts = cuts_on_wall(spec, wi);
  // The slab runs half a thickness past each end so that corners close.
  double cursor = -t2;
  for (const Cut& c : cuts) {
    add_local(out, f, cursor, c.u0, -t2, t2, 0.0, h, Surface::kWall, item);
    const double top = std::min(c.height, h);
    add_local(out, f, c.u0, c.u1, -t2, t2, top, h, Surface::kDoorFrame, item);
    if (c.recess) {
      // Pocket: empty from the open face to `depth` into the wall; material behind it.
      const double face = c.sigma * t2;
      const double back = face - c.sigma * c.depth;  // the pocket's back plane
      if (c.depth < w.thickness) {
        add_local(out, f, c.u0, c.u1, std::min(back, -face), std::max(back, -face), 0.0, top,
                  Surface::kRecess, c.item);
      } else {
        const double b2 = back - c.sigma * kPocketShell;
        add_local(out, f, c.u0, c.u1, std::min(back, b2), std::max(back, b2), 0.0, top,
                  Surface::kRecess, c.item);
        // Jambs close the sides of the pocket behind the wall's far face.
        const double v0 = std::min(-face, b2), v1 = std::max(-face, b2);
        add_local(out, f, c.u0, c.u0 + kPocketShell, v0, v1, 0.0, top, Surface::kRecess, c.item);
        add_local(out, f, c.u1 - kPocketShell, c.u1, v0, v1, 0.0, top, Surface::kRecess, c.item);
      }
    }
    cursor = std::max(cursor, c.u1);
  }
  add_local(out, f, cursor, f.len + t2, -t2, t2, 0.0, h, Surface::kWall, item);
}

std::vector<Solid> build_solids(const WorldSpec& spec) {
  std::vector<Solid> out;
  for (std::size_t i = 0; i < spec.walls.size(); ++i) build_wall(spec, i, out);
  for (std::size_t i = 0; i < spec.stairs.size(); ++i) {
    const StairSpec& st = spec.stairs[i];
    const WallFrame f{
        st.base[0],       st.base[1], std::cos(st.yaw), std::sin(st.yaw), -std::sin(st.yaw),
        std::cos(st.yaw), 0.0};
    for (int k = 0; k < st.steps; ++k) {
      add_local(out, f, k * st.run, (k + 1) * st.run, -0.5 * st.width, 0.5 * st.width, 0.0,
                (k + 1) * st.rise, Surface::kStair, static_cast<std::uint16_t>(i));
    }
  }
  for (std::size_t i = 0; i < spec.boxes.size(); ++i) {
    const BoxSpec& b = spec.boxes[i];
    Solid s;
    s.cx = b.center[0];
    s.cy = b.center[1];
    s.c = std::cos(b.yaw);
    s.s = std::sin(b.yaw);
    s.hx = 0.5 * b.size[0];
    s.hy = 0.5 * b.size[1];
    s.z0 = b.center[2] - 0.5 * b.size[2];
    s.z1 = b.center[2] + 0.5 * b.size[2];
    s.kind = Surface::kBox;
    s.item = static_cast<std::uint16_t>(i);
    out.push_back(s);
  }
  return out;
}

void aabb(const Solid& s, double& x0, double& y0, double& x1, double& y1) {
  const double ex = std::fabs(s.c) * s.hx + std::fabs(s.s) * s.hy;
  const double ey = std::fabs(s.s) * s.hx + std::fabs(s.c) * s.hy;
  x0 = s.cx - ex;
  x1 = s.cx + ex;
  y0 = s.cy - ey;
  y1 = s.cy + ey;
}

// 2D slab test of the ray o + h u against a solid: the horizontal entry / exit distances and the
// entry face normal. False when the ray misses or the box lies behind.
bool slab(const Solid& s, double ox, double oy, double ux, double uy, double& h_in, double& h_out,
          double& nx, double& ny) {
  const double qx = ox - s.cx, qy = oy - s.cy;
  const double px = s.c * qx + s.s * qy, py = -s.s * qx + s.c * qy;
  const double dx = s.c * ux + s.s * uy, dy = -s.s * ux + s.c * uy;
  double tx0 = -kInf, tx1 = kInf, ty0 = -kInf, ty1 = kInf;
  if (std::fabs(dx) > 1e-12) {
    const double a = (-s.hx - px) / dx, b = (s.hx - px) / dx;
    tx0 = std::min(a, b);
    tx1 = std::max(a, b);
  } else if (std::fabs(px) > s.hx) {
    return false;
  }
  if (std::fabs(dy) > 1e-12) {
    const double a = (-s.hy - py) / dy, b = (s.hy - py) / dy;
    ty0 = std::min(a, b);
    ty1 = std::max(a, b);
  } else if (std::fabs(py) > s.hy) {
    return false;
  }
  h_in = std::max(tx0, ty0);
  h_out = std::min(tx1, ty1);
  if (h_out < std::max(h_in, 0.0)) return false;
  if (tx0 >= ty0) {  // entered through an x face
    const double sg = dx > 0 ? -1.0 : 1.0;
    nx = sg * s.c;
    ny = sg * s.s;
  } else {
    const double sg = dy > 0 ? -1.0 : 1.0;
    nx = -sg * s.s;
    ny = sg * s.c;
  }
  if (h_in < 0.0) {  // origin inside the footprint
    h_in = 0.0;
    nx = -ux;
    ny = -uy;
  }
  return true;
}

}  // namespace

bool CastScratch::init(core::Arena& arena, std::size_t solids, std::size_t max_rays) {
  const std::size_t n = solids == 0 ? 1 : solids;
  return mailbox.init(arena, n) && mailbox.resize(n) && best_h.init(arena, max_rays) &&
         best_h.resize(max_rays) && max_h.init(arena, max_rays) && max_h.resize(max_rays) &&
         open.init(arena, max_rays) && open.resize(max_rays);
}

SpecError validate(const WorldSpec& spec) {
  for (std::size_t i = 0; i < spec.doors.size(); ++i) {
    const DoorSpec& d = spec.doors[i];
    if (!on_some_wall(spec, d.center, d.yaw, d.width)) {
      return {"doors[" + std::to_string(i) + "]",
              "expected a door on a wall (centre within half the thickness of a wall's centre "
              "line, yaw along the wall, the opening inside the wall's length)"};
    }
  }
  for (std::size_t i = 0; i < spec.recesses.size(); ++i) {
    const RecessSpec& r = spec.recesses[i];
    if (!on_some_wall(spec, r.center, r.yaw, r.width)) {
      return {"recesses[" + std::to_string(i) + "]",
              "expected a recess on a wall (centre within half the thickness of a wall's centre "
              "line, yaw along the wall, the pocket inside the wall's length)"};
    }
  }
  // Openings on one wall must not overlap each other.
  for (std::size_t w = 0; w < spec.walls.size(); ++w) {
    const std::vector<Cut> cuts = cuts_on_wall(spec, w);
    for (std::size_t k = 1; k < cuts.size(); ++k) {
      if (cuts[k].u0 < cuts[k - 1].u1 - 1e-9) {
        return {cuts[k].key(), "expected an opening that does not overlap " + cuts[k - 1].key() +
                                   " on walls[" + std::to_string(w) + "]"};
      }
    }
  }
  return {};
}

bool SimWorld::init(core::Arena& arena, const WorldSpec& spec, SpecError* error) {
  const SpecError e = validate(spec);
  if (!e.ok()) {
    if (error != nullptr) *error = e;
    return false;
  }
  ceiling_ = spec.ceiling;
  const std::vector<Solid> solids = build_solids(spec);
  if (!solids_.init(arena, solids.empty() ? 1 : solids.size())) return false;
  double bx0 = kInf, by0 = kInf, bx1 = -kInf, by1 = -kInf;
  for (const Solid& s : solids) {
    double x0, y0, x1, y1;
    aabb(s, x0, y0, x1, y1);
    bx0 = std::min(bx0, x0);
    by0 = std::min(by0, y0);
    bx1 = std::max(bx1, x1);
    by1 = std::max(by1, y1);
    if (!solids_.push_back(s)) return false;
  }
  if (solids.empty()) bx0 = by0 = -1.0, bx1 = by1 = 1.0;
  cell_ = kGridCell;
  while (std::ceil((bx1 - bx0 + 2.0) / cell_) * std::ceil((by1 - by0 + 2.0) / cell_) >
         static_cast<double>(kMaxCells)) {
    cell_ *= 2.0;
  }
  x0_ = bx0 - 1.0;
  y0_ = by0 - 1.0;
  nx_ = static_cast<int>(std::ceil((bx1 - bx0 + 2.0) / cell_));
  ny_ = static_cast<int>(std::ceil((by1 - by0 + 2.0) / cell_));
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<std::uint32_t> counts(cells + 1, 0);
  auto range = [&](const Solid& s, int& i0, int& j0, int& i1, int& j1) {
    double x0, y0, x1, y1;
    aabb(s, x0, y0, x1, y1);
    i0 = std::clamp(static_cast<int>((x0 - x0_) / cell_), 0, nx_ - 1);
    i1 = std::clamp(static_cast<int>((x1 - x0_) / cell_), 0, nx_ - 1);
    j0 = std::clamp(static_cast<int>((y0 - y0_) / cell_), 0, ny_ - 1);
    j1 = std::clamp(static_cast<int>((y1 - y0_) / cell_), 0, ny_ - 1);
  };
  for (const Solid& s : solids) {
    int i0, j0, i1, j1;
    range(s, i0, j0, i1, j1);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) ++counts[cell(i, j) + 1];
    }
  }
  for (std::size_t k = 0; k < cells; ++k) counts[k + 1] += counts[k];
  if (!cell_start_.init(arena, cells + 1) || !cell_items_.init(arena, counts[cells] + 1)) {
    return false;
  }
  for (std::uint32_t c : counts) (void)cell_start_.push_back(c);
  if (!cell_items_.resize(counts[cells])) return false;
  std::vector<std::uint32_t> fill(counts.begin(), counts.end() - 1);
  for (std::size_t n = 0; n < solids.size(); ++n) {
    int i0, j0, i1, j1;
    range(solids[n], i0, j0, i1, j1);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        cell_items_[fill[cell(i, j)]++] = static_cast<std::uint32_t>(n);
      }
    }
  }
  return true;
}

void SimWorld::vertical(const core::Vec3& o, double dz, double max_range, Hit& out) const {
  out = Hit{};
  double best = max_range;
  if (dz < 0.0 && o.z > 0.0 && o.z <= best) {
    best = o.z;
    out = {best, {0, 0, 1}, Surface::kFloor, 0};
  } else if (dz > 0.0 && ceiling_ > o.z && ceiling_ - o.z <= best) {
    best = ceiling_ - o.z;
    out = {best, {0, 0, -1}, Surface::kCeiling, 0};
  }
  const int i = static_cast<int>(std::floor((o.x - x0_) / cell_));
  const int j = static_cast<int>(std::floor((o.y - y0_) / cell_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
  const std::size_t k = cell(i, j);
  for (std::uint32_t n = cell_start_[k]; n < cell_start_[k + 1]; ++n) {
    const Solid& s = solids_[cell_items_[n]];
    const double qx = o.x - s.cx, qy = o.y - s.cy;
    if (std::fabs(s.c * qx + s.s * qy) > s.hx || std::fabs(-s.s * qx + s.c * qy) > s.hy) continue;
    if (dz > 0.0 && s.z0 >= o.z && s.z0 - o.z < best) {
      best = s.z0 - o.z;
      out = {best, {0, 0, -1}, s.kind, s.item};
    } else if (dz < 0.0 && s.z1 <= o.z && o.z - s.z1 < best) {
      best = o.z - s.z1;
      out = {best, {0, 0, 1}, s.kind, s.item};
    }
  }
}

void SimWorld::cast_column(const core::Vec3& o, double ux, double uy,
                           std::span<const double> slopes, double max_range, std::span<Hit> out,
                           CastScratch& sc) const {
  const std::size_t n = std::min({slopes.size(), out.size(), sc.best_h.size()});
  double limit = 0.0;
  std::size_t open = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const double s = slopes[r];
    const double mh = max_range / std::sqrt(1.0 + s * s);
    double bh = kInf;
    Hit h{};
    if (s < -1e-12 && o.z > 0.0) {
      bh = -o.z / s;
      h = {0.0, {0, 0, 1}, Surface::kFloor, 0};
    } else if (s > 1e-12 && ceiling_ > o.z) {
      bh = (ceiling_ - o.z) / s;
      h = {0.0, {0, 0, -1}, Surface::kCeiling, 0};
    }
    out[r] = h;
    sc.best_h[r] = bh;
    sc.max_h[r] = mh;
    const bool is_open = bh > 0.0;
    sc.open[r] = is_open ? 1 : 0;
    open += is_open ? 1 : 0;
    limit = std::max(limit, std::min(bh, mh));
  }

  // Walk the grid cells the horizontal ray crosses (Amanatides & Woo), clipped to the grid.
  if (++sc.stamp == 0) {
    for (std::uint32_t& m : sc.mailbox) m = 0;
    sc.stamp = 1;
  }
  double t_start = 0.0, t_end = limit;
  {
    const double gx1 = x0_ + cell_ * nx_, gy1 = y0_ + cell_ * ny_;
    for (int axis = 0; axis < 2; ++axis) {
      const double p = axis == 0 ? o.x : o.y, d = axis == 0 ? ux : uy;
      const double lo = axis == 0 ? x0_ : y0_, hi = axis == 0 ? gx1 : gy1;
      if (std::fabs(d) < 1e-12) {
        if (p < lo || p >= hi) t_end = -1.0;
        continue;
      }
      const double a = (lo - p) / d, b = (hi - p) / d;
      t_start = std::max(t_start, std::min(a, b));
      t_end = std::min(t_end, std::max(a, b));
    }
  }
  if (open > 0 && t_end > t_start) {
    const double px = o.x + ux * (t_start + 1e-9), py = o.y + uy * (t_start + 1e-9);
    int i = std::clamp(static_cast<int>(std::floor((px - x0_) / cell_)), 0, nx_ - 1);
    int j = std::clamp(static_cast<int>(std::floor((py - y0_) / cell_)), 0, ny_ - 1);
    const int si = ux > 0 ? 1 : -1, sj = uy > 0 ? 1 : -1;
    const double ddx = std::fabs(ux) > 1e-12 ? cell_ / std::fabs(ux) : kInf;
    const double ddy = std::fabs(uy) > 1e-12 ? cell_ / std::fabs(uy) : kInf;
    double tx = std::fabs(ux) > 1e-12 ? ((x0_ + (i + (ux > 0 ? 1 : 0)) * cell_) - o.x) / ux : kInf;
    double ty = std::fabs(uy) > 1e-12 ? ((y0_ + (j + (uy > 0 ? 1 : 0)) * cell_) - o.y) / uy : kInf;
    for (;;) {
      const std::size_t k = cell(i, j);
      for (std::uint32_t m = cell_start_[k]; m < cell_start_[k + 1]; ++m) {
        const std::uint32_t id = cell_items_[m];
        if (sc.mailbox[id] == sc.stamp) continue;
        sc.mailbox[id] = sc.stamp;
        const Solid& s = solids_[id];
        double h_in, h_out, nx, ny;
        if (!slab(s, o.x, o.y, ux, uy, h_in, h_out, nx, ny) || h_in >= limit) continue;
        for (std::size_t r = 0; r < n; ++r) {
          if (sc.open[r] == 0 || h_in >= sc.best_h[r]) continue;
          const double sl = slopes[r];
          const double z_in = o.z + sl * h_in;
          double h = kInf;
          core::Vec3 normal{};
          if (z_in >= s.z0 && z_in <= s.z1) {
            h = h_in;
            normal = {nx, ny, 0.0};
          } else if (z_in < s.z0 && sl > 1e-12) {
            h = (s.z0 - o.z) / sl;
            normal = {0, 0, -1};
          } else if (z_in > s.z1 && sl < -1e-12) {
            h = (s.z1 - o.z) / sl;
            normal = {0, 0, 1};
          }
          if (h <= h_out && h < sc.best_h[r]) {
            sc.best_h[r] = h;
            out[r] = {0.0, normal, s.kind, s.item};
          }
        }
      }
      const double t_exit = std::min(tx, ty);
      // Rays whose best hit lies before this cell's exit cannot be beaten by later cells.
      for (std::size_t r = 0; r < n; ++r) {
        if (sc.open[r] != 0 && (sc.best_h[r] <= t_exit || sc.max_h[r] <= t_exit)) {
          sc.open[r] = 0;
          --open;
        }
      }
      if (open == 0 || t_exit >= t_end) break;
      if (tx < ty) {
        tx += ddx;
        i += si;
        if (i < 0 || i >= nx_) break;
      } else {
        ty += ddy;
        j += sj;
        if (j < 0 || j >= ny_) break;
      }
    }
  }
  for (std::size_t r = 0; r < n; ++r) {
    const double s = slopes[r];
    if (out[r].kind == Surface::kNone || sc.best_h[r] > sc.max_h[r]) {
      out[r] = Hit{};
      continue;
    }
    out[r].range = sc.best_h[r] * std::sqrt(1.0 + s * s);
  }
}

Hit SimWorld::cast(const core::Vec3& o, const core::Vec3& d, double max_range,
                   CastScratch& scratch) const {
  Hit h;
  const double dh = std::hypot(d.x, d.y);
  if (dh < 1e-9) {
    vertical(o, d.z, max_range, h);
    return h;
  }
  const double slope = d.z / dh;
  cast_column(o, d.x / dh, d.y / dh, {&slope, 1}, max_range, {&h, 1}, scratch);
  return h;
}

bool SimWorld::collides(const Footprint& f, double height, std::size_t* which) const {
  const double fc = std::cos(f.yaw), fs = std::sin(f.yaw);
  const double r = std::hypot(f.half_length, f.half_width);
  const int i0 = std::clamp(static_cast<int>(std::floor((f.cx - r - x0_) / cell_)), 0, nx_ - 1);
  const int i1 = std::clamp(static_cast<int>(std::floor((f.cx + r - x0_) / cell_)), 0, nx_ - 1);
  const int j0 = std::clamp(static_cast<int>(std::floor((f.cy - r - y0_) / cell_)), 0, ny_ - 1);
  const int j1 = std::clamp(static_cast<int>(std::floor((f.cy + r - y0_) / cell_)), 0, ny_ - 1);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const std::size_t k = cell(i, j);
      for (std::uint32_t m = cell_start_[k]; m < cell_start_[k + 1]; ++m) {
        const Solid& s = solids_[cell_items_[m]];
        if (s.z0 >= height) continue;
        // Separating axes: the two boxes' own axes.
        const double dx = s.cx - f.cx, dy = s.cy - f.cy;
        const double axes[4][2] = {{fc, fs}, {-fs, fc}, {s.c, s.s}, {-s.s, s.c}};
        bool separated = false;
        for (const auto& a : axes) {
          const double ra = f.half_length * std::fabs(fc * a[0] + fs * a[1]) +
                            f.half_width * std::fabs(-fs * a[0] + fc * a[1]);
          const double rb = s.hx * std::fabs(s.c * a[0] + s.s * a[1]) +
                            s.hy * std::fabs(-s.s * a[0] + s.c * a[1]);
          if (std::fabs(dx * a[0] + dy * a[1]) > ra + rb) {
            separated = true;
            break;
          }
        }
        if (!separated) {
          if (which != nullptr) *which = cell_items_[m];
          return true;
        }
      }
    }
  }
  return false;
}

}  // namespace strider::hal::sim
