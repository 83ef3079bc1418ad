#include "strider/perception/pose_graph.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

extern "C" {
#include <suitesparse/amd.h>
#include <suitesparse/ldl.h>
}

namespace strider::perception {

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

bool PoseGraph2D::init(core::Arena& arena, std::size_t max_nodes, std::size_t max_constraints,
                       std::size_t max_factor_entries) {
  // LDL and AMD index with int: the scalar sizes must fit.
  constexpr std::size_t kIntMax = 0x7FFFFFFF;
  if (max_nodes < 2 || max_constraints == 0 || max_factor_entries == 0 ||
      max_nodes > kIntMax / 12 || max_constraints > kIntMax / 12 || max_factor_entries > kIntMax) {
    return false;
  }
  max_nodes_ = max_nodes;
  max_constraints_ = max_constraints;
  max_factor_ = max_factor_entries;
  const std::size_t n = max_nodes, c = max_constraints, dim = 3 * max_nodes;
  poses_ = arena.allocate<core::Pose2>(n);
  constraints_ = arena.allocate<GraphConstraint>(c);
  Work& w = w_;
  auto ints = [&](std::size_t k) { return arena.allocate<int>(k); };
  auto reals = [&](std::size_t k) { return arena.allocate<double>(k); };
  w.inc_ptr = ints(n + 1);
  w.inc = ints(c);
  w.mark = ints(n);
  w.pair_lo = ints(c);
  w.pair_hi = ints(c);
  w.pair_of = ints(c);
  w.pair_slot = ints(c);
  w.pe = ints(n);
  w.len = ints(n);
  // AMD's elbow room: 1.2 times the graph plus n is its own interface's choice.
  w.iwlen = 2 * c + (2 * c) / 5 + 2 * n;
  w.iw = ints(w.iwlen);
  w.nv = ints(n);
  w.next = ints(n);
  w.last = ints(n);
  w.head = ints(n);
  w.elen = ints(n);
  w.degree = ints(n);
  w.w = ints(n);
  w.ap = ints(dim + 1);
  w.ai = ints(9 * c + 6 * n);
  w.ax = reals(9 * c + 6 * n);
  w.diag_slot = ints(n);
  w.lp = ints(dim + 1);
  w.parent = ints(dim);
  w.lnz = ints(dim);
  w.flag = ints(dim);
  w.pattern = ints(dim);
  w.d = reals(dim);
  w.y = reals(dim);
  w.rhs = reals(dim);
  w.li = ints(max_factor_entries);
  w.lx = reals(max_factor_entries);
  const void* all[] = {poses_,    constraints_, w.inc_ptr, w.inc,    w.mark, w.pair_lo, w.pair_hi,
                       w.pair_of, w.pair_slot,  w.pe,      w.len,    w.iw,   w.nv,      w.next,
                       w.last,    w.head,       w.elen,    w.degree, w.w,    w.ap,      w.ai,
                       w.ax,      w.diag_slot,  w.lp,      w.parent, w.lnz,  w.flag,    w.pattern,
                       w.d,       w.y,          w.rhs,     w.li,     w.lx};
  for (const void* a : all) {
    if (a == nullptr) return false;
  }
  clear();
  return true;
}

void PoseGraph2D::clear() {
  nodes_ = 0;
  constraints_count_ = 0;
}

long PoseGraph2D::add_node(const core::Pose2& initial) {
  if (nodes_ == max_nodes_) return -1;
  poses_[nodes_] = initial;
  return static_cast<long>(nodes_++);
}

bool PoseGraph2D::add_constraint(const GraphConstraint& c) {
  if (constraints_count_ == max_constraints_ || c.from >= nodes_ || c.to >= nodes_ ||
      c.from == c.to || !(c.sigma_translation > 0.0) || !(c.sigma_rotation > 0.0)) {
    return false;
  }
  constraints_[constraints_count_++] = c;
  return true;
}

double PoseGraph2D::cost(double huber_scale, std::size_t* outliers) const {
  double total = 0.0;
  for (std::size_t k = 0; k < constraints_count_; ++k) {
    const GraphConstraint& c = constraints_[k];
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

int PoseGraph2D::analyse() {
  Work& w = w_;
  const int n = static_cast<int>(nodes_);
  const int m = static_cast<int>(constraints_count_);
  // The constraints grouped by their lower node (a counting sort), then the unique node pairs.
  std::fill(w.inc_ptr, w.inc_ptr + n + 1, 0);
  for (int k = 0; k < m; ++k) {
    ++w.inc_ptr[std::min(constraints_[k].from, constraints_[k].to) + 1];
  }
  for (int i = 0; i < n; ++i) w.inc_ptr[i + 1] += w.inc_ptr[i];
  std::copy(w.inc_ptr, w.inc_ptr + n, w.len);  // len: the fill cursor for now
  for (int k = 0; k < m; ++k) {
    w.inc[w.len[std::min(constraints_[k].from, constraints_[k].to)]++] = k;
  }
  std::fill(w.mark, w.mark + n, -1);
  int pairs = 0;
  for (int lo = 0; lo < n; ++lo) {
    for (int e = w.inc_ptr[lo]; e < w.inc_ptr[lo + 1]; ++e) {
      const GraphConstraint& c = constraints_[w.inc[e]];
      const int hi = static_cast<int>(std::max(c.from, c.to));
      int p = w.mark[hi];
      if (p < 0 || w.pair_lo[p] != lo) {
        p = pairs++;
        w.pair_lo[p] = lo;
        w.pair_hi[p] = hi;
        w.mark[hi] = p;
      }
      w.pair_of[w.inc[e]] = p;
    }
  }
  pairs_ = static_cast<std::size_t>(pairs);
  // The node graph for AMD: both directions, no diagonal.
  std::fill(w.len, w.len + n, 0);
  for (int p = 0; p < pairs; ++p) {
    ++w.len[w.pair_lo[p]];
    ++w.len[w.pair_hi[p]];
  }
  int pfree = 0;
  for (int i = 0; i < n; ++i) {
    w.pe[i] = pfree;
    w.nv[i] = pfree;  // nv: the fill cursor until AMD overwrites it
    pfree += w.len[i];
  }
  for (int p = 0; p < pairs; ++p) {
    w.iw[w.nv[w.pair_lo[p]]++] = w.pair_hi[p];
    w.iw[w.nv[w.pair_hi[p]]++] = w.pair_lo[p];
  }
  amd_2(n, w.pe, w.iw, w.len, static_cast<int>(w.iwlen), pfree, w.nv, w.next, w.last, w.head,
        w.elen, w.degree, w.w, nullptr, nullptr);
  // The upper triangle of P H P' by 3 x 3 blocks: a pair's block lies in the columns of its
  // later node (in the new order), its rows those of the earlier one; each column ends with
  // its part of the diagonal block.
  const int* pos = w.next;
  std::fill(w.diag_slot, w.diag_slot + n, 0);  // the pairs per later position
  for (int p = 0; p < pairs; ++p) {
    const int q = std::max(pos[w.pair_lo[p]], pos[w.pair_hi[p]]);
    w.pair_slot[p] = w.diag_slot[q]++;
  }
  const int dim = 3 * n;
  w.ap[0] = 0;
  for (int q = 0; q < n; ++q) {
    for (int a = 0; a < 3; ++a) w.ap[3 * q + a + 1] = w.ap[3 * q + a] + 3 * w.diag_slot[q] + a + 1;
  }
  for (int p = 0; p < pairs; ++p) {
    const int qa = pos[w.pair_lo[p]], qb = pos[w.pair_hi[p]];
    const int later = std::max(qa, qb), earlier = std::min(qa, qb);
    for (int a = 0; a < 3; ++a) {
      const int at = w.ap[3 * later + a] + 3 * w.pair_slot[p];
      int* col = w.ai + at;
      for (int b = 0; b < 3; ++b) col[b] = 3 * earlier + b;
    }
  }
  for (int q = 0; q < n; ++q) {
    for (int a = 0; a < 3; ++a) {
      const int at = w.ap[3 * q + a] + 3 * w.diag_slot[q];
      int* col = w.ai + at;
      for (int b = 0; b <= a; ++b) col[b] = 3 * q + b;
    }
  }
  ldl_symbolic(dim, w.ap, w.ai, w.lp, w.parent, w.lnz, w.flag, nullptr, nullptr);
  return dim;
}

void PoseGraph2D::assemble(double huber_scale, int dim) {
  Work& w = w_;
  const int* pos = w.next;
  std::fill(w.ax, w.ax + w.ap[dim], 0.0);
  std::fill(w.rhs, w.rhs + dim, 0.0);
  // Adds a symmetric 3 x 3 block to the diagonal of the node at position q.
  auto add_diag = [&](int q, const double(&h)[3][3]) {
    for (int a = 0; a < 3; ++a) {
      const int at = w.ap[3 * q + a] + 3 * w.diag_slot[q];
      double* col = w.ax + at;
      for (int b = 0; b <= a; ++b) col[b] += h[b][a];
    }
  };
  for (std::size_t k = 0; k < constraints_count_; ++k) {
    const GraphConstraint& c = constraints_[k];
    const Residual r = residual(poses_[c.from], poses_[c.to], c);
    double wt = 1.0;
    if (c.robust) {
      wt =
          huber_weight(std::sqrt(r.e[0] * r.e[0] + r.e[1] * r.e[1] + r.e[2] * r.e[2]), huber_scale);
    }
    double hii[3][3], hij[3][3], hjj[3][3];
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        double sii = 0.0, sij = 0.0, sjj = 0.0;
        for (int e = 0; e < 3; ++e) {
          sii += r.ji[e][a] * r.ji[e][b];
          sij += r.ji[e][a] * r.jj[e][b];
          sjj += r.jj[e][a] * r.jj[e][b];
        }
        hii[a][b] = wt * sii;
        hij[a][b] = wt * sij;  // row: from's variable a, column: to's variable b
        hjj[a][b] = wt * sjj;
      }
    }
    const int qi = pos[c.from], qj = pos[c.to];
    add_diag(qi, hii);
    add_diag(qj, hjj);
    const int slot = 3 * w.pair_slot[w.pair_of[k]];
    for (int a = 0; a < 3; ++a) {
      if (qi < qj) {  // to's columns, from's rows
        const int at = w.ap[3 * qj + a] + slot;
        double* col = w.ax + at;
        for (int b = 0; b < 3; ++b) col[b] += hij[b][a];
      } else {  // from's columns, to's rows
        const int at = w.ap[3 * qi + a] + slot;
        double* col = w.ax + at;
        for (int b = 0; b < 3; ++b) col[b] += hij[a][b];
      }
      double gi = 0.0, gj = 0.0;
      for (int e = 0; e < 3; ++e) {
        gi += r.ji[e][a] * r.e[e];
        gj += r.jj[e][a] * r.e[e];
      }
      w.rhs[3 * qi + a] -= wt * gi;
      w.rhs[3 * qj + a] -= wt * gj;
    }
  }
  // The gauge (node 0 held) and a small damping on every variable.
  const int n = dim / 3;
  for (int q = 0; q < n; ++q) {
    for (int a = 0; a < 3; ++a) {
      double& diag = w.ax[w.ap[3 * q + a] + 3 * w.diag_slot[q] + a];
      diag += 1e-9;
      if (w.last[q] == 0) diag += 1e12;
    }
  }
}

GraphStats PoseGraph2D::optimize(int max_iterations, double huber_scale) {
  GraphStats stats;
  const std::size_t n = nodes_;
  if (n < 2 || constraints_count_ == 0) return stats;
  stats.initial_cost = cost(huber_scale, nullptr);
  double current = stats.initial_cost;
  const int dim = analyse();
  stats.factor_nonzeros = static_cast<std::size_t>(w_.lp[dim]);
  factor_peak_ = std::max(factor_peak_, stats.factor_nonzeros);
  if (stats.factor_nonzeros > max_factor_) {
    stats.factor_full = true;
    stats.final_cost = current;
    return stats;
  }
  Work& w = w_;
  for (int it = 0; it < max_iterations; ++it) {
    assemble(huber_scale, dim);
    if (ldl_numeric(dim, w.ap, w.ai, w.ax, w.lp, w.parent, w.lnz, w.li, w.lx, w.d, w.y, w.pattern,
                    w.flag, nullptr, nullptr) != dim) {
      stats.singular = true;
      break;
    }
    ldl_lsolve(dim, w.rhs, w.lp, w.li, w.lx);
    ldl_dsolve(dim, w.rhs, w.d);
    ldl_ltsolve(dim, w.rhs, w.lp, w.li, w.lx);
    bool finite = true;
    for (int k = 0; k < dim; ++k) finite = finite && std::isfinite(w.rhs[k]);
    if (!finite) break;
    double max_step = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const int at = 3 * w.next[i];
      const double* dx = w.rhs + at;
      core::Pose2& p = poses_[i];
      p.x += dx[0];
      p.y += dx[1];
      p.yaw = core::wrap_angle(p.yaw + dx[2]);
      max_step = std::max({max_step, std::fabs(dx[0]), std::fabs(dx[1]), std::fabs(dx[2])});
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
