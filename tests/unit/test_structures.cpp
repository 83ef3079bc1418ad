// Door and stair detection on synthetic histograms (the detector's input, set by hand), the
// wall direction, the filter bank, non-maximum suppression, the world-frame list and the point
// labels.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/perception/stream_map.hpp"
#include "strider/perception/structures.hpp"

namespace strider::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kVoxel = 0.1;
constexpr int kN = 80;  // the default 8 x 8 m grid of 0.1 m columns

double axis_err_deg(double a, double b, double period) {
  double d = std::fmod(std::fabs(a - b), period);
  return std::min(d, period - d) * 180.0 / kPi;
}

// A detector over an 8 x 8 m grid whose column (0, 0) starts at the world origin, and a brush
// for the columns (world coordinates).
struct Scene {
  core::Arena arena{"test"};
  StructureParams params;
  StructureDetector det;
  explicit Scene(StructureParams p = {}) : params(p) {
    EXPECT_TRUE(det.init(arena, params, kN, kN, 15, kVoxel, -0.05));
    det.clear_histograms();
    det.set_origin(0, 0);
  }
  ColumnStats* at(double x, double y) {
    const int ix = static_cast<int>(std::floor(x / kVoxel));
    const int iy = static_cast<int>(std::floor(y / kVoxel));
    if (ix < 0 || iy < 0 || ix >= kN || iy >= kN) return nullptr;
    return &det.column(ix, iy);
  }
  void floor(double x0, double y0, double x1, double y1) {
    for (double y = y0 + 0.05; y < y1; y += kVoxel) {
      for (double x = x0 + 0.05; x < x1; x += kVoxel) {
        if (ColumnStats* c = at(x, y)) {
          c->floor = 1;
        }
      }
    }
  }
  // A wall face from a to b; `layers` of vertical voxels, the highest at `top` layers.
  void wall(double ax, double ay, double bx, double by, int layers = 14, int top = 15) {
    const double len = std::hypot(bx - ax, by - ay);
    for (double s = 0; s <= len; s += 0.02) {
      if (ColumnStats* c = at(ax + (bx - ax) * s / len, ay + (by - ay) * s / len)) {
        c->vertical = static_cast<std::uint8_t>(layers);
        c->vertical_top = static_cast<std::uint8_t>(top);
      }
    }
  }
  void tread(double x0, double y0, double x1, double y1, double z) {
    for (double y = y0 + 0.05; y < y1; y += kVoxel) {
      for (double x = x0 + 0.05; x < x1; x += kVoxel) {
        if (ColumnStats* c = at(x, y)) {
          c->tread_mm = static_cast<std::int16_t>(std::lround(z * 1000));
          c->floor = 0;
        }
      }
    }
  }
  // A flight rising along +y from y0: `steps` treads of `run`, `rise` apart; risers seen as
  // one vertical voxel where every tread starts.
  void flight(double x0, double x1, double y0, int steps, double rise, double run) {
    for (int k = 0; k < steps; ++k) {
      tread(x0, y0 + k * run, x1, y0 + (k + 1) * run, (k + 1) * rise);
      wall(x0, y0 + k * run + 0.01, x1, y0 + k * run + 0.01, 1, k + 2);
    }
  }
};

TEST(Structures, CleanDoorIsFoundWithItsWidthAndPlace) {
  Scene s;
  s.floor(0, 0, 8, 8);
  s.wall(0.5, 4.0, 3.55, 4.0);
  s.wall(4.45, 4.0, 7.5, 4.0);
  s.det.detect();
  ASSERT_EQ(s.det.door_count(), 1U);
  const DoorCandidate& d = s.det.doors()[0];
  EXPECT_NEAR(d.x, 4.0, 0.1);
  EXPECT_NEAR(d.y, 4.0, 0.1);
  EXPECT_NEAR(d.width, 0.9, 0.06);
  EXPECT_LT(axis_err_deg(d.yaw, 0.0, kPi), 1.0);
  EXPECT_GT(d.score, 0.9);
  EXPECT_EQ(s.det.stair_count(), 0U);
}

