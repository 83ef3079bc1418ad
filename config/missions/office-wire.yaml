# The default mission on the wire: the same run as office.yaml, but the Hokuyos, the spinning
# lidar and the IMU are read by Strider's Linux drivers through a pty and loopback UDP from
# simulated devices that speak SCIP 2.0, C16 packets and MAVLink (docs/sensors.md). Its
# detections must match office.yaml's. Paths are relative to this file.
mission:
  name: office-wire
  robot: ../robot/p3at_wire.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 300                 # simulated seconds at most; the run ends when the route is done
  seed: 1
  speed: 0.3                    # m/s top speed of the local planner
  navigate: goals               # plan to robot.goals (route: follow robot.route instead)
