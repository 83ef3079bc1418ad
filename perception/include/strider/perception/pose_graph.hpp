#pragma once
// The sparse pose graph of 2D SLAM: node poses, relative-pose constraints between them (the
// local trajectory's and loop closures, these under a Huber loss), Gauss-Newton on Eigen's
// sparse LDLT. Capacities are fixed at init; Eigen's factorisation allocates its own working
// memory on the optimisation thread (docs/localization.md), never on the real-time path.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "strider/core/geometry.hpp"

namespace strider::perception {

struct GraphConstraint {
  std::uint32_t from = 0, to = 0;
  core::Pose2 relative{};  // `to` in `from`'s frame
  double sigma_translation = 0.01;
  double sigma_rotation = 0.005;
  bool robust = false;
};

struct GraphStats {
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::size_t outliers = 0;  // robust constraints beyond the Huber scale at the end
};

class PoseGraph2D {
 public:
  PoseGraph2D();
  ~PoseGraph2D();
  PoseGraph2D(const PoseGraph2D&) = delete;
  PoseGraph2D& operator=(const PoseGraph2D&) = delete;

  [[nodiscard]] bool init(std::size_t max_nodes, std::size_t max_constraints);
  // The new node's index, or -1 when full.
  [[nodiscard]] long add_node(const core::Pose2& initial);
  [[nodiscard]] bool add_constraint(const GraphConstraint& c);
  [[nodiscard]] std::size_t node_count() const { return poses_.size(); }
  [[nodiscard]] std::size_t constraint_count() const { return constraints_.size(); }
  [[nodiscard]] const core::Pose2& pose(std::size_t i) const { return poses_[i]; }
  void set_pose(std::size_t i, const core::Pose2& p) { poses_[i] = p; }
  [[nodiscard]] const GraphConstraint& constraint(std::size_t k) const { return constraints_[k]; }
  // Node 0 is held fixed. huber_scale is in standard deviations.
  GraphStats optimize(int max_iterations, double huber_scale);
  void clear();

 private:
  struct Solver;
  double cost(double huber_scale, std::size_t* outliers) const;
  std::vector<core::Pose2> poses_;
  std::vector<GraphConstraint> constraints_;
  std::size_t max_nodes_ = 0, max_constraints_ = 0;
  std::unique_ptr<Solver> solver_;
};

}  // namespace strider::perception
