# Linux backends: the monotonic clock, SocketCAN and the GPIO character device (libgpiod 1.6).
# The sensor drivers (SCIP, UDP lidars, MAVLink, V4L2) arrive with their own issue.
strider_module(hal_linux
  SOURCES src/linux_clock.cpp src/socket_can.cpp src/gpiod_lines.cpp
          src/thread_priority.cpp
  PUBLIC_DEPS strider::hal Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBGPIOD)
