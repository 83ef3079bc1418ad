# The robot scenario's robot (tests/target/robot.sh): every device real to Strider's Linux
# backend: CiA 402 drives (strider sim-drives) on vcan0, a Hokuyo and a flight controller
# (strider sim-sensor) on ptys whose paths robot.sh fills in, the e-stop on the arm64 virt
# machine's PL061 line 3 (QEMU's power button; @ESTOP_BACKEND@ sim where there is no GPIO), the
# motor enable on line 5, and the operator's control socket.
# Poses: xyz in metres, rpy in radians (roll about x, pitch about y, yaw about z), robot frame
# x forward, y left, z up, origin on the floor under the axle centre.
robot:
  name: target-robot
  base:
    type: skid_steer
    track_width: 0.40
    wheel_radius: 0.11
    skid_multiplier: 1.5        # effective track = multiplier x track width
    footprint: {length: 0.63, width: 0.50}   # collision rectangle, m
    max_speed: 0.7              # m/s
    max_yaw_rate: 2.0           # rad/s
    max_accel: 0.8              # m/s^2
    max_yaw_accel: 3.0          # rad/s^2
    max_jerk: 4.0               # m/s^3
    max_yaw_jerk: 15.0          # rad/s^3
    command_timeout: 0.3        # s without a fresh command -> decelerate to stop
  sensors:
    horizontal_lidar:           # sim-sensor scip on a pty (a UTM-30LX in a 4 x 6 m room)
      backend: linux
      device: @SCIP_TTY@
      rate_hz: 40
      steps: 1081
      fov_deg: 270
      range_min: 0.023
      range_max: 30.0
      mount: {xyz: [0.25, 0.0, 0.30], rpy: [0.0, 0.0, 0.0]}
    imu:                        # sim-sensor mavlink on a pty (a flight controller at rest)
      backend: linux
      device: @IMU_TTY@
      baud: 921600
      rate_hz: 200
      mount: {xyz: [0.0, 0.0, 0.20], rpy: [0.0, 0.0, 0.0]}
  can:
    backend: socketcan
    interface: vcan0
    rx_queue: 256
  drives:                       # one CANopen CiA 402 controller per wheel
    protocol: cia402
    mode: profile_velocity      # or cyclic_velocity (CSV, mode 9)
    left: [1, 2]                # node ids, front to back
    right: [3, 4]
    gear_ratio: 38.3            # motor turns per wheel turn
    encoder_counts_per_rev: 2000  # at the motor, quadrature counted
    invert_right: true          # right motors are mounted mirrored
    host_node_id: 100           # Strider's own heartbeat id
    heartbeat_period: 0.1       # s, set into every drive (0x1017)
    heartbeat_timeout: 0.35     # s, both ways: a silent drive faults, a silent host stops the drives
    transition_timeout: 0.5     # s per CiA 402 state transition
    sync: true                  # CiA 402: Strider produces SYNC; TPDOs answer it (false: event timers)
    quick_stop_decel: 12.0      # wheel rad/s^2 of the drives' own quick-stop ramp (0x6085)
  sim:                          # simulation only
    drive_time_constant: 0.08   # s, velocity loop lag of the simulated drives
    collision_height: 0.5       # m: solids starting higher pass over the robot
    odometry:                   # the simulated pose estimator's errors
      scale_error: 0.005        # fraction of distance
      yaw_drift: 0.002          # rad per sqrt(m), random walk
      xy_noise: 0.002           # m per reported pose
      yaw_noise: 0.001          # rad per reported pose
    range_noise:                # lidars: Gaussian range noise, lost grazing returns
      sigma_near: 0.01          # m, up to near_limit
      sigma_far: 0.03           # m, beyond it
      near_limit: 10.0          # m
      grazing_deg: 85.0         # returns meeting a surface beyond this from its normal are lost
    depth_noise_k: 0.001        # RGB-D depth sigma = k * z^2 (m)
  gpio:
    estop:                      # the virt machine's power button: PL061 line 3, high while pressed
      backend: @ESTOP_BACKEND@
      chip: 9030000.pl061       # found by label
      line: 3
      active_low: false
      debounce: 0.02
    motor_enable:
      backend: @ESTOP_BACKEND@
      chip: 9030000.pl061       # by label: the chip's number changes when it is bound again
      line: 5
      active_low: false
  safety:                       # the safety chain (docs/drive.md)
    control_slip_limit: 3       # control-group slips within 1 s that quick-stop the robot
    quick_stop_time: 1.5        # s a quick stop may take before the drives are held without torque
  control:
    socket: @SOCKET@
    startup_timeout: 20         # s: emulated machines are slow to start the sensors
