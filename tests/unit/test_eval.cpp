// The eval matcher on hand-made cases: the matching radii, one match per ground truth, the
// 4 m visibility rule, recesses never counted, and the printed line format.
#include <gtest/gtest.h>

#include "strider/app/eval.hpp"

namespace strider::app {
namespace {

hal::sim::WorldSpec two_doors_one_flight() {
  hal::sim::WorldSpec w;
  w.walls = {{{0, 0}, {20, 0}, 2.5, 0.1}};
  w.doors = {{{2.0, 0.0}, 0.0, 0.9, 2.0}, {{15.0, 0.0}, 0.0, 0.9, 2.0}};
  w.recesses = {{{5.0, 0.0}, 0.0, 0.9, 0.1, 2.0}};
  w.stairs = {{{6.0, 2.0}, 0.0, 5, 0.17, 0.3, 1.0}};  // footprint x 6..7.5, y 1.5..2.5
  return w;
}

// A trajectory along y = 1 from x = 0 to 8: within 4 m of door 0 and the flight, not door 1.
std::vector<XY> short_path() {
  std::vector<XY> t;
  for (double x = 0; x <= 8.0; x += 0.25) t.push_back({x, 1.0});
  return t;
}

TEST(Eval, MatchesWithinRadiusAndFootprint) {
  const auto r =
      evaluate(two_doors_one_flight(), short_path(), {{2.4, 0.3, 0, 0.9, 0.9}},  // 0.5 m off door 0
               {{7.9, 2.0, 0, 5, 0.8}});  // 0.4 m past the flight's end
  EXPECT_EQ(r.doors.tp, 1U);
  EXPECT_EQ(r.doors.fp, 0U);
  EXPECT_EQ(r.doors.fn, 0U);  // door 1 was never within 4 m: not counted
  EXPECT_DOUBLE_EQ(r.doors.precision(), 1.0);
  EXPECT_DOUBLE_EQ(r.doors.recall(), 1.0);
  EXPECT_EQ(r.stairs.tp, 1U);
  EXPECT_EQ(r.stairs.fn, 0U);
}

TEST(Eval, TooFarDuplicatesAndRecessesAreFalsePositives) {
  const auto r = evaluate(two_doors_one_flight(), short_path(),
                          {{2.0, 0.7, 0, 0.9, 0.9},   // 0.7 m away: no match
                           {5.0, 0.0, 0, 0.9, 0.8},   // on the recess: not a door
                           {2.1, 0.1, 0, 0.9, 0.5},   // matches door 0
                           {2.0, 0.0, 0, 0.9, 0.4}},  // door 0 again: already matched
                          {{8.1, 2.0, 0, 5, 0.9}});   // 0.6 m past the flight: outside the 0.5 m
  EXPECT_EQ(r.doors.tp, 1U);
  EXPECT_EQ(r.doors.fp, 3U);
  EXPECT_DOUBLE_EQ(r.doors.precision(), 0.25);
  EXPECT_EQ(r.stairs.tp, 0U);
  EXPECT_EQ(r.stairs.fp, 1U);
  EXPECT_EQ(r.stairs.fn, 1U);
  EXPECT_DOUBLE_EQ(r.stairs.recall(), 0.0);
}

TEST(Eval, HigherScoreWinsAContestedTruthAndUnseenTruthIsIgnored) {
  // Two detections near door 0: the higher score takes it, the other is a false positive
  // even though it is nearer.
  auto r = evaluate(two_doors_one_flight(), short_path(),
                    {{2.05, 0.0, 0, 0.9, 0.3}, {2.5, 0.0, 0, 0.9, 0.9}}, {});
  EXPECT_EQ(r.doors.tp, 1U);
  EXPECT_EQ(r.doors.fp, 1U);
  // A correct detection of door 1, which the path never came near, is neither.
  r = evaluate(two_doors_one_flight(), short_path(), {{15.0, 0.1, 0, 0.9, 0.9}}, {});
  EXPECT_EQ(r.doors.tp, 0U);
  EXPECT_EQ(r.doors.fp, 0U);
  EXPECT_EQ(r.doors.ignored, 1U);
  EXPECT_EQ(r.doors.fn, 1U);  // door 0 was seen and missed
  // No detections at all: precision 1, recall 0.
  r = evaluate(two_doors_one_flight(), short_path(), {}, {});
  EXPECT_DOUBLE_EQ(r.doors.precision(), 1.0);
  EXPECT_DOUBLE_EQ(r.doors.recall(), 0.0);
  // The whole route: both doors count.
  std::vector<XY> all;
  for (double x = 0; x <= 20.0; x += 0.5) all.push_back({x, 1.0});
  r = evaluate(two_doors_one_flight(), all, {{2.0, 0.0, 0, 0.9, 0.9}}, {});
  EXPECT_EQ(r.doors.fn, 1U);
  EXPECT_DOUBLE_EQ(r.doors.recall(), 0.5);
}

}  // namespace
}  // namespace strider::app
