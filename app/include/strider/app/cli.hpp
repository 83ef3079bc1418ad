#pragma once
// The `strider` command line, callable in-process so tests see exactly what main() returns.
#include <csignal>
#include <cstdio>

namespace strider::app {

struct CliSignals {
  volatile std::sig_atomic_t* stats_request = nullptr;  // SIGUSR1
  volatile std::sig_atomic_t* stop_request = nullptr;   // SIGINT, SIGTERM
};

// Exit codes: 0 success, 1 run-time failure, 2 bad usage or bad configuration.
int cli_main(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
             const CliSignals& signals = {});

}  // namespace strider::app
