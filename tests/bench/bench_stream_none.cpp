// Built when OctoMap or PCL is missing: the comparison figures print as n/a, never as numbers.
#include "bench_stream_compare.hpp"

namespace strider::bench {

Reference reference_available() {
  return {false, false};
}
double octomap_endpoint_ns(const std::vector<Sweep>&, double) {
  return -1;
}
double octomap_insert_ms(const std::vector<Sweep>&, const std::vector<P3>&, double, double) {
  return -1;
}
double pcl_octree_ns(const std::vector<Sweep>&, double) {
  return -1;
}
double pcl_normals_ms(const Sweep&, int, std::vector<std::array<float, 3>>&) {
  return -1;
}

}  // namespace strider::bench
