#pragma once
// OctoMap and PCL on the same points as the streaming benchmark. Built only when the libraries
// are installed (scripts/setup --bench); the product never links them.
#include <array>
#include <vector>

namespace strider::bench {

struct P3 {
  float x, y, z;
};
using Sweep = std::vector<P3>;

struct Reference {
  bool octomap = false;
  bool pcl = false;
};
Reference reference_available();

// Median over repetitions of the per-point cost of OctoMap updateNode(endpoint, occupied) on a
// tree that already holds the other sweeps (steady state).
double octomap_endpoint_ns(const std::vector<Sweep>& sweeps, double resolution);
// Median milliseconds of one insertPointCloud (ray casting from the origin) per sweep.
double octomap_insert_ms(const std::vector<Sweep>& sweeps, const std::vector<P3>& origins,
                         double resolution, double max_range);
// Median per-point cost of PCL octree point insertion (OctreePointCloudPointVector).
double pcl_octree_ns(const std::vector<Sweep>& sweeps, double resolution);
// PCL NormalEstimation with k neighbours (kd-tree build included): milliseconds, and the
// normals per point (unit, sign arbitrary).
double pcl_normals_ms(const Sweep& points, int k, std::vector<std::array<float, 3>>& normals);

}  // namespace strider::bench
