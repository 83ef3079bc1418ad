// The streaming LIDAR architecture: point ring, static grid, rolling grid, fits, chunking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/perception/chunker.hpp"
#include "strider/perception/plane_fit.hpp"
#include "strider/perception/pose_history.hpp"
#include "strider/perception/scan_projector.hpp"
#include "strider/perception/stream_map.hpp"

namespace strider::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;
using core::from_ms;

// A small world for tests: a 24 x 24 m static grid and a 4 x 4 x 1.5 m rolling grid.
StreamingParams small_params(std::size_t ring_points) {
  StreamingParams p;
  p.point_ring.seconds = 1.0;
  p.point_ring.scans_per_second = 1.0;
  p.point_ring.points_per_scan = static_cast<std::uint32_t>(ring_points);
  p.static_grid = {{-12, -12, -2}, {12, 12, 2}, 0.5};
  p.static_nodes = 20'000;
  p.rolling_grid = {{0, -2, -0.05}, {4, 2, 1.45}, 0.1};
  p.rolling_nodes = 24'000;
  p.chunk_overlap = 1.0;
  return p;
}

WorldPoint random_point(std::mt19937& rng, double cx, double cy, double half, core::TimeNs stamp) {
  std::uniform_real_distribution<double> u(-half, half);
  std::uniform_real_distribution<double> z(-0.2, 1.6);
  return {static_cast<float>(cx + u(rng)),
          static_cast<float>(cy + u(rng)),
          static_cast<float>(z(rng)),
          100.0F,
          stamp,
          1};
}

// Brute force: ring slots whose static cell overlaps the box.
std::set<std::uint32_t> brute_box(const StreamMap& m, const Box3& box) {
  std::set<std::uint32_t> out;
  std::uint32_t lo[3], hi[3];
  const StaticGrid& g = m.static_grid();
  if (!g.cell_range(box, lo, hi)) return out;
  const PointCodec& c = g.codec();
  for (std::uint32_t s = 0; s < m.ring().capacity(); ++s) {
    if (!m.ring().occupied(s)) continue;
    const std::uint64_t p = m.ring().packed(s);
    const std::uint32_t cx = static_cast<std::uint32_t>(c.qx(p) >> c.frac_bits());
    const std::uint32_t cy = static_cast<std::uint32_t>(c.qy(p) >> c.frac_bits());
    const std::uint32_t cz = static_cast<std::uint32_t>(c.qz(p) >> c.frac_bits());
    if (cx >= lo[0] && cx <= hi[0] && cy >= lo[1] && cy <= hi[1] && cz >= lo[2] && cz <= hi[2]) {
      out.insert(s);
    }
  }
  return out;
}

TEST(PointCodec, RoundTripsWithinAQuantumAndFindsTheCell) {
  PointCodec c;
  ASSERT_TRUE(c.init({{-200, -200, -5}, {200, 200, 5}, 0.5}));
  EXPECT_EQ(c.frac_bits(), 12);  // 10 + 10 + 5 cell bits leave 12 per axis in 63
  EXPECT_LT(c.quantum(), 0.00013);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-199.99, 199.99), z(-4.99, 4.99);
  for (int i = 0; i < 10000; ++i) {
    const double x = xy(rng), y = xy(rng), zz = z(rng);
    std::uint64_t p = 0;
    ASSERT_TRUE(c.encode(x, y, zz, p));
    EXPECT_NE(p, PointCodec::kEmpty);
    EXPECT_NEAR(c.x(p), x, c.quantum() * 0.5 + 1e-9);
    EXPECT_NEAR(c.y(p), y, c.quantum() * 0.5 + 1e-9);
    EXPECT_NEAR(c.z(p), zz, c.quantum() * 0.5 + 1e-9);
    const auto cx = static_cast<std::uint32_t>(std::floor((x + 200) / 0.5));
    const auto cy = static_cast<std::uint32_t>(std::floor((y + 200) / 0.5));
    const auto cz = static_cast<std::uint32_t>(std::floor((zz + 5) / 0.5));
    EXPECT_EQ(c.cell(p), c.cell_index(cx, cy, cz));
  }
  std::uint64_t p = 0;
  EXPECT_FALSE(c.encode(200.0, 0, 0, p));
  EXPECT_FALSE(c.encode(0, -200.01, 0, p));
  EXPECT_FALSE(c.encode(0, 0, 5.0, p));
  EXPECT_FALSE(c.encode(std::nan(""), 0, 0, p));
  EXPECT_FALSE(c.encode(0, std::numeric_limits<double>::infinity(), 0, p));
  // A grid too large for 63 bits at the minimum precision is refused.
  EXPECT_FALSE(c.init({{-1e4, -1e4, -1e3}, {1e4, 1e4, 1e3}, 0.01}));
}

