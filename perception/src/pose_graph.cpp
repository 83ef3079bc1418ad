#include "strider/perception/pose_graph.hpp"

#include "strider/core/alloc_counter.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>

namespace strider::perception {

struct PoseGraph2D::Solver {
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::SparseMatrix<double> h;
  Eigen::VectorXd b, dx;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
};

namespace {

struct Residual {
  double e[3];
  double ji[3][3];  // d e / d (x_i, y_i, yaw_i)
  double jj[3][3];
};

Residual residual(const core::Pose2& a, const core::Pose2& b, const GraphConstraint& c) {
  Residual r{};
  const double ca = std::cos(a.yaw), sa = std::sin(a.yaw);
  const double cz = std::cos(c.relative.yaw), sz = std::sin(c.relative.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  // Ri^T d - tz, then rotated by Rz^T.
  const double lx = ca * dx + sa * dy - c.relative.x;
  const double ly = -sa * dx + ca * dy - c.relative.y;
  r.e[0] = (cz * lx + sz * ly) / c.sigma_translation;
  r.e[1] = (-sz * lx + cz * ly) / c.sigma_translation;
  r.e[2] = core::wrap_angle(b.yaw - a.yaw - c.relative.yaw) / c.sigma_rotation;
  // d(lx, ly)/d(ti) = -Ri^T, d/d(tj) = Ri^T, d/d(yaw_i) = dRi^T/dyaw * d.
  const double dl[2][3] = {{-ca, -sa, -sa * dx + ca * dy}, {sa, -ca, -ca * dx - sa * dy}};
  const double dlj[2][2] = {{ca, sa}, {-sa, ca}};
  for (int k = 0; k < 3; ++k) {
    r.ji[0][k] = (cz * dl[0][k] + sz * dl[1][k]) / c.sigma_translation;
    r.ji[1][k] = (-sz * dl[0][k] + cz * dl[1][k]) / c.sigma_translation;
  }
  for (int k = 0; k < 2; ++k) {
    r.jj[0][k] = (cz * dlj[0][k] + sz * dlj[1][k]) / c.sigma_translation;
    r.jj[1][k] = (-sz * dlj[0][k] + cz * dlj[1][k]) / c.sigma_translation;
  }
  r.jj[0][2] = r.jj[1][2] = 0.0;
  r.ji[2][0] = r.ji[2][1] = 0.0;
  r.ji[2][2] = -1.0 / c.sigma_rotation;
  r.jj[2][0] = r.jj[2][1] = 0.0;
  r.jj[2][2] = 1.0 / c.sigma_rotation;
  return r;
}

double huber_weight(double norm, double k) {
  return norm <= k ? 1.0 : k / norm;
}
double huber_cost(double norm, double k) {
  return norm <= k ? norm * norm : 2.0 * k * norm - k * k;
}

}  // namespace

PoseGraph2D::PoseGraph2D() : solver_(std::make_unique<Solver>()) {}
PoseGraph2D::~PoseGraph2D() = default;

bool PoseGraph2D::init(std::size_t max_nodes, std::size_t max_constraints) {
  max_nodes_ = max_nodes;
  max_constraints_ = max_constraints;
  poses_.reserve(max_nodes);
  constraints_.reserve(max_constraints);
  solver_->triplets.reserve(max_constraints * 36 + max_nodes * 3);
  return max_nodes > 0;
}

void PoseGraph2D::clear() {
  poses_.clear();
  constraints_.clear();
}

long PoseGraph2D::add_node(const core::Pose2& initial) {
  if (poses_.size() == max_nodes_) return -1;
  poses_.push_back(initial);
  return static_cast<long>(poses_.size() - 1);
}

bool PoseGraph2D::add_constraint(const GraphConstraint& c) {
  if (constraints_.size() == max_constraints_ || c.from >= poses_.size() || c.to >= poses_.size() ||
      c.from == c.to || !(c.sigma_translation > 0.0) || !(c.sigma_rotation > 0.0)) {
    return false;
  }
  constraints_.push_back(c);
  return true;
}

double PoseGraph2D::cost(double huber_scale, std::size_t* outliers) const {
  double total = 0.0;
  for (const GraphConstraint& c : constraints_) {
    const Residual r = residual(poses_[c.from], poses_[c.to], c);
    const double n = std::sqrt(r.e[0] * r.e[0] + r.e[1] * r.e[1] + r.e[2] * r.e[2]);
    if (c.robust) {
      total += huber_cost(n, huber_scale);
      if (outliers != nullptr && n > huber_scale) ++*outliers;
    } else {
      total += n * n;
    }
  }
  return total;
}

GraphStats PoseGraph2D::optimize(int max_iterations, double huber_scale) {
  // Eigen's triplet assembly and sparse LDLT allocate: the declared exception to the
  // steady-state zero-allocation rule, counted apart (strider/core/alloc_counter.hpp).
  const core::AllocationExemption exempt;
  GraphStats stats;
  const std::size_t n = poses_.size();
  if (n < 2 || constraints_.empty()) return stats;
  Solver& s = *solver_;
  const auto dim = static_cast<Eigen::Index>(3 * n);
  stats.initial_cost = cost(huber_scale, nullptr);
  double current = stats.initial_cost;
  bool analysed = false;
  for (int it = 0; it < max_iterations; ++it) {
    s.triplets.clear();
    s.b.setZero(dim);
    for (const GraphConstraint& c : constraints_) {
      const Residual r = residual(poses_[c.from], poses_[c.to], c);
      double w = 1.0;
      if (c.robust) {
        w = huber_weight(std::sqrt(r.e[0] * r.e[0] + r.e[1] * r.e[1] + r.e[2] * r.e[2]),
                         huber_scale);
      }
      const Eigen::Index bi = 3 * static_cast<Eigen::Index>(c.from);
      const Eigen::Index bj = 3 * static_cast<Eigen::Index>(c.to);
      for (int a = 0; a < 3; ++a) {
        for (int k = 0; k < 3; ++k) {
          double hii = 0.0, hij = 0.0, hjj = 0.0;
          for (int e = 0; e < 3; ++e) {
            hii += r.ji[e][a] * r.ji[e][k];
            hij += r.ji[e][a] * r.jj[e][k];
            hjj += r.jj[e][a] * r.jj[e][k];
          }
          s.triplets.emplace_back(bi + a, bi + k, w * hii);
          s.triplets.emplace_back(bi + a, bj + k, w * hij);
          s.triplets.emplace_back(bj + k, bi + a, w * hij);
          s.triplets.emplace_back(bj + a, bj + k, w * hjj);
        }
        double gi = 0.0, gj = 0.0;
        for (int e = 0; e < 3; ++e) {
          gi += r.ji[e][a] * r.e[e];
          gj += r.jj[e][a] * r.e[e];
        }
        s.b[bi + a] -= w * gi;
        s.b[bj + a] -= w * gj;
      }
    }
    for (int a = 0; a < 3; ++a) s.triplets.emplace_back(a, a, 1e12);  // the gauge: node 0
    for (Eigen::Index k = 0; k < dim; ++k) s.triplets.emplace_back(k, k, 1e-9);
    s.h.resize(dim, dim);
    s.h.setFromTriplets(s.triplets.begin(), s.triplets.end());
    if (!analysed) {
      s.ldlt.analyzePattern(s.h);
      analysed = true;
    }
    s.ldlt.factorize(s.h);
    if (s.ldlt.info() != Eigen::Success) break;
    s.dx = s.ldlt.solve(s.b);
    if (!s.dx.allFinite()) break;
    std::vector<core::Pose2>& p = poses_;
    double max_step = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<Eigen::Index>(3 * i);
      p[i].x += s.dx[k];
      p[i].y += s.dx[k + 1];
      p[i].yaw = core::wrap_angle(p[i].yaw + s.dx[k + 2]);
      max_step =
          std::max({max_step, std::fabs(s.dx[k]), std::fabs(s.dx[k + 1]), std::fabs(s.dx[k + 2])});
    }
    stats.iterations = it + 1;
    const double next = cost(huber_scale, nullptr);
    if (max_step < 1e-6 || std::fabs(current - next) < 1e-9 * (1.0 + current)) {
      current = next;
      break;
    }
    current = next;
  }
  stats.final_cost = cost(huber_scale, &stats.outliers);
  return stats;
}

}  // namespace strider::perception
