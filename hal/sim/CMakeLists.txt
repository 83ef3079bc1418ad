strider_module(hal_sim
  SOURCES src/sim_world.cpp src/sim_sensors.cpp src/sim_render.cpp src/sim_can.cpp src/sim_gpio.cpp
          src/sim_cia402.cpp src/sim_odrive.cpp src/sim_plant.cpp src/sim_scip.cpp src/sim_wire.cpp
  PUBLIC_DEPS strider::hal strider::hal_canopen strider::hal_odrive strider::hal_scip
              strider::hal_lidar strider::hal_mavlink)
# The ray caster and the rasteriser are the simulation's hot loops (every sensor, every frame).
set_source_files_properties(src/sim_render.cpp src/sim_sensors.cpp src/sim_world.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
