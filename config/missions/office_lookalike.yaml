# A kidnapped robot the scans alone cannot place: at 20 s the simulated body is put down 2 m
# further along the east leg, beside a door, where one scan fits two other places about as
# well (docs/localization.md). The robot is lost and stops; at 26 s the operator tells it
# where it is, roughly (`strider ctl pose 8.3 -0.3 0.15` on a robot; here the schedule's
# set_pose), the localizer finds the fit near that pose and the robot goes on to its goal.
mission:
  name: office-lookalike
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  map: ../maps/office.yaml
  duration: 300
  seed: 1
  speed: 0.3
  navigate: goals
  faults:
    - {kind: kidnap, at: 20.0, to: [8.0, -0.5, 0.0]}
    - {kind: set_pose, at: 26.0, pose: [8.3, -0.3, 0.15]}
