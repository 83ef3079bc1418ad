# Pioneer P3-AT-like skid-steer robot with the full simulated sensor set.
# Poses: xyz in metres, rpy in radians (roll about x, pitch about y, yaw about z), robot frame
# x forward, y left, z up, origin on the floor under the axle centre.
robot:
  name: p3at-sim
  base:
    type: skid_steer
    track_width: 0.40
    wheel_radius: 0.11
    skid_multiplier: 1.5        # effective track = multiplier x track width
    max_speed: 0.7              # m/s
    max_yaw_rate: 2.0           # rad/s
    max_accel: 0.8              # m/s^2
    max_yaw_accel: 3.0          # rad/s^2
    command_timeout: 0.3        # s without a fresh command -> decelerate to stop
  sensors:
    coronal_lidar:              # Hokuyo UTM-30LX on the mast, scan plane across the motion
      backend: sim
      device: /dev/serial/by-id/usb-Hokuyo_Data_Flex_for_USB_URG-Series_USB_Driver-if00
      rate_hz: 40
      steps: 1081
      fov_deg: 270
      range_min: 0.023
      range_max: 30.0
      mount: {xyz: [0.0, 0.0, 1.20], rpy: [0.0, 1.5707963, 0.0]}
    horizontal_lidar:           # Hokuyo UTM-30LX at the front, horizontal
      backend: sim
      rate_hz: 40
      steps: 1081
      fov_deg: 270
      range_min: 0.023
      range_max: 30.0
      mount: {xyz: [0.25, 0.0, 0.30], rpy: [0.0, 0.0, 0.0]}
    spinning_lidar:             # 16-channel spinning lidar on the mast top
      backend: sim
      model: c16
      channels: 16
      rate_hz: 10
      azimuth_step_deg: 0.2
      fov_min_deg: -15
      fov_max_deg: 15
      range_min: 0.2
      range_max: 100.0
      mount: {xyz: [0.0, 0.0, 1.40], rpy: [0.0, 0.0, 0.0]}
    rgbd:                       # D435-like colour + depth camera looking forward
      backend: sim
      width: 640
      height: 480
      rate_hz: 30
      fx: 615.0
      fy: 615.0
      cx: 320.0
      cy: 240.0
      range_max: 10.0
      mount: {xyz: [0.20, 0.0, 0.50], rpy: [0.0, 0.2, 0.0]}
    imu:
      backend: sim
      rate_hz: 200
      mount: {xyz: [0.0, 0.0, 0.20], rpy: [0.0, 0.0, 0.0]}
  can:
    backend: sim
    interface: can0
    node_ids: [1, 2, 3, 4]      # left front, left rear, right front, right rear drives
    rx_queue: 256
  gpio:
    estop:                      # normally-closed button to ground: pressed = line high
      backend: sim
      chip: gpiochip0
      line: 3
      active_low: true
    motor_enable:
      backend: sim
      chip: gpiochip0
      line: 5
      active_low: false
