#pragma once
// The counting allocator (core/src/alloc_counter.cpp, the strider_alloc_counter object
// library): every malloc / operator new while g_count_allocations is set is counted. It is
// the steady state's zero-allocation check, in the tests and in the robot program itself.
//
// One declared exception: code inside an AllocationExemption on its thread is counted apart,
// in g_exempt_allocations. Only the pose-graph optimiser uses it (Eigen's sparse LDLT takes its
// working memory from the heap; docs/localization.md), so the report can show both numbers.
#include <atomic>
#include <cstdint>

namespace strider::core {
extern std::atomic<bool> g_count_allocations;
extern std::atomic<std::uint64_t> g_allocations;
extern std::atomic<std::uint64_t> g_frees;
// Defined in the core library (every executable has them, counting or not).
extern std::atomic<std::uint64_t> g_exempt_allocations;
extern thread_local int t_allocation_exemption __attribute__((tls_model("initial-exec")));

// Out of line (core/src/alloc_exemption.cpp): UBSan's null check misreads an initial-exec
// thread-local's address in inlined code.
void enter_allocation_exemption();
void leave_allocation_exemption();

class AllocationExemption {
 public:
  AllocationExemption() { enter_allocation_exemption(); }
  ~AllocationExemption() { leave_allocation_exemption(); }
  AllocationExemption(const AllocationExemption&) = delete;
  AllocationExemption& operator=(const AllocationExemption&) = delete;
};
}  // namespace strider::core
