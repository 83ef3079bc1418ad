// Streaming LIDAR architecture figures (issue 4), one core, on the same points for every method:
//   * a coronal UTM-30LX stream along the simulated office corridor (0.3 m/s, 40 Hz, one pass);
//   * HDL-64-like sweeps (64 channels, -24.8..+2 deg, 2083 azimuths: 133,312 rays) along a lane
//     of the simulated hall (24 x 18 x 5 m, pillars, clutter), with 1 cm range noise and the
//     surfaces' true normals.
// Ours: ingest (ring + static grid + rolling grid + moments), rolls, chunk moves and plane fits
// with the default parameters. Side by side, when installed: OctoMap (endpoint updateNode and
// insertPointCloud) and PCL (octree insertion, NormalEstimation k = 20).
//   build/host/tests/bench/strider_bench_stream [--quick]
// The last line is machine-readable.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_stream_compare.hpp"
#include "strider/app/config.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_sensors.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "strider/perception/scan_projector.hpp"
#include "strider/perception/stream_map.hpp"

namespace {

using namespace strider;
using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

const char* kMission = STRIDER_SOURCE_DIR "/config/missions/office.yaml";
const char* kHall = STRIDER_SOURCE_DIR "/config/worlds/hall.yaml";

double ns_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Truth {
  float n[3];
  bool planar;  // on a flat face, not within 5 cm of its edges (the truth there is ambiguous)
};

struct SweepData {
  std::vector<perception::WorldPoint> points;
  std::vector<Truth> truth;
  bench::P3 origin{};
};

// One HDL-64-like revolution from (x, y, 1.4 m).
SweepData hdl64_sweep(const hal::sim::SimWorld& world, double x, double y, double yaw,
                      core::TimeNs t0, std::uint64_t seed, bool truth) {
  SweepData s;
  s.origin = {static_cast<float>(x), static_cast<float>(y), 1.4F};
  const core::Vec3 o{x, y, 1.4};
  core::Arena arena("sweep");
  hal::sim::CastScratch scratch;
  if (!scratch.init(arena, world.solid_count(), 64)) std::abort();
  std::uint64_t st = seed * 0x9E3779B97F4A7C15ULL + 1;
  auto gauss = [&]() {  // Box-Muller on a splitmix stream
    auto next = [&]() {
      st += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = st;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      return (static_cast<double>((z ^ (z >> 31)) >> 11) + 0.5) / 9007199254740992.0;
    };
    const double u1 = next(), u2 = next();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
  };
  constexpr int kAz = 2083, kCh = 64;
  for (int a = 0; a < kAz; ++a) {
    const double az = yaw + 2 * kPi * a / kAz;
    for (int c = 0; c < kCh; ++c) {
      const double el = (-24.8 + 26.8 * c / (kCh - 1)) * kPi / 180.0;
      const core::Vec3 d{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
      const hal::sim::Hit h = world.cast(o, d, 100.0, scratch);
      if (!h.valid()) continue;
      const double r = h.range + 0.01 * gauss();
      const core::Vec3 p = o + d * r;
      s.points.push_back({static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z),
                          50.0F, t0 + a * 48'000LL, 10});
      if (!truth) continue;
      const core::Vec3 hp = o + d * h.range;
      // Near an edge of the solid the surface normal flips within the fit neighbourhood: probe
      // 5 cm around the hit in the face plane and keep the point only if the face continues.
      bool planar = true;
      const core::Vec3 n = h.normal;
      const core::Vec3 t1 = std::fabs(n.z) < 0.9 ? core::Vec3{-n.y, n.x, 0} : core::Vec3{1, 0, 0};
      const double t1n = std::sqrt(t1.dot(t1));
      const core::Vec3 u = t1 * (1.0 / t1n);
      const core::Vec3 v{n.y * u.z - n.z * u.y, n.z * u.x - n.x * u.z, n.x * u.y - n.y * u.x};
      for (int k = 0; k < 4 && planar; ++k) {
        const core::Vec3 off = (k < 2 ? u : v) * (k % 2 == 0 ? 0.05 : -0.05);
        const core::Vec3 probe = hp + off + n * 0.02;  // from just in front of the face
        const hal::sim::Hit back = world.cast(probe, n * -1.0, 0.2, scratch);
        planar = back.valid() && std::fabs(back.range - 0.02) < 0.005 && back.normal.dot(n) > 0.999;
      }
      s.truth.push_back(
          {{static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)}, planar});
    }
  }
  return s;
}

// The coronal scanner's stream along the corridor, registered with the exact pose.
std::vector<perception::WorldPoint> coronal_stream(const app::MissionConfig& mission,
                                                   const hal::sim::SimWorld& world,
                                                   core::Arena& arena, int scans) {
  hal::sim::SimClock clock;
  hal::sim::SimBody body{core::Pose2{1.0, 0.0, 0.0}};
  hal::sim::SimScannerConfig c;
  c.info.steps = 1081;
  c.info.angle_min = static_cast<float>(-135.0 * kPi / 180.0);
  c.info.angle_increment = static_cast<float>(0.25 * kPi / 180.0);
  c.info.range_min = 0.023F;
  c.info.range_max = 30.0F;
  c.info.scan_period = 25'000'000;
  c.info.time_increment = 25'000'000 / 1440;
  c.mount = mission.robot.coronal_lidar->mount.pose();
  hal::sim::SimLaserScanner s(c, clock, world, body);
  if (!s.init(arena)) std::abort();
  perception::ScanProjector pr;
  if (!pr.init(arena, 1081)) std::abort();
  std::vector<float> r(1081), in(1081);
  std::vector<perception::WorldPoint> out;
  for (int i = 0; i < scans; ++i) {
    const core::Pose2 pose{1.0 + 0.0075 * (i % 1600), 0.0, 0.0};  // 12 m, then again
    s.simulate(pose, r.data(), in.data(), true);
    hal::LaserScan scan;
    scan.stamp = i * 25'000'000LL;
    scan.count = 1081;
    scan.ranges = {r.data(), r.size()};
    scan.intensities = {in.data(), in.size()};
    pr.clear();
    pr.add_scan(c.info, scan, pose.to_pose3().compose(c.mount), 1);
    out.insert(out.end(), pr.points().begin(), pr.points().end());
  }
  return out;
}

std::string percentiles(std::vector<double> v) {
  if (v.empty()) return "n/a";
  std::sort(v.begin(), v.end());
  char buf[96];
  auto at = [&](double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  std::snprintf(buf, sizeof buf, "%.2f/%.2f/%.2f/%.2f", at(0.25), at(0.5), at(0.75), at(0.9));
  return buf;
}

double angle_deg(const float a[3], const double b[3]) {
  const double dot = std::fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
  return std::acos(std::min(dot, 1.0)) * 180.0 / kPi;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const app::MissionConfig mission = app::load_mission(kMission);
  const app::ParamsConfig& params = mission.params;
  core::Arena world_arena("world");
  hal::sim::SimWorld world;
  if (!world.init(world_arena, mission.world.spec)) return 1;
  const app::WorldConfig hall_cfg = app::load_world(kHall);
  hal::sim::SimWorld hall;
  if (!hall.init(world_arena, hall_cfg.spec)) return 1;
  const bench::Reference ref = bench::reference_available();

  std::printf("# generating data (office corridor, hall)...\n");
  // Sweeps along the hall's middle lane (y = 9 m, x 3 to 21 m).
  const int kSweeps = quick ? 12 : 24;
  const double step = 18.0 / (kSweeps - 1);
  std::vector<SweepData> sweeps;
  for (int i = 0; i < kSweeps; ++i) {
    sweeps.push_back(hdl64_sweep(hall, 3.0 + step * i, 9.0 + 0.05 * (i % 3), 0.01 * i,
                                 1'000'000'000LL + i * 100'000'000LL, 7 + i, i == 8));
  }
  const SweepData& s0 = sweeps[8];  // the one with true normals
  core::Arena scan_arena("scan");
  const std::vector<perception::WorldPoint> coronal =
      coronal_stream(mission, world, scan_arena, 1600);
  std::printf("# hdl64: %d sweeps of %zu points; coronal: %zu points\n", kSweeps, s0.points.size(),
              coronal.size());

  // ---- ingest, default parameters, ring wrapped (steady state: every insert also evicts)
  core::Arena arena("perception");
  perception::StreamMap map;
  if (!map.init(arena, params.streaming)) {
    std::printf("stream map init failed\n");
    return 1;
  }
  const std::size_t bytes = map.bytes();
  const std::uint32_t cap = map.ring().capacity();
  auto ingest_ns = [&](const std::vector<perception::WorldPoint>& pts) {
    const auto t0 = Clock::now();
    map.ingest(pts.data(), pts.size());
    return ns_since(t0) / static_cast<double>(pts.size());
  };
  // Fill the ring first with data from elsewhere in the building (the corridor stream moved
  // 60 m away), as three minutes of driving would have left it: every measured insert then also
  // evicts, and what it evicts lies far from the robot, as it would.
  {
    std::vector<perception::WorldPoint> far(coronal);
    for (perception::WorldPoint& p : far) p.x += 60.0F;
    std::size_t filled = 0;
    while (filled < cap + 100'000ULL) {
      map.ingest(far.data(), far.size());
      filled += far.size();
    }
  }
  // Steady state along the path: before each sweep (or each coronal scan) the robot pose goes
  // to the chunker, whose chunk moves are timed apart from the ingest.
  std::vector<double> hdl_ns, cor_ns, chunk_ns;
  std::uint64_t chunked_points = 0;
  // A due chunk is completed before the next data (the app spreads the same steps over its
  // perception cycles), so what is measured is the architecture's steady state.
  auto drive = [&](double x, double y) {
    const auto t0 = Clock::now();
    bool done = map.update(x, y, 0);
    while (map.chunk_in_progress()) done = map.update(x, y, 0);
    if (done) chunk_ns.push_back(ns_since(t0));
  };
  for (const SweepData& s : sweeps) {
    drive(s.origin.x, s.origin.y);
    hdl_ns.push_back(ingest_ns(s.points));
    chunked_points += s.points.size();
  }
  // Far away: the chunker sees a jump and starts over, and the rolling grid leaves the corridor,
  // so the coronal pass starts as a robot arriving there would.
  drive(-150.0, 0.0);
  map.rolling().move_to(-150.0, 0.0, map.static_grid(), map.ring());
  const std::uint64_t hdl_chunks = chunk_ns.size();
  const double hdl_chunk_ms = median(chunk_ns) * 1e-6;
  double hdl_chunk_total = 0;
  for (double v : chunk_ns) hdl_chunk_total += v;
  // The coronal stream: 1 s blocks (40 scans), the pose to the chunker before each scan.
  chunk_ns.clear();
  double cor_chunk_total = 0;
  for (std::size_t off = 0; off + 43'200 <= coronal.size(); off += 43'200) {
    const auto t0 = Clock::now();
    for (std::size_t k = off; k < off + 43'200; k += 1080) {
      drive(coronal[k].x, 0.0);  // the scan plane is at the robot's x
    }
    cor_chunk_total += ns_since(t0);
    std::vector<perception::WorldPoint> part(coronal.begin() + static_cast<long>(off),
                                             coronal.begin() + static_cast<long>(off + 43'200));
    cor_ns.push_back(ingest_ns(part));
  }
  const double hdl = median(hdl_ns), cor = median(cor_ns);
  const double ingest = std::max(hdl, cor);
  std::printf(
      "ingest hdl64   %.1f ns/pt (%.1f M pts/s, %.2f ms per sweep); %zu chunks, %.1f ms "
      "each, %.1f ns/pt amortised\n",
      hdl, 1e3 / hdl, hdl * static_cast<double>(s0.points.size()) * 1e-6,
      static_cast<std::size_t>(hdl_chunks), hdl_chunk_ms,
      hdl_chunk_total / static_cast<double>(chunked_points));
  std::printf("ingest coronal %.1f ns/pt (%.1f M pts/s); chunking %.1f ns/pt amortised\n", cor,
              1e3 / cor, cor_chunk_total / static_cast<double>(cor_ns.size() * 43'200));
  // Worst case, not the architecture's use: the rolling grid centred on the sensor, so most
  // points of the sweep also update voxel moments (and evicted ones leave them).
  map.rolling().move_to(s0.origin.x, s0.origin.y, map.static_grid(), map.ring());
  std::vector<double> worst;
  for (int rep = 0; rep < 3; ++rep) worst.push_back(ingest_ns(s0.points));
  std::size_t in_rolling = 0;
  {
    const perception::RollingGrid& g = map.rolling();
    for (const auto& p : s0.points) {
      const double lx = std::floor(p.x / g.voxel()) - static_cast<double>(g.gx0());
      const double ly = std::floor(p.y / g.voxel()) - static_cast<double>(g.gy0());
      const double lz = std::floor((p.z - g.z_min()) / g.voxel());
      in_rolling += (lx >= 0 && lx < g.nx() && ly >= 0 && ly < g.ny() && lz >= 0 && lz < g.nz());
    }
  }
  std::printf(
      "ingest hdl64, rolling grid on the sensor (worst case, %.0f%% of points in it): %.1f "
      "ns/pt\n",
      100.0 * static_cast<double>(in_rolling) / static_cast<double>(s0.points.size()),
      median(worst));
  // The ring and the static grid alone: the rolling grid far from every point.
  map.rolling().move_to(-150.0, 0.0, map.static_grid(), map.ring());
  std::vector<double> base;
  for (int rep = 0; rep < 3; ++rep) base.push_back(ingest_ns(s0.points));
  std::printf(
      "ingest hdl64, ring and static grid only (no point in the rolling grid): %.1f ns/pt\n",
      median(base));

  // ---- rolls and chunk moves, on the grid around the hall sweeps: the roll alone (freeing
  // the slices that left), the refill of R_new from the static grid, the refits.
  perception::RollingGrid& g = map.rolling();
  const perception::StaticGrid& sg = map.static_grid();
  std::vector<double> roll_x, roll_y, refill_x, refill_y, chunk_ms, fit_per_voxel;
  auto timed_move = [&](double x, double y, std::vector<double>& roll,
                        std::vector<double>& refill) {
    const std::uint64_t slices = g.counters().slices_invalidated;
    auto t0 = Clock::now();
    g.begin_move(x, y, sg);
    const double roll_ns = ns_since(t0);
    t0 = Clock::now();
    g.refill_step(sg, map.ring(), ~std::uint64_t{0});
    const double refill_ns = ns_since(t0);
    const auto n = static_cast<double>(g.counters().slices_invalidated - slices);
    roll.push_back(roll_ns / n);
    refill.push_back(refill_ns / n);
    return roll_ns + refill_ns;
  };
  for (int rep = 0; rep < 6; ++rep) {
    const double cx = s0.origin.x + (rep % 2 == 0 ? -1.0 : 0.0), cy = s0.origin.y;
    g.move_to(cx, cy, sg, map.ring());
    g.update_fits();
    // A chunk move of 2 m in x (20 slices): roll, refill, refits.
    std::vector<double> unused_roll, unused_refill;
    const double move_ns = timed_move(cx + 2.0, cy, unused_roll, unused_refill);
    auto t0 = Clock::now();
    const std::uint32_t fits = g.update_fits();
    const double fit_ns = ns_since(t0);
    chunk_ms.push_back((move_ns + fit_ns) * 1e-6);
    if (fits > 0) fit_per_voxel.push_back(fit_ns / fits);
    // Single slices: one x slice (contiguous rows) and one y slice (strided).
    timed_move(cx + 2.1, cy, roll_x, refill_x);
    timed_move(cx + 2.1, cy + 0.1, roll_y, refill_y);
    g.update_fits();
  }
  std::printf("roll  per slice: x %.1f us, y %.1f us; refill per slice: x %.0f us, y %.0f us\n",
              median(roll_x) * 1e-3, median(roll_y) * 1e-3, median(refill_x) * 1e-3,
              median(refill_y) * 1e-3);
  std::printf(
      "chunk 2 m move (roll + refill + refits) %.2f ms; plane fits %.2f us per voxel (3 radii)\n",
      median(chunk_ms), median(fit_per_voxel) * 1e-3);

  // ---- plane fits vs PCL NormalEstimation on the same points: one sweep, the rolling grid
  // centred on the sensor, built from scratch (moments included) and fitted.
  core::Arena fit_arena("fits");
  perception::StreamingParams fp = params.streaming;
  fp.point_ring.seconds = 1;
  fp.point_ring.scans_per_second = 1;
  fp.point_ring.points_per_scan = 200'000;
  perception::StreamMap one;
  if (!one.init(fit_arena, fp)) return 1;
  one.ingest(s0.points.data(), s0.points.size());
  std::vector<double> ours_ms;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = Clock::now();
    one.rolling().rebuild(std::llround(s0.origin.x * 10.0 - 40),
                          std::llround(s0.origin.y * 10.0 - 40), one.static_grid(), one.ring());
    one.rolling().fit_all();
    ours_ms.push_back(ns_since(t0) * 1e-6);
  }
  const perception::RollingGrid& rg = one.rolling();
  bench::Sweep region;
  std::vector<std::size_t> region_idx;
  std::vector<double> err_ours;
  for (std::size_t i = 0; i < s0.points.size(); ++i) {
    const auto& p = s0.points[i];
    const double fx = std::floor(p.x / rg.voxel()), fy = std::floor(p.y / rg.voxel());
    const int lx = static_cast<int>(fx - static_cast<double>(rg.gx0()));
    const int ly = static_cast<int>(fy - static_cast<double>(rg.gy0()));
    const int lz = static_cast<int>(std::floor((p.z - rg.z_min()) / rg.voxel()));
    if (lx < 0 || lx >= rg.nx() || ly < 0 || ly >= rg.ny() || lz < 0 || lz >= rg.nz()) continue;
    region.push_back({p.x, p.y, p.z});
    region_idx.push_back(i);
    if (!s0.truth[i].planar) continue;
    const perception::RollingGrid::Node* nd = rg.node_at(lx, ly, lz);
    if (nd == nullptr) continue;
    // The smallest radius with a planar fit; the smallest fit when none is planar.
    const perception::PlaneFit* f = &nd->fit[0];
    for (const perception::PlaneFit& c : nd->fit) {
      if (c.planar()) {
        f = &c;
        break;
      }
    }
    double n[3];
    f->normal(n);
    err_ours.push_back(angle_deg(s0.truth[i].n, n));
  }
  const double ours_pp = median(ours_ms) * 1e6 / static_cast<double>(region.size());
  std::printf(
      "fits  ours %.2f ms for %zu points in the rolling grid (%.0f ns/pt, %u voxels), "
      "normal error deg p25/p50/p75/p90 %s over %zu points\n",
      median(ours_ms), region.size(), ours_pp, rg.nodes_used(), percentiles(err_ours).c_str(),
      err_ours.size());

  double pcl_pp = -1;
  if (ref.pcl) {
    std::vector<std::array<float, 3>> normals;
    std::vector<double> pcl_ms;
    for (int rep = 0; rep < (quick ? 1 : 3); ++rep) {
      pcl_ms.push_back(bench::pcl_normals_ms(region, 20, normals));
    }
    std::vector<double> err;
    for (std::size_t k = 0; k < region.size(); ++k) {
      const std::size_t i = region_idx[k];
      if (!s0.truth[i].planar || !std::isfinite(normals[k][0])) continue;
      const double n[3] = {normals[k][0], normals[k][1], normals[k][2]};
      err.push_back(angle_deg(s0.truth[i].n, n));
    }
    pcl_pp = median(pcl_ms) * 1e6 / static_cast<double>(region.size());
    std::printf(
        "fits  pcl NormalEstimation k=20 %.1f ms (%.0f ns/pt), normal error deg "
        "p25/p50/p75/p90 %s\n",
        median(pcl_ms), pcl_pp, percentiles(err).c_str());
  }

  // ---- OctoMap and PCL octree on the same sweeps
  std::vector<bench::Sweep> raw;
  std::vector<bench::P3> origins;
  for (const SweepData& s : sweeps) {
    bench::Sweep r;
    r.reserve(s.points.size());
    for (const auto& p : s.points) r.push_back({p.x, p.y, p.z});
    raw.push_back(std::move(r));
    origins.push_back(s.origin);
  }
  const double sweep_ms = hdl * static_cast<double>(s0.points.size()) * 1e-6;
  double oct_ep = -1, oct_ins = -1, pcl_oct = -1;
  if (ref.octomap) {
    oct_ep = bench::octomap_endpoint_ns(raw, 0.1);
    const double oct_ep_coarse = bench::octomap_endpoint_ns(raw, 0.5);
    std::vector<bench::Sweep> few(raw.begin(), raw.begin() + (quick ? 2 : 3));
    oct_ins = bench::octomap_insert_ms(few, origins, 0.1, -1.0);
    std::printf(
        "octomap 0.1 m: updateNode %.1f ns/pt, insertPointCloud %.1f ms per sweep "
        "(no range cap); at 0.5 m updateNode %.1f ns/pt\n",
        oct_ep, oct_ins, oct_ep_coarse);
  }
  if (ref.pcl) {
    pcl_oct = bench::pcl_octree_ns(raw, 0.1);
    std::printf("pcl octree 0.1 m: %.1f ns/pt\n", pcl_oct);
  }

  // Ratios are theirs over ours on the same points: the hall sweeps for OctoMap and the PCL
  // octree, the sweep's rolling-grid points for the normals.
  auto ratio = [](double theirs, double ours) { return theirs > 0 ? theirs / ours : -1.0; };
  auto field = [](char* buf, std::size_t n, double v) {
    if (v < 0) {
      std::snprintf(buf, n, "n/a");
    } else {
      std::snprintf(buf, n, "%.1f", v);
    }
  };
  char r_ep[32], r_ins[32], r_po[32], r_pn[32];
  field(r_ep, sizeof r_ep, ratio(oct_ep, hdl));
  field(r_ins, sizeof r_ins, ratio(oct_ins, sweep_ms));
  field(r_po, sizeof r_po, ratio(pcl_oct, hdl));
  field(r_pn, sizeof r_pn, ratio(pcl_pp, ours_pp));
  std::printf("memory %zu bytes (%.1f MB, %.1f MiB) for a ring of %u points\n", bytes,
              static_cast<double>(bytes) / 1e6, static_cast<double>(bytes) / 1048576.0, cap);
  std::printf(
      "stream ingest_ns_per_point=%.1f octomap_endpoint_ratio=%s octomap_insert_ratio=%s "
      "pcl_octree_ratio=%s pcl_normals_ratio=%s normal_err_deg=%.2f memory_mb=%.1f\n",
      ingest, r_ep, r_ins, r_po, r_pn, median(err_ours), static_cast<double>(bytes) / 1e6);
  return 0;
}
