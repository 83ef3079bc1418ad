strider_module(hal_sim
  SOURCES src/sim_world.cpp src/sim_sensors.cpp src/sim_can.cpp src/sim_gpio.cpp
  PUBLIC_DEPS strider::hal)
