find_package(benchmark REQUIRED)
add_executable(strider_bench_core bench_core.cpp)
target_link_libraries(strider_bench_core PRIVATE strider::tools strider::hal_sim benchmark::benchmark
  strider::options)

add_executable(strider_bench_sim bench_sim.cpp)
target_link_libraries(strider_bench_sim PRIVATE strider::tools strider::hal_sim benchmark::benchmark
  strider::options)
target_compile_definitions(strider_bench_sim PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Streaming-architecture comparison (issue 4). OctoMap and PCL are optional: without them the
# comparison columns print n/a.
find_package(octomap QUIET)
find_package(PCL 1.10 QUIET COMPONENTS common octree kdtree search features)
add_executable(strider_bench_stream bench_stream.cpp)
if(octomap_FOUND AND PCL_FOUND)
  add_library(strider_bench_stream_ref STATIC bench_stream_compare.cpp)
  target_include_directories(strider_bench_stream_ref SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS}
    ${PCL_INCLUDE_DIRS})
  target_compile_definitions(strider_bench_stream_ref PRIVATE ${PCL_DEFINITIONS})
  target_compile_options(strider_bench_stream_ref PRIVATE -w)
  target_link_libraries(strider_bench_stream_ref PRIVATE ${OCTOMAP_LIBRARIES} ${PCL_LIBRARIES})
  message(STATUS "strider_bench_stream: comparing with OctoMap ${octomap_VERSION} and PCL ${PCL_VERSION}")
else()
  add_library(strider_bench_stream_ref STATIC bench_stream_none.cpp)
  message(STATUS "strider_bench_stream: OctoMap / PCL not found (scripts/setup --bench), comparisons n/a")
endif()
target_link_libraries(strider_bench_stream PRIVATE strider_bench_stream_ref strider::tools
  strider::hal_sim strider::perception strider::options)
target_compile_definitions(strider_bench_stream PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(strider_bench_structures bench_structures.cpp)
target_link_libraries(strider_bench_structures PRIVATE strider::tools strider::options)
target_compile_definitions(strider_bench_structures PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Navigation costs (issue 7): plan, inflation, DWA and mapping medians.
add_executable(strider_bench_nav bench_nav.cpp)
target_link_libraries(strider_bench_nav PRIVATE strider::nav strider::perception strider::options)

# The thesis' adaptive-planning experiment: step modes across three kinds of environment
# (the table in docs/navigation.md).
add_executable(strider_bench_nav_modes bench_nav_modes.cpp)
target_link_libraries(strider_bench_nav_modes PRIVATE strider::nav strider::options)

# Sensor decode throughput (issue 8): SCIP scans, lidar packets (and over loopback UDP), MAVLink.
add_executable(strider_bench_sensors bench_sensors.cpp)
find_package(JPEG REQUIRED)  # frames to decode, and libjpeg-turbo's speed for scale
target_link_libraries(strider_bench_sensors PRIVATE strider::hal_linux strider::hal_sim
  strider::hal_scip strider::hal_lidar strider::hal_mavlink strider::hal_jpeg JPEG::JPEG
  strider::options)
target_include_directories(strider_bench_sensors PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# RGB-D stair detection: frames/s on one core and the time of each stage (issue 9).
add_executable(strider_bench_stairs bench_stairs.cpp)
target_link_libraries(strider_bench_stairs PRIVATE strider::tools strider::options)
target_include_directories(strider_bench_stairs PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${PROJECT_SOURCE_DIR}/app/tools)
target_compile_definitions(strider_bench_stairs PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# 2D SLAM (issue 22): the benchmark log's metric, ms per scan, the Hokuyo-sized matcher.
add_executable(strider_bench_slam bench_slam.cpp)
target_link_libraries(strider_bench_slam PRIVATE strider::tools)
target_include_directories(strider_bench_slam PRIVATE ${CMAKE_SOURCE_DIR}/app/tools)
target_compile_definitions(strider_bench_slam PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The default mission end to end (issue 23): real-time factor, the robot's CPU per simulated
# second apart from the simulator's, overruns and the costliest task.
add_executable(strider_bench_mission bench_mission.cpp)
target_link_libraries(strider_bench_mission PRIVATE strider::tools)
target_compile_definitions(strider_bench_mission PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
