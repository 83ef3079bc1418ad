#pragma once
// A vector whose capacity is fixed at init (from config) with storage from an Arena.
// Growth past capacity is refused ([[nodiscard]] bool), never reallocated.
#include <cstddef>
#include <new>
#include <utility>

#include "strider/core/arena.hpp"
#include "strider/core/check.hpp"

namespace strider::core {

template <class T>
class FixedVector {
 public:
  FixedVector() = default;
  ~FixedVector() { clear(); }
  FixedVector(const FixedVector&) = delete;
  FixedVector& operator=(const FixedVector&) = delete;

  [[nodiscard]] bool init(Arena& arena, std::size_t capacity) {
    STRIDER_BOUNDS_CHECK(data_ == nullptr);
    data_ = arena.allocate<T>(capacity);
    if (data_ == nullptr) return false;
    capacity_ = capacity;
    return true;
  }

  [[nodiscard]] bool push_back(const T& value) { return emplace_back(value); }

  template <class... Args>
  [[nodiscard]] bool emplace_back(Args&&... args) {
    if (size_ == capacity_) return false;
    new (data_ + size_) T(std::forward<Args>(args)...);
    ++size_;
    return true;
  }

  void pop_back() {
    STRIDER_BOUNDS_CHECK(size_ > 0);
    data_[--size_].~T();
  }

  // Shrinks or grows (value-initialising) within capacity; false if n > capacity.
  [[nodiscard]] bool resize(std::size_t n) {
    if (n > capacity_) return false;
    while (size_ > n) pop_back();
    while (size_ < n) new (data_ + size_++) T();
    return true;
  }

  void clear() {
    while (size_ > 0) data_[--size_].~T();
  }

  T& operator[](std::size_t i) {
    STRIDER_BOUNDS_CHECK(i < size_);
    return data_[i];
  }
  const T& operator[](std::size_t i) const {
    STRIDER_BOUNDS_CHECK(i < size_);
    return data_[i];
  }
  T& back() {
    STRIDER_BOUNDS_CHECK(size_ > 0);
    return data_[size_ - 1];
  }
  const T& back() const {
    STRIDER_BOUNDS_CHECK(size_ > 0);
    return data_[size_ - 1];
  }

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool full() const { return size_ == capacity_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace strider::core
