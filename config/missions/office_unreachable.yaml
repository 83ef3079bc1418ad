# The office corridor with a goal that cannot be reached: it lies inside the cabinet on the
# corridor's north wall. The robot drives toward it, maps the cabinet, reports the goal
# infeasible ("goal in an obstacle") and goes on to the corridor's far end.
mission:
  name: office-unreachable
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  duration: 400
  seed: 1
  speed: 0.3
  goals: [[6.0, 1.05], [12, 16]]
