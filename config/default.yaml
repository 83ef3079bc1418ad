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
  static_grid:                  # coarse static voxel array
    min: [-200, -200, -5]
    max: [200, 200, 5]
    voxel: 0.5
  rolling_grid:                 # fine rolling voxel array behind the robot
    min: [0, -4, -0.05]
    max: [8, 4, 1.45]
    voxel: 0.1
  alpha: 0.75                   # share of the rolling grid re-used on each roll
  chunk_overlap: 2.0            # t_olap, metres between chunk centres
report:
  progress_period: 10.0         # simulated seconds between progress lines
