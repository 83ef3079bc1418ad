strider_module(hal_mavlink
  SOURCES src/mavlink.cpp src/mavlink_imu.cpp
  PUBLIC_DEPS strider::hal)
