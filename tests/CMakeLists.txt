if(STRIDER_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)

  # strider_test(NAME SOURCES... LIBS ... [LABELS ...]): one gtest binary, tests discovered when
  # ctest runs (through qemu-aarch64 in the cross build).
  # COST: `ctest -j` starts the costliest tests first, but a fresh clone has no timing
  # history, so the binaries whose tests run missions (up to a minute each) say so; started
  # last, one of them would leave a core idle at the end of the stage.
  function(strider_test name)
    cmake_parse_arguments(T "" "COST" "SOURCES;LIBS;LABELS" ${ARGN})
    if(NOT T_COST)
      set(T_COST 0)
    endif()
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main strider::options)
    target_compile_definitions(${name} PRIVATE STRIDER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600 COST ${T_COST})
  endfunction()

  add_subdirectory(unit)
  add_subdirectory(integration)
  add_subdirectory(fuzz)
  if(STRIDER_TARGET_TESTS)
    add_subdirectory(target)
  endif()
endif()
if(STRIDER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
