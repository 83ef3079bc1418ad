#include "strider/hal/sim/sim_render.hpp"

#include <algorithm>
#include <cmath>

namespace strider::hal::sim {

namespace {

constexpr double kNear = 0.02;  // m, near clipping plane

struct V3 {
  double x, y, z;
};

// Corners of side `side` of a solid and its outward normal, in the world frame.
void face_of(const Solid& s, int side, V3 out[4], core::Vec3& n) {
  const double ex = s.c, ey = s.s;   // local x axis
  const double fx = -s.s, fy = s.c;  // local y axis
  auto at = [&](double lx, double ly, double z) {
    return V3{s.cx + ex * lx + fx * ly, s.cy + ey * lx + fy * ly, z};
  };
  const double hx = s.hx, hy = s.hy, z0 = s.z0, z1 = s.z1;
  switch (side) {
    case 0:
      out[0] = at(-hx, -hy, z0), out[1] = at(-hx, hy, z0), out[2] = at(-hx, hy, z1),
      out[3] = at(-hx, -hy, z1);
      n = {-ex, -ey, 0};
      break;
    case 1:
      out[0] = at(hx, -hy, z0), out[1] = at(hx, hy, z0), out[2] = at(hx, hy, z1),
      out[3] = at(hx, -hy, z1);
      n = {ex, ey, 0};
      break;
    case 2:
      out[0] = at(-hx, -hy, z0), out[1] = at(hx, -hy, z0), out[2] = at(hx, -hy, z1),
      out[3] = at(-hx, -hy, z1);
      n = {-fx, -fy, 0};
      break;
    case 3:
      out[0] = at(-hx, hy, z0), out[1] = at(hx, hy, z0), out[2] = at(hx, hy, z1),
      out[3] = at(-hx, hy, z1);
      n = {fx, fy, 0};
      break;
    case 4:
      out[0] = at(-hx, -hy, z1), out[1] = at(hx, -hy, z1), out[2] = at(hx, hy, z1),
      out[3] = at(-hx, hy, z1);
      n = {0, 0, 1};
      break;
    default:
      out[0] = at(-hx, -hy, z0), out[1] = at(hx, -hy, z0), out[2] = at(hx, hy, z0),
      out[3] = at(-hx, hy, z0);
      n = {0, 0, -1};
      break;
  }
}

}  // namespace

bool DepthRenderer::init(core::Arena& arena, const CameraIntrinsics& k, const SimWorld& world) {
  k_ = k;
  world_ = &world;
  floor_face_ = static_cast<std::uint32_t>(world.solid_count() * 6);
  const std::size_t px = static_cast<std::size_t>(k.width) * k.height;
  return inv_.init(arena, px) && inv_.resize(px) && face_.init(arena, px) && face_.resize(px);
}

core::Vec3 DepthRenderer::face_normal(std::uint32_t face) const {
  if (face == floor_face_) return {0, 0, 1};
  if (face == floor_face_ + 1) return {0, 0, -1};
  if (face >= no_face()) return {0, 0, 0};
  V3 c[4];
  core::Vec3 n;
  face_of(world_->solid(face / 6), static_cast<int>(face % 6), c, n);
  return n;
}

DepthRenderer::Plane DepthRenderer::plane_in_image(const core::Vec3& n, double d) const {
  // Optical ray through pixel coordinate (u, v): ((u - cx) / fx, (v - cy) / fy, 1); on the
  // plane n . X = d the inverse depth is (n . ray) / d, affine in (u, v).
  const double fx = k_.fx, fy = k_.fy, cx = k_.cx, cy = k_.cy;
  return {n.x / (fx * d), n.y / (fy * d), (n.z - n.x * cx / fx - n.y * cy / fy) / d};
}

void DepthRenderer::fill_polygon(const double* px, const double* py, int n, const Plane& p,
                                 std::uint32_t id) {
  double ymin = py[0], ymax = py[0], xmin = px[0], xmax = px[0];
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, py[i]);
    ymax = std::max(ymax, py[i]);
    xmin = std::min(xmin, px[i]);
    xmax = std::max(xmax, px[i]);
  }
  const int w = static_cast<int>(k_.width), h = static_cast<int>(k_.height);
  if (xmax < 0.0 || ymax < 0.0 || xmin > w || ymin > h) return;
  const int r0 = std::max(0, static_cast<int>(std::ceil(ymin - 0.5)));
  const int r1 = std::min(h - 1, static_cast<int>(std::floor(ymax - 0.5)));
  float* inv = inv_.data();
  std::uint32_t* face = face_.data();
  for (int r = r0; r <= r1; ++r) {
    const double yc = r + 0.5;
    double xl = 1e300, xr = -1e300;
    for (int i = 0; i < n; ++i) {
      const int j = i + 1 == n ? 0 : i + 1;
      const double ya = py[i], yb = py[j];
      if ((yc < ya) == (yc < yb)) continue;  // the edge does not cross this row
      const double x = px[i] + (yc - ya) * (px[j] - px[i]) / (yb - ya);
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
    if (xr < xl) continue;
    const int c0 = std::max(0, static_cast<int>(std::ceil(xl - 0.5)));
    const int c1 = std::min(w - 1, static_cast<int>(std::floor(xr - 0.5)));
    if (c1 < c0) continue;
    float* __restrict row_inv = inv + static_cast<std::ptrdiff_t>(r) * w;
    std::uint32_t* __restrict row_face = face + static_cast<std::ptrdiff_t>(r) * w;
    const auto a = static_cast<float>(p.a);
    const auto base = static_cast<float>(p.b * yc + p.c + 0.5 * p.a);
    // Unconditional stores of the kept or the new value, so the loop vectorises.
    for (int c = c0; c <= c1; ++c) {
      const float iv = a * static_cast<float>(c) + base;
      const float old = row_inv[c];
      const bool nearer = iv > old;
      row_inv[c] = nearer ? iv : old;
      row_face[c] = nearer ? id : row_face[c];
    }
  }
}

