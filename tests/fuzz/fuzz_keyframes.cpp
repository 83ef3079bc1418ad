// libFuzzer entry (configure with -DSTRIDER_FUZZ=ON and clang): see keyframes_harness.hpp.
#include "keyframes_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strider::fuzz::run_keyframes(data, size);
  return 0;
}
