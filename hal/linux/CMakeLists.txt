# Linux backends: the monotonic clock, SocketCAN and the GPIO character device (libgpiod 1.6).
# The sensor links: serial, TCP, UDP byte streams and the UDP spinning lidar (recvmmsg).
strider_module(hal_linux
  SOURCES src/linux_clock.cpp src/socket_can.cpp src/gpiod_lines.cpp src/byte_streams.cpp
          src/udp_lidar.cpp src/v4l2_capture.cpp src/v4l2_rgbd.cpp
          src/thread_priority.cpp
  PUBLIC_DEPS strider::hal strider::hal_lidar Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBGPIOD)
