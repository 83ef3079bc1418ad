// 2D SLAM: the grid matchers recover known transforms on synthetic scans, the pose graph
// solves a loop with a known answer, the estimator tracks a synthetic run with biased odometry
// and survives bad input, the CARMEN parser and the benchmark metric.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "carmen_log.hpp"
#include "slam_cli.hpp"
#include "strider/perception/map_localizer.hpp"
#include "strider/perception/pose_graph.hpp"
#include "strider/perception/scan_matcher.hpp"
#include "strider/perception/slam2d.hpp"
#if STRIDER_COUNT_ALLOCATIONS
#include "counting_allocator.hpp"
#endif

namespace {

using strider::core::Pose2;
using namespace strider::perception;
constexpr double kPi = 3.14159265358979323846;

struct Segment {
  double x0, y0, x1, y1;
};

// A 12 x 8 m room with a few boxes and a wall stub: enough structure in every direction.
std::vector<Segment> room() {
  std::vector<Segment> s = {{-6, -4, 6, -4},  {6, -4, 6, 4},  {6, 4, -6, 4},       {-6, 4, -6, -4},
                            {-2, 1, -1, 1},   {-1, 1, -1, 2}, {-1, 2, -2, 2},      {-2, 2, -2, 1},
                            {3, -2, 4, -1.5}, {2, 3, 2, 4},   {-4, -4, -4.5, -2.5}};
  return s;
}

// Ranges of n beams over [angle_min, angle_min + (n - 1) * inc] from pose (no return: 0).
std::vector<float> cast(const std::vector<Segment>& world, const Pose2& pose, std::size_t n,
                        double angle_min, double inc) {
  std::vector<float> out(n, 0.0F);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = pose.yaw + angle_min + static_cast<double>(i) * inc;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = std::numeric_limits<double>::max();
    for (const Segment& s : world) {
      const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
      const double den = dx * ey - dy * ex;
      if (std::fabs(den) < 1e-12) continue;
      const double t = ((s.x0 - pose.x) * ey - (s.y0 - pose.y) * ex) / den;
      const double u = ((s.x0 - pose.x) * dy - (s.y0 - pose.y) * dx) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    out[i] = best < 30.0 ? static_cast<float>(best) : 0.0F;
  }
  return out;
}

std::vector<Point2f> points(const std::vector<float>& r, double angle_min, double inc) {
  std::vector<Point2f> p;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (r[i] <= 0.0F) continue;
    const double a = angle_min + static_cast<double>(i) * inc;
    p.push_back({static_cast<float>(r[i] * std::cos(a)), static_cast<float>(r[i] * std::sin(a))});
  }
  return p;
}

struct Fixture {
  strider::core::Arena arena{"test"};
  GridTables tables;
  SubmapGrid grid;
  Fixture() {
    EXPECT_TRUE(tables.init(arena, GridUpdateParams{}));
    EXPECT_TRUE(grid.init(arena, 400, 0.05, 400000));
    grid.reset(0.0, 0.0);
    // Several scans from around the origin make a well-defined map.
    const auto world = room();
    for (int k = 0; k < 8; ++k) {
      const Pose2 at{0.3 * std::cos(k), 0.3 * std::sin(k), 0.4 * k};
      const auto r = cast(world, at, 720, -kPi, 2 * kPi / 720);
      auto p = points(r, -kPi, 2 * kPi / 720);
      std::vector<Point2f> w;
      for (const Point2f& q : p) {
        w.push_back({static_cast<float>(at.x + std::cos(at.yaw) * q.x - std::sin(at.yaw) * q.y),
                     static_cast<float>(at.y + std::sin(at.yaw) * q.x + std::cos(at.yaw) * q.y)});
      }
      grid.insert(at.x, at.y, w.data(), w.size(), nullptr, 0, tables);
    }
  }
};

TEST(SlamMatcher, RefinementRecoversASmallOffset) {
  Fixture f;
  const Pose2 truth{0.5, -0.3, 0.2};
  const auto r = cast(room(), truth, 361, -kPi / 2, kPi / 360);
  const auto p = points(r, -kPi / 2, kPi / 360);
  const Pose2 start{truth.x + 0.06, truth.y - 0.05, truth.yaw + 0.04};
  RefineWeights w;
  w.translation = 0.01;  // the grid alone decides
  w.rotation = 0.01;
  const RefineResult rr = refine_pose(f.grid.view(), p.data(), p.size(), start, start, w);
  EXPECT_NEAR(rr.pose.x, truth.x, 0.026);  // walls on cell boundaries: within half a cell
  EXPECT_NEAR(rr.pose.y, truth.y, 0.026);
  EXPECT_NEAR(rr.pose.yaw, truth.yaw, 0.005);
  EXPECT_GT(match_score(f.grid.view(), p.data(), p.size(), rr.pose),
            match_score(f.grid.view(), p.data(), p.size(), start));
}

