#pragma once
// Plane fits from moment sums: mean and covariance of a neighbourhood, a closed-form 3x3
// symmetric eigen-decomposition, and the classification of the surface.
#include <cmath>
#include <cstdint>

#include "strider/perception/params.hpp"

namespace strider::perception {

enum class Surface : std::uint8_t {
  kUnknown = 0,  // too few points for a fit
  kNonPlanar,    // blob, corner, clutter: the fit is badly conditioned
  kLinear,       // points along a line (an edge, one scan line): no plane is defined
  kHorizontal,
  kVertical,
  kSloped,
};
const char* surface_name(Surface s);

// Sorted eigenvalues (ascending) of the symmetric matrix {xx, xy, xz, yy, yz, zz} and the unit
// eigenvector of the smallest one.
void symmetric_eigen3(const double a[6], double eval[3], double evec0[3]);

// A fit compressed for storage in a voxel: the unit normal in 1/32767 steps.
struct PlaneFit {
  std::int16_t n[3] = {0, 0, 0};
  Surface surface = Surface::kUnknown;
  std::uint8_t curvature_q = 0;  // lambda0 / trace in 1/255 of 1/3 (the maximum)
  // The unit normal. Rounding each component alone leaves the vector slightly off unit length
  // (a component near 1 rounds to 1 for tilts up to 0.3 degrees), so it is renormalised.
  void normal(double v[3]) const {
    const double x = n[0], y = n[1], z = n[2];
    const double len = std::sqrt(x * x + y * y + z * z);
    const double inv = len > 0 ? 1.0 / len : 0.0;
    v[0] = x * inv;
    v[1] = y * inv;
    v[2] = z * inv;
  }
  [[nodiscard]] double nz() const {
    double v[3];
    normal(v);
    return v[2];
  }
  [[nodiscard]] bool planar() const {
    return surface == Surface::kHorizontal || surface == Surface::kVertical ||
           surface == Surface::kSloped;
  }
};

// Classifies a neighbourhood from its point count, sum and sum of outer products (any frame).
PlaneFit fit_plane(double n, const double s1[3], const double s2[6], const PlaneParams& p);

}  // namespace strider::perception
