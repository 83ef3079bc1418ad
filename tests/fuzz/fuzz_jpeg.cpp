// libFuzzer entry (configure with -DSTRIDER_FUZZ=ON and clang): see sensors_harness.hpp.
#include "sensors_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strider::fuzz::run_jpeg(data, size);
  return 0;
}