TEST(SlamMatcher, CorrelativeWindowAndBranchAndBoundFindLargeOffsets) {
  Fixture f;
  strider::core::Arena arena{"matcher"};
  CorrelativeMatcher m;
  MatcherLimits lim;
  ASSERT_TRUE(m.init(arena, lim));
  const Pose2 truth{-1.0, 0.8, -0.5};
  const auto r = cast(room(), truth, 361, -kPi / 2, kPi / 360);
  const auto p = points(r, -kPi / 2, kPi / 360);
  // Window: 15 cm and 8 degrees off.
  const Pose2 near{truth.x + 0.15, truth.y - 0.1, truth.yaw + 0.14};
  const SearchResult w =
      m.search_window(f.grid.view(), p.data(), p.size(), near, {0.25, 0.3}, 0.0, 0.0);
  ASSERT_TRUE(w.found);
  EXPECT_NEAR(w.pose.x, truth.x, 0.06);
  EXPECT_NEAR(w.pose.y, truth.y, 0.06);
  EXPECT_NEAR(w.pose.yaw, truth.yaw, 0.02);
  // Branch and bound: 1.5 m and 25 degrees off.
  PrecomputedGrid pre;
  ASSERT_TRUE(pre.init(arena, 500 * 500, 7));
  ASSERT_TRUE(pre.build(f.grid.view()));
  const Pose2 far{truth.x + 1.2, truth.y - 0.9, truth.yaw - 0.44};
  const SearchResult b = m.search_bnb(pre, p.data(), p.size(), far, {2.0, 0.6}, 0.5F);
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.pose.x, truth.x, 0.06);
  EXPECT_NEAR(b.pose.y, truth.y, 0.06);
  EXPECT_NEAR(b.pose.yaw, truth.yaw, 0.02);
  // It is a real bound: the exhaustive best is no better than what it returned.
  const SearchResult e =
      m.search_window(f.grid.view(), p.data(), p.size(), b.pose, {0.1, 0.02}, 0.0, 0.0);
  EXPECT_LE(e.score, b.score + 1e-4F);
  // Nothing above a score no pose reaches.
  EXPECT_FALSE(m.search_bnb(pre, p.data(), p.size(), far, {2.0, 0.6}, 0.95F).found);
}

TEST(SlamMatcher, TheRealTimeWindowAndBranchAndBoundAgreeOnOneWindow) {
  // The real-time window (+- 2 cells: its fused rows) and branch and bound (its fused
  // children) search the same candidates here, so the best score must be the same; the
  // points run off the grid too (the edge paths).
  Fixture f;
  strider::core::Arena arena{"matcher"};
  CorrelativeMatcher m;
  ASSERT_TRUE(m.init(arena, MatcherLimits{}));
  PrecomputedGrid pre;
  ASSERT_TRUE(pre.init(arena, 500 * 500, 7));
  ASSERT_TRUE(pre.build(f.grid.view()));
  for (const Pose2& truth : {Pose2{-1.0, 0.8, -0.5}, Pose2{0.3, -0.2, 2.0}}) {
    const auto r = cast(room(), truth, 361, -kPi / 2, kPi / 360);
    auto p = points(r, -kPi / 2, kPi / 360);
    p.push_back({30.0F, 0.0F});  // off the grid in any pose: an edge point
    const Pose2 near{truth.x + 0.07, truth.y - 0.04, truth.yaw + 0.05};
    const SearchWindow window{0.1, 0.1};
    const SearchResult w = m.search_window(f.grid.view(), p.data(), p.size(), near, window, 0, 0);
    const SearchResult b = m.search_bnb(pre, p.data(), p.size(), near, window, 0.0F);
    ASSERT_TRUE(w.found);
    ASSERT_TRUE(b.found);
    EXPECT_NEAR(w.score, b.score, 1e-6F);
    EXPECT_NEAR(w.pose.x, truth.x, 0.06);
    EXPECT_NEAR(w.pose.y, truth.y, 0.06);
  }
}

TEST(SlamPoseGraph, ClosesASquareLoopToTheKnownAnswer) {
  strider::core::Arena arena("graph");
  PoseGraph2D g;
  ASSERT_TRUE(g.init(arena, 8, 16, 256));
  // Truth: a 2 m square, turning 90 degrees at each corner. Odometry turns 95 each time.
  const Pose2 truth[4] = {{0, 0, 0}, {2, 0, kPi / 2}, {2, 2, kPi}, {0, 2, -kPi / 2}};
  Pose2 est{0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    ASSERT_GE(g.add_node(est), 0);
    est = compose(est, Pose2{2.0, 0.0, kPi / 2 + 0.087});
  }
  for (std::uint32_t i = 0; i + 1 < 4; ++i) {
    GraphConstraint c;
    c.from = i;
    c.to = i + 1;
    c.relative = Pose2{2.0, 0.0, kPi / 2 + 0.087};
    c.sigma_translation = 0.05;
    c.sigma_rotation = 0.1;
    ASSERT_TRUE(g.add_constraint(c));
  }
  // Exact loop closures, and one outlier the Huber loss must shrug off.
  GraphConstraint loop;
  loop.from = 3;
  loop.to = 0;
  loop.relative = between(truth[3], truth[0]);
  loop.sigma_translation = 0.01;
  loop.sigma_rotation = 0.005;
  loop.robust = true;
  ASSERT_TRUE(g.add_constraint(loop));
  GraphConstraint loop2 = loop;
  loop2.from = 0;
  loop2.to = 2;
  loop2.relative = between(truth[0], truth[2]);
  ASSERT_TRUE(g.add_constraint(loop2));
  GraphConstraint bad = loop;
  bad.from = 1;
  bad.to = 3;
  bad.relative = Pose2{5.0, 5.0, 1.0};
  bad.sigma_translation = 0.1;
  bad.sigma_rotation = 0.05;
  ASSERT_TRUE(g.add_constraint(bad));
  const GraphStats st = g.optimize(30, 1.0);
  EXPECT_LT(st.final_cost, st.initial_cost);
  EXPECT_GE(st.outliers, 1U);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(g.pose(i).x, truth[i].x, 0.1) << i;
    EXPECT_NEAR(g.pose(i).y, truth[i].y, 0.1) << i;
    EXPECT_NEAR(std::fabs(strider::core::wrap_angle(g.pose(i).yaw - truth[i].yaw)), 0.0, 0.03) << i;
  }
  EXPECT_FALSE(g.add_constraint(GraphConstraint{0, 0, {}, 0.1, 0.1, false}));  // self-loop refused
}

