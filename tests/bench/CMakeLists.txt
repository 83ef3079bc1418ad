find_package(benchmark REQUIRED)
add_executable(strider_bench_core bench_core.cpp)
target_link_libraries(strider_bench_core PRIVATE strider::app strider::hal_sim benchmark::benchmark
  strider::options)
