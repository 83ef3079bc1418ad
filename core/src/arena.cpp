#include "strider/core/arena.hpp"

#include "strider/core/log.hpp"

namespace strider::core {

Arena::~Arena() {
  for (std::size_t i = 0; i < block_count_; ++i) {
    ::operator delete (blocks_[i].ptr, std::align_val_t{blocks_[i].alignment});
  }
}

void* Arena::allocate_bytes(std::size_t bytes, std::size_t alignment) {
  if (sealed_ || block_count_ == kMaxBlocks) {
    ++refused_;
    log(LogLevel::kError, "arena '%s': refused %zu bytes (%s)", name_, bytes,
        sealed_ ? "sealed after start" : "out of block slots");
    return nullptr;
  }
  if (alignment < alignof(std::max_align_t)) {
    alignment = alignof(std::max_align_t);
  }
  const std::size_t size = bytes == 0 ? 1 : bytes;
  void* p = ::operator new (size, std::align_val_t{alignment}, std::nothrow);
  if (p == nullptr) {
    ++refused_;
    log(LogLevel::kError, "arena '%s': out of memory for %zu bytes", name_, bytes);
    return nullptr;
  }
  blocks_[block_count_++] = Block{p, alignment};
  bytes_ += bytes;
  return p;
}

}  // namespace strider::core
