#pragma once
// Single-thread circular queue with capacity fixed at init. push_overwrite() evicts the oldest
// element when full (the point ring's behaviour) and returns the slot it wrote, so callers can
// keep parallel arrays indexed by slot.
#include <cstddef>
#include <type_traits>

#include "strider/core/arena.hpp"
#include "strider/core/check.hpp"

namespace strider::core {

template <class T>
class RingBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "RingBuffer holds plain data");

 public:
  [[nodiscard]] bool init(Arena& arena, std::size_t capacity) {
    STRIDER_BOUNDS_CHECK(data_ == nullptr && capacity > 0);
    data_ = arena.allocate<T>(capacity);
    if (data_ == nullptr) return false;
    capacity_ = capacity;
    return true;
  }

  // Refuses when full.
  [[nodiscard]] bool try_push(const T& value) {
    if (size_ == capacity_) return false;
    data_[slot_of(size_)] = value;
    ++size_;
    return true;
  }

  // Always succeeds; when full the oldest element is overwritten. Returns the slot written.
  std::size_t push_overwrite(const T& value) {
    std::size_t slot;
    if (size_ == capacity_) {
      slot = head_;
      head_ = next(head_);
    } else {
      slot = slot_of(size_);
      ++size_;
    }
    data_[slot] = value;
    return slot;
  }

  [[nodiscard]] bool try_pop(T& out) {
    if (size_ == 0) return false;
    out = data_[head_];
    head_ = next(head_);
    --size_;
    return true;
  }

  // i = 0 is the oldest element.
  T& operator[](std::size_t i) {
    STRIDER_BOUNDS_CHECK(i < size_);
    return data_[slot_of(i)];
  }
  const T& operator[](std::size_t i) const {
    STRIDER_BOUNDS_CHECK(i < size_);
    return data_[slot_of(i)];
  }
  // Direct slot access for parallel arrays.
  T& at_slot(std::size_t slot) {
    STRIDER_BOUNDS_CHECK(slot < capacity_);
    return data_[slot];
  }
  const T& front() const {
    STRIDER_BOUNDS_CHECK(size_ > 0);
    return data_[head_];
  }
  const T& back() const {
    STRIDER_BOUNDS_CHECK(size_ > 0);
    return data_[slot_of(size_ - 1)];
  }

  void clear() { head_ = size_ = 0; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool full() const { return size_ == capacity_; }

 private:
  // The offset is < 2 * capacity, so one conditional subtraction replaces the modulus.
  std::size_t slot_of(std::size_t i) const {
    std::size_t s = head_ + i;
    return s >= capacity_ ? s - capacity_ : s;
  }
  std::size_t next(std::size_t s) const { return s + 1 == capacity_ ? 0 : s + 1; }

  T* data_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace strider::core
