# The office mission with one of every fault the simulation can inject, and the operator's
# re-enables after the latched stops; the report lists each with the system's reaction
# (docs/report.md, docs/drive.md). It drives the world's fixed route, so the faults meet the
# robot at the same places every run.
mission:
  name: office-faults
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 240
  seed: 7
  speed: 0.3
  navigate: route
  faults:
    - {kind: sensor_dropout, sensor: coronal_lidar, at: 8.0, duration: 1.5}
    - {kind: nan_ranges, sensor: horizontal_lidar, at: 14.0, duration: 1.0}
    - {kind: pose_jump, at: 20.0, jump: [0.6, -0.4, 0.05]}
    - {kind: can_bus_off, at: 26.0, duration: 0.8}
    - {kind: reenable, at: 30.0}                  # the operator, once the cause has cleared
    - {kind: heartbeat_loss, node: 3, at: 34.0, duration: 1.0}
    - {kind: reenable, at: 38.0}
    - {kind: estop_press, at: 42.0}
    - {kind: reenable, at: 43.0}                  # refused: the e-stop is still pressed
    - {kind: estop_release, at: 44.0}
    - {kind: reenable, at: 45.0}
    - {kind: command_silence, at: 50.0, duration: 1.5}  # the navigator hangs