TEST(Structures, RecessAndUnseenFarSideAreNotDoors) {
  // A niche 0.2 m deep: its back wall stands in the gap's clearance and no floor lies beyond.
  Scene recess;
  recess.floor(0, 0, 8, 4.0);
  recess.floor(3.55, 4.0, 4.45, 4.2);
  recess.wall(0.5, 4.0, 3.55, 4.0);
  recess.wall(4.45, 4.0, 7.5, 4.0);
  recess.wall(3.55, 4.2, 4.45, 4.2);
  recess.det.detect();
  EXPECT_EQ(recess.det.door_count(), 0U);
  // An opening with nothing seen through it (a closed door leaf out of view, a dark room).
  Scene unseen;
  unseen.floor(0, 0, 8, 3.9);
  unseen.wall(0.5, 4.0, 3.55, 4.0);
  unseen.wall(4.45, 4.0, 7.5, 4.0);
  unseen.det.detect();
  EXPECT_EQ(unseen.det.door_count(), 0U);
  // Low furniture either side of a gap is not a wall with a door in it.
  Scene boxes;
  boxes.floor(0, 0, 8, 8);
  boxes.wall(2.0, 4.0, 3.55, 4.0, 8, 9);
  boxes.wall(4.45, 4.0, 6.0, 4.0, 8, 9);
  boxes.det.detect();
  EXPECT_EQ(boxes.det.door_count(), 0U);
  // Nor is an opening wider than the widest door (a corridor junction).
  Scene junction;
  junction.floor(0, 0, 8, 8);
  junction.wall(0.5, 4.0, 3.0, 4.0);
  junction.wall(5.0, 4.0, 7.5, 4.0);
  junction.det.detect();
  EXPECT_EQ(junction.det.door_count(), 0U);
}

TEST(Structures, RadonFindsTheWallDirection) {
  for (const double deg : {0.0, 7.0, 22.5, 30.0, 44.0, 61.0, 83.0, 95.0, 150.0}) {
    Scene s;
    const double t = deg * kPi / 180.0, c = std::cos(t), sn = std::sin(t);
    // A corridor: two parallel walls 3 m apart through the grid's middle, and a cross wall.
    for (const double off : {-1.5, 1.5}) {
      s.wall(4 - 3.5 * c - off * sn, 4 - 3.5 * sn + off * c, 4 + 3.5 * c - off * sn,
             4 + 3.5 * sn + off * c);
    }
    s.wall(4 + 2 * c + 1.5 * sn, 4 + 2 * sn - 1.5 * c, 4 + 2 * c + 3.5 * sn, 4 + 2 * sn - 3.5 * c);
    const double found = s.det.radon_direction();
    EXPECT_LT(axis_err_deg(found, t, 0.5 * kPi), 1.0) << deg;
    EXPECT_GE(found, 0.0);
    EXPECT_LT(found, 0.5 * kPi);
  }
}

TEST(Structures, DoorInAWallAt30DegreesIsFoundAlongTheWall) {
  Scene s;
  s.floor(0, 0, 8, 8);
  const double t = 30.0 * kPi / 180.0, c = std::cos(t), sn = std::sin(t);
  // Wall through (4, 4) along 30 degrees, a 1.0 m opening centred there.
  s.wall(4 - 3.5 * c, 4 - 3.5 * sn, 4 - 0.5 * c, 4 - 0.5 * sn);
  s.wall(4 + 0.5 * c, 4 + 0.5 * sn, 4 + 3.5 * c, 4 + 3.5 * sn);
  s.det.detect();
  EXPECT_LT(axis_err_deg(s.det.wall_angle(), t, 0.5 * kPi), 1.0);
  ASSERT_EQ(s.det.door_count(), 1U);
  const DoorCandidate& d = s.det.doors()[0];
  EXPECT_LT(std::hypot(d.x - 4.0, d.y - 4.0), 0.15);
  EXPECT_LT(axis_err_deg(d.yaw, t, kPi), 2.0);
  EXPECT_NEAR(d.width, 1.0, 0.15);
}

TEST(Structures, FilterBankFollowsTheConfiguration) {
  Scene def;
  ASSERT_EQ(def.det.door_width_count(), 6);  // 0.7 .. 1.2 m in voxel steps
  for (int i = 0; i < 6; ++i) EXPECT_EQ(def.det.door_widths()[i], 7 + i);
  StructureParams narrow;
  narrow.door_min_width = 0.8;
  narrow.door_max_width = 1.0;
  Scene n(narrow);
  ASSERT_EQ(n.det.door_width_count(), 3);
  EXPECT_EQ(n.det.door_widths()[0], 8);
  EXPECT_EQ(n.det.door_widths()[2], 10);
  // A 0.9 m door is outside a 1.0 - 1.2 m bank.
  StructureParams wide;
  wide.door_min_width = 1.0;
  wide.door_max_width = 1.2;
  Scene w(wide);
  w.floor(0, 0, 8, 8);
  w.wall(0.5, 4.0, 3.55, 4.0);
  w.wall(4.45, 4.0, 7.5, 4.0);
  w.det.detect();
  EXPECT_EQ(w.det.door_count(), 0U);
}

