#pragma once
// The RGB-D stair classifier's operating point, chosen on a validation set (`strider train
// stairs --validation DIR`): nothing of the test set is used (docs/perception.md).
#include <cstddef>
#include <vector>

#include "stair_dataset.hpp"

namespace strider::app {

// The targets each viewpoint must meet (docs/perception.md, "RGB-D stairs").
inline constexpr double kStairTargetSensitivity = 0.98;
inline constexpr double kStairTargetSpecificity = 0.93;

// One validation frame: its label, viewpoint and the highest decision value of its groups
// (-infinity where no group formed). A frame is called stair when that value exceeds the
// margin.
struct StairFrameScore {
  bool stair = false;
  StairView view = StairView::kHuman;
  double score = 0;
};

struct StairMarginRow {
  double margin = 0;
  StairConfusion view[2];  // by StairView
  double worst = 0;        // the least, over viewpoints, of sensitivity and specificity less
                           // their targets
};

struct StairMarginChoice {
  double margin = 0;
  std::vector<StairMarginRow> rows;  // every candidate, rising
  std::size_t chosen = 0;            // its row
};

// Candidates from `lo` to `hi` in steps of `step`: the margin whose worst viewpoint is
// farthest above (or least below) the targets; where several consecutive candidates tie, the
// middle one, the farthest from where the figure drops.
[[nodiscard]] StairMarginChoice choose_stair_margin(const std::vector<StairFrameScore>& frames,
                                                    double lo = -1.5, double hi = 1.0,
                                                    double step = 0.05);

}  // namespace strider::app
