#include <csignal>
#include <cstdio>

#include "strider/app/cli.hpp"
#if STRIDER_ALLOC_COUNTER
#include "strider/core/alloc_counter.hpp"
#endif

namespace {
// Signal handlers can only touch flags; these two are the program's only globals.
volatile std::sig_atomic_t g_stats_request = 0;
volatile std::sig_atomic_t g_stop_request = 0;
}  // namespace

int main(int argc, char** argv) {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stats_request = 1; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = [](int) { g_stop_request = 1; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
#if STRIDER_ALLOC_COUNTER
  const strider::app::CliSignals signals{&g_stats_request, &g_stop_request,
                                         &strider::core::g_count_allocations,
                                         &strider::core::g_allocations};
#else
  const strider::app::CliSignals signals{&g_stats_request, &g_stop_request};
#endif
  return strider::app::cli_main(argc, argv, stdout, stderr, signals);
}
