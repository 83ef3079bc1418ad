strider_module(core
  SOURCES src/arena.cpp src/log.cpp src/check.cpp src/error_text.cpp
  PUBLIC_DEPS Threads::Threads)

# The counting allocator, for executables only (a static library's malloc would not interpose
# reliably): the zero-allocation tests and the robot program's own steady-state count.
add_library(strider_alloc_counter OBJECT src/alloc_counter.cpp)
target_link_libraries(strider_alloc_counter PRIVATE strider::options)
target_include_directories(strider_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
