// The fuzz harness in the ordinary test run (and under ASan / UBSan in the asan preset): seeded
// random frame streams, some biased to the COB-IDs and SDO commands the stack parses, and a
// check that the stack still works afterwards.
#include <gtest/gtest.h>

#include <vector>

#include "canopen_harness.hpp"
#include "strider/core/rng.hpp"

namespace strider::fuzz {
namespace {

std::vector<std::uint8_t> random_stream(core::Rng& rng, std::size_t frames) {
  // CANopen COB-IDs of the configured drives, and ODrive ids of axes 5 and 6 (heartbeat,
  // encoder estimates, set state, set input velocity).
  static constexpr std::uint16_t kIds[] = {0x000, 0x080, 0x081, 0x082, 0x181, 0x182, 0x281,
                                           0x282, 0x581, 0x582, 0x602, 0x701, 0x702, 0x764,
                                           0x0A1, 0x0A9, 0x0C1, 0x0C9, 0x0A7, 0x0AD};
  std::vector<std::uint8_t> out(frames * 11);
  for (std::size_t i = 0; i < frames; ++i) {
    std::uint8_t* f = out.data() + i * 11;
    for (int b = 0; b < 11; ++b) f[b] = static_cast<std::uint8_t>(rng.next());
    if (rng.uniform() < 0.7) {  // mostly frames the stack will parse
      const std::uint16_t id = kIds[rng.next() % std::size(kIds)];
      f[0] = static_cast<std::uint8_t>(id);
      f[1] = static_cast<std::uint8_t>(id >> 8);
      f[2] = static_cast<std::uint8_t>(rng.next() % 9);  // valid dlc, no flags
      if (rng.uniform() < 0.5) {
        static constexpr std::uint8_t kCmds[] = {0x23, 0x27, 0x2B, 0x2F, 0x40, 0x43,
                                                 0x60, 0x80, 0x00, 0x01, 0x81, 0x82};
        f[3] = kCmds[rng.next() % std::size(kCmds)];
      }
    }
  }
  return out;
}

TEST(CanopenFuzz, RandomFramesNeitherCrashNorWedgeTheStack) {
  core::Rng rng(2026);
  for (int round = 0; round < 40; ++round) {
    CanopenHarness h;
    const std::vector<std::uint8_t> s = random_stream(rng, 2000);
    h.run(s.data(), s.size());
    // Afterwards, on a quiet bus, the simulated drive still answers an SDO upload.
    hal::CanFrame f;
    while (h.host->receive(f).is_ok()) {
    }
    ASSERT_TRUE(
        h.injector->send(hal::canopen::sdo_upload(2, hal::canopen::kDeviceType, 0)).is_ok());
    h.clock.advance(core::from_ms(1));
    h.drive.step(h.clock.now(), 0.001, true);
    bool answered = false;
    while (h.injector->receive(f).is_ok()) {
      if (f.id == hal::canopen::kSdoResponse + 2) answered = true;
    }
    EXPECT_TRUE(answered) << "round " << round;
    EXPECT_GT(h.master.counters().frames_rx, 0U);
    EXPECT_GT(h.odrive.counters().frames_rx, 0U);
  }
}

}  // namespace
}  // namespace strider::fuzz
