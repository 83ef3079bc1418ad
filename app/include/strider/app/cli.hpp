#pragma once
// The `strider` command line, callable in-process so tests see exactly what main() returns.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>

namespace strider::app {

struct CliSignals {
  volatile std::sig_atomic_t* stats_request = nullptr;  // SIGUSR1
  volatile std::sig_atomic_t* stop_request = nullptr;   // SIGINT, SIGTERM
  // The executable's counting allocator, where it links one (strider_alloc_counter): `run`
  // counts the heap allocations of the steady state into the report.
  std::atomic<bool>* count_allocations = nullptr;
  const std::atomic<std::uint64_t>* allocations = nullptr;
};

// Exit codes: 0 success, 1 run-time failure, 2 bad usage or bad configuration.
int cli_main(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
             const CliSignals& signals = {});

}  // namespace strider::app
