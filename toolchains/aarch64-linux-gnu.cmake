# Cross-compiles Strider for aarch64 Linux (Jetson Orin / Xavier / TX2 / Nano) with Debian's
# aarch64-linux-gnu toolchain against an arm64 sysroot built by `scripts/setup --cross`.
#   STRIDER_SYSROOT     the sysroot (default /var/cache/strider/sysroot-arm64, or $STRIDER_SYSROOT)
#   STRIDER_TARGET_CPU  generic (armv8-a) | orin (cortex-a78ae) | xavier (carmel, armv8.2-a) |
#                       tx2 | nano (cortex-a57)
# Tests run through qemu-aarch64 (CMAKE_CROSSCOMPILING_EMULATOR), so `ctest` works on the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(DEFINED ENV{STRIDER_SYSROOT})
  set(_strider_sysroot_default "$ENV{STRIDER_SYSROOT}")
else()
  set(_strider_sysroot_default "/var/cache/strider/sysroot-arm64")
endif()
set(STRIDER_SYSROOT "${_strider_sysroot_default}" CACHE PATH "arm64 sysroot (scripts/setup --cross)")
if(NOT EXISTS "${STRIDER_SYSROOT}/usr/include/aarch64-linux-gnu")
  message(FATAL_ERROR "No arm64 sysroot at ${STRIDER_SYSROOT}: run `scripts/setup --cross` "
    "or set STRIDER_SYSROOT")
endif()

# JetPack 6 ships g++ 11: build with Debian's cross g++ 11 where it is installed (scripts/setup
# --cross installs it, and scripts/sysroot-packages picks the same one for the sysroot's C++
# library), else with the default cross compiler.
find_program(_strider_cross_cxx NAMES aarch64-linux-gnu-g++-11 aarch64-linux-gnu-g++ NO_CACHE)
if(NOT _strider_cross_cxx)
  message(FATAL_ERROR "No aarch64-linux-gnu-g++: run `scripts/setup --cross`")
endif()
string(REGEX REPLACE "g\\+\\+(-[0-9]+)?$" "gcc\\1" _strider_cross_cc "${_strider_cross_cxx}")
set(CMAKE_C_COMPILER "${_strider_cross_cc}")
set(CMAKE_CXX_COMPILER "${_strider_cross_cxx}")
set(CMAKE_SYSROOT "${STRIDER_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${STRIDER_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Debian's cross gcc finds the startup files of a multiarch sysroot only with -B.
set(_strider_libdir "${STRIDER_SYSROOT}/usr/lib/aarch64-linux-gnu")
string(APPEND CMAKE_C_FLAGS_INIT " -B${_strider_libdir}")
string(APPEND CMAKE_CXX_FLAGS_INIT " -B${_strider_libdir}")
string(APPEND CMAKE_EXE_LINKER_FLAGS_INIT " -B${_strider_libdir} -Wl,-rpath-link,${_strider_libdir}")
string(APPEND CMAKE_SHARED_LINKER_FLAGS_INIT " -B${_strider_libdir} -Wl,-rpath-link,${_strider_libdir}")

set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR} "${_strider_libdir}/pkgconfig:${STRIDER_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${STRIDER_SYSROOT}")

set(STRIDER_TARGET_CPU "generic" CACHE STRING "Jetson CPU: generic, orin, xavier, tx2, nano")
set_property(CACHE STRIDER_TARGET_CPU PROPERTY STRINGS generic orin xavier tx2 nano)
if(STRIDER_TARGET_CPU STREQUAL "generic")
  set(STRIDER_TARGET_CPU_FLAGS "-march=armv8-a")
elseif(STRIDER_TARGET_CPU STREQUAL "orin")
  set(STRIDER_TARGET_CPU_FLAGS "-mcpu=cortex-a78ae")
elseif(STRIDER_TARGET_CPU STREQUAL "xavier")
  # NVIDIA Carmel is an ARMv8.2-A core with FP16; GCC has no -mcpu=carmel (only LLVM does).
  set(STRIDER_TARGET_CPU_FLAGS "-march=armv8.2-a+fp16")
elseif(STRIDER_TARGET_CPU STREQUAL "tx2" OR STRIDER_TARGET_CPU STREQUAL "nano")
  set(STRIDER_TARGET_CPU_FLAGS "-mcpu=cortex-a57")
else()
  message(FATAL_ERROR "STRIDER_TARGET_CPU='${STRIDER_TARGET_CPU}': expected generic, orin, "
    "xavier, tx2 or nano")
endif()

find_program(STRIDER_QEMU_AARCH64 qemu-aarch64)
if(STRIDER_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${STRIDER_QEMU_AARCH64};-L;${STRIDER_SYSROOT}")
else()
  message(WARNING "qemu-aarch64 not found (scripts/setup --cross installs qemu-user): "
    "the cross-built tests cannot run on this host")
endif()