// A graph larger than the solver's corner cases: a lawnmower path of 300 nodes that crosses
// itself, with consistent closures between every node and its neighbours on earlier lanes
// (AMD's order and the factor's fill matter here), from an initial guess bent by 3 degrees per
// node. Consistent constraints have a zero-cost answer: the truth, with node 0 held.
TEST(SlamPoseGraph, ALargeConsistentGraphConvergesToTheTruthWithoutAllocating) {
  constexpr int kLane = 30, kLanes = 10, kNodes = kLane * kLanes;
  std::vector<Pose2> truth;
  for (int l = 0; l < kLanes; ++l) {
    for (int k = 0; k < kLane; ++k) {
      const int x = (l % 2 == 0) ? k : kLane - 1 - k;
      truth.push_back({0.5 * x, 1.0 * l, (l % 2 == 0) ? 0.1 * l : kPi - 0.1 * l});
    }
  }
  strider::core::Arena arena("graph");
  PoseGraph2D g;
  ASSERT_TRUE(g.init(arena, kNodes, 4 * kNodes, 200'000));
  Pose2 est = truth[0];
  for (int i = 0; i < kNodes; ++i) {
    ASSERT_EQ(g.add_node(est), i);
    if (i + 1 < kNodes) est = compose(est, compose(between(truth[i], truth[i + 1]), {0, 0, 0.05}));
  }
  auto link = [&](int a, int b, double st, double sr, bool robust) {
    GraphConstraint c;
    c.from = static_cast<std::uint32_t>(a);
    c.to = static_cast<std::uint32_t>(b);
    c.relative = between(truth[a], truth[b]);
    c.sigma_translation = st;
    c.sigma_rotation = sr;
    c.robust = robust;
    ASSERT_TRUE(g.add_constraint(c));
  };
  for (int i = 0; i + 1 < kNodes; ++i) link(i, i + 1, 0.01, 0.005, false);
  int closures = 0;
  for (int i = kLane; i < kNodes; ++i) {
    for (int j = 0; j < i - 1; ++j) {
      if (std::hypot(truth[i].x - truth[j].x, truth[i].y - truth[j].y) < 1.05 && closures < 900) {
        link(i, j, 0.03, 0.01, true);
        ++closures;
      }
    }
  }
  ASSERT_GT(closures, 400);
#if STRIDER_COUNT_ALLOCATIONS
  strider::test::g_allocations = 0;
  strider::test::g_count_allocations = true;
#endif
  const GraphStats st = g.optimize(20, 3.0);
#if STRIDER_COUNT_ALLOCATIONS
  strider::test::g_count_allocations = false;
  EXPECT_EQ(strider::test::g_allocations.load(), 0U);  // the optimiser's memory is fixed
#endif
  EXPECT_FALSE(st.factor_full);
  EXPECT_FALSE(st.singular);
  EXPECT_GT(st.factor_nonzeros, static_cast<std::size_t>(3 * kNodes));
  EXPECT_LT(st.final_cost, 1e-9 * st.initial_cost);
  double worst = 0.0, worst_yaw = 0.0;
  for (int i = 0; i < kNodes; ++i) {
    worst = std::max(worst, std::hypot(g.pose(i).x - truth[i].x, g.pose(i).y - truth[i].y));
    worst_yaw =
        std::max(worst_yaw, std::fabs(strider::core::wrap_angle(g.pose(i).yaw - truth[i].yaw)));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_yaw, 1e-7);
  EXPECT_EQ(g.factor_peak(), st.factor_nonzeros);

  // The same graph with a factor capacity below its fill: refused, said so, nothing moved.
  strider::core::Arena small_arena("graph");
  PoseGraph2D h;
  ASSERT_TRUE(h.init(small_arena, kNodes, 4 * kNodes, st.factor_nonzeros - 1));
  for (int i = 0; i < kNodes; ++i) ASSERT_EQ(h.add_node(truth[i]), i);
  const Pose2 moved{truth[5].x + 0.3, truth[5].y, truth[5].yaw};
  h.set_pose(5, moved);
  for (std::size_t k = 0; k < g.constraint_count(); ++k)
    ASSERT_TRUE(h.add_constraint(g.constraint(k)));
  const GraphStats refused = h.optimize(20, 3.0);
  EXPECT_TRUE(refused.factor_full);
  EXPECT_EQ(refused.iterations, 0);
  EXPECT_EQ(refused.factor_nonzeros, st.factor_nonzeros);
  EXPECT_EQ(h.pose(5).x, moved.x);
}

SlamParams small_params() {
  SlamParams p;
  p.submap_cells = 480;
  p.scans_per_submap = 20;
  p.max_nodes = 600;
  p.max_points = 400;
  p.submap_bytes = 8u << 20;
  p.precomputed_cells = 600 * 600;
  p.precomputed_slots = 2;
  p.loop_stride = 4;
  p.loop_batch = 20;
  return p;
}

// A loop around the room's boxes with odometry that over-turns by 2 %, and bad input mixed in.
TEST(Slam2D, TracksBiasedOdometryAndSurvivesBadInput) {
  auto slam = std::make_unique<Slam2D>();
  ASSERT_TRUE(slam->init(small_params()));
  const auto world = room();
  Pose2 odom{10.0, -3.0, 1.0};  // odometry has its own frame
  Pose2 truth{0.0, -3.0, 0.0};  // a circle of 3 m around the room's centre, 1.3 times
  Pose2 first_truth = truth, first_est{};
  double worst = 0.0;
  const std::size_t n = 361;
  std::vector<float> r;
  for (int k = 0; k < 400; ++k) {
    const double t = k * 0.1;
    const Pose2 step{0.06, 0.0, 0.02};
    truth = compose(truth, step);
    odom = compose(odom, Pose2{step.x, 0.0, step.yaw * 1.02});
    r = cast(world, truth, n, -kPi / 2, kPi / (n - 1));
    if (k % 37 == 5) r[10] = std::numeric_limits<float>::quiet_NaN();
    if (k % 41 == 7) r[20] = std::numeric_limits<float>::infinity();
    LaserScan s;
    s.stamp = static_cast<strider::core::TimeNs>((k == 150 ? t - 0.5 : t) * 1e9) + 1'000'000'000;
    s.ranges = r.data();
    s.count = r.size();
    s.angle_min = -kPi / 2;
    s.angle_increment = kPi / (n - 1);
    s.no_return_range = 0.0;
    s.odom = odom;
    s.has_odom = true;
    if (k == 200) s.count = 3;  // an empty scan
    const ScanResult res = slam->add_scan(s);
    (void)slam->run_background(false);
    ASSERT_TRUE(finite(res.global)) << k;
    if (k == 0) {
      first_truth = truth;
      first_est = res.global;
      continue;
    }
    // Compare in the first pose's frame: the estimator's frame starts there.
    const Pose2 rel_truth = between(first_truth, truth);
    const Pose2 rel_est = between(first_est, res.global);
    worst = std::max(worst, std::hypot(rel_truth.x - rel_est.x, rel_truth.y - rel_est.y));
  }
  (void)slam->run_background(true);
  const SlamCounters& c = slam->counters();
  EXPECT_EQ(c.scans, 400U);
  EXPECT_EQ(c.time_backwards, 1U);
  EXPECT_EQ(c.empty_scans, 1U);
  EXPECT_GE(c.invalid_readings, 10U);
  EXPECT_GT(c.submaps, 3U);
  EXPECT_GT(c.matched, 380U);
  EXPECT_LT(worst, 0.15) << "worst position error along the run";
  std::printf("worst position error %.3f m, loop closures %llu\n", worst,
              static_cast<unsigned long long>(c.loop_closures));
}

TEST(Slam2D, StandingStillDoesNotDrift) {
  auto slam = std::make_unique<Slam2D>();
  ASSERT_TRUE(slam->init(small_params()));
  const Pose2 at{1.0, 0.5, 0.3};
  const std::size_t n = 361;
  Pose2 first{};
  for (int k = 0; k < 100; ++k) {
    auto r = cast(room(), at, n, -kPi / 2, kPi / (n - 1));
    for (std::size_t i = 0; i < n; ++i)
      r[i] += 0.01F * static_cast<float>(std::sin(i * 7.0 + k));  // range noise
    LaserScan s;
    s.stamp = static_cast<strider::core::TimeNs>(k) * 100'000'000 + 1;
    s.ranges = r.data();
    s.count = n;
    s.angle_min = -kPi / 2;
    s.angle_increment = kPi / (n - 1);
    s.odom = Pose2{};
    s.has_odom = true;
    const ScanResult res = slam->add_scan(s);
    if (k == 0) first = res.global;
    EXPECT_LT(std::hypot(res.global.x - first.x, res.global.y - first.y), 0.02) << k;
  }
  EXPECT_LE(slam->counters().nodes, 3U);  // the motion filter: time only
}

// The room as a trinary map (walls occupied, the inside free), 5 cm cells.
struct RoomMap {
  static constexpr int kW = 280, kH = 200;  // 14 x 10 m from (-7, -5)
  std::vector<std::uint8_t> trinary, codes;
  GridView view() const { return {codes.data(), kW, kH, 0.05, -7.0, -5.0}; }
  // The world's walls on free space |x| < half_x, |y| < half_y.
  explicit RoomMap(const std::vector<Segment>& world = room(), double half_x = 6.0,
                   double half_y = 4.0)
      : trinary(kW * kH, kMapUnknownCell), codes(kW * kH) {
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const double wx = -7.0 + (x + 0.5) * 0.05, wy = -5.0 + (y + 0.5) * 0.05;
        if (std::fabs(wx) < half_x && std::fabs(wy) < half_y) trinary[y * kW + x] = kFree;
      }
    }
    for (const Segment& sg : world) {
      const double len = std::hypot(sg.x1 - sg.x0, sg.y1 - sg.y0);
      for (double t = 0.0; t <= 1.0; t += 0.01 / len) {
        const int x = static_cast<int>(std::floor((sg.x0 + t * (sg.x1 - sg.x0) + 7.0) / 0.05));
        const int y = static_cast<int>(std::floor((sg.y0 + t * (sg.y1 - sg.y0) + 5.0) / 0.05));
        trinary[y * kW + x] = kOccupied;
      }
    }
    trinary_to_codes(trinary.data(), kW, kH, kOccupied, kFree, 0.05, LocalizerParams{}.field_sigma,
                     codes.data());
  }
  static constexpr std::uint8_t kFree = 0, kOccupied = 254, kMapUnknownCell = 255;
};

