#include "strider/core/alloc_counter.hpp"

namespace strider::core {
std::atomic<std::uint64_t> g_exempt_allocations{0};
thread_local int t_allocation_exemption __attribute__((tls_model("initial-exec"))) = 0;

// The thread-local's address is the thread pointer plus a fixed offset; GCC's -fsanitize=null
// flags that load as a null pointer, so the two accessors are not instrumented.
__attribute__((no_sanitize("undefined"))) void enter_allocation_exemption() {
  ++t_allocation_exemption;
}
__attribute__((no_sanitize("undefined"))) void leave_allocation_exemption() {
  --t_allocation_exemption;
}
}  // namespace strider::core
