#pragma once
// `strider ctl SOCKET status | enable | stop | goal X Y YAW | cancel`: the operator's client of a
// running robot's control socket (robot file control.socket, docs/robot.md).
#include <cstdio>

namespace strider::app {

int cmd_ctl(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

}  // namespace strider::app