// Two 6 x 6 m rooms side by side, alike but for a box in the right-hand one (x > 0): a robot
// carried from one to the other at the same place in the room sees the same walls.
std::vector<Segment> twin_rooms() {
  return {{-6, -3, 6, -3},    {6, -3, 6, 3},      {6, 3, -6, 3},     {-6, 3, -6, -3},
          {0, -3, 0, 3},      {-5, -3, -5, -2},   {1, -3, 1, -2},    {-1.5, 3, -1.5, 2.2},
          {4.5, 3, 4.5, 2.2}, {4, -0.5, 5, -0.5}, {5, -0.5, 5, 0.5}, {5, 0.5, 4, 0.5},
          {4, 0.5, 4, -0.5}};
}

LaserScan scan_at(const Pose2& truth, const Pose2& odom, std::vector<float>& r,
                  strider::core::TimeNs t, const std::vector<Segment>& world = room()) {
  const std::size_t n = 361;
  r = cast(world, truth, n, -kPi / 2, kPi / (n - 1));
  LaserScan s;
  s.stamp = t;
  s.ranges = r.data();
  s.count = n;
  s.angle_min = -kPi / 2;
  s.angle_increment = kPi / (n - 1);
  s.odom = odom;
  s.has_odom = true;
  return s;
}

