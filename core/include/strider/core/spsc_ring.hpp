#pragma once
// Lock-free single-producer / single-consumer ring for handing data between rate-group
// threads. Capacity is rounded up to a power of two at init; one thread pushes, one pops.
// A full ring refuses the push: the producer counts the drop, nothing blocks.
#include <atomic>
#include <cstddef>
#include <type_traits>

#include "strider/core/arena.hpp"
#include "strider/core/check.hpp"

namespace strider::core {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds plain data");

 public:
  [[nodiscard]] bool init(Arena& arena, std::size_t min_capacity) {
    STRIDER_BOUNDS_CHECK(data_ == nullptr && min_capacity > 0);
    std::size_t cap = 1;
    while (cap < min_capacity) cap <<= 1;
    data_ = arena.allocate<T>(cap);
    if (data_ == nullptr) return false;
    mask_ = cap - 1;
    return true;
  }

  // Producer thread only.
  [[nodiscard]] bool try_push(const T& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ > mask_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ > mask_) return false;
    }
    data_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer thread only.
  [[nodiscard]] bool try_pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = data_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Approximate when called concurrently; exact when both sides are quiet.
  [[nodiscard]] std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::size_t capacity() const { return data_ == nullptr ? 0 : mask_ + 1; }

 private:
  static constexpr std::size_t kLine = 64;
  T* data_ = nullptr;
  std::size_t mask_ = 0;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the producer
  std::size_t tail_cache_ = 0;                       // producer's view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the consumer
  std::size_t head_cache_ = 0;                       // consumer's view of head_
};

}  // namespace strider::core
