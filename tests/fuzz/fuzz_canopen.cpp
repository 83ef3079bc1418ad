// libFuzzer entry (configure with -DSTRIDER_FUZZ=ON and clang): see canopen_harness.hpp.
#include "canopen_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  strider::fuzz::CanopenHarness h;
  h.run(data, size);
  return 0;
}
