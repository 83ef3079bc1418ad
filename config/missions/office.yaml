# The default mission: the simulated P3-AT maps the L-shaped office corridor as it goes and
# plans its own way to the world's goal (robot.goals) at the speed of the streaming-lidar
# paper. Paths are relative to this file.
mission:
  name: office
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 300                 # simulated seconds at most; the run ends when the route is done
  seed: 1
  speed: 0.3                    # m/s top speed of the local planner
  navigate: goals               # plan to robot.goals (route: follow robot.route instead)