TEST(Structures, NonMaximumSuppressionKeepsOneDetectionPerDoor) {
  Scene s;
  s.floor(0, 0, 8, 8);
  // Two doors 1.9 m apart on one wall, a third on a cross wall.
  s.wall(0.3, 4.0, 1.55, 4.0);
  s.wall(2.45, 4.0, 3.45, 4.0);
  s.wall(4.35, 4.0, 7.7, 4.0);
  s.wall(6.0, 4.1, 6.0, 5.5);
  s.wall(6.0, 6.5, 6.0, 7.8);
  s.det.detect();
  ASSERT_EQ(s.det.door_count(), 3U);
  std::vector<double> xs;
  for (std::size_t i = 0; i < 3; ++i) xs.push_back(s.det.doors()[i].x);
  std::sort(xs.begin(), xs.end());
  EXPECT_NEAR(xs[0], 2.0, 0.1);
  EXPECT_NEAR(xs[1], 3.9, 0.1);
  EXPECT_NEAR(xs[2], 6.0, 0.1);
}

TEST(Structures, StaircaseIsFoundWithItsRiseRunAndDirection) {
  Scene s;
  s.floor(0, 0, 8, 8);
  s.flight(3.5, 4.5, 2.5, 6, 0.17, 0.28);
  s.floor(3.5, 2.5 + 6 * 0.28, 4.5, 8);  // a landing at floor level... no: the floor beyond
  s.tread(3.5, 2.5 + 6 * 0.28, 4.5, 2.5 + 6 * 0.28 + 0.2, 0.02);
  s.det.detect();
  ASSERT_EQ(s.det.stair_count(), 1U);
  const StairCandidate& f = s.det.stairs()[0];
  EXPECT_EQ(f.steps, 6U);
  EXPECT_NEAR(f.rise, 0.17, 0.01);
  EXPECT_NEAR(f.run, 0.28, 0.04);
  EXPECT_NEAR(f.width, 1.0, 0.15);
  EXPECT_LT(axis_err_deg(f.yaw, 0.5 * kPi, 2 * kPi), 2.0);  // rising towards +y
  EXPECT_NEAR(f.x, 4.0, 0.15);
  EXPECT_NEAR(f.y, 2.5 + 3 * 0.28, 0.2);
  EXPECT_FALSE(f.open);
  EXPECT_EQ(s.det.door_count(), 0U);
}

TEST(Structures, FlightAcrossTheWallsIsClimbedAlongItsOwnSlope) {
  // Walls along the axes; a flight of 6 rising at 35 degrees to them.
  Scene s;
  s.floor(0, 0, 8, 8);
  s.wall(0.3, 0.3, 7.7, 0.3);
  s.wall(0.3, 7.7, 7.7, 7.7);
  s.wall(0.3, 0.3, 0.3, 7.7);
  const double t = 35.0 * kPi / 180.0, c = std::cos(t), sn = std::sin(t);
  for (double u = 0; u < 6 * 0.28; u += 0.02) {
    for (double v = -0.6; v <= 0.6; v += 0.02) {
      ColumnStats* col = s.at(2.5 + u * c - v * sn, 3.0 + u * sn + v * c);
      col->tread_mm = static_cast<std::int16_t>(std::lround((std::floor(u / 0.28) + 1) * 170));
      col->floor = 0;
    }
  }
  s.det.detect();
  EXPECT_LT(axis_err_deg(s.det.wall_angle(), 0.0, 0.5 * kPi), 1.0);
  ASSERT_EQ(s.det.stair_count(), 1U);
  const StairCandidate& f = s.det.stairs()[0];
  EXPECT_LT(axis_err_deg(f.yaw, t, 2 * kPi), 5.0);
  EXPECT_EQ(f.steps, 6U);
  EXPECT_NEAR(f.rise, 0.17, 0.01);
  EXPECT_NEAR(f.run, 0.28, 0.05);
}

