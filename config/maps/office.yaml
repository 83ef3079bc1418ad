# The office world mapped by the default mission (config/missions/office.yaml, seed 1), in
# the map_server format: a prior for `strider run --map config/maps/office.yaml`, on which
# the robot then localizes instead of mapping (docs/localization.md, "On a prior map").
image: office.pgm
mode: trinary
resolution: 0.05
origin: [-3.075, -8.575, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
