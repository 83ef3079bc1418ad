#include <gtest/gtest.h>

#include <thread>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/object_pool.hpp"
#include "strider/core/ring_buffer.hpp"
#include "strider/core/spsc_ring.hpp"

namespace strider::core {
namespace {

#define STRIDER_EXPECT_BOUNDS_DEATH(stmt)                                         \
  do {                                                                            \
    if (!kStriderBoundsChecks) GTEST_SKIP() << "bounds checks off in this build"; \
    EXPECT_DEATH(stmt, "bounds check failed");                                    \
  } while (0)

TEST(FixedVector, RefusesGrowthPastCapacity) {
  Arena arena("test");
  FixedVector<int> v;
  ASSERT_TRUE(v.init(arena, 3));
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_TRUE(v.emplace_back(3));
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push_back(4));
  EXPECT_EQ(v.size(), 3U);
  EXPECT_EQ(v[2], 3);
  EXPECT_FALSE(v.resize(4));
  EXPECT_TRUE(v.resize(1));
  EXPECT_EQ(v.size(), 1U);
  EXPECT_EQ(arena.bytes(), 3 * sizeof(int));
}

TEST(FixedVector, IndexPastSizeIsCaught) {
  Arena arena("test");
  FixedVector<int> v;
  ASSERT_TRUE(v.init(arena, 4));
  ASSERT_TRUE(v.push_back(1));
  STRIDER_EXPECT_BOUNDS_DEATH((void)v[1]);
}

TEST(FixedVector, PopEmptyIsCaught) {
  Arena arena("test");
  FixedVector<int> v;
  ASSERT_TRUE(v.init(arena, 1));
  STRIDER_EXPECT_BOUNDS_DEATH(v.pop_back());
}

TEST(RingBuffer, OverwritesOldestAndReportsSlot) {
  Arena arena("test");
  RingBuffer<int> r;
  ASSERT_TRUE(r.init(arena, 3));
  EXPECT_EQ(r.push_overwrite(10), 0U);
  EXPECT_EQ(r.push_overwrite(11), 1U);
  EXPECT_EQ(r.push_overwrite(12), 2U);
  EXPECT_TRUE(r.full());
  EXPECT_EQ(r.push_overwrite(13), 0U);  // evicts 10
  EXPECT_EQ(r.push_overwrite(14), 1U);  // evicts 11
  ASSERT_EQ(r.size(), 3U);
  EXPECT_EQ(r[0], 12);
  EXPECT_EQ(r[1], 13);
  EXPECT_EQ(r[2], 14);
  EXPECT_EQ(r.front(), 12);
  EXPECT_EQ(r.back(), 14);
  EXPECT_FALSE(r.try_push(15));
  int x = 0;
  ASSERT_TRUE(r.try_pop(x));
  EXPECT_EQ(x, 12);
  EXPECT_TRUE(r.try_push(15));
  EXPECT_EQ(r[2], 15);
}

TEST(RingBuffer, FifoAcrossManyWraps) {
  Arena arena("test");
  RingBuffer<int> r;
  ASSERT_TRUE(r.init(arena, 7));
  int next_in = 0, next_out = 0;
  for (int round = 0; round < 100; ++round) {
    for (int k = 0; k < (round % 5) + 1; ++k) {
      if (r.try_push(next_in)) ++next_in;
    }
    for (int k = 0; k < (round % 3) + 1; ++k) {
      int v;
      if (r.try_pop(v)) {
        EXPECT_EQ(v, next_out++);
      }
    }
  }
  EXPECT_EQ(static_cast<std::size_t>(next_in - next_out), r.size());
}

TEST(RingBuffer, EmptyAndIndexBoundsAreCaught) {
  Arena arena("test");
  RingBuffer<int> r;
  ASSERT_TRUE(r.init(arena, 2));
  int x;
  EXPECT_FALSE(r.try_pop(x));
  (void)r.push_overwrite(1);
  STRIDER_EXPECT_BOUNDS_DEATH((void)r[1]);
}

TEST(RingBuffer, SlotBoundsAreCaught) {
  Arena arena("test");
  RingBuffer<int> r;
  ASSERT_TRUE(r.init(arena, 2));
  STRIDER_EXPECT_BOUNDS_DEATH((void)r.at_slot(2));
}

TEST(SpscRing, CapacityRoundsUpAndFullRefuses) {
  Arena arena("test");
  SpscRing<int> q;
  ASSERT_TRUE(q.init(arena, 5));
  EXPECT_EQ(q.capacity(), 8U);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  int v;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(q.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.try_pop(v));
}

TEST(SpscRing, TwoThreadsKeepOrderAndLoseNothing) {
  Arena arena("test");
  SpscRing<std::uint64_t> q;
  ASSERT_TRUE(q.init(arena, 64));
  constexpr std::uint64_t kCount = 200000;
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (q.try_push(i)) {
        ++i;
      } else {
        ++refused;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0;
  bool in_order = true;
  while (expected < kCount) {
    std::uint64_t v;
    if (q.try_pop(v)) {
      in_order = in_order && v == expected;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expected, kCount);
  EXPECT_EQ(q.size(), 0U);
}

struct Node {
  int value = 0;
};

TEST(ObjectPool, ExhaustionIsCountedAndReleaseRecycles) {
  Arena arena("test");
  ObjectPool<Node> pool;
  ASSERT_TRUE(pool.init(arena, 2));
  Node* a = pool.acquire();
  Node* b = pool.acquire();
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_NE(a, b);
  EXPECT_EQ(pool.acquire(), nullptr);
  EXPECT_EQ(pool.exhausted(), 1U);
  pool.release(a);
  EXPECT_EQ(pool.available(), 1U);
  Node* c = pool.acquire();
  EXPECT_EQ(c, a);  // O(1) free list hands the released slot back
  EXPECT_EQ(pool.in_use(), 2U);
}

TEST(ObjectPool, DoubleReleaseIsCaught) {
  Arena arena("test");
  ObjectPool<Node> pool;
  ASSERT_TRUE(pool.init(arena, 2));
  Node* a = pool.acquire();
  pool.release(a);
  STRIDER_EXPECT_BOUNDS_DEATH(pool.release(a));
}

TEST(ObjectPool, ForeignPointerIsCaught) {
  Arena arena("test");
  ObjectPool<Node> pool;
  ASSERT_TRUE(pool.init(arena, 2));
  Node other;
  STRIDER_EXPECT_BOUNDS_DEATH(pool.release(&other));
}

}  // namespace
}  // namespace strider::core
