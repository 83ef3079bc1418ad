#include "config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "strider/perception/point_ring.hpp"
#include "task_table.hpp"

namespace strider::app {

namespace config_detail {

perception::GridExtent read_grid(Reader r, double max_cells) {
  perception::GridExtent g;
  const auto mn = r.numbers<3>("min", -10000.0, 10000.0);
  const auto mx = r.numbers<3>("max", -10000.0, 10000.0);
  g.voxel = r.number("voxel", 0.01, 10.0);
  for (int a = 0; a < 3; ++a) {
    g.min[a] = mn[static_cast<std::size_t>(a)];
    g.max[a] = mx[static_cast<std::size_t>(a)];
    if (g.max[a] <= g.min[a]) {
      r.fail("max", "expected each axis above min (axis " + std::to_string(a) + ")");
    }
    const double cells = (g.max[a] - g.min[a]) / g.voxel;
    if (std::fabs(cells - std::round(cells)) > 1e-6 * std::max(1.0, cells)) {
      r.fail("voxel", "expected a voxel size that divides the extent on axis " + std::to_string(a) +
                          " (" + fmt_num(g.max[a] - g.min[a]) + " m)");
    }
  }
  if (static_cast<double>(g.total_cells()) > max_cells) {
    r.fail("voxel", "expected at most " + fmt_num(max_cells) + " cells, the extent gives " +
                        fmt_num(static_cast<double>(g.total_cells())));
  }
  r.finish();
  return g;
}

void read_navigation(Reader& r, NavigationConfig& n) {
  {
    Reader m = r.child("mapping");
    perception::OccupancyParams& o = n.mapping;
    o.resolution = m.number("resolution", 0.01, 1.0);
    n.map_margin = m.number("margin", 0.0, 100.0);
    o.free_thresh = m.number("free_thresh", 0.0, 1.0);
    o.occupied_thresh = m.number("occupied_thresh", 0.0, 1.0);
    if (o.free_thresh >= o.occupied_thresh) {
      m.fail("free_thresh",
             "expected a value below occupied_thresh (" + fmt_num(o.occupied_thresh) + ")");
    }
    o.max_range = m.number("max_range", 0.5, 200.0);
    o.max_height = m.number("max_height", 0.1, 10.0);
    o.local_counters = m.boolean("local_counters");
    o.use_visit_threshold = m.boolean("use_visit_threshold");
    o.visit_threshold = static_cast<std::uint32_t>(m.integer("visit_threshold", 1, 1000));
    o.height_threshold = m.boolean("height_threshold");
    o.floor_height = m.number("floor_height", 0.0, 1.0);
    o.slope_threshold = m.boolean("slope_threshold");
    o.slope_max_deg = m.number("slope_max_deg", 0.0, 45.0);
    o.smoothing = m.boolean("smoothing");
    o.canny = m.boolean("canny");
    o.canny_low = m.number("canny_low", 0.0, 2000.0);
    o.canny_high = m.number("canny_high", 0.0, 2000.0);
    if (o.canny_low > o.canny_high) m.fail("canny_low", "expected at most canny_high");
    m.finish();
  }
  {
    Reader c = r.child("costmap");
    n.local_size = c.number("local_size", 2.0, 50.0);
    n.inflation.inflation_radius = c.number("inflation_radius", 0.0, 10.0);
    n.inflation.cost_scaling_factor = c.number("cost_scaling_factor", 0.01, 100.0);
    n.obstacle_min_height = c.number("obstacle_min_height", 0.0, 1.0);
    n.obstacle_max_height = c.number("obstacle_max_height", 0.1, 10.0);
    n.obstacle_range = c.number("obstacle_range", 0.1, 100.0);
    n.raytrace_range = c.number("raytrace_range", 0.1, 100.0);
    n.depth_stride = static_cast<std::uint32_t>(c.integer("depth_stride", 1, 64));
    c.finish();
  }
  {
    Reader g = r.child("planner");
    nav::PlannerParams& pp = n.planner;
    pp.use_astar = g.choice("algorithm", {"astar", "dijkstra"}) == std::string("astar");
    pp.allow_unknown = g.boolean("allow_unknown");
    pp.unknown_cost = static_cast<std::uint8_t>(g.integer("unknown_cost", 0, 252));
    pp.neutral_cost = g.number("neutral_cost", 1.0, 1000.0);
    pp.cost_factor = g.number("cost_factor", 0.0, 10.0);
    pp.time_budget_s = g.number("time_budget", 0.001, 10.0);
    n.navigator.replan_period = g.number("replan_period", 0.1, 600.0);
    g.finish();
  }
  {
    Reader d = r.child("dwa");
    nav::DwaParams& dp = n.dwa;
    dp.sim_time = d.number("sim_time", 0.2, 10.0);
    dp.v_samples = static_cast<int>(d.integer("v_samples", 2, 200));
    dp.w_samples = static_cast<int>(d.integer("w_samples", 2, 200));
    const std::string mode = d.choice("step_mode", {"fine", "coarse", "hybrid", "continuous"});
    (void)nav::parse_step_mode(mode.c_str(), dp.mode);
    const auto fine = d.numbers<2>("fine_step", 0.01, 10.0);
    const auto coarse = d.numbers<2>("coarse_step", 0.01, 10.0);
    dp.fine_step = fine[0];
    dp.fine_angle = fine[1];
    dp.coarse_step = coarse[0];
    dp.coarse_angle = coarse[1];
    if (coarse[0] < fine[0] || coarse[1] < fine[1]) {
      d.fail("coarse_step", "expected a step at least the fine one in both parts");
    }
    dp.switch_distance = d.number("switch_distance", 0.0, 20.0);
    dp.path_scale = d.number("path_scale", 0.0, 100.0);
    dp.goal_scale = d.number("goal_scale", 0.0, 100.0);
    dp.obstacle_scale = d.number("obstacle_scale", 0.0, 100.0);
    dp.heading_scale = d.number("heading_scale", 0.0, 100.0);
    dp.lookahead = d.number("lookahead", 0.2, 20.0);
    dp.rotate_enter = d.number("rotate_enter", 0.0, 3.2);
    dp.rotate_exit = d.number("rotate_exit", 0.0, 3.2);
    if (dp.rotate_exit > dp.rotate_enter) d.fail("rotate_exit", "expected at most rotate_enter");
    dp.oscillation_reset = d.number("oscillation_reset", 0.0, 10.0);
    dp.goal_tolerance = d.number("goal_tolerance", 0.02, 5.0);
    d.finish();
  }
  {
    Reader v = r.child("recovery");
    nav::NavigatorParams& np = n.navigator;
    np.progress_distance = v.number("progress_distance", 0.01, 10.0);
    np.progress_time = v.number("progress_time", 0.5, 600.0);
    np.max_recoveries = static_cast<std::uint32_t>(v.integer("max_recoveries", 0, 100));
    np.max_plan_failures = static_cast<std::uint32_t>(v.integer("max_plan_failures", 1, 100));
    np.goal_time_limit = v.number("goal_time_limit", 1.0, 1e5);
    np.recovery.clear_radius = v.number("clear_radius", 0.1, 50.0);
    np.recovery.rotate_angle = v.number("rotate_angle", 0.1, 20.0);
    np.recovery.rotate_time = v.number("rotate_time", 0.5, 600.0);
    np.recovery.backup_distance = v.number("backup_distance", 0.0, 5.0);
    np.recovery.backup_speed = v.number("backup_speed", 0.01, 2.0);
    np.recovery.backup_time = v.number("backup_time", 0.5, 600.0);
    v.finish();
  }
  {
    Reader b = r.child("backpressure");
    n.backpressure_chunks = static_cast<std::uint32_t>(b.integer("max_queued_chunks", 1, 1000));
    n.backpressure_speed = b.number("speed_share", 0.05, 1.0);
    b.finish();
  }
}

void read_structures(Reader& r, perception::StructureParams& s) {
  s.floor_max_z = r.number("floor_max_z", 0.0, 0.5);
  s.wall_full = r.number("wall_full", 0.05, 10.0);
  {
    Reader d = r.child("doors");
    const auto w = d.numbers<2>("width", 0.3, 5.0);
    if (w[1] < w[0]) d.fail("width", "expected [min, max] with min <= max");
    s.door_min_width = w[0];
    s.door_max_width = w[1];
    s.door_jamb = d.number("jamb", 0.1, 2.0);
    s.door_wall_height = d.number("wall_height", 0.1, 10.0);
    s.door_clearance = d.number("clearance", 0.1, 2.0);
    s.door_floor_depth = d.number("floor_depth", 0.1, 3.0);
    s.door_threshold = d.number("threshold", 0.0, 1.0);
    d.finish();
  }
  {
    Reader st = r.child("stairs");
    const auto rise = st.numbers<2>("rise", 0.03, 0.5);
    const auto run = st.numbers<2>("run", 0.1, 1.0);
    if (rise[1] < rise[0]) st.fail("rise", "expected [min, max] with min <= max");
    if (run[1] < run[0]) st.fail("run", "expected [min, max] with min <= max");
    s.rise_min = rise[0];
    s.rise_max = rise[1];
    s.run_min = run[0];
    s.run_max = run[1];
    s.stair_min_steps = static_cast<std::uint32_t>(st.integer("min_steps", 3, 100));
    s.stair_min_steps_open =
        static_cast<std::uint32_t>(st.integer("min_steps_open", 3, s.stair_min_steps));
    s.stair_min_width = st.number("min_width", 0.2, 10.0);
    s.stair_threshold = st.number("threshold", 0.0, 1.0);
    st.finish();
  }
  s.nms_radius = r.number("nms_radius", 0.1, 5.0);
  s.merge_radius = r.number("merge_radius", 0.1, 5.0);
  s.max_doors = static_cast<std::uint32_t>(r.integer("max_doors", 1, 100000));
  s.max_stairs = static_cast<std::uint32_t>(r.integer("max_stairs", 1, 100000));
  r.finish();
}

void read_localization(Reader& r, LocalizationConfig& c) {
  const std::string source = r.choice("source", {"slam", "odometry", "simulator"});
  c.source = source == "slam"       ? LocalizationConfig::Source::kSlam
             : source == "odometry" ? LocalizationConfig::Source::kOdometry
                                    : LocalizationConfig::Source::kSimulator;
  perception::SlamParams& s = c.slam;
  s.resolution = r.number("resolution", 0.01, 0.5);
  s.submap_cells = static_cast<int>(r.integer("submap_cells", 64, 8192));
  s.scans_per_submap = static_cast<int>(r.integer("scans_per_submap", 2, 10000));
  s.max_nodes = static_cast<std::size_t>(r.integer("max_nodes", 2, 1000000));
  s.submap_bytes = static_cast<std::size_t>(r.integer("submap_memory_mb", 1, 4096)) << 20;
  // 12 bytes an entry: LDL's row index and value.
  s.max_factor_entries =
      static_cast<std::size_t>(r.integer("graph_factor_mb", 1, 4096)) * 1'000'000 / 12;
  s.loop_closure = r.boolean("loop_closure");
  s.loop_distance = r.number("loop_distance", 0.5, 1000.0);
  {
    Reader w = r.child("loop_window");
    s.loop_window.linear = w.number("linear", 0.05, 50.0);
    s.loop_window.angular = w.number("angular_deg", 1.0, 180.0) * M_PI / 180.0;
    w.finish();
  }
  s.loop_min_score = static_cast<float>(r.number("loop_min_score", 0.3, 0.95));
  s.local_weights.rotation = r.number("odometry_rotation_weight", 0.0, 10000.0);
  c.loop_searches_per_cycle =
      static_cast<std::uint32_t>(r.integer("loop_searches_per_cycle", 1, 1000));
  c.scan_queue = static_cast<std::uint32_t>(r.integer("scan_queue", 1, 256));
  c.max_rate_hz = r.number("max_rate_hz", 1.0, 1000.0);
  const char* why = perception::check_slam_params(s);
  if (*why != '\0') r.fail("resolution", why);
}

void read_stair_vision(Reader& r, const std::string& file, StairVisionConfig& c) {
  c.enabled = r.boolean("enabled");
  c.model = resolve(file, r.string("model"));
  perception::StairVisionParams& v = c.vision;
  const auto kernel = r.numbers<2>("dilate_kernel", 1, 63);
  v.dilate_width = static_cast<std::uint32_t>(kernel[0]);
  v.dilate_height = static_cast<std::uint32_t>(kernel[1]);
  if (kernel[0] != std::floor(kernel[0]) || kernel[1] != std::floor(kernel[1])) {
    r.fail("dilate_kernel", "expected whole pixels [width, height]");
  }
  const auto canny = r.numbers<2>("canny", 1, 2000);
  if (canny[1] < canny[0]) r.fail("canny", "expected [low, high] with low <= high");
  v.canny_low = static_cast<std::uint32_t>(canny[0]);
  v.canny_high = static_cast<std::uint32_t>(canny[1]);
  {
    Reader h = r.child("hough");
    v.hough_rho = h.number("rho", 0.1, 10.0);
    v.hough_theta_deg = h.number("theta_deg", 0.1, 45.0);
    v.hough_threshold = static_cast<std::uint32_t>(h.integer("threshold", 2, 100000));
    v.min_line_length = static_cast<std::uint32_t>(h.integer("min_length", 2, 10000));
    v.max_line_gap = static_cast<std::uint32_t>(h.integer("max_gap", 0, 1000));
    v.max_lines = static_cast<std::uint32_t>(h.integer("max_lines", 8, 100000));
    v.hough_track_edges = h.boolean("track_edges");
    h.finish();
  }
  v.max_line_angle_deg = r.number("max_line_angle_deg", 1.0, 90.0);
  v.duplicate_px = r.number("duplicate_px", 0.0, 100.0);
  v.group_slope_deg = r.number("group_slope_deg", 0.0, 45.0);
  v.group_window_px = r.number("group_window_px", 1.0, 2000.0);
  v.min_group_lines = static_cast<std::uint32_t>(r.integer("min_group_lines", 2, 64));
  v.edge_depth_px = static_cast<std::uint32_t>(r.integer("edge_depth_px", 0, 32));
  v.group_depth_gap_m = r.number("group_depth_gap", 0.0, 100.0);
  v.max_range_m = static_cast<float>(r.number("max_range", 0.5, 50.0));
  {
    Reader d = r.child("depth_edges");
    v.depth_edges = d.boolean("enabled");
    v.depth_smooth_px = static_cast<std::uint32_t>(d.integer("smooth_px", 1, 63));
    if (v.depth_smooth_px % 2 == 0) d.fail("smooth_px", "expected an odd number of columns");
    v.depth_jump_m = d.number("jump", 0.0, 10.0);
    v.depth_jump_per_m2 = d.number("jump_per_m2", 0.0, 1.0);
    v.depth_merge_px = d.number("merge_px", 0.0, 100.0);
    d.finish();
  }
  c.ring_frames = static_cast<std::uint32_t>(r.integer("ring_frames", 1, 64));
  c.rule_set = r.has("rule");
  if (c.rule_set) {
    (void)perception::parse_stair_rule(r.choice("rule", {"both", "positive", "negative", "margin"}),
                                       c.rule);
  }
  c.margin = r.number_or("margin", 0.0, -100.0, 100.0);
  c.confirm_frames = static_cast<std::uint32_t>(r.integer("confirm_frames", 1, 1000));
  {
    Reader m = r.child("min_motion");
    c.min_motion.translation = m.number("translation", 0.0, 10.0);
    c.min_motion.rotation = m.number("rotation_deg", 0.0, 180.0) * M_PI / 180.0;
    c.refresh_s = m.number("refresh", 0.0, 3600.0);
    m.finish();
  }
  r.finish();
}

ParamsConfig read_params(const std::string& file) {
  Reader top(load_file(file), file, "");
  ParamsConfig p;
  p.file = file;
  {
    Reader s = top.child("scheduler");
    p.base_tick_us = s.integer("base_tick_us", 100, 1'000'000);
    // The task table's group periods must be whole numbers of base ticks.
    for (const GroupRow& g : kGroupTable) {
      if (g.period_us % p.base_tick_us != 0) {
        std::string periods;
        for (const GroupRow& h : kGroupTable) {
          periods += (periods.empty() ? "" : ", ") + std::string(h.name) + " " +
                     std::to_string(h.period_us);
        }
        s.fail("base_tick_us", "expected a divisor of every rate-group period (" + periods +
                                   " us), got " + std::to_string(p.base_tick_us));
      }
    }
    Reader rt = s.child("realtime");
    p.lock_memory = rt.boolean("lock_memory");
    p.sched_fifo = rt.boolean("sched_fifo");
    rt.finish();
    Reader g = s.child("groups");
    for (const GroupRow& row : kGroupTable) {
      const char* name = row.name;
      Reader one = g.child(name);
      GroupConfig gc;
      gc.name = name;
      gc.priority = static_cast<int>(one.integer("priority", 1, 99));
      gc.cpu = static_cast<int>(one.integer("cpu", -1, 1023));
      one.finish();
      p.groups.push_back(gc);
    }
    g.finish();
    s.finish();
  }
  {
    Reader pr = top.child("perception");
    Reader ring = pr.child("point_ring");
    auto& pt = p.streaming.point_ring;
    pt.seconds = ring.number("seconds", 1.0, 3600.0);
    pt.points_per_scan = static_cast<std::uint32_t>(ring.integer("points_per_scan", 1, 1'000'000));
    pt.scans_per_second = ring.number("scans_per_second", 0.1, 1000.0);
    if (pt.capacity() > 200'000'000ULL || pt.capacity() == 0) {
      ring.fail("seconds",
                "expected a ring of at most 200 M points, got " + std::to_string(pt.capacity()));
    }
    ring.finish();
    {
      Reader sg = pr.child("static_grid");
      p.streaming.static_nodes = static_cast<std::uint32_t>(sg.integer("max_nodes", 1, 50'000'000));
      p.streaming.static_grid = read_grid(sg, 5e7);
      perception::PointCodec codec;
      if (!codec.init(p.streaming.static_grid)) {
        sg.fail("voxel",
                "expected an extent whose points pack into 63 bits at voxel / 512 "
                "precision (fewer cells or a larger voxel)");
      }
    }
    {
      Reader rg = pr.child("rolling_grid");
      p.streaming.rolling_nodes =
          static_cast<std::uint32_t>(rg.integer("max_nodes", 1, 10'000'000));
      p.streaming.rolling_grid = read_grid(rg, 1e7);
      const perception::GridExtent& g = p.streaming.rolling_grid;
      if (g.cells(0) < 4 || g.cells(1) < 4 || g.cells(2) > 64) {
        rg.fail("voxel", "expected at least 4 cells in x and y and at most 64 in z");
      }
    }
    p.streaming.alpha = pr.number("alpha", 0.5, 0.99);
    p.streaming.chunk_overlap = pr.number("chunk_overlap", 0.1, 50.0);
    {
      const perception::GridExtent& g = p.streaming.rolling_grid;
      const double bound = (1.0 - p.streaming.alpha) * (g.max[0] - g.min[0]);
      if (p.streaming.chunk_overlap > bound + 1e-9) {
        pr.fail("chunk_overlap", "expected at most (1 - alpha) x the rolling grid's x size (" +
                                     fmt_num(bound) + " m), so a chunk move is one bounded roll");
      }
    }
    {
      Reader mm = pr.child("min_motion");
      auto gate = [&](const char* key) {
        Reader one = mm.child(key);
        perception::MotionGate gm;
        gm.translation = one.number("translation", 0.0, 10.0);
        gm.rotation = one.number("rotation_deg", 0.0, 180.0) * M_PI / 180.0;
        one.finish();
        return gm;
      };
      p.streaming.scanner_gate = gate("scanner");
      p.streaming.lidar_gate = gate("spinning_lidar");
      mm.finish();
    }
    {
      Reader cs = pr.child("chunk_step");
      p.streaming.chunk_step.max_refill_points =
          static_cast<std::uint64_t>(cs.integer("max_refill_points", 1000, 100'000'000));
      p.streaming.chunk_step.max_fits =
          static_cast<std::uint32_t>(cs.integer("max_fits", 10, 10'000'000));
      cs.finish();
    }
    {
      Reader pl = pr.child("planes");
      perception::PlaneParams& pp = p.streaming.planes;
      const auto radii = pl.numbers<perception::PlaneParams::kRadii>("radii", 0.01, 5.0);
      for (int i = 0; i < perception::PlaneParams::kRadii; ++i) {
        pp.radii[i] = radii[static_cast<std::size_t>(i)];
        if (i > 0 && pp.radii[i] <= pp.radii[i - 1]) {
          pl.fail("radii", "expected radii in increasing order");
        }
      }
      const double v = p.streaming.rolling_grid.voxel;
      if (pp.radii[0] < 1.5 * v - 1e-9 || pp.radii[perception::PlaneParams::kRadii - 1] > 8.5 * v) {
        pl.fail("radii", "expected radii from 1.5 to 8.5 rolling-grid voxels (" + fmt_num(1.5 * v) +
                             " to " + fmt_num(8.5 * v) + " m)");
      }
      pp.min_points = static_cast<std::uint32_t>(pl.integer("min_points", 3, 100000));
      pp.max_curvature = pl.number("max_curvature", 0.0, 1.0 / 3.0);
      pp.min_spread = pl.number("min_spread", 0.0, 1.0);
      pp.vertical_deg = pl.number("vertical_deg", 0.0, 45.0);
      pp.horizontal_deg = pl.number("horizontal_deg", 0.0, 45.0);
      pp.voxel_max_curvature = pl.number("voxel_max_curvature", 0.0, 1.0 / 3.0);
      pp.voxel_min_spread = pl.number("voxel_min_spread", 0.0, 1.0);
      pl.finish();
    }
    p.streaming.flush_after_still = pr.number("flush_after_still", 0.1, 600.0);
    {
      Reader st = pr.child("structures");
      read_structures(st, p.structures);
      // The detector sees only what the rolling grid holds.
      const double z_hi = p.streaming.rolling_grid.max[2];
      const double z_lo = p.streaming.rolling_grid.min[2];
      const std::string inside = "expected a height inside the rolling grid (" + fmt_num(z_lo) +
                                 " to " + fmt_num(z_hi) + " m)";
      if (p.structures.door_wall_height > z_hi || p.structures.door_wall_height <= z_lo) {
        st.fail("doors.wall_height", inside);
      }
      if (p.structures.floor_max_z <= z_lo || p.structures.floor_max_z >= z_hi) {
        st.fail("floor_max_z", inside);
      }
    }
    {
      Reader sv = pr.child("stair_vision");
      read_stair_vision(sv, file, p.stair_vision);
    }
    {
      Reader lo = pr.child("localization");
      read_localization(lo, p.localization);
      lo.finish();
    }
    pr.finish();
  }
  {
    Reader nv = top.child("navigation");
    read_navigation(nv, p.navigation);
    nv.finish();
  }
  {
    Reader rep = top.child("report");
    p.progress_period_s = rep.number("progress_period", 0.1, 3600.0);
    rep.finish();
  }
  top.finish();
  return p;
}

}  // namespace config_detail

ParamsConfig load_params(const std::string& path) {
  return config_detail::read_params(path);
}

}  // namespace strider::app