// A localizer on the twin rooms' map.
struct TwinRoomsLocalizer {
  std::vector<Segment> world = twin_rooms();
  RoomMap map{world, 6.0, 3.0};
  std::unique_ptr<MapLocalizer> loc = std::make_unique<MapLocalizer>();
  LocalizerParams p;
  std::vector<float> r;
  explicit TwinRoomsLocalizer(bool background, int global_every = 10) {
    p.max_points = 400;
    p.search_in_background = background;
    p.global_every = global_every;
    EXPECT_TRUE(loc->init(p, map.view()));
  }
  LaserScan scan(const Pose2& truth, const Pose2& odom, strider::core::TimeNs t) {
    return scan_at(truth, odom, r, t, world);
  }
  // One step of the walk: the truth and the odometry move alike.
  static void walk(Pose2& truth, Pose2& odom, const Pose2& step) {
    truth = compose(truth, step);
    odom = compose(odom, step);
  }
  // The localizer's pose is the truth, and so is the next scan's track from there.
  void expect_at(const Pose2& truth, const Pose2& odom, strider::core::TimeNs t) {
    EXPECT_LT(std::hypot(loc->pose().x - truth.x, loc->pose().y - truth.y), 0.05);
    EXPECT_NEAR(strider::core::wrap_angle(loc->pose().yaw - truth.yaw), 0.0, 0.02);
    const LocalizeResult res = loc->add_scan(scan(truth, odom, t));
    EXPECT_TRUE(res.localized);
    EXPECT_LT(std::hypot(res.pose.x - truth.x, res.pose.y - truth.y), 0.05);
  }
};

// Logged robots' odometry stalls: the pose repeats for a few scans while the robot turns on, then
// jumps to where it is. The catch-up is measured from the scan where it last moved (the scans
// matched the stalled part already); taken from the stale pose it would count that turn twice.
double heading_error_after_stalls(double stall_max, std::uint64_t& catch_ups) {
  auto slam = std::make_unique<Slam2D>();
  SlamParams p = small_params();
  p.odometry_stall_max = stall_max;
  EXPECT_TRUE(slam->init(p));
  Pose2 truth{-1.0, -2.5, 0.0}, odom{}, sent{};
  Pose2 first_truth{}, first_est{};
  double worst = 0.0;
  std::vector<float> r;
  for (int k = 0; k < 120; ++k) {
    const Pose2 step{0.05, 0.0, 0.1};  // 5 Hz scans, 0.5 rad/s
    if (k > 0) {
      truth = compose(truth, step);
      odom = compose(odom, step);
    }
    const bool stalled = k % 30 >= 20 && k % 30 < 24;  // four scans in every thirty
    if (!stalled) sent = odom;
    const LaserScan s =
        scan_at(truth, sent, r, static_cast<strider::core::TimeNs>(k) * 200'000'000 + 1);
    const ScanResult res = slam->add_scan(s);
    (void)slam->run_background(false);
    if (k == 0) {
      first_truth = truth;
      first_est = res.global;
      continue;
    }
    const Pose2 rel_truth = between(first_truth, truth), rel_est = between(first_est, res.global);
    worst = std::max(worst, std::fabs(strider::core::wrap_angle(rel_truth.yaw - rel_est.yaw)));
  }
  catch_ups = slam->counters().odom_catch_ups;
  return worst;
}

