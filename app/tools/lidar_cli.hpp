#pragma once
// `strider lidar decode`: the points of a spinning-lidar capture as CSV, to check a sensor.
#include <cstdio>

namespace strider::app {

int cmd_lidar(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

}  // namespace strider::app
