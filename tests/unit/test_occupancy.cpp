// Occupancy mapping by ray casting: the cells a ray visits, each of the thesis' refinements on
// a case that shows its effect, endpoint de-duplication, keyframe rebuilds after a loop
// closure, and the map_server export loading back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "image_file.hpp"
#include "map_io.hpp"
#include "planning.hpp"
#include "strider/core/arena.hpp"
#include "strider/perception/occupancy_map.hpp"

namespace strider::perception {
namespace {

// 1 m cells from (0, 0), every refinement off: the bare counter method.
OccupancyParams bare(int n = 30) {
  OccupancyParams p;
  p.resolution = 1.0;
  p.nx = n;
  p.ny = n;
  p.max_range = 100.0;
  p.local_counters = false;
  p.use_visit_threshold = false;
  p.height_threshold = false;
  p.slope_threshold = false;
  p.smoothing = false;
  p.canny = false;
  p.max_keyframes = 8;
  p.max_keyframe_points = 256;
  return p;
}

MapPoint at_cell(int i, int j, float z = 0.5F, float nz = NAN) {
  return {static_cast<float>(i) + 0.5F, static_cast<float>(j) + 0.5F, z, nz};
}

void sweep(OccupancyMapper& m, int oi, int oj, const std::vector<MapPoint>& pts) {
  m.begin_sweep(oi + 0.5, oj + 0.5, 0.5);
  for (const MapPoint& p : pts) m.add(p);
  m.end_sweep();
}

TEST(Occupancy, RayVisitsTheBresenhamCellsAndOccupiesItsEnd) {
  core::Arena arena("t");
  OccupancyMapper m;
  ASSERT_TRUE(m.init(arena, bare()));
  sweep(m, 0, 0, {at_cell(5, 2)});
  (void)m.compute(true);
  // By hand: error term 5 - 2 = 3, steps (1,0) (2,1) (3,1) (4,2), end (5,2).
  const std::vector<std::pair<int, int>> free_cells{{0, 0}, {1, 0}, {2, 1}, {3, 1}, {4, 2}};
  for (auto [i, j] : free_cells) {
    EXPECT_EQ(m.visits(i, j), 1U) << i << "," << j;
    EXPECT_EQ(m.occupied(i, j), 0U);
    EXPECT_EQ(m.at(i, j), kMapFree);
  }
  EXPECT_EQ(m.visits(5, 2), 1U);
  EXPECT_EQ(m.occupied(5, 2), 1U);
  EXPECT_EQ(m.at(5, 2), kMapOccupied);
  EXPECT_FLOAT_EQ(m.probability(5, 2), 1.0F);
  // Nothing else was touched.
  int touched = 0;
  for (int j = 0; j < 30; ++j) {
    for (int i = 0; i < 30; ++i) touched += m.visits(i, j) > 0 ? 1 : 0;
  }
  EXPECT_EQ(touched, 6);
  EXPECT_EQ(m.at(10, 10), kMapUnknown);
}

TEST(Occupancy, LocalCountersKeepCollinearEndpointsOccupied) {
  for (bool local : {false, true}) {
    core::Arena arena("t");
    OccupancyParams p = bare();
    p.local_counters = local;
    OccupancyMapper m;
    ASSERT_TRUE(m.init(arena, p));
    // A wall seen at grazing incidence: the ray to the far point crosses the near one's cell.
    sweep(m, 0, 0, {at_cell(5, 0), at_cell(9, 0)});
    (void)m.compute(true);
    if (local) {
      EXPECT_EQ(m.visits(5, 0), 1U);
      EXPECT_EQ(m.at(5, 0), kMapOccupied);
    } else {
      EXPECT_EQ(m.visits(5, 0), 2U);
      EXPECT_EQ(m.at(5, 0), kMapUnknown);  // p = 0.5: the far ray half-cleared it
    }
    EXPECT_EQ(m.at(9, 0), kMapOccupied);
  }
}

TEST(Occupancy, VisitThresholdDefersDecisions) {
  core::Arena arena("t");
  OccupancyParams p = bare();
  p.use_visit_threshold = true;
  p.visit_threshold = 5;
  OccupancyMapper m;
  ASSERT_TRUE(m.init(arena, p));
  for (int k = 0; k < 4; ++k) sweep(m, 0, 0, {at_cell(6, 0)});
  (void)m.compute();
  EXPECT_EQ(m.at(6, 0), kMapUnknown);
  EXPECT_EQ(m.at(3, 0), kMapUnknown);
  sweep(m, 0, 0, {at_cell(6, 0)});
  (void)m.compute();
  EXPECT_EQ(m.at(6, 0), kMapOccupied);
  EXPECT_EQ(m.at(3, 0), kMapFree);
}

TEST(Occupancy, HeightAndSlopeThresholdsTurnFloorPointsFree) {
  for (bool on : {false, true}) {
    core::Arena arena("t");
    OccupancyParams p = bare();
    p.height_threshold = on;
    p.floor_height = 0.08;
    p.slope_threshold = on;
    p.slope_max_deg = 15.0;
    OccupancyMapper m;
    ASSERT_TRUE(m.init(arena, p));
    sweep(m, 0, 0,
          {at_cell(4, 0, 0.02F),           // below the floor height
           at_cell(0, 4, 0.50F, 0.99F),    // a near-horizontal plane (a ramp, a table top)
           at_cell(4, 4, 0.50F, 0.10F)});  // a wall
    (void)m.compute(true);
    EXPECT_EQ(m.at(4, 0), on ? kMapFree : kMapOccupied);
    EXPECT_EQ(m.at(0, 4), on ? kMapFree : kMapOccupied);
    EXPECT_EQ(m.at(4, 4), kMapOccupied);
  }
}

TEST(Occupancy, SmoothingSuppressesAnIsolatedSpuriousHit) {
  for (bool smooth : {false, true}) {
    core::Arena arena("t");
    OccupancyParams p = bare();
    p.smoothing = smooth;
    OccupancyMapper m;
    ASSERT_TRUE(m.init(arena, p));
    // Rows 4 and 6 are seen free ten times; between them one noisy return is the only thing
    // that ever reached cell (10, 5).
    for (int k = 0; k < 10; ++k) {
      sweep(m, 0, 4, {at_cell(20, 4)});
      sweep(m, 0, 6, {at_cell(20, 6)});
    }
    sweep(m, 10, 5, {at_cell(10, 5)});
    (void)m.compute(true);
    EXPECT_EQ(m.visits(10, 5), 1U);
    // Alone it is p = 1; weighed with its neighbours, 4 / 84.
    EXPECT_EQ(m.at(10, 5), smooth ? kMapFree : kMapOccupied);
    if (smooth) {
      EXPECT_NEAR(m.probability(10, 5), 4.0 / 84.0, 1e-6);
    }
  }
}

TEST(Occupancy, CannyRestoresAnUndecidedWallCell) {
  for (bool canny : {false, true}) {
    core::Arena arena("t");
    OccupancyParams p = bare();
    p.canny = canny;
    p.canny_low = 300.0;
    p.canny_high = 600.0;
    OccupancyMapper m;
    ASSERT_TRUE(m.init(arena, p));
    for (int j = 0; j < 20; ++j) sweep(m, 0, j, {at_cell(10, j)});  // a wall along x = 10
    sweep(m, 0, 10, {at_cell(15, 10)});  // one ray through the wall at y = 10: p = 0.5 there
    (void)m.compute(true);
    EXPECT_FLOAT_EQ(m.probability(10, 10), 0.5F);
    EXPECT_EQ(m.at(10, 10), canny ? kMapOccupied : kMapUnknown);
    // The restoration closes the wall, it does not thicken it into the free side.
    for (int j = 2; j < 18; ++j) {
      EXPECT_EQ(m.at(9, j), kMapFree) << j;
      EXPECT_EQ(m.at(10, j), j == 10 && !canny ? kMapUnknown : kMapOccupied) << j;
    }
  }
}

TEST(Occupancy, EndpointsAreDeduplicatedPerSweep) {
  core::Arena arena("t");
  OccupancyParams p = bare();
  p.resolution = 0.5;
  OccupancyMapper m;
  ASSERT_TRUE(m.init(arena, p));
  m.begin_sweep(0.25, 0.25, 0.5);
  m.add({5.1F, 2.1F, 0.5F, NAN});
  m.add({5.2F, 2.2F, 0.5F, NAN});   // same cell: merged, no second ray
  m.add({5.3F, 2.3F, 0.02F, NAN});  // the same cell again
  m.end_sweep();
  EXPECT_EQ(m.rays(), 1U);
  EXPECT_EQ(m.duplicates(), 2U);
  EXPECT_EQ(m.visits(10, 4), 1U);
  EXPECT_EQ(m.occupied(10, 4), 1U);
  // The next sweep casts again.
  sweep(m, 0, 0, {{5.1F, 2.1F, 0.5F, NAN}});
  EXPECT_EQ(m.rays(), 2U);
  // Points above max_height or beyond max_range: ignored, or cut without an end.
  m.params().max_range = 3.0;
  m.begin_sweep(0.25, 0.25, 0.5);
  m.add({1.0F, 1.0F, 5.0F, NAN});
  m.add({10.25F, 0.25F, 0.5F, NAN});
  m.end_sweep();
  EXPECT_EQ(m.occupied(20, 0), 0U);
  EXPECT_EQ(m.visits(5, 0), 1U);  // 2.75 m along: inside the cut range
  EXPECT_EQ(m.visits(8, 0), 0U);  // beyond it
}

TEST(Occupancy, LoopClosureRebuildsFromStoredKeyframes) {
  core::Arena arena("t");
  OccupancyMapper m;
  ASSERT_TRUE(m.init(arena, bare()));
  // Two keyframes see the same wall point 4 m ahead of them; the second's pose has drifted
  // 3 m in y, so its wall lands at the wrong place until the loop closure corrects it.
  const KeyframePoint wall[] = {{4.0F, 0.0F, 0.5F, 1.0F, 0.0F, 0.0F}};
  ASSERT_TRUE(m.add_keyframe(1, core::Pose3::from_xyz_rpy(2.5, 5.5, 0, 0, 0, 0), wall, 1));
  ASSERT_TRUE(m.add_keyframe(2, core::Pose3::from_xyz_rpy(2.5, 8.5, 0, 0, 0, 0), wall, 1));
  (void)m.compute();
  EXPECT_EQ(m.at(6, 5), kMapOccupied);
  EXPECT_EQ(m.at(6, 8), kMapOccupied);
  const KeyframePose bad[] = {{7, core::Pose3{}}};
  EXPECT_FALSE(m.correct_keyframes(bad, 1));  // unknown id: nothing changes
  EXPECT_EQ(m.rebuilds(), 0U);
  const KeyframePose fix[] = {{2, core::Pose3::from_xyz_rpy(2.5, 5.5, 0, 0, 0, 0)}};
  ASSERT_TRUE(m.correct_keyframes(fix, 1));
  (void)m.compute();
  EXPECT_EQ(m.rebuilds(), 1U);
  EXPECT_EQ(m.at(6, 8), kMapUnknown);  // the drifted wall is gone
  EXPECT_EQ(m.visits(6, 5), 2U);       // both keyframes now agree
  EXPECT_EQ(m.keyframes(), 2U);
  // A keyframe's normal is rotated into the world: a camera-like keyframe pitched 90 degrees
  // down sees a point 0.5 m above the floor whose plane normal is its own x axis (world up).
  const KeyframePoint floor_pt[] = {{-0.5F, 0.0F, -1.5F, 1.0F, 0.0F, 0.0F}};
  OccupancyParams p = bare();
  p.slope_threshold = true;
  OccupancyMapper s;
  ASSERT_TRUE(s.init(arena, p));
  ASSERT_TRUE(
      s.add_keyframe(1, core::Pose3::from_xyz_rpy(10.5, 10.5, 1.0, 0, -M_PI / 2, 0), floor_pt, 1));
  (void)s.compute();
  EXPECT_EQ(s.at(12, 10), kMapFree);
}

}  // namespace
}  // namespace strider::perception

