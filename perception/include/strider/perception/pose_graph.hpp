#pragma once
// The sparse pose graph of 2D SLAM: node poses, relative-pose constraints between them (the
// local trajectory's and loop closures, these under a Huber loss), Gauss-Newton on a sparse
// LDL' factorisation. Every array, the solver's included, comes from the caller's arena at
// init: the optimisation thread never allocates. The fill-reducing order is SuiteSparse's AMD
// (amd_2, the entry point that works in caller-provided workspace) on the node graph, and the
// factorisation SuiteSparse's LDL, which takes all of its memory from the caller too.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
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
  std::size_t outliers = 0;         // robust constraints beyond the Huber scale at the end
  std::size_t factor_nonzeros = 0;  // entries of L below the diagonal
  bool factor_full = false;         // the factor needed more than its capacity: nothing was changed
  bool singular = false;            // a zero pivot (cannot happen with the gauge and the damping)
};

class PoseGraph2D {
 public:
  PoseGraph2D() = default;
  PoseGraph2D(const PoseGraph2D&) = delete;
  PoseGraph2D& operator=(const PoseGraph2D&) = delete;

  // max_factor_entries: the factor's capacity (entries of L below the diagonal); a graph whose
  // factor needs more is not optimised and says so (GraphStats::factor_full).
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_nodes, std::size_t max_constraints,
                          std::size_t max_factor_entries);
  // The new node's index, or -1 when full.
  [[nodiscard]] long add_node(const core::Pose2& initial);
  [[nodiscard]] bool add_constraint(const GraphConstraint& c);
  [[nodiscard]] std::size_t node_count() const { return nodes_; }
  [[nodiscard]] std::size_t constraint_count() const { return constraints_count_; }
  [[nodiscard]] const core::Pose2& pose(std::size_t i) const { return poses_[i]; }
  void set_pose(std::size_t i, const core::Pose2& p) { poses_[i] = p; }
  [[nodiscard]] const GraphConstraint& constraint(std::size_t k) const { return constraints_[k]; }
  // Node 0 is held fixed. huber_scale is in standard deviations.
  GraphStats optimize(int max_iterations, double huber_scale);
  void clear();
  [[nodiscard]] std::size_t factor_capacity() const { return max_factor_; }
  [[nodiscard]] std::size_t factor_peak() const { return factor_peak_; }

 private:
  // The workspace, sized at init for max_nodes and max_constraints.
  struct Work {
    int* inc_ptr = nullptr;  // constraints by lower node: counting-sort offsets (n + 1)
    int* inc = nullptr;      // constraint ids (max_c)
    int* mark = nullptr;     // per node: the pair its current lower node made with it (n)
    int* pair_lo = nullptr;  // the unique node pairs, lower node first (max_c)
    int* pair_hi = nullptr;
    int* pair_of = nullptr;    // per constraint, its pair (max_c)
    int* pair_slot = nullptr;  // per pair, its first entry in the permuted matrix (max_c)
    // AMD's inputs and workspaces (n each; iw: iwlen).
    int* pe = nullptr;
    int* len = nullptr;
    int* iw = nullptr;
    int* nv = nullptr;
    int* next = nullptr;  // the inverse permutation on output: node -> position
    int* last = nullptr;  // the permutation: position -> node
    int* head = nullptr;
    int* elen = nullptr;
    int* degree = nullptr;
    int* w = nullptr;
    std::size_t iwlen = 0;
    // The upper triangle of P H P' in compressed columns (N = 3 n scalar rows).
    int* ap = nullptr;
    int* ai = nullptr;
    double* ax = nullptr;
    int* diag_slot = nullptr;  // per position, the first diagonal entry of its columns (n)
    // LDL's arrays (N each, N + 1 for lp) and the factor (max_factor).
    int* lp = nullptr;
    int* parent = nullptr;
    int* lnz = nullptr;
    int* flag = nullptr;
    int* pattern = nullptr;
    double* d = nullptr;
    double* y = nullptr;
    double* rhs = nullptr;
    int* li = nullptr;
    double* lx = nullptr;
  };

  double cost(double huber_scale, std::size_t* outliers) const;
  // Builds the pattern of P H P' for the current graph; the scalar size.
  int analyse();
  void assemble(double huber_scale, int dim);

  core::Pose2* poses_ = nullptr;
  GraphConstraint* constraints_ = nullptr;
  std::size_t nodes_ = 0, constraints_count_ = 0;
  std::size_t max_nodes_ = 0, max_constraints_ = 0, max_factor_ = 0, factor_peak_ = 0;
  std::size_t pairs_ = 0;
  Work w_;
};

}  // namespace strider::perception
