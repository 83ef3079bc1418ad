# The office corridor on the world's fixed route (pure pursuit, no planning): the route the
# perception experiments of the streaming-lidar paper are measured on, the same every run.
mission:
  name: office-route
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 300                 # simulated seconds at most; the run ends when the route is done
  seed: 1
  speed: 0.3                    # m/s cruise along the route
  navigate: route
