find_package(benchmark REQUIRED)
add_executable(strider_bench_core bench_core.cpp)
target_link_libraries(strider_bench_core PRIVATE strider::app strider::hal_sim benchmark::benchmark
  strider::options)

add_executable(strider_bench_sim bench_sim.cpp)
target_link_libraries(strider_bench_sim PRIVATE strider::app strider::hal_sim benchmark::benchmark
  strider::options)
target_compile_definitions(strider_bench_sim PRIVATE STRIDER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
