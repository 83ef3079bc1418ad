strider_module(nav
  SOURCES src/command_limiter.cpp src/route_follower.cpp
  PUBLIC_DEPS strider::hal)
