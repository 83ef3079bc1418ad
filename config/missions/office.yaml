# The default mission: the simulated P3-AT in the L-shaped office corridor.
# Paths are relative to this file.
mission:
  name: office
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 60                  # simulated seconds (strider run --duration overrides)
  seed: 1
