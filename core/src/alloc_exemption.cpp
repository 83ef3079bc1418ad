#include "strider/core/alloc_counter.hpp"

namespace strider::core {
std::atomic<std::uint64_t> g_exempt_allocations{0};
thread_local int t_allocation_exemption __attribute__((tls_model("initial-exec"))) = 0;
}  // namespace strider::core
