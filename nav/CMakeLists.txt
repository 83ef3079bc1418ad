strider_module(nav
  SOURCES src/command_limiter.cpp src/route_follower.cpp src/safety_chain.cpp
  PUBLIC_DEPS strider::hal)