void DepthRenderer::render(const core::Pose3& wc) {
  // Optical axes in the world: x right = -y_cam, y down = -z_cam, z forward = x_cam.
  const core::Vec3 ox{-wc.r[1], -wc.r[4], -wc.r[7]};
  const core::Vec3 oy{-wc.r[2], -wc.r[5], -wc.r[8]};
  const core::Vec3 oz{wc.r[0], wc.r[3], wc.r[6]};
  const core::Vec3 t = wc.t;
  auto to_optical = [&](const core::Vec3& v) {
    return core::Vec3{ox.dot(v), oy.dot(v), oz.dot(v)};
  };
  const int w = static_cast<int>(k_.width), h = static_cast<int>(k_.height);

  // Floor (n = +z through the origin) and ceiling: closed form per pixel, nearest positive.
  const bool has_floor = t.z > 0.0;
  const Plane fl = has_floor ? plane_in_image(to_optical({0, 0, 1}), -t.z) : Plane{0, 0, 0};
  const double ceil = world_->ceiling();
  const Plane cl = ceil > t.z ? plane_in_image(to_optical({0, 0, -1}), t.z - ceil) : Plane{0, 0, 0};
  const std::uint32_t floor_id = floor_face_, ceiling_id = floor_face_ + 1, none = no_face();
  for (int r = 0; r < h; ++r) {
    const double yc = r + 0.5;
    // A missing plane has zero coefficients: it never wins.
    const auto fa = static_cast<float>(fl.a),
               fb = static_cast<float>(fl.b * yc + fl.c + 0.5 * fl.a);
    const auto ca = static_cast<float>(cl.a),
               cb = static_cast<float>(cl.b * yc + cl.c + 0.5 * cl.a);
    float* __restrict row = inv_.data() + static_cast<std::ptrdiff_t>(r) * w;
    std::uint32_t* __restrict ids = face_.data() + static_cast<std::ptrdiff_t>(r) * w;
    for (int c = 0; c < w; ++c) {
      const float u = static_cast<float>(c);
      const float f = fa * u + fb;
      const float g = ca * u + cb;
      const float m = f > g ? f : g;
      row[c] = m > 0.0F ? m : 0.0F;
      ids[c] = m <= 0.0F ? none : (f >= g ? floor_id : ceiling_id);
    }
  }

  const double fx = k_.fx, fy = k_.fy, cx = k_.cx, cy = k_.cy;
  for (std::size_t si = 0; si < world_->solid_count(); ++si) {
    const Solid& s = world_->solid(si);
    for (int side = 0; side < 6; ++side) {
      if (side == 5 && s.z0 <= 1e-9) continue;  // standing on the floor: never seen
      V3 c[4];
      core::Vec3 n;
      face_of(s, side, c, n);
      const core::Vec3 p0{c[0].x, c[0].y, c[0].z};
      if (n.dot(t - p0) <= 0.0) continue;  // back face
      // To the optical frame, then clip against the near plane (Sutherland-Hodgman).
      core::Vec3 q[4];
      for (int i = 0; i < 4; ++i) q[i] = to_optical(core::Vec3{c[i].x, c[i].y, c[i].z} - t);
      core::Vec3 poly[8];
      int m = 0;
      for (int i = 0; i < 4; ++i) {
        const core::Vec3& a = q[i];
        const core::Vec3& b = q[(i + 1) % 4];
        const bool ain = a.z >= kNear, bin = b.z >= kNear;
        if (ain) poly[m++] = a;
        if (ain != bin) poly[m++] = a + (b - a) * ((kNear - a.z) / (b.z - a.z));
      }
      if (m < 3) continue;
      double px[8], py[8];
      for (int i = 0; i < m; ++i) {
        px[i] = fx * poly[i].x / poly[i].z + cx;
        py[i] = fy * poly[i].y / poly[i].z + cy;
      }
      const core::Vec3 n_o = to_optical(n);
      const double d_o = n_o.dot(q[0]);  // negative for a face turned to the camera
      fill_polygon(px, py, m, plane_in_image(n_o, d_o),
                   static_cast<std::uint32_t>(si * 6) + static_cast<std::uint32_t>(side));
    }
  }
}

}  // namespace strider::hal::sim
