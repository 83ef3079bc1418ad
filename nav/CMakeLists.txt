strider_module(nav
  SOURCES src/command_limiter.cpp
  PUBLIC_DEPS strider::hal)
