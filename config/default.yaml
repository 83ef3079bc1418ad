# Strider parameters: scheduler threads and the streaming-grid defaults.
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
report:
  progress_period: 10.0         # simulated seconds between progress lines
