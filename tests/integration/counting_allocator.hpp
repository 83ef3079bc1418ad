#pragma once
#include <atomic>
#include <cstdint>

namespace strider::test {
extern std::atomic<bool> g_count_allocations;
extern std::atomic<std::uint64_t> g_allocations;
extern std::atomic<std::uint64_t> g_frees;
}  // namespace strider::test
