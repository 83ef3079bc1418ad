#pragma once
// strider slam (2D SLAM of a CARMEN log) and strider eval slam (the Freiburg benchmark metric).
#include <cstdio>
#include <string>
#include <vector>

#include "strider/core/geometry.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::app {

// The estimator's map as a map_server trinary image (kMapOccupied / kMapFree / kMapUnknown,
// rows from the bottom), 0.05 m cells; `info` its extent. Empty when there is no map yet.
[[nodiscard]] std::vector<std::uint8_t> trinary_map(const perception::Slam2D& slam,
                                                    perception::Slam2D::MapImage& info);

int cmd_slam(int argc, const char* const* argv, std::FILE* out, std::FILE* err);
int cmd_eval_slam(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

struct StampedPose {
  double stamp = 0.0;
  core::Pose2 pose{};
};
struct Relation {
  double t1 = 0.0, t2 = 0.0;
  core::Pose2 relative{};  // the pose at t2 in the robot frame at t1
};
struct ErrorStats {
  std::size_t count = 0;
  double trans_mean = 0.0, trans_std = 0.0, rot_mean_deg = 0.0, rot_std_deg = 0.0;
};
struct SlamEval {
  ErrorStats all, short_ones, long_ones;
  std::size_t unmatched = 0;
};
// "stamp x y theta" lines / the benchmark's "t1 t2 x y z roll pitch yaw" lines; false with the
// file, line and why.
[[nodiscard]] bool read_trajectory(const std::string& file, std::vector<StampedPose>& out,
                                   std::string& error);
[[nodiscard]] bool read_relations(const std::string& file, std::vector<Relation>& out,
                                  std::string& error);
// Relations whose stamps have no trajectory pose within 1 ms are counted as unmatched.
[[nodiscard]] SlamEval evaluate_relations(const std::vector<StampedPose>& trajectory,
                                          const std::vector<Relation>& relations);

}  // namespace strider::app
