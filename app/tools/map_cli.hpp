#pragma once
// `strider map`: an occupancy map from a keyframe file, in the map_server format.
#include <cstdio>

namespace strider::app {

int cmd_map(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

}  // namespace strider::app