TEST(Slam2D, AStalledOdometrysCatchUpIsNotCountedTwice) {
  std::uint64_t catch_ups = 0;
  const double anchored = heading_error_after_stalls(2.0, catch_ups);
  EXPECT_EQ(catch_ups, 4U);
  EXPECT_LT(anchored, 0.02) << "worst heading error (rad), catch-up from the last fresh pose";
  const double naive = heading_error_after_stalls(0.0, catch_ups);
  EXPECT_EQ(catch_ups, 0U);
  EXPECT_GT(naive, 2.0 * anchored + 0.02) << "from the stale pose the turn is counted twice";
  std::printf("worst heading error: catch-up anchored %.4f rad, from the stale pose %.4f rad\n",
              anchored, naive);
}

TEST(MapLocalizer, FindsAnUnknownStartAndRecoversFromAPoseJump) {
  const RoomMap map;
  auto loc = std::make_unique<MapLocalizer>();
  LocalizerParams p;
  p.max_points = 400;
  ASSERT_TRUE(loc->init(p, map.view()));
  Pose2 truth{2.5, -1.0, 2.2};  // nothing tells the localizer where
  Pose2 odom{0.0, 0.0, 0.0};
  std::vector<float> r;
  LocalizeResult res = loc->add_scan(scan_at(truth, odom, r, 1));
  ASSERT_TRUE(res.localized);
  EXPECT_NEAR(res.pose.x, truth.x, 0.05);
  EXPECT_NEAR(res.pose.y, truth.y, 0.05);
  EXPECT_NEAR(strider::core::wrap_angle(res.pose.yaw - truth.yaw), 0.0, 0.02);
  // Drive on odometry that over-turns by 3 %: tracked on the map.
  for (int k = 1; k < 60; ++k) {
    const Pose2 step{0.05, 0.0, 0.03};
    truth = compose(truth, step);
    odom = compose(odom, Pose2{step.x, 0.0, step.yaw * 1.03});
    res = loc->add_scan(scan_at(truth, odom, r, k * 100'000'000LL));
    ASSERT_TRUE(res.localized) << k;
    EXPECT_LT(std::hypot(res.pose.x - truth.x, res.pose.y - truth.y), 0.05) << k;
  }
  EXPECT_EQ(loc->counters().global_searches, 1U);
  // Kidnapped: carried 3 m and turned, odometry unaware. Lost within a few scans, found again.
  truth = Pose2{-3.5, 2.0, -0.7};
  int found_after = -1;
  for (int k = 0; k < 40; ++k) {
    res = loc->add_scan(scan_at(truth, odom, r, (100 + k) * 100'000'000LL));
    if (k > 0 && res.localized && std::hypot(res.pose.x - truth.x, res.pose.y - truth.y) < 0.05) {
      found_after = k;
      break;
    }
  }
  EXPECT_GE(found_after, 1);
  EXPECT_LE(found_after, p.lost_after + p.global_every + 1);
  EXPECT_GE(loc->counters().relocalisations, 2U);
  EXPECT_GT(loc->counters().bad_fits, 0U);
}

// The robot's way: the global search runs in slices of headings in a background task while
// the scans go on arriving and the robot (here) goes on moving on its odometry; the pose found
// on the searched scan is carried to the newest one by the odometry since.
TEST(MapLocalizer, TheSearchInBackgroundSlicesFindsTheRobotWhereItIsNow) {
  const RoomMap map;
  auto loc = std::make_unique<MapLocalizer>();
  LocalizerParams p;
  p.max_points = 400;
  p.search_in_background = true;
  ASSERT_TRUE(loc->init(p, map.view()));
  Pose2 truth{2.5, -1.0, 2.2}, odom{1.0, 2.0, 0.3};
  std::vector<float> r;
  const Pose2 step{0.04, 0.0, 0.02};
  int slices = 0;
  Pose2 scanned{};  // where the newest scan was taken
  for (int k = 0; k < 40 && !loc->localized(); ++k) {
    scanned = truth;
    const LocalizeResult res = loc->add_scan(scan_at(truth, odom, r, (k + 1) * 100'000'000LL));
    EXPECT_FALSE(res.localized) << "the scan path searches nothing itself";
    ASSERT_TRUE(loc->searching()) << k;
    const bool found = loc->search_step(2);
    ++slices;
    EXPECT_EQ(found, loc->localized());
    truth = compose(truth, step);
    odom = compose(odom, step);
  }
  ASSERT_TRUE(loc->localized());
  EXPECT_EQ(slices, p.global_sectors / 2 + 1)
      << "two of the sectors per slice, then the refinement";
  EXPECT_FALSE(loc->searching());
  EXPECT_EQ(loc->counters().global_searches, 1U);
  EXPECT_EQ(loc->counters().relocalisations, 1U);
  // pose() is where the newest scan was taken, sixteen scans after the searched one.
  EXPECT_LT(std::hypot(loc->pose().x - scanned.x, loc->pose().y - scanned.y), 0.05);
  EXPECT_NEAR(strider::core::wrap_angle(loc->pose().yaw - scanned.yaw), 0.0, 0.02);
  // Tracking from there; a check every five scans of a pose that is right changes nothing.
  p.verify_every = 5;
  loc = std::make_unique<MapLocalizer>();
  ASSERT_TRUE(loc->init(p, map.view()));
  loc->set_pose(truth);
  for (int k = 0; k < 40; ++k) {
    const LocalizeResult res = loc->add_scan(scan_at(truth, odom, r, (60 + k) * 100'000'000LL));
    ASSERT_TRUE(res.localized) << k;
    EXPECT_LT(std::hypot(res.pose.x - truth.x, res.pose.y - truth.y), 0.05) << k;
    EXPECT_FALSE(loc->in_doubt()) << "a routine check is no doubt " << k;
    (void)loc->search_step(8);
    truth = compose(truth, step);
    odom = compose(odom, step);
  }
  EXPECT_GE(loc->counters().verifications, 3U);
  EXPECT_EQ(loc->counters().corrections, 0U);
  EXPECT_EQ(loc->counters().relocalisations, 0U);
}

