# Strider parameters: scheduler threads, the streaming-grid defaults and navigation.
# Every key is required; unknown keys are errors. Units: metres, seconds, microseconds (_us).
scheduler:
  base_tick_us: 5000            # all rate-group periods are multiples of this
  realtime:
    lock_memory: true           # mlockall when permitted (a warning otherwise)
    sched_fifo: true            # SCHED_FIFO for the rate-group threads when permitted
  groups:                       # the groups of the task table (app/src/task_table.hpp)
    fast:       {priority: 80, cpu: -1}     # 200 Hz: IMU, e-stop
    control:    {priority: 70, cpu: -1}     # 50 Hz: CAN, drive commands
    perception: {priority: 60, cpu: -1}     # 40 Hz: scans, camera, spinning lidar
    slow:       {priority: 40, cpu: -1}     # 10 Hz: health
    planning:   {priority: 30, cpu: -1}     # 10 Hz: mapping, costmaps, planners
    vision:     {priority: 50, cpu: -1}     # 33 Hz: RGB-D stair detection
    localization: {priority: 45, cpu: -1}   # 40 Hz: scan matching, loop closure in slices
perception:
  point_ring:                   # the circular point buffer: 3 minutes of a 40 Hz Hokuyo
    seconds: 180
    points_per_scan: 1080
    scans_per_second: 40
  static_grid:                  # coarse static voxel array, world frame
    min: [-200, -200, -5]
    max: [200, 200, 5]
    voxel: 0.5
    max_nodes: 262144           # voxel-node pool (occupied cells at once); empty: points dropped
  rolling_grid:                 # fine rolling voxel array over the chunk behind the robot
    min: [0, -4, -0.05]         # x, y: the size (centred on the chunk centre); z: world frame
    max: [8, 4, 1.45]
    voxel: 0.1
    max_nodes: 32768            # node inventory (occupied voxels at once)
  alpha: 0.75                   # share of the rolling grid re-used on each roll
  chunk_overlap: 2.0            # t_olap, metres between chunk centres
  min_motion:                   # keep a scan only after the robot moved this much
    scanner:        {translation: 0.005, rotation_deg: 0.5}
    spinning_lidar: {translation: 0.05, rotation_deg: 2.0}
  chunk_step:                   # a chunk is built over several perception cycles, at most:
    max_refill_points: 60000    # static-grid points looked at per cycle (~4-6 ms)
    max_fits: 1500              # voxel fits per cycle (~3-5 ms)
  planes:                       # per-voxel plane fits from the rolling grid's moments
    radii: [0.15, 0.25, 0.40]   # m, neighbourhood half-widths
    min_points: 6
    max_curvature: 0.04         # lambda0 / trace above this: not planar
    min_spread: 0.05            # lambda1 / lambda2 below this: a line
    vertical_deg: 20.0          # normal within this of horizontal: vertical surface
    horizontal_deg: 20.0        # normal within this of vertical: horizontal surface
    voxel_max_curvature: 0.10   # the same bound for a voxel's own points (10 noise sigmas wide)
    voxel_min_spread: 0.25      # and its line bound (a noisy scan line on a wall is a ribbon)
  flush_after_still: 1.0        # s standing still before the queued chunks are built anyway
  structures:                   # door and stair detection on each chunk (docs/perception.md)
    floor_max_z: 0.06           # m: horizontal voxels below are floor
    wall_full: 0.6              # m of vertical surface that make a column a full wall
    doors:
      width: [0.7, 1.2]         # m, the opening
      jamb: 0.4                 # m of wall needed on both sides
      wall_height: 1.4          # m the walls' vertical surface must reach (furniture does not)
      clearance: 0.6            # m either side of the wall line that must hold nothing vertical
      floor_depth: 0.6          # m beyond the wall band searched for floor, both sides
      threshold: 0.75           # fused score in [0, 1]
    stairs:
      rise: [0.13, 0.22]        # m
      run: [0.22, 0.35]         # m
      min_steps: 5
      min_steps_open: 4         # where the flight's top runs out of the observed region
      min_width: 0.5            # m of treads repeating the riser pattern side by side
      threshold: 0.6            # fused score in [0, 1]
    nms_radius: 0.5             # m between two detections of one chunk
    merge_radius: 0.6           # m: a detection this close to a known door is that door
    max_doors: 128              # world-frame list capacity
    max_stairs: 32
  stair_vision:                 # RGB-D stair detection on camera frames as the robot moves (docs/perception.md)
    enabled: true
    model: models/stairs_geometric.yml   # relative to this file; models/stairs_thesis.yml: the thesis'
    dilate_kernel: [20, 10]     # px, elliptical
    canny: [25, 40]             # low, high thresholds on the L1 gradient
    hough:                      # progressive probabilistic Hough transform
      rho: 1.0                  # px
      theta_deg: 3.0
      threshold: 40             # votes (the thesis: 75, which misses most robot-eye flights)
      min_length: 40            # px; also the shortest line kept
      max_gap: 5                # px
      max_lines: 256
      track_edges: true         # follow an edge up to the angle bin's width off the bin (false: OpenCV's walk)
    max_line_angle_deg: 80      # lines this steep or steeper are dropped
    duplicate_px: 5             # midpoints this close: keep the longer line
    group_slope_deg: 1.5        # parallel lines of a group differ by less
    group_window_px: 85         # consecutive lines of a group are at most this far apart
    min_group_lines: 2
    edge_depth_px: 5            # an edge's depth: the nearest surface this many rows about it (0: its pixel)
    group_depth_gap: 1.0        # m: consecutive lines of a group differ in depth by at most this (0: off)
    max_range: 10.0             # m: depth scale; groups with a depth beyond are rejected
    depth_edges:                # Strider's addition: occlusion steps in depth as edges too
      enabled: true             # (false: the thesis' image edges only)
      smooth_px: 9              # odd: columns each row's depth is averaged over
      jump: 0.04                # m: a step larger than jump + jump_per_m2 * depth^2 ...
      jump_per_m2: 0.008        # ... and 3 times the slope just above and below it
      merge_px: 10              # a depth line this close to a parallel image line is that line
    ring_frames: 4              # camera -> detector FIFO; frames beyond it are dropped, counted
    confirm_frames: 3           # a flight only the camera saw counts after this many detections
    min_motion:                 # a frame is looked at once the camera moved this much since the last one
      translation: 0.05         # m (as the spinning lidar's sweeps: about 6 frames/s at 0.3 m/s)
      rotation_deg: 2.0
      refresh: 1.0              # s: or this long after it, standing (0: motion alone)
  localization:                 # the robot's pose (docs/localization.md)
    source: slam                # slam (horizontal lidar + wheel/gyro odometry) | odometry | simulator
    resolution: 0.05            # m per submap cell
    submap_cells: 800           # cells per side of a submap (40 m at 0.05 m)
    scans_per_submap: 90        # insertions (one per 0.2 m or 1 degree moved) per submap
    max_nodes: 20000            # scans kept in the pose graph; a long run recycles submaps first
    submap_memory_mb: 32        # the finished submaps' ring (the oldest recycled)
    graph_factor_mb: 24         # the pose-graph optimiser's factor (12 bytes an entry; the MIT
                                # log's 1782 nodes needed 0.5 MB); too small: not optimised, counted
    loop_closure: true          # background search against older submaps, pose-graph optimisation
    loop_distance: 15.0         # m from a scan to a submap for it to be searched
    loop_window:                # how far from the current estimate a closure may put the scan:
      linear: 1.0               # m; the drift the estimate can have built up since it was there
      angular_deg: 12.0         # a closure beyond is taken as a look-alike place, not searched
    loop_min_score: 0.6         # share of the scan's points on the submap's walls to accept one
    loop_searches_per_cycle: 4  # branch-and-bound searches per localization cycle (bounded time)
    odometry_rotation_weight: 120  # per rad: the scan fit's pull to the odometry's turn; a gyro's
                                # turn is better than wheels' alone (the log default, 40)
    scan_queue: 8               # horizontal scans waiting between scan_ingest and the localizer
    max_rate_hz: 40             # scans matched per second at most (40: every Hokuyo scan); the
                                # pose between is the last match moved by the odometry
