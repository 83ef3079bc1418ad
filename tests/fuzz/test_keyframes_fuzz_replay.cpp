// The keyframe fuzz harness in the ordinary test run (and sanitized in the asan preset):
// seeded mutations of a valid file (bytes flipped, lines cut, numbers made huge or NaN), and
// the parser's error messages on hand-made bad lines.
#include <gtest/gtest.h>

#include <string>

#include "keyframes_harness.hpp"
#include "strider/core/rng.hpp"

namespace strider::fuzz {
namespace {

const char* const kValid =
    "# strider keyframes\n"
    "keyframe 1 0 0 0.5 1 0 0 0\n"
    "point 4 0 0.5\n"
    "point 4 1 0.5 1 0 0\n"
    "keyframe 2 1 0 0.5 0.7071 0 0 0.7071\n"
    "point 3 0 0.02\n"
    "correction 2 1 0.1 0.5 1 0 0 0\n"
    "correction 1 0 0 0.5 1 0 0 0\n"
    "keyframe 3 2 0 0.5 1 0 0 0\n"
    "point 1e3 -1e3 0.5\n";

TEST(KeyframesFuzz, MutatedFilesNeitherCrashNorHang) {
  core::Rng rng(77);
  const std::string base = kValid;
  static const char* const kTokens[] = {"nan",        "inf",      "-1",    "1e308",
                                        "4294967296", "keyframe", "point", "correction",
                                        "\n",         "#",        " ",     "0 0 0 0"};
  for (int k = 0; k < 3000; ++k) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng.next() % 6);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng.next() % s.size();
      switch (rng.next() % 4) {
        case 0:
          s[at] = static_cast<char>(rng.next());
          break;
        case 1:
          s.erase(at, rng.next() % 12);
          break;
        case 2:
          s.insert(at, kTokens[rng.next() % std::size(kTokens)]);
          break;
        default:
          s.resize(at);
          break;
      }
    }
    run_keyframes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
  run_keyframes(reinterpret_cast<const std::uint8_t*>(kValid), std::string(kValid).size());
  // Found by the fuzzer: a keyframe 7e16 m away overflowed the cell conversion.
  const std::string far = "keyframe\v3-27\v70000000000000000\v7\v7\v7\v7\v2";
  run_keyframes(reinterpret_cast<const std::uint8_t*>(far.data()), far.size());
  // Found by the fuzzer (UBSan): the smoothing's fast path indexed the row above by a
  // wrapped unsigned offset from the row's start.
  const std::string row = "keyframe\t88888-888-88-88-8888-888-80-80";
  run_keyframes(reinterpret_cast<const std::uint8_t*>(row.data()), row.size());
}

TEST(KeyframeFile, ParsesAndNamesTheLineOfEachError) {
  perception::KeyframeFile kf;
  std::string error;
  ASSERT_TRUE(perception::parse_keyframes(kValid, "k.txt", kf, error)) << error;
  EXPECT_EQ(kf.keyframes.size(), 3U);
  EXPECT_EQ(kf.points, 4U);
  ASSERT_EQ(kf.steps.size(), 4U);  // keyframe, keyframe, one batch of two, keyframe
  EXPECT_TRUE(kf.steps[2].is_batch);
  EXPECT_EQ(kf.steps[2].corrections.size(), 2U);
  // The quaternion of keyframe 2 is a quarter turn about z, normalised.
  EXPECT_NEAR(kf.keyframes[1].pose.r[1], -1.0, 1e-4);
  EXPECT_NEAR(kf.keyframes[0].points[1].nx, 1.0F, 1e-6);
  EXPECT_TRUE(std::isnan(kf.keyframes[0].points[0].nx));
  struct Bad {
    const char* text;
    const char* message;
  };
  const Bad cases[] = {
      {"keyframe 1 0 0 0 1 0 0\n", "k.txt:1: expected keyframe ID X Y Z QW QX QY QZ"},
      {"keyframe 1 0 0 0 0 0 0 0\n", "k.txt:1: expected a non-zero quaternion"},
      {"point 1 2 3\n", "k.txt:1: a point belongs after its keyframe line"},
      {"keyframe 1 0 0 0 1 0 0 0\npoint 1 2\n", "k.txt:2: expected point X Y Z [NX NY NZ]"},
      {"keyframe 1 0 0 0 1 0 0 0\npoint 1 2 nan\n", "k.txt:2: expected point X Y Z"},
      {"keyframe 1 0 0 0 1 0 0 0\ncorrection 9 0 0 0 1 0 0 0\n",
       "k.txt:2: correction of keyframe 9, not defined before"},
      {"keyframe 1 0 0 0 1 0 0 0\nkeyframe 1 0 0 0 1 0 0 0\n",
       "k.txt:2: keyframe 1 is defined twice"},
      {"pose 1 2 3\n", "k.txt:1: unknown record 'pose'"},
      {"# nothing\n", "k.txt: no keyframe records"},
  };
  for (const Bad& b : cases) {
    EXPECT_FALSE(perception::parse_keyframes(b.text, "k.txt", kf, error)) << b.text;
    EXPECT_EQ(error.rfind(b.message, 0), 0U) << error;
  }
}

}  // namespace
}  // namespace strider::fuzz
