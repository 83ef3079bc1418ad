strider_test(strider_integration_run SOURCES test_run.cpp
  LIBS strider::tools yaml-cpp LABELS integration COST 50)

# Closed-loop navigation in every shipped world (several simulated minutes each): host-speed
# builds only; the sanitized and emulated builds run the default mission's tests instead.
if(NOT STRIDER_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  strider_test(strider_integration_nav_worlds SOURCES test_nav_worlds.cpp
    LIBS strider::tools yaml-cpp LABELS "integration;nav-worlds" COST 50)
endif()

# The wire-level mission: a short run in every build; the whole mission against the direct
# simulation's detections in host-speed builds.
strider_test(strider_integration_wire SOURCES test_wire.cpp
  LIBS strider::tools strider::hal_linux strider::hal_lidar yaml-cpp LABELS integration COST 50)
if(NOT STRIDER_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  target_compile_definitions(strider_integration_wire PRIVATE STRIDER_WIRE_FULL_MISSION=1)
else()
  target_compile_definitions(strider_integration_wire PRIVATE STRIDER_WIRE_FULL_MISSION=0)
endif()

# The zero-allocation test replaces malloc / operator new with counting versions, which
# AddressSanitizer's own allocator forbids: it runs in every build but the asan one.
if(NOT STRIDER_SANITIZE)
  strider_test(strider_integration_zero_alloc SOURCES test_zero_alloc.cpp $<TARGET_OBJECTS:strider_alloc_counter>
    LIBS strider::tools LABELS integration COST 50)
endif()

# The real binary, as a user runs it: exit codes and a valid JSON report. These start host
# processes from a shell, so the emulated cross build leaves them out.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 COMPONENTS Interpreter)
  add_test(NAME cli.run_default_mission
    COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_run.sh
            $<TARGET_FILE:strider> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  set_tests_properties(cli.run_default_mission PROPERTIES LABELS "integration;host-only"
    TIMEOUT 300 COST 50)
  add_test(NAME cli.prior_map_mission
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prior_map_run.sh $<TARGET_FILE:strider>
            ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/prior_map)
  set_tests_properties(cli.prior_map_mission PROPERTIES LABELS "integration;host-only"
    TIMEOUT 300 COST 40)
  add_test(NAME cli.kidnap_mission
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kidnap_run.sh $<TARGET_FILE:strider>
            ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/kidnap)
  set_tests_properties(cli.kidnap_mission PROPERTIES LABELS "integration;host-only"
    TIMEOUT 300 COST 40)
  add_test(NAME cli.slam
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slam_cli.sh $<TARGET_FILE:strider>
            ${CMAKE_CURRENT_BINARY_DIR}/slam_cli)
  set_tests_properties(cli.slam PROPERTIES LABELS "integration;host-only" TIMEOUT 300 COST 50)
  # The RGB-D stair classifier on the shipped test set (not under the sanitizers: rendering
  # 400 frames there takes minutes and checks nothing the unit tests do not).
  if(NOT STRIDER_SANITIZE)
    add_test(NAME cli.stairs_shipped_test_set
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stairs_eval.sh $<TARGET_FILE:strider>
              ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/stairs_test_set)
    set_tests_properties(cli.stairs_shipped_test_set PROPERTIES LABELS "integration;host-only"
      TIMEOUT 600 COST 50)
  endif()
endif()
