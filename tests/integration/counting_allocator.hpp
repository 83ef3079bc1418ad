#pragma once
// The tests' names for the counting allocator (strider/core/alloc_counter.hpp).
#include "strider/core/alloc_counter.hpp"

namespace strider::test {
using core::g_allocations;
using core::g_count_allocations;
using core::g_frees;
}  // namespace strider::test
