strider_module(hal_lidar
  SOURCES src/packets.cpp src/pcap.cpp
  PUBLIC_DEPS strider::hal)