TEST(Structures, BoxStacksAreNotStairs) {
  // The streaming-lidar paper's false positive: three tiers 0.2 m apart, floor behind them.
  Scene three;
  three.floor(0, 0, 8, 8);
  three.flight(3.5, 4.5, 3.0, 3, 0.2, 0.3);
  three.det.detect();
  EXPECT_EQ(three.det.stair_count(), 0U);
  EXPECT_GE(three.det.counters().stair_few_steps, 1U);
  EXPECT_GE(three.det.refuted_count(), 1U);  // seen whole: it ends in view
  // Five tiers, but of irregular height.
  Scene odd;
  odd.floor(0, 0, 8, 8);
  const double h[5] = {0.2, 0.35, 0.6, 0.7, 0.95};
  for (int k = 0; k < 5; ++k) odd.tread(3.5, 3.0 + 0.3 * k, 4.5, 3.3 + 0.3 * k, h[k]);
  odd.det.detect();
  EXPECT_EQ(odd.det.stair_count(), 0U);
  // Regular steps but too narrow to climb (a shelf edge, a skirting profile).
  Scene narrow;
  narrow.floor(0, 0, 8, 8);
  narrow.flight(3.5, 3.8, 3.0, 6, 0.17, 0.28);
  narrow.det.detect();
  EXPECT_EQ(narrow.det.stair_count(), 0U);
}

TEST(Structures, FlightCutByTheGridEdgeNeedsFewerSteps) {
  // Four steps up to the grid's far edge: the flight goes on out of the chunk.
  Scene edge;
  edge.floor(0, 0, 8, 8);
  edge.flight(3.5, 4.5, 8.0 - 4 * 0.28, 4, 0.17, 0.28);
  edge.det.detect();
  ASSERT_EQ(edge.det.stair_count(), 1U);
  EXPECT_TRUE(edge.det.stairs()[0].open);
  // The same four steps ending in view (floor behind): a stack, not a flight.
  Scene inside;
  inside.floor(0, 0, 8, 8);
  inside.flight(3.5, 4.5, 5.0, 4, 0.17, 0.28);
  inside.det.detect();
  EXPECT_EQ(inside.det.stair_count(), 0U);
  EXPECT_GE(inside.det.refuted_count(), 1U);
  // Four steps whose top is merely unseen (nothing observed past it, inside the grid): not a
  // flight yet, and no evidence against one either.
  Scene unseen;
  unseen.floor(0, 0, 8, 5.0);
  unseen.flight(3.5, 4.5, 5.0, 4, 0.17, 0.28);
  unseen.det.detect();
  EXPECT_EQ(unseen.det.stair_count(), 0U);
  EXPECT_EQ(unseen.det.refuted_count(), 0U);
}

