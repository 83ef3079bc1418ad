strider_test(strider_unit_core SOURCES test_containers.cpp test_arena.cpp test_geometry.cpp
  LIBS strider::core Threads::Threads LABELS unit)
strider_test(strider_unit_scheduler SOURCES test_scheduler.cpp
  LIBS strider::tools strider::hal_sim strider::hal_linux LABELS unit)
strider_test(strider_unit_hal_sim SOURCES test_sim_hal.cpp
  LIBS strider::hal_sim LABELS unit)
strider_test(strider_unit_modules SOURCES test_modules.cpp
  LIBS strider::perception strider::nav LABELS unit)
strider_test(strider_unit_stream SOURCES test_stream.cpp
  LIBS strider::perception LABELS unit)
strider_test(strider_unit_structures SOURCES test_structures.cpp
  LIBS strider::perception LABELS unit)
strider_test(strider_unit_config SOURCES test_config.cpp
  LIBS strider::tools LABELS unit)
strider_test(strider_unit_clock SOURCES test_clock_conformance.cpp
  LIBS strider::hal_sim strider::hal_linux LABELS unit)
strider_test(strider_unit_dependencies SOURCES test_dependencies.cpp
  LIBS Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp PkgConfig::LIBUSB PkgConfig::LIBGPIOD LABELS unit)
strider_test(strider_unit_canopen SOURCES test_canopen.cpp
  LIBS strider::hal_sim strider::hal_canopen LABELS unit)
strider_test(strider_unit_eval SOURCES test_eval.cpp LIBS strider::tools LABELS unit)
strider_test(strider_unit_plant SOURCES test_plant.cpp
  LIBS strider::hal_sim strider::hal_canopen strider::nav LABELS unit)
strider_test(strider_unit_drive SOURCES test_drive.cpp
  LIBS strider::nav strider::hal_sim strider::hal_odrive strider::hal_linux LABELS unit)
strider_test(strider_unit_drive_task SOURCES test_drive_task.cpp
  LIBS strider::tools strider::hal_sim LABELS unit)
# The drive's tasks are private to the app; this test reaches them directly.
target_include_directories(strider_unit_drive_task PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
strider_test(strider_unit_localization_task SOURCES test_localization_task.cpp
  LIBS strider::tools LABELS unit)
target_include_directories(strider_unit_localization_task PRIVATE ${STRIDER_APP_PRIVATE_DIRS})
strider_test(strider_unit_control SOURCES test_control.cpp LIBS strider::tools LABELS unit)
target_include_directories(strider_unit_control PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
strider_test(strider_unit_nav SOURCES test_nav.cpp LIBS strider::nav LABELS unit)
strider_test(strider_unit_occupancy SOURCES test_occupancy.cpp LIBS strider::tools LABELS unit)
target_include_directories(strider_unit_occupancy PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
strider_test(strider_unit_mavlink SOURCES test_mavlink.cpp
  LIBS strider::hal_mavlink strider::hal_sim LABELS unit)
strider_test(strider_unit_lidar_packets SOURCES test_lidar_packets.cpp
  LIBS strider::hal_lidar LABELS unit)
strider_test(strider_unit_scip SOURCES test_scip.cpp
  LIBS strider::hal_scip strider::hal_sim strider::hal_linux LABELS unit)
strider_test(strider_unit_sensor_links SOURCES test_sensor_links.cpp
  LIBS strider::hal_linux strider::hal_mavlink LABELS unit)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(strider_unit_sensor_links PRIVATE STRIDER_QEMU_USER=1)
else()
  target_compile_definitions(strider_unit_sensor_links PRIVATE STRIDER_QEMU_USER=0)
endif()
strider_test(strider_unit_lidar_cli SOURCES test_lidar_cli.cpp LIBS strider::tools strider::hal_lidar LABELS unit)
target_include_directories(strider_unit_lidar_cli PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
strider_test(strider_unit_v4l2 SOURCES test_v4l2.cpp LIBS strider::hal_linux LABELS unit)
strider_test(strider_unit_usb SOURCES test_usb.cpp LIBS strider::hal_linux LABELS unit)
# The JPEG decoder is checked against libjpeg-turbo (a test-only dependency, installed with
# OpenCV); the allocation count needs the counting allocator, which asan forbids.
find_package(JPEG REQUIRED)
if(NOT STRIDER_SANITIZE)
  strider_test(strider_unit_jpeg SOURCES test_jpeg.cpp $<TARGET_OBJECTS:strider_alloc_counter>
    LIBS strider::hal_jpeg JPEG::JPEG LABELS unit)
  target_compile_definitions(strider_unit_jpeg PRIVATE STRIDER_COUNT_ALLOCATIONS=1)
  target_include_directories(strider_unit_jpeg PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
else()
  strider_test(strider_unit_jpeg SOURCES test_jpeg.cpp LIBS strider::hal_jpeg JPEG::JPEG LABELS unit)
endif()
target_include_directories(strider_unit_jpeg PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
# The RGB-D stair pipeline, its stages checked against OpenCV; the allocation count as above.
if(NOT STRIDER_SANITIZE)
  strider_test(strider_unit_stair_vision SOURCES test_stair_vision.cpp
    $<TARGET_OBJECTS:strider_alloc_counter> LIBS strider::perception ${OpenCV_LIBS} LABELS unit)
  target_compile_definitions(strider_unit_stair_vision PRIVATE STRIDER_COUNT_ALLOCATIONS=1)
  target_include_directories(strider_unit_stair_vision PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
else()
  strider_test(strider_unit_stair_vision SOURCES test_stair_vision.cpp
    LIBS strider::perception ${OpenCV_LIBS} LABELS unit)
endif()
strider_test(strider_unit_stairs_app SOURCES test_stairs_app.cpp LIBS strider::tools LABELS unit)
target_include_directories(strider_unit_stairs_app PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
# The pose graph's allocation count as for the JPEG decoder.
if(NOT STRIDER_SANITIZE)
  strider_test(strider_unit_slam SOURCES test_slam.cpp $<TARGET_OBJECTS:strider_alloc_counter>
    LIBS strider::tools LABELS unit COST 20)
  target_compile_definitions(strider_unit_slam PRIVATE STRIDER_COUNT_ALLOCATIONS=1)
  target_include_directories(strider_unit_slam PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration)
else()
  strider_test(strider_unit_slam SOURCES test_slam.cpp LIBS strider::tools LABELS unit COST 20)
endif()
target_include_directories(strider_unit_slam PRIVATE ${STRIDER_APP_PRIVATE_DIRS} ${CMAKE_SOURCE_DIR}/app/tools)
strider_test(strider_unit_odom_filter SOURCES test_odom_filter.cpp LIBS strider::perception LABELS unit)
