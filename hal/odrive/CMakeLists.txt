strider_module(hal_odrive
  SOURCES src/cansimple.cpp src/odrive_master.cpp
  PUBLIC_DEPS strider::hal)
