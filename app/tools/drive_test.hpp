#pragma once
// `strider drive-test`: the drive stack alone on real interfaces (SocketCAN, libgpiod), wheels
// off the ground: the same e-stop, CAN, drive and safety-chain tasks as a mission, on the
// static scheduler in real time, fed a back-and-forth speed profile instead of a navigator.
// `strider sim-drives`: simulated motor controllers (CiA 402 or ODrive, per the robot file)
// on a real SocketCAN interface, the peer of drive-test in the target test bed.
#include <cstdio>

#include "strider/app/cli.hpp"

namespace strider::app {

int cmd_drive_test(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals);
int cmd_sim_drives(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals);

}  // namespace strider::app
