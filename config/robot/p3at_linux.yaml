# The P3-AT-like robot of p3at_sim.yaml on its real hardware: every sensor's backend is linux,
# with the link it is found at (docs/sensors.md), SocketCAN and libgpiod lines. Check each sensor
# with `strider sensor-check robot --robot config/robot/p3at_linux.yaml --sensor NAME` and the
# drives with `strider drive-test --robot ...`; a simulated mission refuses this file.
# Poses: xyz in metres, rpy in radians (roll about x, pitch about y, yaw about z), robot frame
# x forward, y left, z up, origin on the floor under the axle centre.
robot:
  name: p3at-linux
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
    coronal_lidar:              # Hokuyo UTM-30LX on the mast, scan plane across the motion
      backend: linux            # USB: the tty by id (or usb: 15d1:0000:SERIAL for libusb)
      device: /dev/serial/by-id/usb-Hokuyo_Data_Flex_for_USB_URG-Series_USB_Driver-if00
      rate_hz: 40
      steps: 1081
      fov_deg: 270
      range_min: 0.023
      range_max: 30.0
      mount: {xyz: [0.0, 0.0, 1.20], rpy: [0.0, 1.5707963, 0.0]}
    horizontal_lidar:           # Hokuyo UTM-30LX-EW at the front, horizontal, on Ethernet
      backend: linux
      tcp: 192.168.0.10:10940
      rate_hz: 40
      steps: 1081
      fov_deg: 270
      range_min: 0.023
      range_max: 30.0
      mount: {xyz: [0.25, 0.0, 0.30], rpy: [0.0, 0.0, 0.0]}
    spinning_lidar:             # 16-channel spinning lidar on the mast top
      backend: linux
      model: c16
      data_port: 2368           # MSOP, where the sensor sends
      device_port: 2369         # DIFOP (rpm, UTC, vertical angles)
      source: 192.168.1.200     # the only sender accepted
      channels: 16
      rate_hz: 10
      azimuth_step_deg: 0.2
      fov_min_deg: -15
      fov_max_deg: 15
      range_min: 0.2
      range_max: 100.0
      mount: {xyz: [0.0, 0.0, 1.40], rpy: [0.0, 0.0, 0.0]}
    rgbd:                       # D435-like colour + depth camera looking forward
      backend: linux
      device: /dev/v4l/by-id/usb-Intel_R__RealSense_TM__Depth_Camera_435-video-index2
      depth_device: /dev/v4l/by-id/usb-Intel_R__RealSense_TM__Depth_Camera_435-video-index0
      color_format: YUYV        # or MJPG
      depth_format: Z16
      pair_ms: 10               # colour and depth stamps closer than this pair up
      width: 640
      height: 480
      rate_hz: 30
      fx: 615.0
      fy: 615.0
      cx: 320.0
      cy: 240.0
      range_max: 10.0
      mount: {xyz: [0.20, 0.0, 0.50], rpy: [0.0, 0.2, 0.0]}
    imu:                        # the flight controller's IMU over MAVLink
      backend: linux
      device: /dev/serial/by-id/usb-ArduPilot_fmuv3-if00
      baud: 921600
      rate_hz: 200
      mount: {xyz: [0.0, 0.0, 0.20], rpy: [0.0, 0.0, 0.0]}
  can:
    backend: socketcan
    interface: can0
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
    estop:                      # normally-closed button to ground: pressed = line high
      backend: gpiod
      chip: gpiochip0           # path, name, label (tegra234-gpio) or number
      line: 3                   # offset; or line_name: a name from the device tree
      active_low: true
      debounce: 0.02            # s; the first edge acts at once, chatter after it is ignored
    motor_enable:
      backend: gpiod
      chip: gpiochip0
      line: 5
      active_low: false
  safety:                       # the safety chain (docs/drive.md)
    control_slip_limit: 3       # control-group slips within 1 s that quick-stop the robot
    quick_stop_time: 1.5        # s a quick stop may take before the drives are held without torque
  control:                      # the operator's socket: `strider ctl /run/strider/control.sock status`
    socket: /run/strider/control.sock   # owner and group only (mode 0660); the folder must exist
    startup_timeout: 10         # s for every sensor to deliver and every drive to come up
