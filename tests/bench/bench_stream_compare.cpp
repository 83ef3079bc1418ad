#include "bench_stream_compare.hpp"

#include <algorithm>
#include <chrono>

#include <octomap/OcTree.h>
#include <pcl/features/normal_3d.h>
#include <pcl/octree/octree_pointcloud_pointvector.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

namespace strider::bench {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
pcl::PointCloud<pcl::PointXYZ>::Ptr to_cloud(const Sweep& s) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(s.size());
  for (const P3& p : s) c->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  return c;
}
}  // namespace

Reference reference_available() {
  return {true, true};
}

double octomap_endpoint_ns(const std::vector<Sweep>& sweeps, double resolution) {
  octomap::OcTree tree(resolution);
  for (const P3& p : sweeps[0]) tree.updateNode(octomap::point3d(p.x, p.y, p.z), true);
  std::vector<double> per_point;
  for (std::size_t i = 1; i < sweeps.size(); ++i) {
    const auto t0 = Clock::now();
    for (const P3& p : sweeps[i]) tree.updateNode(octomap::point3d(p.x, p.y, p.z), true);
    per_point.push_back(ms_since(t0) * 1e6 / static_cast<double>(sweeps[i].size()));
  }
  return median(per_point);
}

double octomap_insert_ms(const std::vector<Sweep>& sweeps, const std::vector<P3>& origins,
                         double resolution, double max_range) {
  octomap::OcTree tree(resolution);
  std::vector<double> ms;
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    octomap::Pointcloud cloud;
    cloud.reserve(sweeps[i].size());
    for (const P3& p : sweeps[i]) cloud.push_back(p.x, p.y, p.z);
    const octomap::point3d o(origins[i].x, origins[i].y, origins[i].z);
    const auto t0 = Clock::now();
    tree.insertPointCloud(cloud, o, max_range);
    if (i > 0) ms.push_back(ms_since(t0));  // the first one builds the tree from nothing
  }
  return median(ms);
}

double pcl_octree_ns(const std::vector<Sweep>& sweeps, double resolution) {
  std::vector<double> per_point;
  for (const Sweep& s : sweeps) {
    auto cloud = to_cloud(s);
    pcl::octree::OctreePointCloudPointVector<pcl::PointXYZ> oct(resolution);
    oct.setInputCloud(cloud);
    const auto t0 = Clock::now();
    oct.addPointsFromInputCloud();
    per_point.push_back(ms_since(t0) * 1e6 / static_cast<double>(s.size()));
  }
  return median(per_point);
}

double pcl_normals_ms(const Sweep& points, int k, std::vector<std::array<float, 3>>& normals) {
  auto cloud = to_cloud(points);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal> out;
  const auto t0 = Clock::now();
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  ne.compute(out);
  const double ms = ms_since(t0);
  normals.resize(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    normals[i] = {out[i].normal_x, out[i].normal_y, out[i].normal_z};
  }
  return ms;
}

}  // namespace strider::bench
