configure_file(cli/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

# The robot program (docs/architecture.md): the backend-neutral assembly, its tasks and table
# (robot/), one assembly per backend (backends/), the configuration (config/) and the report
# and map files (report/). Private headers are found by name across these folders.
set(STRIDER_APP_PRIVATE_DIRS
  ${CMAKE_CURRENT_SOURCE_DIR}/robot ${CMAKE_CURRENT_SOURCE_DIR}/backends
  ${CMAKE_CURRENT_SOURCE_DIR}/report ${CMAKE_CURRENT_SOURCE_DIR}/config
  ${CMAKE_CURRENT_BINARY_DIR}/generated CACHE INTERNAL "the robot program's private headers")
strider_module(app
  SOURCES robot/scheduler.cpp robot/tasks.cpp robot/localization.cpp robot/runtime.cpp robot/planning.cpp
          robot/stair_task.cpp robot/drive_setup.cpp robot/drive_stack.cpp robot/control.cpp
          backends/sim_backend.cpp backends/wire_sim.cpp backends/linux_backend.cpp
          config/config.cpp config/robot_config.cpp config/params_config.cpp config/world_config.cpp
          report/report.cpp report/trajectory_eval.cpp report/nav_report.cpp report/map.cpp report/map_io.cpp
          report/image_file.cpp
  PUBLIC_DEPS strider::hal strider::hal_sim strider::perception strider::nav
  PRIVATE_DEPS strider::hal_canopen strider::hal_odrive strider::hal_linux strider::hal_lidar
               strider::hal_scip strider::hal_mavlink yaml-cpp Threads::Threads opencv_core
               opencv_imgproc PkgConfig::LIBPNG)
target_include_directories(strider_app PRIVATE ${STRIDER_APP_PRIVATE_DIRS})

# The command-line tools (tools/): datasets, training and evaluation, lidar decoding, sensor
# checks and simulated sensors, the drive bench, maps from keyframes, the control client. The
# robot program does not depend on them.
add_library(strider_tools STATIC
  tools/lidar_cli.cpp tools/map_cli.cpp tools/sensor_options.cpp tools/sensor_check.cpp tools/sim_sensor.cpp tools/ffs_gadget.cpp
  tools/stair_dataset.cpp tools/stair_margin.cpp tools/stairs_cli.cpp tools/eval.cpp tools/drive_test.cpp
  tools/ctl.cpp tools/carmen_log.cpp tools/slam_cli.cpp cli/cli.cpp cli/run_cli.cpp)
add_library(strider::tools ALIAS strider_tools)
target_include_directories(strider_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools
  ${CMAKE_CURRENT_SOURCE_DIR}/cli
  PRIVATE ${STRIDER_APP_PRIVATE_DIRS})
target_link_libraries(strider_tools PUBLIC strider::options strider::app
  PRIVATE strider::hal_canopen strider::hal_odrive strider::hal_linux strider::hal_lidar
          strider::hal_scip strider::hal_mavlink yaml-cpp nlohmann_json::nlohmann_json
          Threads::Threads opencv_core opencv_imgproc opencv_imgcodecs opencv_ml)

add_executable(strider cli/main.cpp cli/signals.cpp)
target_link_libraries(strider PRIVATE strider::tools)
target_include_directories(strider PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)

# The robot computer's program: the robot (run, ctl) and the bench tools (drive-test,
# sim-drives, sensor-check, sim-sensor), without the dataset, training and evaluation code
# and their libraries (OpenCV's imgcodecs and its closure). The same command line as strider.
add_executable(strider-robot cli/robot_main.cpp cli/signals.cpp)
target_link_libraries(strider-robot PRIVATE strider::tools)
target_include_directories(strider-robot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_options(strider-robot PRIVATE -Wl,--as-needed)

# The bench tools without OpenCV and the perception stack (only what the drive code
# references is linked; --as-needed keeps the unused shared libraries out).
add_executable(strider-drive cli/drive_main.cpp)
target_link_libraries(strider-drive PRIVATE strider::tools)
target_include_directories(strider-drive PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_options(strider-drive PRIVATE -Wl,--as-needed)

# The steady state's own allocation count in report.json (memory.heap_allocations_after_start),
# from the counting allocator; not under AddressSanitizer, whose allocator forbids replacing it.
foreach(exe strider strider-robot)
  if(NOT STRIDER_SANITIZE)
    target_sources(${exe} PRIVATE $<TARGET_OBJECTS:strider_alloc_counter>)
    target_compile_definitions(${exe} PRIVATE STRIDER_ALLOC_COUNTER=1)
  else()
    target_compile_definitions(${exe} PRIVATE STRIDER_ALLOC_COUNTER=0)
  endif()
endforeach()
