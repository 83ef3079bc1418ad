# The MRPT peer's side of the SLAM comparison (scripts/compare-mrpt): a CARMEN-to-rawlog
# converter that keeps the log's own timestamps. A project of its own: the product's build and
# CI do not need MRPT.
cmake_minimum_required(VERSION 3.20)
project(strider_peer_mrpt CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mrpt-obs REQUIRED)
find_package(mrpt-io REQUIRED)
find_package(mrpt-serialization REQUIRED)
add_executable(carmen_to_rawlog carmen_to_rawlog.cpp)
target_link_libraries(carmen_to_rawlog PRIVATE mrpt::obs mrpt::io mrpt::serialization)
