# The real robot: the P3-AT-like robot of p3at_linux.yaml on its own devices (Hokuyos, the
# spinning lidar, the RGB-D camera and the IMU through the Linux drivers, the drives on
# SocketCAN, the e-stop and motor enable on libgpiod). No world: the robot starts at the origin
# of its own map, which covers `area`, and estimates its pose from wheel odometry turned by
# the IMU's yaw rate. It does not move until every drive is up, the e-stop is released and an
# operator enables motion: `strider ctl /run/strider/control.sock enable`, then
# `strider ctl /run/strider/control.sock goal X Y YAW`. SIGINT / SIGTERM bring it to rest,
# disable the drives and write the report. Bring-up step by step: docs/robot.md.
mission:
  name: robot
  robot: ../robot/p3at_linux.yaml
  parameters: ../default.yaml
  duration: 86400               # s at most (wall time); SIGTERM ends it earlier
  seed: 1
  speed: 0.3                    # m/s top speed of the local planner
  navigate: goals
  area: [-25, -25, 25, 25]      # m: min x, min y, max x, max y of the map around the start
  # goals: [[2.0, 0.0]]         # optional; more come from `strider ctl ... goal X Y YAW`
