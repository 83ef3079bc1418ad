// The CARMEN fuzz harness on hand-made hostile logs, in every preset (the libFuzzer binary
// runs in scripts/fuzz).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "carmen_harness.hpp"

namespace {

std::string flaser(double stamp, double ox, double oy, double ot, const std::string& ranges,
                   int n) {
  char tail[160];
  std::snprintf(tail, sizeof tail, " 0 0 0 %.3f %.3f %.3f %.6f host %.6f\n", ox, oy, ot, stamp,
                stamp);
  return "FLASER " + std::to_string(n) + ranges + tail;
}

std::string ranges(int n, const char* value) {
  std::string r;
  for (int i = 0; i < n; ++i) r += std::string(" ") + value;
  return r;
}

void run(const std::string& s) {
  strider::fuzz::run_carmen(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

TEST(CarmenFuzzReplay, HostileLogsAreRefusedOrSurvived) {
  std::string room;  // a square room seen from a robot that moves, jumps and goes back in time
  for (int k = 0; k < 30; ++k) {
    std::string r;
    for (int i = 0; i < 181; ++i) {
      const double a = -M_PI / 2 + i * M_PI / 180;
      const double d = std::min(3.0 / std::max(std::fabs(std::cos(a)), 1e-6),
                                3.0 / std::max(std::fabs(std::sin(a)), 1e-6));
      r += " " + std::to_string(i % 17 == 0 ? 81.91 : d);
    }
    const double stamp = k == 12 ? 1.0 : 2.0 + 0.2 * k;
    const double ox = k == 20 ? 500.0 : 0.05 * k;
    room += flaser(stamp, ox, 0.0, 0.01 * k, r, 181);
  }
  run(room);
  run(flaser(1.0, 0, 0, 0, ranges(361, "nan"), 361) +
      flaser(1.2, 0, 0, 0, ranges(361, "inf"), 361));
  run(flaser(1.0, 0, 0, 0, ranges(361, "0"), 361) + flaser(1.2, 0, 0, 0, ranges(361, "-5"), 361));
  run(flaser(1.0, 1e300, -1e300, 1e300, ranges(5, "1e30"), 5));
  // A finite but huge heading after a sane one (libFuzzer found it): the odometry step wraps
  // the difference of the two, which a loop of 2 pi steps never finished.
  run(flaser(1.0, 0, 0, 0, ranges(181, "2"), 181) + "FLASER 181" + ranges(181, "2") +
      " 0 0 0 0 0 1e300 1.2 h 1.2\n" + "FLASER 181" + ranges(181, "2") +
      " 0 0 0 0 0 -1e300 1.4 h 1.4\n");
  run("FLASER 2 1 2 0 0 0 0 0 0 1e308 h 1\nFLASER 2 1 2 0 0 0 0 0 0 -1e308 h 1\n");
  run("ROBOTLASER1 0 -1e300 3 1e300 80 0 0 3 1 1 1 0 0 0 0 0 0 0 0 0 0 0 0 1 h 1\n");
  run("FLASER 8192" + ranges(8192, "2") + " 0 0 0 0 0 0 1 h 1\n");
  run("FLASER 3 1 2\nODOM\n\n\n");
  run(std::string("FLASER \0 3", 10));
  SUCCEED();  // the harness aborts on a crash, a silent refusal or a non-finite pose
}

}  // namespace