// Kidnapped into the look-alike room: the walls still fit the old room well enough to track,
// but the fit drops (the box lands on free space), which starts a check; the map's best pose,
// in the other room, fits clearly better and the robot is moved there.
TEST(MapLocalizer, ACheckFindsAKidnappedRobotThatStillFitsALookAlikePlace) {
  TwinRoomsLocalizer f(true);
  auto& loc = f.loc;
  const LocalizerParams& p = f.p;
  Pose2 truth{-3.6, 0.1, 0.05}, odom{};
  loc->set_pose(truth);
  const Pose2 step{0.02, 0.0, 0.0};
  strider::core::TimeNs t = 0;
  for (int k = 0; k < 15; ++k) {
    const LocalizeResult res = loc->add_scan(f.scan(truth, odom, t += 100'000'000));
    ASSERT_TRUE(res.localized);
    EXPECT_LT(std::hypot(res.pose.x - truth.x, res.pose.y - truth.y), 0.05) << k;
    EXPECT_FALSE(loc->search_step(4)) << k;
    TwinRoomsLocalizer::walk(truth, odom, step);
  }
  EXPECT_EQ(loc->counters().verifications, 0U) << "a steady fit starts no check";
  truth.x += 6.0;  // the same place in the other room; the odometry saw nothing
  int found_after = -1;
  bool doubted = false;  // the check started by the drop puts the pose in doubt meanwhile
  for (int k = 0; k < 30; ++k) {
    const LocalizeResult res = loc->add_scan(f.scan(truth, odom, t += 100'000'000));
    EXPECT_TRUE(res.localized) << "tracking goes on meanwhile: the old room still fits " << k;
    doubted = doubted || loc->in_doubt();
    if (loc->search_step(4)) {
      found_after = k;
      break;
    }
    TwinRoomsLocalizer::walk(truth, odom, step);
  }
  ASSERT_GE(found_after, 0) << "never corrected";
  EXPECT_TRUE(doubted);
  EXPECT_FALSE(loc->in_doubt());
  EXPECT_LE(found_after, 4 + p.global_sectors / 4);
  EXPECT_EQ(loc->counters().corrections, 1U);
  f.expect_at(truth, odom, t += 100'000'000);
}

// One scan that fits the other room better (a glitch, a crowd in front of the scanner) starts a
// check, but the scans after it fit the tracked pose: the better place elsewhere is not
// confirmed on the newest scan and the robot is not moved.
TEST(MapLocalizer, ACheckIsNotTakenOnOneScanAlone) {
  TwinRoomsLocalizer f(true);
  auto& loc = f.loc;
  Pose2 truth{-3.6, 0.1, 0.05}, odom{};
  loc->set_pose(truth);
  const Pose2 step{0.02, 0.0, 0.0};
  strider::core::TimeNs t = 0;
  for (int k = 0; k < 40; ++k) {
    // Scan 15 only is taken as if from the same place in the other room.
    const Pose2 seen = k == 15 ? Pose2{truth.x + 6.0, truth.y, truth.yaw} : truth;
    const LocalizeResult res = loc->add_scan(f.scan(seen, odom, t += 100'000'000));
    EXPECT_TRUE(res.localized) << k;
    EXPECT_FALSE(loc->search_step(4)) << k;
    if (k != 15) {
      EXPECT_LT(std::hypot(res.pose.x - truth.x, res.pose.y - truth.y), 0.05) << k;
    }
    TwinRoomsLocalizer::walk(truth, odom, step);
  }
  EXPECT_EQ(loc->counters().verifications, 1U);
  EXPECT_EQ(loc->counters().unconfirmed, 1U);
  EXPECT_EQ(loc->counters().corrections, 0U);
}

// Lost where both rooms fit the scan alike: the localizer takes neither (a wrong one would send
// the robot into the wrong room) and stays lost; once the box is in view it is found.
TEST(MapLocalizer, ALookAlikePlaceLeavesTheRobotLostUntilTheScanTellsThemApart) {
  TwinRoomsLocalizer f(false, 1);
  auto& loc = f.loc;
  const Pose2 odom{};
  const Pose2 in_left{-3.0, 0.0, 0.0};  // facing the dividing wall: the box is behind it
  for (int k = 0; k < 3; ++k) {
    const LocalizeResult res = loc->add_scan(f.scan(in_left, odom, (k + 1) * 100'000'000LL));
    EXPECT_FALSE(res.localized) << k;
  }
  EXPECT_EQ(loc->counters().global_searches, 3U);
  EXPECT_EQ(loc->counters().ambiguous_searches, 3U);
  EXPECT_EQ(loc->counters().relocalisations, 0U);
  const Pose2 in_right{3.0, 0.0, 0.0};  // facing the box
  const LocalizeResult res = loc->add_scan(f.scan(in_right, odom, 400'000'000LL));
  ASSERT_TRUE(res.localized);
  EXPECT_LT(std::hypot(res.pose.x - in_right.x, res.pose.y - in_right.y), 0.05);
  EXPECT_EQ(loc->counters().relocalisations, 1U);
}