navigation:                     # mapping, costmaps, planners, recovery (docs/navigation.md)
  mapping:                      # occupancy grid by ray casting (the service-robot thesis)
    resolution: 0.05            # m per cell; the costmaps share the lattice
    margin: 2.0                 # m mapped around the world's extent
    free_thresh: 0.196          # occupancy probability at or below: free (map_server's default)
    occupied_thresh: 0.65       # at or above: occupied
    max_range: 12.0             # m: longer rays are cut, their end not counted
    max_height: 1.8             # m: points above do not touch the 2D map
    local_counters: true        # count each cell once per sweep, occupied wins
    use_visit_threshold: true
    visit_threshold: 5          # visits before a cell is decided
    height_threshold: true
    floor_height: 0.08          # m: points below are floor (their cell free)
    slope_threshold: true
    slope_max_deg: 15.0         # local plane within this of horizontal: floor
    smoothing: true             # 3 x 3 Gaussian on both counters
    canny: true                 # edges of the probability image forced occupied
    canny_low: 300.0            # Sobel L1 magnitude on the 0..255 probability image
    canny_high: 600.0
  costmap:
    local_size: 8.0             # m, side of the rolling local costmap around the robot
    inflation_radius: 0.70      # m (Nav2 bringup's 0.70 / 3.0)
    cost_scaling_factor: 3.0    # 1/m
    obstacle_min_height: 0.05   # m: hits between these heights mark obstacles
    obstacle_max_height: 1.6
    obstacle_range: 4.0         # m: farther hits do not mark the local costmap
    raytrace_range: 5.0         # m: clearing reaches this far along a ray
    depth_stride: 8             # RGB-D pixels: every 8th in both directions
  planner:
    algorithm: astar            # or dijkstra (NavFn's wavefront costs)
    allow_unknown: true         # plan through unmapped space (the robot maps as it goes)
    unknown_cost: 60            # the cost an unknown cell counts as (0..252)
    neutral_cost: 50.0          # step cost = neutral + cost_factor * cell cost (NavFn)
    cost_factor: 0.8
    time_budget: 0.25           # s of host time per plan before it fails
    replan_period: 2.0          # s between plans while following
  dwa:
    sim_time: 1.7               # s
    v_samples: 20
    w_samples: 20
    step_mode: continuous       # fine | coarse | hybrid (switch at 1.5 m) | continuous
    fine_step: [0.25, 0.2]      # m, rad: near obstacles
    coarse_step: [0.85, 0.75]   # m, rad: in the open
    switch_distance: 1.5        # m, hybrid's switch
    path_scale: 6.0             # per m off the global path
    goal_scale: 4.0             # per m of path still to go
    obstacle_scale: 1.0         # per unit of inflation cost along the trajectory (252 = 1)
    heading_scale: 0.5          # per pi rad between the end heading and the path ahead
    lookahead: 3.0              # m of the path that guides the local planner
    rotate_enter: 1.0           # rad of heading error that starts a turn in place
    rotate_exit: 0.35           # rad that ends it
    oscillation_reset: 0.25     # m the robot must move before a reversed turn is allowed
    goal_tolerance: 0.2         # m
  recovery:
    progress_distance: 0.4      # m the robot must make within progress_time
    progress_time: 8.0          # s
    max_recoveries: 6           # per goal; then the goal is infeasible
    max_plan_failures: 5        # consecutive failed plans, 1 s apart; then infeasible
    goal_time_limit: 300.0      # s per goal
    clear_radius: 2.0           # m of local obstacles forgotten around the robot
    rotate_angle: 6.283         # rad turned in place at most
    rotate_time: 15.0           # s
    backup_distance: 0.3        # m
    backup_speed: 0.15          # m/s
    backup_time: 4.0            # s
  backpressure:                 # the robot slows when chunk processing trails it
    max_queued_chunks: 2        # chunks queued beyond this: slow down
    speed_share: 0.5            # of the top speed while perception catches up
report:
  progress_period: 10.0         # simulated seconds between progress lines
