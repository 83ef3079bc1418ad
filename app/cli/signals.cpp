#include "signals.hpp"

#include <csignal>

#if STRIDER_ALLOC_COUNTER
#include "strider/core/alloc_counter.hpp"
#endif

namespace strider::app {

namespace {
// Signal handlers can only touch flags; these two are the program's only globals.
volatile std::sig_atomic_t g_stats_request = 0;
volatile std::sig_atomic_t g_stop_request = 0;
}  // namespace

CliSignals install_cli_signals() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stats_request = 1; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = [](int) { g_stop_request = 1; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
#if STRIDER_ALLOC_COUNTER
  return CliSignals{&g_stats_request, &g_stop_request, &core::g_count_allocations,
                    &core::g_allocations};
#else
  return CliSignals{&g_stats_request, &g_stop_request};
#endif
}

}  // namespace strider::app