// What one scan cannot tell a person can: the operator's pose (a metre and a few degrees off)
// puts the lost robot in the right one of the look-alike rooms; a pose where the scan fits
// nowhere near is not taken.
TEST(MapLocalizer, AnOperatorsPoseSettlesALookAlikePlace) {
  TwinRoomsLocalizer f(true);
  auto& loc = f.loc;
  const Pose2 odom{};
  const Pose2 truth{-3.0, 0.0, 0.0};
  strider::core::TimeNs t = 0;
  auto run_search = [&] {
    bool found = false;
    for (int i = 0; i < 40 && loc->searching(); ++i) found = loc->search_step(4);
    return found;
  };
  (void)loc->add_scan(f.scan(truth, odom, t += 100'000'000));
  EXPECT_FALSE(run_search()) << "alike: neither room taken";
  EXPECT_EQ(loc->counters().ambiguous_searches, 1U);
  EXPECT_FALSE(loc->localized());
  // A hint in the wrong place (a wall stub's corner, facing away): nothing fits there.
  loc->set_hint({-5.5, -2.5, 2.5});
  (void)loc->add_scan(f.scan(truth, odom, t += 100'000'000));
  EXPECT_EQ(loc->search_kind(), SearchKind::kHint);
  EXPECT_FALSE(run_search());
  EXPECT_EQ(loc->counters().refused_hints, 1U);
  EXPECT_FALSE(loc->localized());
  loc->set_hint({-2.3, 0.6, 0.3});  // about right: 0.9 m and 17 degrees off
  (void)loc->add_scan(f.scan(truth, odom, t += 100'000'000));
  ASSERT_TRUE(run_search());
  EXPECT_EQ(loc->search_kind(), SearchKind::kHint);
  EXPECT_TRUE(loc->localized());
  EXPECT_EQ(loc->counters().operator_poses, 1U);
  f.expect_at(truth, odom, t += 100'000'000);
}

TEST(Carmen, ParsesFlaserAndRobotlaserAndNamesTheBadLine) {
  using strider::app::CarmenLog;
  std::string text = "# comment\nPARAM robot_x 0\nODOM 1 2 0.1 0 0 0 5.0 host 5.0\n";
  text += "FLASER 3 1.0 2.0 81.91 0 0 0 1.5 2.5 0.25 10.25 host 10.3\n";
  text +=
      "ROBOTLASER1 0 -1.57 3.14 0.0174 81.9 0.01 0 4 1 2 3 4 0 0.2 0 0 0 0 0 0 0 0 0 0 11.0 h "
      "11.0\n";
  CarmenLog log;
  std::string why;
  ASSERT_TRUE(strider::app::parse_carmen(text, log, why)) << why;
  ASSERT_EQ(log.scans.size(), 2U);
  EXPECT_EQ(log.odom_lines, 1U);
  EXPECT_EQ(log.scans[0].ranges.size(), 3U);
  EXPECT_DOUBLE_EQ(log.scans[0].odom_x, 1.5);
  EXPECT_DOUBLE_EQ(log.scans[0].stamp, 10.25);
  EXPECT_NEAR(log.scans[0].angle_increment, kPi / 2, 1e-12);
  EXPECT_NEAR(log.scans[1].laser_x, 0.2, 1e-12);
  EXPECT_NEAR(log.scans[1].angle_min, -1.57, 1e-12);
  EXPECT_FALSE(strider::app::parse_carmen("FLASER 3 1.0 2.0 0 0 0\nFLASER 2 1 2\n", log, why));
  EXPECT_EQ(why.rfind("line 1: FLASER", 0), 0U) << why;
  EXPECT_FALSE(strider::app::parse_carmen("\nFLASER 99999 1\n", log, why));
  EXPECT_EQ(why.rfind("line 2:", 0), 0U) << why;
  EXPECT_FALSE(strider::app::parse_carmen("FLASER 2 1 2 0 0 0 nan 0 0 1 h 1\n", log, why));
  EXPECT_FALSE(strider::app::parse_carmen("ODOM 1 2\n", log, why));
  EXPECT_FALSE(strider::app::parse_carmen("PARAM only\n", log, why));
}

TEST(SlamEval, TheBenchmarkMetricOnAKnownAnswer) {
  using strider::app::Relation;
  using strider::app::StampedPose;
  std::vector<StampedPose> t = {
      {1.0, {0, 0, 0}}, {2.0, {1.0, 0.0, 0.0}}, {5.0, {1.0, 1.0, kPi / 2}}};
  std::vector<Relation> r = {{1.0, 2.0, {1.1, 0.0, 0.0}},         // 0.1 m off, short
                             {2.0005, 5.0, {0.0, 1.0, kPi / 2}},  // exact, long; 0.5 ms off
                             {1.0, 9.0, {0, 0, 0}}};              // no pose at 9 s
  const auto ev = strider::app::evaluate_relations(t, r);
  EXPECT_EQ(ev.all.count, 2U);
  EXPECT_EQ(ev.unmatched, 1U);
  EXPECT_NEAR(ev.all.trans_mean, 0.05, 1e-9);
  EXPECT_NEAR(ev.short_ones.trans_mean, 0.1, 1e-9);
  EXPECT_NEAR(ev.long_ones.trans_mean, 0.0, 1e-9);
  EXPECT_NEAR(ev.all.trans_std, 0.05, 1e-9);
}

}  // namespace
