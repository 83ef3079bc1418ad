# Linux backends. The device drivers (SocketCAN, libgpiod, V4L2, SCIP, UDP lidars, MAVLink)
# arrive with their own issues; the monotonic clock is needed by the real-time scheduler now.
strider_module(hal_linux
  SOURCES src/linux_clock.cpp
  PUBLIC_DEPS strider::hal)