TEST(StaticGrid, BoxQueriesEqualBruteForceAcrossRingWrap) {
  core::Arena arena("t");
  StreamMap m;
  ASSERT_TRUE(m.init(arena, small_params(4096)));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> c(-11, 11), w(0.1, 6.0);
  std::vector<WorldPoint> batch;
  core::TimeNs t = 0;
  std::uint64_t outside = 0;
  for (int round = 0; round < 14; ++round) {
    batch.clear();
    // Clustered points (like scans) around a moving centre, some outside the extent.
    const double cx = -10 + 1.5 * round, cy = 3 * std::sin(round);
    for (int i = 0; i < 1000; ++i) batch.push_back(random_point(rng, cx, cy, 3.0, t += 10'000));
    batch.push_back({50.0F, 0.0F, 0.0F, 1.0F, t, 1});
    for (const WorldPoint& pt : batch) {
      outside +=
          (pt.x < -12 || pt.x >= 12 || pt.y < -12 || pt.y >= 12 || pt.z < -2 || pt.z >= 2) ? 1 : 0;
    }
    m.ingest(batch.data(), batch.size());
    ASSERT_TRUE(m.static_grid().check_invariants(m.ring(), m.oldest_slot())) << round;
    for (int q = 0; q < 6; ++q) {
      Box3 b;
      b.min[0] = c(rng), b.min[1] = c(rng), b.min[2] = -1.0;
      b.max[0] = b.min[0] + w(rng), b.max[1] = b.min[1] + w(rng), b.max[2] = 1.0 + w(rng) / 4;
      core::Arena qa("q");
      core::FixedVector<std::uint32_t> out;
      ASSERT_TRUE(out.init(qa, 8192));
      ASSERT_TRUE(m.static_grid().query_box(b, m.ring().links(), out));
      const std::set<std::uint32_t> got(out.begin(), out.end());
      EXPECT_EQ(got.size(), out.size()) << "a slot listed twice";
      EXPECT_EQ(got, brute_box(m, b)) << "round " << round << " query " << q;
      // Superset: every point inside the box is listed.
      const PointCodec& codec = m.static_grid().codec();
      for (std::uint32_t s = 0; s < m.ring().capacity(); ++s) {
        if (!m.ring().occupied(s)) continue;
        const std::uint64_t p = m.ring().packed(s);
        const double x = codec.x(p), y = codec.y(p), z = codec.z(p);
        if (x >= b.min[0] && x < b.max[0] && y >= b.min[1] && y < b.max[1] && z >= b.min[2] &&
            z < b.max[2]) {
          EXPECT_TRUE(got.count(s) == 1) << "point " << s << " inside the box is missing";
        }
      }
    }
  }
  EXPECT_GT(m.counters().evicted, 8000U);  // the ring wrapped several times
  EXPECT_EQ(m.counters().outside, outside);
  EXPECT_GT(outside, 14U);
  EXPECT_EQ(m.size(), m.ring().capacity());
  // A query buffer too small says so and keeps what fitted.
  core::Arena qa("q");
  core::FixedVector<std::uint32_t> small;
  ASSERT_TRUE(small.init(qa, 10));
  Box3 all{{-12, -12, -2}, {12, 12, 2}};
  EXPECT_FALSE(m.static_grid().query_box(all, m.ring().links(), small));
  EXPECT_EQ(small.size(), 10U);
}

TEST(StaticGrid, EvictionKeepsListsConsistentThroughGapsAndPoolExhaustion) {
  core::Arena arena("t");
  StreamingParams p = small_params(2048);
  p.static_nodes = 40;  // far fewer voxels than the points cover
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  std::mt19937 rng(5);
  core::TimeNs t = 0;
  std::vector<WorldPoint> batch;
  for (int round = 0; round < 20; ++round) {
    batch.clear();
    for (int i = 0; i < 700; ++i)
      batch.push_back(random_point(rng, 0, 0, 6.0, t += PointRing::kStampUnit));
    // Every few rounds the robot "stands still" for minutes: the time base page closes.
    if (round % 4 == 3) t += 36'621 * 1000 * PointRing::kStampUnit;  // ~10 minutes
    m.ingest(batch.data(), batch.size());
    ASSERT_TRUE(m.static_grid().check_invariants(m.ring(), m.oldest_slot())) << round;
    EXPECT_LE(m.static_grid().nodes_used(), 40U);
  }
  EXPECT_GT(m.counters().pool_drops, 0U);
  EXPECT_GT(m.counters().page_skips, 0U);
  EXPECT_EQ(m.static_grid().pool_exhausted(), m.counters().pool_drops);
  EXPECT_EQ(m.counters().offered, m.counters().stored + m.counters().pool_drops);
  // Stamps survive the gaps: every stored stamp is an offered one (whole units) plus the half
  // unit the ring adds to centre its rounding.
  for (std::uint32_t s = 0; s < m.ring().capacity(); ++s) {
    if (!m.ring().occupied(s)) continue;
    EXPECT_EQ((m.ring().stamp(s) - PointRing::kStampUnit / 2) % PointRing::kStampUnit, 0) << s;
    EXPECT_EQ(m.ring().sensor(s), 1);
    EXPECT_EQ(m.ring().intensity(s), 100);
  }
}

TEST(StaticGrid, StampsComeBackAtTheirResolution) {
  core::Arena arena("t");
  StreamMap m;
  ASSERT_TRUE(m.init(arena, small_params(4096)));
  std::vector<WorldPoint> pts;
  const core::TimeNs t0 = 123'456'789'000LL;
  for (int i = 0; i < 3000; ++i) {
    pts.push_back({0.1F, 0.2F, 0.3F, 7.0F, t0 + i * 17'361LL, 2});  // Hokuyo step time
  }
  ASSERT_EQ(m.ingest(pts.data(), pts.size()), pts.size());
  for (std::uint32_t s = 0; s < 3000; ++s) {
    EXPECT_NEAR(static_cast<double>(m.ring().stamp(s)), static_cast<double>(pts[s].stamp),
                PointRing::kStampUnit / 2 + 1);
  }
}

// Compares every logical cell of two rolling grids: counts, moments and (optionally) fits.
void expect_same_grid(const RollingGrid& a, const RollingGrid& b, bool fits, const char* what) {
  ASSERT_EQ(a.gx0(), b.gx0());
  ASSERT_EQ(a.gy0(), b.gy0());
  int diffs = 0;
  for (int lx = 0; lx < a.nx(); ++lx) {
    for (int ly = 0; ly < a.ny(); ++ly) {
      for (int lz = 0; lz < a.nz(); ++lz) {
        const RollingGrid::Node* na = a.node_at(lx, ly, lz);
        const RollingGrid::Node* nb = b.node_at(lx, ly, lz);
        if ((na == nullptr) != (nb == nullptr)) {
          ++diffs;
          continue;
        }
        if (na == nullptr) continue;
        bool same = na->m.count == nb->m.count;
        for (int i = 0; i < 3; ++i) same = same && na->m.s1[i] == nb->m.s1[i];
        for (int i = 0; i < 6; ++i) same = same && na->m.s2[i] == nb->m.s2[i];
        if (fits) {
          for (int r = 0; r < RollingGrid::kRadii; ++r) {
            same = same && na->fit[r].surface == nb->fit[r].surface &&
                   na->fit[r].n[0] == nb->fit[r].n[0] && na->fit[r].n[1] == nb->fit[r].n[1] &&
                   na->fit[r].n[2] == nb->fit[r].n[2];
          }
        }
        if (!same) ++diffs;
      }
    }
  }
  EXPECT_EQ(diffs, 0) << what;
}

TEST(RollingGrid, RolledGridEqualsGridBuiltFromScratch) {
  core::Arena arena("t");
  StreamingParams p = small_params(60'000);
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  RollingGrid scratch;
  ASSERT_TRUE(scratch.init(arena, p.rolling_grid, p.rolling_nodes, p.alpha, p.planes));
  std::mt19937 rng(21);
  std::vector<WorldPoint> batch;
  core::TimeNs t = 0;
  // Fill the area, then wander: random steps of both signs, diagonals, steps beyond the alpha
  // bound (clamped) and jumps beyond the grid (rebuilt); points keep streaming in (and the ring
  // keeps evicting) between moves, inside and outside the rolling grid.
  for (int i = 0; i < 50'000; ++i) batch.push_back(random_point(rng, 0, 0, 8.0, t += 1000));
  m.ingest(batch.data(), batch.size());
  RollingGrid& g = m.rolling();
  double cx = 0, cy = 0;
  g.move_to(cx, cy, m.static_grid(), m.ring());
  g.update_fits();
  std::uniform_real_distribution<double> step(-1.2, 1.2);
  std::uniform_int_distribution<int> kind(0, 9);
  for (int k = 0; k < 40; ++k) {
    const int what = kind(rng);
    if (what == 0) {
      cx = std::clamp(cx + 3 * step(rng), -6.0, 6.0);  // far: a clamped roll
    } else if (what == 1) {
      cx = -cx, cy = -cy;  // a jump across the grid: rebuilt
    } else {
      cx = std::clamp(cx + step(rng), -6.0, 6.0);
      cy = std::clamp(cy + step(rng), -6.0, 6.0);
    }
    batch.clear();
    for (int i = 0; i < 3000; ++i) batch.push_back(random_point(rng, cx, cy, 3.0, t += 1000));
    m.ingest(batch.data(), batch.size());
    g.move_to(cx, cy, m.static_grid(), m.ring());
    g.update_fits();
    ASSERT_TRUE(g.check_invariants()) << k;
    ASSERT_FALSE(g.degraded());
    scratch.rebuild(g.gx0(), g.gy0(), m.static_grid(), m.ring());
    scratch.fit_all();
    expect_same_grid(g, scratch, true, "after move");
  }
  EXPECT_GT(g.counters().rolls_x, 20U);
  EXPECT_GT(g.counters().rolls_y, 20U);
  EXPECT_GT(g.counters().clamped_moves, 0U);
  EXPECT_GT(g.counters().resets, 0U);
  EXPECT_GT(m.counters().evicted, 0U);
}

TEST(RollingGrid, RollsStayWithinTheAlphaBoundAndInvalidateOnlyLeavingSlices) {
  core::Arena arena("t");
  StreamingParams p = small_params(200'000);
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  std::mt19937 rng(2);
  std::vector<WorldPoint> batch;
  for (int i = 0; i < 150'000; ++i) batch.push_back(random_point(rng, 0, 0, 9.0, i * 1000LL));
  m.ingest(batch.data(), batch.size());
  RollingGrid& g = m.rolling();
  g.move_to(0, 0, m.static_grid(), m.ring());
  const int nx = g.nx();
  EXPECT_EQ(g.max_shift(0), 10);  // (1 - 0.75) * 40 cells
  // Slice lists: logical x slice 7 holds exactly the nodes with lx == 7.
  std::uint32_t in_slice = 0;
  for (int ly = 0; ly < g.ny(); ++ly) {
    for (int lz = 0; lz < g.nz(); ++lz) in_slice += g.node_at(7, ly, lz) != nullptr ? 1 : 0;
  }
  EXPECT_EQ(g.slice_count(0, 7), in_slice);
  const std::uint32_t kept_slice = g.slice_count(0, 7);
  const std::uint64_t before = g.counters().slices_invalidated;
  const std::int64_t gx = g.gx0();
  g.move_to(0.3, 0, m.static_grid(), m.ring());  // 3 cells
  EXPECT_EQ(g.gx0(), gx + 3);
  EXPECT_EQ(g.counters().slices_invalidated - before, 3U);
  EXPECT_EQ(g.slice_count(0, 4), kept_slice);    // the old slice 7, not touched
  g.move_to(2.0, 0, m.static_grid(), m.ring());  // 17 cells asked, 10 allowed
  EXPECT_EQ(g.gx0(), gx + 13);
  EXPECT_GE(g.counters().clamped_moves, 1U);
  EXPECT_LT(g.counters().slices_invalidated - before, static_cast<std::uint64_t>(nx));
}

TEST(RollingGrid, FitsPerRollFollowTheNewRegionNotTheGrid) {
  core::Arena arena("t");
  StreamingParams p = small_params(300'000);
  p.rolling_grid = {{0, -4, -0.05}, {8, 4, 1.45}, 0.1};  // the default 80 x 80 x 15 grid
  p.rolling_nodes = 96'000;
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  std::mt19937 rng(8);
  std::vector<WorldPoint> batch;
  for (int i = 0; i < 280'000; ++i) batch.push_back(random_point(rng, 0, 0, 10.0, i * 1000LL));
  m.ingest(batch.data(), batch.size());
  RollingGrid& g = m.rolling();
  g.move_to(0, 0, m.static_grid(), m.ring());
  const std::uint32_t all = g.update_fits();
  EXPECT_EQ(all, g.nodes_used());
  EXPECT_EQ(g.update_fits(), 0U) << "nothing changed: nothing refitted";
  auto fits_for_roll = [&](double dx) {
    g.move_to(g.gx0() * 0.1 + 4.0 + dx, 0, m.static_grid(), m.ring());
    return g.update_fits();
  };
  const std::uint32_t f2 = fits_for_roll(0.2);   // 2 slices enter
  const std::uint32_t f10 = fits_for_roll(1.0);  // 10 slices
  const std::uint32_t f20 = fits_for_roll(2.0);  // 20 slices (the alpha bound)
  const double per_slice = static_cast<double>(all) / g.nx();
  // Refits: the entered slices, the k_max = 4 slices next to them, and the 4 at the trailing
  // edge (they lost neighbours).
  EXPECT_NEAR(f2, per_slice * (2 + 4 + 4), per_slice * 2);
  EXPECT_NEAR(f10, per_slice * (10 + 4 + 4), per_slice * 2);
  EXPECT_NEAR(f20, per_slice * (20 + 4 + 4), per_slice * 2);
  EXPECT_LT(f20, all / 2);
}

TEST(RollingGrid, InventoryExhaustionIsCountedAndRepairedByTheNextMove) {
  core::Arena arena("t");
  StreamingParams p = small_params(50'000);
  p.rolling_nodes = 500;
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  std::mt19937 rng(4);
  std::vector<WorldPoint> batch;
  for (int i = 0; i < 40'000; ++i) batch.push_back(random_point(rng, 0, 0, 4.0, i * 1000LL));
  m.ingest(batch.data(), batch.size());
  RollingGrid& g = m.rolling();
  g.move_to(0, 0, m.static_grid(), m.ring());
  EXPECT_TRUE(g.degraded());
  EXPECT_GT(g.counters().inventory_exhausted, 0U);
  EXPECT_EQ(g.nodes_used(), 500U);
  EXPECT_TRUE(g.check_invariants());
  // Live points are ignored while degraded; the next move rebuilds.
  m.ingest(batch.data(), 1000);
  g.move_to(0.1, 0, m.static_grid(), m.ring());
  EXPECT_GE(g.counters().resets, 1U);
  EXPECT_TRUE(g.check_invariants());
}

// Points on a plane through (cx, cy, cz) with normal n, 1 cm Gaussian noise along it.
void plane_points(std::vector<WorldPoint>& out, std::mt19937& rng, const double c[3],
                  const double n[3], double half, int count) {
  double u[3], v[3];
  const double a[3] = {std::fabs(n[0]) < 0.9 ? 1.0 : 0.0, std::fabs(n[0]) < 0.9 ? 0.0 : 1.0, 0};
  u[0] = a[1] * n[2] - a[2] * n[1], u[1] = a[2] * n[0] - a[0] * n[2],
  u[2] = a[0] * n[1] - a[1] * n[0];
  const double un = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (double& x : u) x /= un;
  v[0] = n[1] * u[2] - n[2] * u[1], v[1] = n[2] * u[0] - n[0] * u[2],
  v[2] = n[0] * u[1] - n[1] * u[0];
  std::uniform_real_distribution<double> s(-half, half);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < count; ++i) {
    const double a1 = s(rng), a2 = s(rng), e = noise(rng);
    out.push_back({static_cast<float>(c[0] + a1 * u[0] + a2 * v[0] + e * n[0]),
                   static_cast<float>(c[1] + a1 * u[1] + a2 * v[1] + e * n[1]),
                   static_cast<float>(c[2] + a1 * u[2] + a2 * v[2] + e * n[2]), 1.0F,
                   static_cast<core::TimeNs>(i) * 1000, 1});
  }
}

TEST(PlaneFits, NormalsMatchAnalyticPlanesWithNoise) {
  struct Case {
    double n[3];
    Surface expect;
  };
  const double s = std::sqrt(0.5);
  const Case cases[] = {{{0, 0, 1}, Surface::kHorizontal},
                        {{1, 0, 0}, Surface::kVertical},
                        {{s, s, 0}, Surface::kVertical},
                        {{0, s, s}, Surface::kSloped}};
  for (const Case& cs : cases) {
    core::Arena arena("t");
    StreamingParams p = small_params(100'000);
    StreamMap m;
    ASSERT_TRUE(m.init(arena, p));
    std::mt19937 rng(9);
    std::vector<WorldPoint> pts;
    const double c[3] = {0.03, 0.02, 0.7};
    plane_points(pts, rng, c, cs.n, 1.4, 60'000);
    m.ingest(pts.data(), pts.size());
    RollingGrid& g = m.rolling();
    g.move_to(0, 0, m.static_grid(), m.ring());
    g.fit_all();
    for (int r = 0; r < RollingGrid::kRadii; ++r) {
      std::vector<double> err;
      int right_class = 0;
      for (int lx = 6; lx < g.nx() - 6; ++lx) {
        for (int ly = 6; ly < g.ny() - 6; ++ly) {
          for (int lz = 0; lz < g.nz(); ++lz) {
            const RollingGrid::Node* nd = g.node_at(lx, ly, lz);
            if (nd == nullptr || nd->m.count < 3) continue;
            const PlaneFit& f = nd->fit[r];
            double v[3];
            f.normal(v);
            const double dot = std::fabs(v[0] * cs.n[0] + v[1] * cs.n[1] + v[2] * cs.n[2]);
            err.push_back(std::acos(std::min(dot, 1.0)) * 180.0 / kPi);
            right_class += f.surface == cs.expect ? 1 : 0;
          }
        }
      }
      ASSERT_GT(err.size(), 50U);
      std::sort(err.begin(), err.end());
      const double median = err[err.size() / 2];
      EXPECT_LT(median, r == 0 ? 3.0 : 1.5)
          << "radius " << r << " normal " << cs.n[0] << "," << cs.n[1] << "," << cs.n[2];
      EXPECT_GT(right_class, static_cast<int>(err.size() * 9 / 10)) << "radius " << r;
    }
  }
}

TEST(PlaneFits, LinesAndBlobsAreNotPlanes) {
  const PlaneParams pp;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  auto fit_of = [&](auto gen) {
    double n = 0, s1[3] = {0, 0, 0}, s2[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 400; ++i) {
      double p[3];
      gen(p);
      n += 1;
      for (int k = 0; k < 3; ++k) s1[k] += p[k];
      s2[0] += p[0] * p[0], s2[1] += p[0] * p[1], s2[2] += p[0] * p[2];
      s2[3] += p[1] * p[1], s2[4] += p[1] * p[2], s2[5] += p[2] * p[2];
    }
    return fit_plane(n, s1, s2, pp);
  };
  const PlaneFit line = fit_of([&](double p[3]) {
    const double t = u(rng);
    p[0] = t + noise(rng), p[1] = 0.5 * t + noise(rng), p[2] = 1.0 + noise(rng);
  });
  EXPECT_EQ(line.surface, Surface::kLinear);
  const PlaneFit blob = fit_of([&](double p[3]) { p[0] = u(rng), p[1] = u(rng), p[2] = u(rng); });
  EXPECT_EQ(blob.surface, Surface::kNonPlanar);
  const PlaneFit floor =
      fit_of([&](double p[3]) { p[0] = u(rng), p[1] = u(rng), p[2] = noise(rng); });
  EXPECT_EQ(floor.surface, Surface::kHorizontal);
  EXPECT_GT(floor.nz(), 0.999);
  double few_s1[3] = {0, 0, 0}, few_s2[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(fit_plane(3, few_s1, few_s2, pp).surface, Surface::kUnknown);
}

TEST(PlaneFits, EigenDecompositionOfKnownMatrices) {
  // diag(3, 1, 2) rotated about z by 30 degrees.
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const double a[6] = {3 * c * c + 1 * s * s, (3 - 1) * c * s, 0, 3 * s * s + 1 * c * c, 0, 2};
  double ev[3], v[3];
  symmetric_eigen3(a, ev, v);
  EXPECT_NEAR(ev[0], 1, 1e-12);
  EXPECT_NEAR(ev[1], 2, 1e-12);
  EXPECT_NEAR(ev[2], 3, 1e-12);
  EXPECT_NEAR(std::fabs(v[0] * -s + v[1] * c), 1.0, 1e-12);
  // Nearly flat: the smallest eigenvalue is tiny against the others.
  const double flat[6] = {1, 0, 0, 1, 0, 1e-10};
  symmetric_eigen3(flat, ev, v);
  EXPECT_NEAR(ev[0], 1e-10, 1e-15);
  EXPECT_NEAR(std::fabs(v[2]), 1.0, 1e-9);
}

TEST(Chunker, ChunksTrailTheRobotEveryOverlapAndNeverWhileStill) {
  core::Arena arena("t");
  Chunker ch;
  const double t_min = 8.0 * std::sqrt(2.0) / 2.0;
  ASSERT_TRUE(ch.init(arena, 32, 2.0, t_min));
  std::vector<double> centres;
  double cx = 0, cy = 0;
  for (int i = 0; i <= 3000; ++i) {  // 30 m straight along x in 1 cm steps
    const double x = i * 0.01;
    if (ch.update(x, 0, cx, cy)) {
      centres.push_back(cx);
      EXPECT_GT(x - cx, t_min - 0.011);  // the chunk is behind the robot by t_min
      EXPECT_LT(x - cx, t_min + 0.011);
    }
  }
  ASSERT_EQ(centres.size(), 13U);  // 0, 2, ..., 24: chunks up to 30 - t_min
  for (std::size_t i = 0; i < centres.size(); ++i) EXPECT_NEAR(centres[i], 2.0 * i, 1e-9);
  for (int i = 0; i < 500; ++i) EXPECT_FALSE(ch.update(30.0, 0, cx, cy));  // standing still
  // Diagonal: centres stay t_olap apart.
  Chunker d;
  ASSERT_TRUE(d.init(arena, 32, 2.0, t_min));
  double px = 0, py = 0;
  bool first = true;
  for (int i = 0; i <= 3000; ++i) {
    if (d.update(i * 0.007, i * 0.007, cx, cy)) {
      if (!first) {
        EXPECT_NEAR(std::hypot(cx - px, cy - py), 2.0, 1e-9);
      }
      px = cx, py = cy, first = false;
    }
  }
  EXPECT_FALSE(first);
  // A jump (relocalisation) starts over instead of inventing a path.
  EXPECT_FALSE(d.update(500, 500, cx, cy));
  EXPECT_EQ(d.jumps(), 1U);
}

TEST(StreamMap, ChunksComeFromTheRobotPathAndReuseTheOverlap) {
  core::Arena arena("t");
  StreamingParams p = small_params(400'000);
  p.rolling_grid = {{0, -4, -0.05}, {8, 4, 1.45}, 0.1};
  p.rolling_nodes = 96'000;
  p.chunk_overlap = 2.0;
  p.static_grid = {{-40, -40, -2}, {40, 40, 2}, 0.5};
  p.static_nodes = 100'000;
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  std::mt19937 rng(6);
  std::vector<WorldPoint> batch;
  core::TimeNs t = 0;
  int chunks = 0;
  for (int step = 0; step < 300; ++step) {  // 30 m along x at 10 cm steps
    const double x = step * 0.1;
    batch.clear();
    // What the sensors see: the space around the robot, ahead of the trailing chunk.
    for (int i = 0; i < 1500; ++i) batch.push_back(random_point(rng, x, 0, 1.5, t += 1000));
    m.ingest(batch.data(), batch.size());
    if (m.update(x, 0, t)) {
      ++chunks;
      const ChunkInfo& c = m.last_chunk();
      EXPECT_EQ(c.sequence, static_cast<std::uint64_t>(chunks));
      EXPECT_FALSE(c.degraded);
      EXPECT_NEAR(c.cx, 2.0 * (chunks - 1), 1e-9);
      EXPECT_GT(x - c.cx, 8.0 * std::sqrt(2.0) / 2.0);
      if (chunks == 1) {
        EXPECT_TRUE(c.rebuilt);
        EXPECT_EQ(c.fits, c.occupied);
      } else {
        EXPECT_FALSE(c.rebuilt);
        EXPECT_EQ(c.entered_cells, 20U * 80U * 15U);  // one 2 m x roll
        // Entered slices (20 of 80) plus 4 on each side of the seams: about 35 % of the grid.
        EXPECT_GT(c.fits, 0U);
        EXPECT_LT(c.fits, c.occupied / 2) << "chunk " << chunks;
      }
      ASSERT_TRUE(m.rolling().check_invariants());
    }
  }
  while (m.chunk_in_progress()) chunks += m.update(29.9, 0, t) ? 1 : 0;
  EXPECT_EQ(chunks, 13);  // centres 0, 2, ..., 24 m: the last one t_min behind 29.9 m
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(m.update(29.9, 0, t));
}

TEST(StreamMap, ChunksBuiltInSmallStepsWithLivePointsMatchAGridBuiltAtOnce) {
  core::Arena arena("t");
  StreamingParams p = small_params(120'000);
  p.static_grid = {{-40, -40, -2}, {40, 40, 2}, 0.5};
  p.static_nodes = 60'000;
  p.chunk_step.max_refill_points = 4000;  // a chunk takes many cycles
  p.chunk_step.max_fits = 150;
  StreamMap m;
  ASSERT_TRUE(m.init(arena, p));
  RollingGrid scratch;
  ASSERT_TRUE(scratch.init(arena, p.rolling_grid, p.rolling_nodes, p.alpha, p.planes));
  std::mt19937 rng(17);
  std::vector<WorldPoint> batch;
  core::TimeNs t = 0;
  int chunks = 0, max_steps = 0;
  for (int step = 0; step < 900; ++step) {  // 18 m along a wavy path, 2 cm per cycle
    const double x = step * 0.02, y = std::sin(x * 0.4);
    batch.clear();
    // Points everywhere around the robot, so live ones land in the chunk while it is built
    // and the ring evicts points of the chunk too.
    for (int i = 0; i < 300; ++i) batch.push_back(random_point(rng, x - 2.0, y, 4.0, t += 1000));
    m.ingest(batch.data(), batch.size());
    if (!m.update(x, y, t)) continue;
    ++chunks;
    max_steps = std::max(max_steps, static_cast<int>(m.last_chunk().steps));
    const RollingGrid& g = m.rolling();
    ASSERT_TRUE(g.check_invariants());
    scratch.rebuild(g.gx0(), g.gy0(), m.static_grid(), m.ring());
    expect_same_grid(g, scratch, false, "stepwise chunk");
  }
  EXPECT_GE(chunks, 6);
  EXPECT_GT(max_steps, 5) << "the small budgets did spread the chunks over cycles";
  EXPECT_GT(m.counters().evicted, 0U);
}

TEST(PoseHistory, InterpolatesExtrapolatesAndClamps) {
  core::Arena arena("t");
  PoseHistory h;
  ASSERT_TRUE(h.init(arena, 8));
  h.push(0, {0, 0, 3.0});
  h.push(100, {1, 2, -3.0});  // yaw crosses +-pi: interpolate the short way
  h.push(100, {9, 9, 9});     // repeated stamp: ignored
  core::Pose2 q = h.at(50);
  EXPECT_DOUBLE_EQ(q.x, 0.5);
  EXPECT_DOUBLE_EQ(q.y, 1.0);
  EXPECT_NEAR(std::fabs(q.yaw), kPi, 1e-9);
  q = h.at(150);  // extrapolated
  EXPECT_DOUBLE_EQ(q.x, 1.5);
  EXPECT_EQ(h.extrapolated(), 1U);
  q = h.at(-10);
  EXPECT_DOUBLE_EQ(q.x, 0.0);
  q = h.at(100 + PoseHistory::kMaxExtrapolation + 1);
  EXPECT_DOUBLE_EQ(q.x, 1.0);
  EXPECT_EQ(h.clamped(), 2U);
  for (int i = 2; i < 20; ++i) h.push(i * 100, {static_cast<double>(i), 0, 0});
  EXPECT_EQ(h.size(), 8U);
  EXPECT_DOUBLE_EQ(h.at(1650).x, 16.5);
}

TEST(ScanProjector, DeskewsEachPointWithThePoseAtItsTime) {
  core::Arena arena("t");
  PoseHistory h;
  ASSERT_TRUE(h.init(arena, 16));
  // The robot turns at 2 rad/s while a 1 s scan is taken (exaggerated).
  for (int i = 0; i <= 10; ++i) h.push(from_ms(i * 100), {0.3 * i * 0.1, 0, 2.0 * i * 0.1});
  hal::LaserScannerInfo info;
  info.steps = 5;
  info.angle_min = 0;
  info.angle_increment = 0;
  info.range_min = 0.1F;
  info.range_max = 30.0F;
  info.time_increment = from_ms(250);
  float ranges[5] = {2, 2, 2, 2, 2};
  hal::LaserScan scan;
  scan.stamp = 0;
  scan.count = 5;
  scan.ranges = {ranges, 5};
  ScanProjector pr;
  ASSERT_TRUE(pr.init(arena, 16));
  const core::Pose3 mount = core::Pose3::from_xyz_rpy(0.1, 0, 1.0, 0, 0, 0);
  ASSERT_EQ(pr.add_scan(info, scan, h, mount, 3), 5U);
  for (int i = 0; i < 5; ++i) {
    const double t = i * 0.25, yaw = 2.0 * t, x = 0.3 * t;
    const WorldPoint& w = pr.points()[static_cast<std::size_t>(i)];
    EXPECT_NEAR(w.x, x + 2.1 * std::cos(yaw), 1e-5) << i;
    EXPECT_NEAR(w.y, 2.1 * std::sin(yaw), 1e-5) << i;
    EXPECT_NEAR(w.z, 1.0, 1e-6);
    EXPECT_EQ(w.stamp, from_ms(250 * i));
  }
}

TEST(ScanGate, KeepsScansOnlyAfterEnoughMotion) {
  ScanGate g(MotionGate{0.05, 0.1});
  EXPECT_TRUE(g.accept({0, 0, 0}));
  EXPECT_FALSE(g.accept({0.01, 0, 0}));
  EXPECT_FALSE(g.accept({0.04, 0, 0.05}));
  EXPECT_TRUE(g.accept({0.06, 0, 0}));
  EXPECT_TRUE(g.accept({0.06, 0, 0.2}));  // turning in place counts as motion
  EXPECT_EQ(g.accepted(), 3U);
  EXPECT_EQ(g.rejected(), 2U);
}

TEST(ViewGate, KeepsFramesAfterTheCameraMovedTurnedOrTheRefresh) {
  ViewGate g;
  g.configure(MotionGate{0.05, 0.035}, from_ms(1000));
  const auto at = [](double x, double z, double pitch, double yaw) {
    return core::Pose3::from_xyz_rpy(x, 0.0, z, 0.0, pitch, yaw);
  };
  EXPECT_TRUE(g.accept(at(0, 0.5, 0, 0), from_ms(0)));
  EXPECT_FALSE(g.accept(at(0.02, 0.5, 0, 0.01), from_ms(33)));
  EXPECT_TRUE(g.accept(at(0, 0.56, 0, 0), from_ms(66)));     // raised: 3D motion counts
  EXPECT_TRUE(g.accept(at(0, 0.56, 0.05, 0), from_ms(99)));  // tilted, the base standing
  EXPECT_FALSE(g.accept(at(0, 0.56, 0.05, 0), from_ms(500)));
  EXPECT_TRUE(g.accept(at(0, 0.56, 0.05, 0), from_ms(1099)));  // the refresh
  EXPECT_EQ(g.accepted(), 4U);
  EXPECT_EQ(g.rejected(), 2U);
  ViewGate motion_only;
  motion_only.configure(MotionGate{0.05, 0.035}, 0);
  EXPECT_TRUE(motion_only.accept(at(0, 0, 0, 0), from_ms(0)));
  EXPECT_FALSE(motion_only.accept(at(0, 0, 0, 0), from_ms(100000)));
}

}  // namespace
}  // namespace strider::perception
