strider_module(hal_canopen
  SOURCES src/protocol.cpp src/cia402_master.cpp
  PUBLIC_DEPS strider::hal)
