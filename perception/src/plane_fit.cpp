#include "strider/perception/plane_fit.hpp"

#include <algorithm>
#include <cmath>

namespace strider::perception {

const char* surface_name(Surface s) {
  switch (s) {
    case Surface::kUnknown:
      return "unknown";
    case Surface::kNonPlanar:
      return "non_planar";
    case Surface::kLinear:
      return "linear";
    case Surface::kHorizontal:
      return "horizontal";
    case Surface::kVertical:
      return "vertical";
    case Surface::kSloped:
      return "sloped";
  }
  return "unknown";
}

namespace {

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
double norm2(const double v[3]) {
  return v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
}

}  // namespace

void symmetric_eigen3(const double a[6], double eval[3], double evec0[3]) {
  const double xx = a[0], xy = a[1], xz = a[2], yy = a[3], yz = a[4], zz = a[5];
  // Eigenvalues in closed form (trigonometric solution of the characteristic cubic), on the
  // matrix shifted by its mean eigenvalue and scaled, which keeps the cubic well conditioned.
  const double q = (xx + yy + zz) / 3.0;
  const double p1 = xy * xy + xz * xz + yz * yz;
  const double dx = xx - q, dy = yy - q, dz = zz - q;
  const double p2 = dx * dx + dy * dy + dz * dz + 2.0 * p1;
  const double p = std::sqrt(p2 / 6.0);
  if (p < 1e-300) {
    eval[0] = eval[1] = eval[2] = q;
    evec0[0] = 0, evec0[1] = 0, evec0[2] = 1;
    return;
  }
  const double bxx = dx / p, byy = dy / p, bzz = dz / p;
  const double bxy = xy / p, bxz = xz / p, byz = yz / p;
  const double det =
      bxx * (byy * bzz - byz * byz) - bxy * (bxy * bzz - byz * bxz) + bxz * (bxy * byz - byy * bxz);
  const double r = std::clamp(det / 2.0, -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  const double e2 = q + 2.0 * p * std::cos(phi);
  const double e0 = q + 2.0 * p * std::cos(phi + 2.0943951023931953);  // + 2 pi / 3
  const double e1 = 3.0 * q - e0 - e2;
  eval[0] = e0;
  eval[1] = e1;
  eval[2] = e2;
  // The eigenvector of e0 is orthogonal to the rows of (A - e0 I): take the best-conditioned
  // cross product of two rows.
  const double r0[3] = {xx - e0, xy, xz};
  const double r1[3] = {xy, yy - e0, yz};
  const double r2[3] = {xz, yz, zz - e0};
  double c01[3], c02[3], c12[3];
  cross(r0, r1, c01);
  cross(r0, r2, c02);
  cross(r1, r2, c12);
  const double n01 = norm2(c01), n02 = norm2(c02), n12 = norm2(c12);
  const double* best = c01;
  double bn = n01;
  if (n02 > bn) best = c02, bn = n02;
  if (n12 > bn) best = c12, bn = n12;
  if (bn <= 0.0) {
    evec0[0] = 0, evec0[1] = 0, evec0[2] = 1;
    return;
  }
  const double inv = 1.0 / std::sqrt(bn);
  evec0[0] = best[0] * inv;
  evec0[1] = best[1] * inv;
  evec0[2] = best[2] * inv;
}

PlaneFit fit_plane(double n, const double s1[3], const double s2[6], const PlaneParams& p) {
  PlaneFit f;
  if (n < static_cast<double>(p.min_points)) return f;
  const double inv = 1.0 / n;
  const double m[3] = {s1[0] * inv, s1[1] * inv, s1[2] * inv};
  const double c[6] = {s2[0] * inv - m[0] * m[0], s2[1] * inv - m[0] * m[1],
                       s2[2] * inv - m[0] * m[2], s2[3] * inv - m[1] * m[1],
                       s2[4] * inv - m[1] * m[2], s2[5] * inv - m[2] * m[2]};
  double ev[3], v[3];
  symmetric_eigen3(c, ev, v);
  const double l0 = std::max(ev[0], 0.0), l1 = std::max(ev[1], 0.0), l2 = std::max(ev[2], 0.0);
  const double trace = l0 + l1 + l2;
  if (trace <= 0.0) {
    f.surface = Surface::kNonPlanar;
    return f;
  }
  const double curvature = l0 / trace;
  f.curvature_q = static_cast<std::uint8_t>(std::lround(std::min(curvature * 3.0, 1.0) * 255.0));
  // Orient normals upwards (or towards +x, +y for vertical ones) so stored fits compare.
  double s = 1.0;
  if (std::fabs(v[2]) > 1e-9) {
    s = v[2] < 0 ? -1.0 : 1.0;
  } else if (std::fabs(v[0]) > 1e-9) {
    s = v[0] < 0 ? -1.0 : 1.0;
  } else if (v[1] < 0) {
    s = -1.0;
  }
  for (int i = 0; i < 3; ++i) f.n[i] = static_cast<std::int16_t>(std::lround(v[i] * s * 32767.0));
  if (l2 <= 0.0 || l1 / l2 < p.min_spread) {
    f.surface = Surface::kLinear;
  } else if (curvature > p.max_curvature) {
    f.surface = Surface::kNonPlanar;
  } else {
    const double nz = std::fabs(v[2]);
    const double deg = 180.0 / 3.14159265358979323846;
    const double tilt = std::acos(std::min(nz, 1.0)) * deg;  // normal from vertical
    if (tilt <= p.horizontal_deg) {
      f.surface = Surface::kHorizontal;
    } else if (tilt >= 90.0 - p.vertical_deg) {
      f.surface = Surface::kVertical;
    } else {
      f.surface = Surface::kSloped;
    }
  }
  return f;
}

}  // namespace strider::perception
