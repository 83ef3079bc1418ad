#include <gtest/gtest.h>

#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"

namespace strider::core {
namespace {

TEST(Arena, CountsBytesAndAligns) {
  Arena arena("module");
  auto* a = arena.allocate<std::uint8_t>(3);
  auto* b = arena.allocate<double>(4);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) % alignof(double), 0U);
  EXPECT_EQ(arena.bytes(), 3 + 4 * sizeof(double));
  EXPECT_EQ(arena.blocks(), 2U);
  EXPECT_STREQ(arena.name(), "module");
}

TEST(Arena, RefusesEverythingAfterSeal) {
  Arena arena("module");
  arena.seal();
  EXPECT_EQ(arena.allocate<int>(1), nullptr);
  FixedVector<int> v;
  EXPECT_FALSE(v.init(arena, 8));
  EXPECT_EQ(arena.refused(), 2U);
  EXPECT_EQ(arena.bytes(), 0U);
}

TEST(Arena, RefusesWhenOutOfBlockSlots) {
  Arena arena("module");
  for (std::size_t i = 0; i < Arena::kMaxBlocks; ++i) ASSERT_NE(arena.allocate<int>(1), nullptr);
  EXPECT_EQ(arena.allocate<int>(1), nullptr);
  EXPECT_EQ(arena.refused(), 1U);
}

}  // namespace
}  // namespace strider::core
