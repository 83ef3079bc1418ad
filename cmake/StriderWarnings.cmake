# Project-wide compile options, applied through one interface target every module links.
add_library(strider_options INTERFACE)
add_library(strider::options ALIAS strider_options)
target_compile_options(strider_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align
  -Wformat=2 -Wimplicit-fallthrough)
if(STRIDER_WERROR)
  target_compile_options(strider_options INTERFACE -Werror)
endif()
if(STRIDER_BOUNDS_CHECKS OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_definitions(strider_options INTERFACE STRIDER_BOUNDS_CHECKS=1)
endif()
if(STRIDER_SANITIZE)
  target_compile_definitions(strider_options INTERFACE STRIDER_SANITIZE=1 STRIDER_BOUNDS_CHECKS=1)
  target_compile_options(strider_options INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(strider_options INTERFACE -fsanitize=address,undefined)
endif()
# Target CPU tuning for the Jetson cross build (see toolchains/aarch64-linux-gnu.cmake).
if(STRIDER_TARGET_CPU_FLAGS)
  target_compile_options(strider_options INTERFACE ${STRIDER_TARGET_CPU_FLAGS})
endif()

# strider_module(NAME SOURCES ... DEPS ...): one library per module, public headers in
# <dir>/include/strider/<module>/.
function(strider_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(strider_${name} STATIC ${M_SOURCES})
  add_library(strider::${name} ALIAS strider_${name})
  target_include_directories(strider_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(strider_${name} PUBLIC strider::options ${M_PUBLIC_DEPS}
    PRIVATE ${M_PRIVATE_DEPS})
endfunction()
