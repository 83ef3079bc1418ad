cmake_minimum_required(VERSION 3.22)
project(strider VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# CI exports CI=true: warnings are errors there, and for anyone who asks for it.
if(DEFINED ENV{CI})
  set(_strider_werror_default ON)
else()
  set(_strider_werror_default OFF)
endif()
option(STRIDER_WERROR "Treat compiler warnings as errors" ${_strider_werror_default})
option(STRIDER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STRIDER_BOUNDS_CHECKS "Bounds-check the fixed containers (on in debug and asan)" OFF)
option(STRIDER_BUILD_TESTS "Build the unit and integration tests" ON)
option(STRIDER_BUILD_BENCH "Build the benchmarks" ON)
option(STRIDER_TARGET_TESTS "Register the real-kernel target stage (tests/target, label target)" OFF)

include(cmake/StriderWarnings.cmake)

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# SuiteSparse's AMD ordering and LDL factorisation (the pose graph's solver). Debian 12 and
# Ubuntu 22.04 ship no CMake package for them: the header and the library by name.
find_path(SUITESPARSE_INCLUDE_DIR suitesparse/ldl.h REQUIRED)
find_library(SUITESPARSE_AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSE_LDL_LIBRARY ldl REQUIRED)
add_library(strider_suitesparse INTERFACE)
target_include_directories(strider_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(strider_suitesparse INTERFACE ${SUITESPARSE_LDL_LIBRARY}
                      ${SUITESPARSE_AMD_LIBRARY})
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ml)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod>=1.6)
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2.0)
  message(FATAL_ERROR "libgpiod ${LIBGPIOD_VERSION} found; Strider uses the 1.6 API (as on JetPack's Ubuntu)")
endif()

# Build identity for `strider version` and the report.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE STRIDER_GIT_SHA
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT STRIDER_GIT_SHA)
  set(STRIDER_GIT_SHA "unknown")
endif()

if(STRIDER_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(perception)
add_subdirectory(nav)
add_subdirectory(app)
if(STRIDER_BUILD_TESTS OR STRIDER_BUILD_BENCH)
  add_subdirectory(tests)
endif()
