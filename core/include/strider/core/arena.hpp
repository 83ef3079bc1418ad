#pragma once
// Start-up memory. Each module owns an Arena and takes all its buffers from it during init.
// After seal() (the start barrier) the arena refuses every request and counts it: the steady
// state never grows. The bytes each arena handed out make the memory table of the report.
#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

namespace strider::core {

class Arena {
 public:
  static constexpr std::size_t kMaxBlocks = 256;

  explicit Arena(const char* name) : name_(name) {}
  ~Arena();
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  // Raw, aligned, uninitialised storage; nullptr when sealed or out of block slots.
  [[nodiscard]] void* allocate_bytes(std::size_t bytes, std::size_t alignment);

  template <class T>
  [[nodiscard]] T* allocate(std::size_t count) {
    return static_cast<T*>(allocate_bytes(count * sizeof(T), alignof(T)));
  }

  void seal() { sealed_ = true; }
  [[nodiscard]] bool sealed() const { return sealed_; }
  [[nodiscard]] const char* name() const { return name_; }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  [[nodiscard]] std::size_t blocks() const { return block_count_; }
  [[nodiscard]] std::uint64_t refused() const { return refused_; }

 private:
  struct Block {
    void* ptr;
    std::size_t alignment;
  };
  const char* name_;
  std::array<Block, kMaxBlocks> blocks_{};
  std::size_t block_count_ = 0;
  std::size_t bytes_ = 0;
  std::uint64_t refused_ = 0;
  bool sealed_ = false;
};

}  // namespace strider::core