namespace strider::app {
namespace {

// The semantic layer from perception's list: stairs lethal (unless the robot climbs them),
// doors passable openings through unknown space.
TEST(SemanticLayer, StairsAreLethalUnlessClimbableAndDoorsPassable) {
  for (bool climbs : {false, true}) {
    core::Arena arena("t");
    nav::CostmapParams cp;
    cp.nx = cp.ny = 120;
    nav::Costmap map;
    ASSERT_TRUE(map.init(arena, cp));
    nav::SemanticSnapshot s;
    s.items[s.count++] = {2.0F, 2.0F, 0.0F, 1.4F, 1.0F, 1};         // a flight, 1.4 x 1.0 m
    s.items[s.count++] = {4.5F, 4.0F, 1.5707963F, 0.9F, 0.35F, 0};  // a door in a wall along y
    nav::apply_semantic(s, climbs, map);
    (void)map.update();
    EXPECT_EQ(map.cost_at(2.0, 2.0), climbs ? nav::kCostUnknown : nav::kCostLethal);
    EXPECT_EQ(map.cost_at(2.75, 2.55), climbs ? nav::kCostUnknown : nav::kCostLethal);  // margin
    EXPECT_EQ(map.cost_at(2.9, 2.0), climbs ? nav::kCostUnknown : nav::kCostInscribed);
    EXPECT_EQ(map.cost_at(4.5, 4.0), nav::kCostFree);  // the opening, though never seen
    EXPECT_EQ(map.cost_at(4.5, 4.4), nav::kCostFree);  // 0.45 m along the wall: still in it
    EXPECT_EQ(map.cost_at(4.5, 4.6), nav::kCostUnknown);
    EXPECT_EQ(map.cost_at(4.8, 4.0), nav::kCostUnknown);  // beyond the wall's thickness
    // A new snapshot replaces the old one.
    nav::SemanticSnapshot empty;
    nav::apply_semantic(empty, climbs, map);
    (void)map.update();
    EXPECT_EQ(map.cost_at(2.0, 2.0), nav::kCostUnknown);
    EXPECT_EQ(map.cost_at(4.5, 4.0), nav::kCostUnknown);
  }
}

TEST(MapServer, ExportLoadsBackCellForCell) {
  core::Arena arena("t");
  perception::OccupancyParams p;
  p.resolution = 0.1;
  p.origin_x = -2.0;
  p.origin_y = -1.0;
  p.nx = 37;
  p.ny = 23;
  p.use_visit_threshold = false;
  perception::OccupancyMapper m;
  ASSERT_TRUE(m.init(arena, p));
  m.begin_sweep(0.0, 0.0, 0.5);
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * M_PI * k / 40;
    m.add(
        {static_cast<float>(1.2 * std::cos(a)), static_cast<float>(0.8 * std::sin(a)), 0.5F, NAN});
  }
  m.end_sweep();
  (void)m.compute(true);
  const std::string dir = ::testing::TempDir() + "/strider_map_rt";
  std::filesystem::create_directories(dir);
  ErrorText error;
  ASSERT_TRUE(write_map_server(m, dir, "occupancy", error)) << error.text;
  LoadedMap back;
  ASSERT_TRUE(load_map_server(dir + "/occupancy.yaml", back, error)) << error.text;
  EXPECT_EQ(back.nx, 37);
  EXPECT_EQ(back.ny, 23);
  EXPECT_DOUBLE_EQ(back.resolution, 0.1);
  EXPECT_DOUBLE_EQ(back.origin_x, -2.0);
  EXPECT_DOUBLE_EQ(back.origin_y, -1.0);
  int occupied = 0, free_cells = 0;
  for (int j = 0; j < 23; ++j) {
    for (int i = 0; i < 37; ++i) {
      ASSERT_EQ(back.at(i, j), m.at(i, j)) << i << "," << j;
      occupied += m.at(i, j) == perception::kMapOccupied ? 1 : 0;
      free_cells += m.at(i, j) == perception::kMapFree ? 1 : 0;
    }
  }
  EXPECT_GT(occupied, 20);
  EXPECT_GT(free_cells, 50);
  // A broken file names itself and the key.
  std::FILE* f = std::fopen((dir + "/bad.yaml").c_str(), "w");
  std::fputs(
      "image: occupancy.pgm\nresolution: -1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
      "free_thresh: 0.2\n",
      f);
  std::fclose(f);
  EXPECT_FALSE(load_map_server(dir + "/bad.yaml", back, error));
  EXPECT_NE(std::string(error.text).find("bad.yaml: resolution: expected a number"),
            std::string::npos)
      << error.text;
}

// The robot's own image files (libpng, hand-written PGM): what is written reads back, grey from
// colour by luminance, and a file that is neither says so.
TEST(ImageFile, PngAndPgmRoundTripAndBadFilesAreRefused) {
  const std::string dir = std::filesystem::temp_directory_path() / "strider-image-file";
  std::filesystem::create_directories(dir);
  std::vector<std::uint8_t> grey(7 * 5);
  for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint8_t>(i * 7);
  std::string why;
  for (const char* name : {"/g.png", "/g.pgm"}) {
    ASSERT_TRUE(write_image(dir + name, grey.data(), 7, 5, 1, 7, why)) << why;
    Image8 back;
    ASSERT_TRUE(read_grey_image(dir + name, back, why)) << name << ": " << why;
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.pixels, grey) << name;
  }
  // BGR: pure blue, green and red pixels, read back as grey by luminance (green brightest).
  const std::uint8_t bgr[9] = {255, 0, 0, 0, 255, 0, 0, 0, 255};
  ASSERT_TRUE(write_image(dir + "/c.png", bgr, 3, 1, 3, 9, why)) << why;
  Image8 c;
  ASSERT_TRUE(read_grey_image(dir + "/c.png", c, why)) << why;
  ASSERT_EQ(c.pixels.size(), 3U);
  EXPECT_GT(c.pixels[1], c.pixels[2]);
  EXPECT_GT(c.pixels[2], c.pixels[0]);
  EXPECT_FALSE(write_image(dir + "/c.pgm", bgr, 3, 1, 3, 9, why));  // PGM is grey only
  EXPECT_FALSE(write_image(dir + "/g.jpg", grey.data(), 7, 5, 1, 7, why));
  {
    std::FILE* f = std::fopen((dir + "/bad.pgm").c_str(), "wb");
    std::fputs("P5\n7 5\n255\nshort", f);
    std::fclose(f);
  }
  Image8 bad;
  EXPECT_FALSE(read_grey_image(dir + "/bad.pgm", bad, why));
  EXPECT_EQ(why, "truncated PGM");
  EXPECT_FALSE(read_grey_image(dir + "/missing.png", bad, why));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace strider::app
