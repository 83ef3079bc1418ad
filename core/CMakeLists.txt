strider_module(core
  SOURCES src/arena.cpp src/log.cpp src/check.cpp
  PUBLIC_DEPS Threads::Threads)
