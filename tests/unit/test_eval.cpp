// The eval matcher on hand-made cases: the matching radii, one match per ground truth, the
// 4 m visibility rule, recesses never counted, and the printed line format.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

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

// report.json read with a JSON library: the report's nulls (NaN and infinities) are read, not
// refused; a missing or mistyped key is an error naming it.
TEST(EvalReport, NullsAreReadAndTheirDetectionsScoredSafely) {
  const std::string text = R"({"trajectory_dropped": 0, "cost": null,
    "trajectory": [[0, 1, 0], [null, 1, 0], [2, 1, null], [8, 1, 0]],
    "detections": {
      "doors": [{"x": 2.05, "y": 0, "yaw": 0, "width": 0.9, "score": null},
                {"x": 2.5, "y": 0, "yaw": null, "width": 0.9, "score": 0.3},
                {"x": null, "y": 0, "yaw": 0, "width": 0.9, "score": 0.9}],
      "stairs": [{"x": 7, "y": 2, "yaw": 0, "steps": 5, "sensors": ["lidar"],
                  "camera_frames": 0, "score": 0.8}]}})";
  const ReportDetections run = read_report_json(text);
  ASSERT_EQ(run.trajectory.size(), 3U);  // the point with a null x is left out
  EXPECT_DOUBLE_EQ(run.trajectory[1].x, 2.0);
  ASSERT_EQ(run.doors.size(), 3U);
  EXPECT_TRUE(std::isinf(run.doors[0].score) && run.doors[0].score < 0);
  EXPECT_TRUE(std::isnan(run.doors[1].yaw));
  ASSERT_EQ(run.stairs.size(), 1U);
  EXPECT_DOUBLE_EQ(run.stairs[0].size, 5.0);

  // The null score ranks last, so the 0.3 detection takes door 0; the null position matches
  // nothing.
  const EvalResult r = evaluate(two_doors_one_flight(), run.trajectory, run.doors, run.stairs);
  EXPECT_EQ(r.doors.tp, 1U);
  EXPECT_EQ(r.doors.fp, 2U);
  EXPECT_EQ(r.stairs.tp, 1U);
}

TEST(EvalReport, MalformedReportsNameWhatIsWrong) {
  auto error_of = [](const std::string& text) {
    try {
      (void)read_report_json(text);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string dets = R"("detections": {"doors": [], "stairs": []})";
  EXPECT_NE(error_of("{\"trajectory\": [").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error_of("{" + dets + "}").find("report.trajectory missing"), std::string::npos);
  EXPECT_NE(error_of(R"({"trajectory": [[0, "a"]], )" + dets + "}").find("trajectory[0][1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"trajectory": [[0]], )" + dets + "}").find("trajectory[0]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"trajectory": [], "detections": {"doors": [{"x": 1}], "stairs": []}})")
                .find("detections.doors[0].y missing"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"trajectory": [], "detections": {"doors": []}})")
                .find("detections.stairs missing"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"trajectory": [], )" + dets + "}"), "no error");
}

}  // namespace
}  // namespace strider::app
