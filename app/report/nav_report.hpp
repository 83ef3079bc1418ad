#pragma once
// Goal navigation in the report: per goal, reached or why not, with ground-truth
// reachability; the planners' counters; back-pressure; and the occupancy map scored against
// the simulated world (docs/report.md, docs/navigation.md).
#include <cstdint>
#include <vector>

#include "json_writer.hpp"
#include "runtime_parts.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::app {

// The world's truth on the mapper's lattice: 1 where a solid the robot would hit (or a map
// point would come from) covers the cell.
struct TruthGrid {
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> occupied;
  std::vector<std::uint8_t> inside;  // within the world's extent
};
TruthGrid truth_grid(const hal::sim::SimWorld& world, const Runtime::Parts& p, double height);

struct MapScore {
  double completeness = 0.0;  // observable true cells that the map decided
  double accuracy = 0.0;      // decided cells whose label is the truth's
  // Occupied cells against the true surfaces facing the mapped area, matched within one cell:
  // found / (found + missed + spurious).
  double occupied_iou = 0.0;
  std::uint64_t truth_cells = 0, mapped_cells = 0;
};
MapScore score_map(const perception::OccupancyMapper& map, const TruthGrid& truth);

// Whether each goal can be reached from the start on the true map (the footprint's inscribed
// radius around every solid the robot collides with).
std::vector<bool> truth_reachable(const hal::sim::SimWorld& world, const Runtime::Parts& p,
                                  const MissionConfig& config);

void write_navigation(JsonWriter& j, const Runtime::Parts& p, const MissionConfig& config);

}  // namespace strider::app
