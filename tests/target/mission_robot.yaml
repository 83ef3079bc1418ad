# The robot scenario's mission (tests/target/robot.sh): the real-robot mission of
# config/missions/robot.yaml with the test bed's robot file; goals come from `strider ctl`.
mission:
  name: target-robot
  robot: robot.yaml
  parameters: @PARAMS@
  duration: 600
  seed: 1
  speed: 0.3
  navigate: goals
  area: [-10, -10, 10, 10]
