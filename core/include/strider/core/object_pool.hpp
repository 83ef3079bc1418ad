#pragma once
// Fixed pool of objects created at init. acquire() hands out a free slot or nullptr (and counts
// the exhaustion); release() returns it in O(1) through an index free list.
#include <cstddef>
#include <cstdint>
#include <new>

#include "strider/core/arena.hpp"
#include "strider/core/check.hpp"

namespace strider::core {

template <class T>
class ObjectPool {
 public:
  ObjectPool() = default;
  ~ObjectPool() {
    for (std::size_t i = 0; i < capacity_; ++i) slots_[i].~T();
  }
  ObjectPool(const ObjectPool&) = delete;
  ObjectPool& operator=(const ObjectPool&) = delete;

  [[nodiscard]] bool init(Arena& arena, std::size_t capacity) {
    STRIDER_BOUNDS_CHECK(slots_ == nullptr && capacity > 0 && capacity < UINT32_MAX);
    slots_ = arena.allocate<T>(capacity);
    next_free_ = arena.allocate<std::uint32_t>(capacity);
    in_use_ = arena.allocate<bool>(capacity);
    if (slots_ == nullptr || next_free_ == nullptr || in_use_ == nullptr) return false;
    for (std::size_t i = 0; i < capacity; ++i) {
      new (slots_ + i) T();
      next_free_[i] = static_cast<std::uint32_t>(i + 1);
      in_use_[i] = false;
    }
    capacity_ = capacity;
    free_head_ = 0;
    available_ = capacity;
    return true;
  }

  [[nodiscard]] T* acquire() {
    if (available_ == 0) {
      ++exhausted_;
      return nullptr;
    }
    const std::uint32_t i = free_head_;
    free_head_ = next_free_[i];
    in_use_[i] = true;
    --available_;
    return slots_ + i;
  }

  void release(T* object) {
    const std::size_t i = index_of(object);
    STRIDER_BOUNDS_CHECK(i < capacity_ && in_use_[i]);
    if (i >= capacity_ || !in_use_[i]) return;  // foreign pointer or double release: ignore
    in_use_[i] = false;
    next_free_[i] = free_head_;
    free_head_ = static_cast<std::uint32_t>(i);
    ++available_;
  }

  [[nodiscard]] std::size_t index_of(const T* object) const {
    return static_cast<std::size_t>(object - slots_);
  }
  T& at(std::size_t i) {
    STRIDER_BOUNDS_CHECK(i < capacity_);
    return slots_[i];
  }

  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] std::size_t available() const { return available_; }
  [[nodiscard]] std::size_t in_use() const { return capacity_ - available_; }
  [[nodiscard]] std::uint64_t exhausted() const { return exhausted_; }

 private:
  T* slots_ = nullptr;
  std::uint32_t* next_free_ = nullptr;
  bool* in_use_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t available_ = 0;
  std::uint32_t free_head_ = 0;
  std::uint64_t exhausted_ = 0;
};

}  // namespace strider::core
