#pragma once
// The executables' signal handlers (SIGUSR1: statistics; SIGINT / SIGTERM: stop) and, where
// the executable links the counting allocator, its counters: what `run` reads through
// CliSignals. Compiled into each executable, not into a library: the flags are its only globals.
#include "strider/app/cli.hpp"

namespace strider::app {

CliSignals install_cli_signals();

}  // namespace strider::app
