# Interfaces only: header-only target every backend and consumer links.
add_library(strider_hal INTERFACE)
add_library(strider::hal ALIAS strider_hal)
target_include_directories(strider_hal INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(strider_hal INTERFACE strider::core)

add_subdirectory(canopen)
add_subdirectory(odrive)
add_subdirectory(scip)
add_subdirectory(lidar)
add_subdirectory(mavlink)
add_subdirectory(jpeg)
add_subdirectory(sim)
add_subdirectory(linux)
