# Linux backends: the monotonic clock, SocketCAN and the GPIO character device (libgpiod 1.6).
# The sensor links: serial, TCP, UDP byte streams and the UDP spinning lidar (recvmmsg);
# V4L2 capture and the RGB-D camera (MJPG through hal_jpeg); USB discovery, hotplug, reset
# and the libusb bulk transport (usb.hpp).
strider_module(hal_linux
  SOURCES src/linux_clock.cpp src/socket_can.cpp src/gpiod_lines.cpp src/byte_streams.cpp
          src/udp_lidar.cpp src/v4l2_capture.cpp src/v4l2_rgbd.cpp src/usb.cpp
          src/thread_priority.cpp src/pty.cpp
  PUBLIC_DEPS strider::hal strider::hal_lidar strider::hal_jpeg Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBGPIOD PkgConfig::LIBUSB)
