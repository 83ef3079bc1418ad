// libFuzzer entry (configure with -DSTRIDER_FUZZ=ON and clang): see carmen_harness.hpp.
#include "carmen_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strider::fuzz::run_carmen(data, size);
  return 0;
}
