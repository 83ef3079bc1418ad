strider_module(perception
  SOURCES src/scan_projector.cpp src/depth_summary.cpp
  PUBLIC_DEPS strider::hal)
