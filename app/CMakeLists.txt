configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp @ONLY)

strider_module(app
  SOURCES src/scheduler.cpp src/config.cpp src/tasks.cpp src/runtime.cpp src/report.cpp
          src/planning.cpp src/map_io.cpp src/nav_report.cpp src/map_cli.cpp src/lidar_cli.cpp src/sensor_cli.cpp src/ffs_gadget.cpp
          src/map.cpp src/eval.cpp src/cli.cpp src/drive_setup.cpp src/drive_test.cpp
          src/wire_sim.cpp src/stair_dataset.cpp src/stairs_cli.cpp src/stair_task.cpp
  PUBLIC_DEPS strider::hal strider::hal_sim strider::perception strider::nav
  PRIVATE_DEPS strider::hal_canopen strider::hal_odrive strider::hal_linux strider::hal_lidar
               strider::hal_scip strider::hal_mavlink yaml-cpp Threads::Threads opencv_core
               opencv_imgproc opencv_imgcodecs)
target_include_directories(strider_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(strider src/main.cpp)
target_link_libraries(strider PRIVATE strider::app)

# The drive bench tools without OpenCV and the perception stack (only what the drive code
# references is linked; --as-needed keeps the unused shared libraries out).
add_executable(strider-drive src/drive_main.cpp)
target_link_libraries(strider-drive PRIVATE strider::app)
target_link_options(strider-drive PRIVATE -Wl,--as-needed)
