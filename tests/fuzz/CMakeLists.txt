# Fuzz harnesses. The replay test runs in every preset; with -DSTRIDER_FUZZ=ON (clang) the
# libFuzzer binary is built too:
#   CXX=clang++ cmake -B build/fuzz -DSTRIDER_FUZZ=ON -DSTRIDER_BUILD_BENCH=OFF
#   cmake --build build/fuzz --target strider_fuzz_canopen && build/fuzz/tests/fuzz/strider_fuzz_canopen
strider_test(strider_fuzz_replay_canopen SOURCES test_canopen_fuzz_replay.cpp
  LIBS strider::hal_sim strider::hal_canopen strider::hal_odrive LABELS unit)
strider_test(strider_fuzz_replay_keyframes SOURCES test_keyframes_fuzz_replay.cpp
  LIBS strider::perception LABELS unit)
strider_test(strider_fuzz_replay_carmen SOURCES test_carmen_fuzz_replay.cpp
  LIBS strider::tools LABELS unit)
target_include_directories(strider_fuzz_replay_carmen PRIVATE ${CMAKE_SOURCE_DIR}/app/tools)
find_package(JPEG REQUIRED)  # the replay test's MJPG seeds come from libjpeg
strider_test(strider_fuzz_replay_sensors SOURCES test_sensors_fuzz_replay.cpp
  LIBS strider::hal_sim strider::hal_scip strider::hal_lidar strider::hal_mavlink
  strider::hal_jpeg JPEG::JPEG LABELS unit)
option(STRIDER_FUZZ "Build libFuzzer targets (clang only)" OFF)
if(STRIDER_FUZZ)
  add_executable(strider_fuzz_canopen fuzz_canopen.cpp)
  target_compile_options(strider_fuzz_canopen PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(strider_fuzz_canopen PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(strider_fuzz_canopen PRIVATE strider::hal_sim strider::hal_canopen
  strider::hal_odrive)
  add_executable(strider_fuzz_keyframes fuzz_keyframes.cpp)
  target_compile_options(strider_fuzz_keyframes PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(strider_fuzz_keyframes PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(strider_fuzz_keyframes PRIVATE strider::perception)
  add_executable(strider_fuzz_carmen fuzz_carmen.cpp)
  target_compile_options(strider_fuzz_carmen PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(strider_fuzz_carmen PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(strider_fuzz_carmen PRIVATE strider::tools)
  target_include_directories(strider_fuzz_carmen PRIVATE ${CMAKE_SOURCE_DIR}/app/tools)
  foreach(t scip lidar mavlink jpeg)
    add_executable(strider_fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(strider_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(strider_fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(strider_fuzz_${t} PRIVATE strider::hal_sim strider::hal_scip
      strider::hal_lidar strider::hal_mavlink strider::hal_jpeg)
  endforeach()
endif()
target_include_directories(strider_fuzz_replay_sensors PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