TEST(Structures, MapMergesRepeatedViewsAndDropsRefutedFlights) {
  core::Arena arena("map");
  StructureParams p;
  StructureMap map;
  ASSERT_TRUE(map.init(arena, p));
  // The same door seen from three chunks, 5 cm apart, and another door 1.9 m along.
  for (int k = 0; k < 3; ++k) {
    Scene s;
    s.det.set_origin(0.05 * k, 0);
    s.floor(0, 0, 8, 8);
    s.wall(0.3, 4.0, 1.55, 4.0);
    s.wall(2.45, 4.0, 3.45, 4.0);
    s.wall(4.35, 4.0, 7.7, 4.0);
    s.det.detect();
    ASSERT_EQ(s.det.door_count(), 2U);
    map.update(s.det, core::from_seconds(k));
  }
  ASSERT_EQ(map.door_count(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    const Door& d = map.doors()[i];
    EXPECT_EQ(d.chunks, 3U);
    EXPECT_EQ(d.first_seen, 0);
    EXPECT_EQ(d.last_seen, core::from_seconds(2));
    // Column origin moved by 0, 5 and 10 cm: the merged centre is their mean.
    const double truth = d.x < 3 ? 2.05 : 3.95;
    EXPECT_NEAR(d.x, truth, 0.1);
  }
  // A flight first seen cut by the chunk's edge, then seen whole and too short.
  Scene cut;
  cut.floor(0, 0, 8, 8);
  cut.flight(3.5, 4.5, 8.0 - 4 * 0.28, 4, 0.17, 0.28);
  cut.det.detect();
  map.update(cut.det, core::from_seconds(3));
  ASSERT_EQ(map.stair_count(), 1U);
  EXPECT_TRUE(map.stairs()[0].open_only);
  Scene whole;
  whole.det.set_origin(0, 1.0);
  whole.floor(0, 0, 8, 8);
  whole.flight(3.5, 4.5, 8.0 - 4 * 0.28 - 1.0, 4, 0.17, 0.28);
  whole.det.detect();
  ASSERT_GE(whole.det.refuted_count(), 1U);
  map.update(whole.det, core::from_seconds(4));
  EXPECT_EQ(map.stair_count(), 0U);
  EXPECT_EQ(map.refuted(), 1U);
}

TEST(Structures, VoxelClassPrefersTheVoxelsOwnFit) {
  RollingGrid::Node n;
  n.own.surface = Surface::kHorizontal;
  n.fit[0].surface = Surface::kSloped;
  EXPECT_EQ(classify_voxel(n), VoxelClass::kHorizontal);
  n.own.surface = Surface::kNonPlanar;
  n.fit[0].surface = Surface::kVertical;
  EXPECT_EQ(classify_voxel(n), VoxelClass::kVertical);
  n.fit[0].surface = Surface::kLinear;
  n.fit[1].surface = Surface::kSloped;
  EXPECT_EQ(classify_voxel(n), VoxelClass::kOther);
  n.fit[1].surface = Surface::kNonPlanar;
  n.fit[2].surface = Surface::kHorizontal;
  EXPECT_EQ(classify_voxel(n), VoxelClass::kHorizontal);
}

TEST(Structures, LabelsReachExactlyThePointsInsideTheDoor) {
  core::Arena arena("labels");
  StreamingParams sp;
  sp.point_ring.seconds = 1.0;
  sp.point_ring.scans_per_second = 1.0;
  sp.point_ring.points_per_scan = 200'000;
  sp.static_grid = {{-12, -12, -2}, {12, 12, 3}, 0.5};
  sp.static_nodes = 20'000;
  sp.rolling_grid = {{0, -4, -0.05}, {8, 4, 1.45}, 0.1};
  sp.rolling_nodes = 30'000;
  StreamMap stream;
  ASSERT_TRUE(stream.init(arena, sp));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 8.0), z(0.0, 2.4);
  std::vector<WorldPoint> pts;
  for (int i = 0; i < 150'000; ++i) {
    pts.push_back({static_cast<float>(u(rng)), static_cast<float>(u(rng)),
                   static_cast<float>(z(rng)), 1.0F, 1000, 0});
  }
  ASSERT_EQ(stream.ingest(pts.data(), pts.size()), pts.size());
  // A door at (4, 4) along x, 0.9 m wide; a flight next to it.
  Scene s;
  s.floor(0, 0, 8, 8);
  s.wall(0.5, 4.0, 3.55, 4.0);
  s.wall(4.45, 4.0, 7.5, 4.0);
  s.flight(1.0, 2.0, 5.0, 6, 0.17, 0.28);
  s.tread(1.0, 5.0 + 6 * 0.28, 2.0, 5.0 + 6 * 0.28 + 0.2, 0.02);
  s.det.detect();
  ASSERT_EQ(s.det.door_count(), 1U);
  ASSERT_EQ(s.det.stair_count(), 1U);
  StructureMap map;
  ASSERT_TRUE(map.init(arena, StructureParams{}));
  map.update(s.det, 0);
  StructureLabeler labeler;
  ASSERT_TRUE(labeler.init(arena, 8));
  labeler.enqueue(map, stream.static_grid());
  // A small budget: the regions take several steps, and come out the same.
  int steps = 0;
  while (!labeler.step(stream, 2000)) ++steps;
  EXPECT_GE(steps, 2);
  const Door& d = map.doors()[0];
  const Stairs& f = map.stairs()[0];
  const PointCodec& codec = stream.static_grid().codec();
  std::size_t door_pts = 0, stair_pts = 0;
  for (std::uint32_t slot = 0; slot < pts.size(); ++slot) {
    const std::uint64_t p = stream.ring().pos()[slot];
    const double x = codec.x(p), y = codec.y(p), zz = codec.z(p);
    const std::uint8_t want = inside_door(d, x, y, zz)     ? kLabelDoor
                              : inside_stairs(f, x, y, zz) ? kLabelStairs
                                                           : kLabelNone;
    ASSERT_EQ(stream.ring().label(slot), want) << slot;
    door_pts += want == kLabelDoor ? 1 : 0;
    stair_pts += want == kLabelStairs ? 1 : 0;
  }
  EXPECT_GT(door_pts, 500U);
  EXPECT_GT(stair_pts, 1000U);
  EXPECT_EQ(labeler.labelled(), door_pts + stair_pts);
  // A point that later takes the slot starts unlabelled.
  EXPECT_TRUE(labeler.idle());
}

}  // namespace
}  // namespace strider::perception
