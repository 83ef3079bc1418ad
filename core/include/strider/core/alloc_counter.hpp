#pragma once
// The counting allocator (core/src/alloc_counter.cpp, the strider_alloc_counter object
// library): every malloc / operator new while g_count_allocations is set is counted. It is
// the steady state's zero-allocation check, in the tests and in the robot program itself. It
// has no exceptions: every thread, the pose-graph optimiser's included, is counted.
#include <atomic>
#include <cstdint>

namespace strider::core {
extern std::atomic<bool> g_count_allocations;
extern std::atomic<std::uint64_t> g_allocations;
extern std::atomic<std::uint64_t> g_frees;
}  // namespace strider::core
