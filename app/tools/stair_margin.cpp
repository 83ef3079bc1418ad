#include "stair_margin.hpp"

#include <algorithm>
#include <cmath>

namespace strider::app {

StairMarginChoice choose_stair_margin(const std::vector<StairFrameScore>& frames, double lo,
                                      double hi, double step) {
  StairMarginChoice out;
  if (!(step > 0.0) || hi < lo) return out;
  const auto n = static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) {
    StairMarginRow row;
    row.margin = std::round((lo + step * k) * 1e6) / 1e6;  // -0.05, not -0.049999...
    for (const StairFrameScore& f : frames) {
      row.view[static_cast<int>(f.view)].add(f.stair, f.score > row.margin);
    }
    row.worst = 1e9;
    for (const StairConfusion& c : row.view) {
      if (c.tp + c.fn > 0)
        row.worst = std::min(row.worst, c.sensitivity() - kStairTargetSensitivity);
      if (c.tn + c.fp > 0)
        row.worst = std::min(row.worst, c.specificity() - kStairTargetSpecificity);
    }
    out.rows.push_back(row);
  }
  // The best figure, and the longest run of consecutive candidates reaching it (ratios of
  // different counts can tie up to rounding).
  double best = -1e9;
  for (const StairMarginRow& r : out.rows) best = std::max(best, r.worst);
  const auto ties = [&](const StairMarginRow& r) { return r.worst >= best - 1e-9; };
  std::size_t run_first = 0, run_len = 0;
  for (std::size_t k = 0; k < out.rows.size();) {
    if (!ties(out.rows[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < out.rows.size() && ties(out.rows[e])) ++e;
    if (e - k > run_len) {
      run_first = k;
      run_len = e - k;
    }
    k = e;
  }
  out.chosen = run_first + (run_len - 1) / 2;
  out.margin = out.rows.empty() ? 0.0 : out.rows[out.chosen].margin;
  return out;
}

}  // namespace strider::app
