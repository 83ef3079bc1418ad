#pragma once
// Single-writer sequence lock for a small trivially copyable value: the writer never waits,
// readers retry while a write is in progress. Words are relaxed atomics, so a torn read is
// detected by the sequence check instead of being a data race.
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace strider::core {

template <typename T>
class SeqLock {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  SeqLock() { store(T{}); }
  explicit SeqLock(const T& v) { store(v); }

  void store(const T& v) {
    std::uint64_t w[kWords] = {};
    std::memcpy(w, &v, sizeof(T));
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }

  [[nodiscard]] T load() const {
    std::uint64_t w[kWords];
    for (;;) {
      const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
      if ((s0 & 1U) != 0) continue;
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) break;
    }
    T v;
    std::memcpy(&v, w, sizeof(T));
    return v;
  }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint64_t> words_[kWords];
};

}  // namespace strider::core
