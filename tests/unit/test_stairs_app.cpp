// The RGB-D stair detector's application side: the camera -> detector FIFO, the structure
// map's merging of camera flights, the evaluation arithmetic, the dataset files, and the
// dataset / train / eval commands end to end on a small rendered set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "stair_dataset.hpp"
#include "stair_margin.hpp"
#include "stair_task.hpp"
#include "strider/app/cli.hpp"
#include "strider/perception/structures.hpp"

using namespace strider;

namespace {

std::string src(const std::string& rel) {
  return std::string(STRIDER_SOURCE_DIR) + "/" + rel;
}

struct Cli {
  int rc = 0;
  std::string out, err;
};

Cli run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "strider");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  Cli r;
  r.rc = app::cli_main(static_cast<int>(argv.size()), argv.data(), out, err, {});
  for (auto [f, s] : {std::pair{out, &r.out}, std::pair{err, &r.err}}) {
    std::rewind(f);
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s->append(buf, n);
    std::fclose(f);
  }
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(StairFrameRing, InOrderAndDropsCountedWhenFull) {
  core::Arena arena("ring");
  app::StairFrameRing ring;
  ASSERT_TRUE(ring.init(arena, 3, 16));
  // The camera delivers five frames while the detector is busy: three queue, two drop.
  for (std::uint32_t seq = 0; seq < 5; ++seq) {
    app::StairFrameSlot* s = ring.begin_write();
    if (s == nullptr) {
      ring.drop();
      continue;
    }
    s->sequence = seq;
    s->color[0] = static_cast<std::uint8_t>(seq);
    ring.commit();
  }
  EXPECT_EQ(ring.pushed(), 3U);
  EXPECT_EQ(ring.dropped(), 2U);
  // Oldest first, and a freed slot takes the next frame.
  app::StairFrameSlot* f = ring.front();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->sequence, 0U);
  ring.pop();
  app::StairFrameSlot* s = ring.begin_write();
  ASSERT_NE(s, nullptr);
  s->sequence = 5;
  ring.commit();
  std::vector<std::uint32_t> order;
  while (app::StairFrameSlot* g = ring.front()) {
    order.push_back(g->sequence);
    ring.pop();
  }
  EXPECT_EQ(order, (std::vector<std::uint32_t>{1, 2, 5}));
  EXPECT_EQ(ring.front(), nullptr);
}

namespace {

perception::Stairs flight(double x, double y, double yaw) {
  perception::Stairs s;
  s.x = x, s.y = y, s.yaw = yaw;
  s.steps = 6, s.rise = 0.17, s.run = 0.28, s.width = 1.0, s.length = 1.7, s.score = 1.0;
  return s;
}

}  // namespace

TEST(StairMerge, CameraFlightsJoinKnownOnesOrStandAlone) {
  core::Arena arena("map");
  perception::StructureParams p;
  p.max_stairs = 3;
  perception::StructureMap map;
  ASSERT_TRUE(map.init(arena, p));
  const int a = map.merge(flight(5.0, 2.0, 0.0), perception::kSeenByCamera, 10);
  ASSERT_EQ(a, 0);
  // Centred on it, even with a rough heading: the same flight.
  EXPECT_EQ(map.merge(flight(5.3, 2.2, 0.9), perception::kSeenByCamera, 20), 0);
  ASSERT_EQ(map.stair_count(), 1U);
  EXPECT_EQ(map.stairs()[0].camera_frames, 2U);
  EXPECT_NEAR(map.stairs()[0].x, 5.15, 1e-9);  // the running mean of the camera's estimates
  EXPECT_EQ(map.stairs()[0].last_seen, 20);
  // Elsewhere: a new entry; a full list refuses and counts.
  EXPECT_EQ(map.merge(flight(9.0, 2.0, 0.0), perception::kSeenByCamera, 30), 1);
  EXPECT_EQ(map.merge(flight(13.0, 2.0, 0.0), perception::kSeenByCamera, 30), 2);
  EXPECT_EQ(map.merge(flight(17.0, 2.0, 0.0), perception::kSeenByCamera, 30), -1);
  EXPECT_EQ(map.full_drops(), 1U);
  EXPECT_FALSE(perception::confirmed(map.stairs()[1], 3));  // one camera frame
  EXPECT_TRUE(perception::confirmed(map.stairs()[0], 2));

  // The lidar searched the chunk around x 8 .. 14 and found nothing: the camera-only flights
  // centred inside it (shrunk by 1 m) go; the one at x 5.15 stays.
  perception::Box3 searched;
  searched.min[0] = 8.0, searched.max[0] = 14.5, searched.min[1] = 0.0, searched.max[1] = 4.0;
  EXPECT_EQ(map.refute_camera_only(searched, 1.0), 2U);
  ASSERT_EQ(map.stair_count(), 1U);
  EXPECT_NEAR(map.stairs()[0].x, 5.15, 1e-9);
  EXPECT_EQ(map.camera_refuted(), 2U);
}

TEST(StairMerge, LidarGeometryOutranksTheCamera) {
  core::Arena arena("map");
  perception::StructureMap map;
  ASSERT_TRUE(map.init(arena, perception::StructureParams{}));
  perception::Stairs lidar = flight(5.0, 2.0, 0.0);
  ASSERT_EQ(map.merge(lidar, perception::kSeenByLidar, 10), 0);
  EXPECT_EQ(map.merge(flight(5.4, 2.3, 0.1), perception::kSeenByCamera, 20), 0);
  const perception::Stairs& s = map.stairs()[0];
  EXPECT_EQ(s.sensors, perception::kSeenByLidar | perception::kSeenByCamera);
  EXPECT_EQ(s.x, 5.0);  // unchanged: the lidar measured it
  EXPECT_EQ(s.camera_frames, 1U);
  EXPECT_TRUE(perception::confirmed(s, 100));
}

TEST(StairEval, ConfusionArithmetic) {
  // A hand-made set: 5 stair frames (4 found), 4 non-stair frames (1 false alarm).
  app::StairConfusion c;
  const bool truth[9] = {true, true, true, true, true, false, false, false, false};
  const bool said[9] = {true, true, false, true, true, false, true, false, false};
  for (int i = 0; i < 9; ++i) c.add(truth[i], said[i]);
  EXPECT_EQ(c.tp, 4U);
  EXPECT_EQ(c.fn, 1U);
  EXPECT_EQ(c.tn, 3U);
  EXPECT_EQ(c.fp, 1U);
  EXPECT_EQ(c.frames(), 9U);
  EXPECT_DOUBLE_EQ(c.sensitivity(), 0.8);
  EXPECT_DOUBLE_EQ(c.specificity(), 0.75);
  const app::StairConfusion none;
  EXPECT_EQ(none.sensitivity(), 0.0);  // no frames of a class: 0, not NaN
}

// The operating point from validation scores: the margin whose worst viewpoint is farthest
// above the targets, the middle of a tie.
TEST(StairMargin, TheWorstViewpointDecidesAndATieTakesItsMiddle) {
  std::vector<app::StairFrameScore> f;
  // Robot eye separated at any margin in (-2, 2); human eye: stair frames scoring 0.005 ..
  // 0.995, non-stair frames -0.985 .. 0.005 (scores between the candidates).
  for (int k = 0; k < 100; ++k) {
    f.push_back({true, app::StairView::kHuman, 0.005 + 0.01 * k});
    f.push_back({false, app::StairView::kHuman, -0.985 + 0.01 * k});
    f.push_back({true, app::StairView::kRobot, 2.0});
    f.push_back({false, app::StairView::kRobot, -2.0});
  }
  const app::StairMarginChoice c = app::choose_stair_margin(f, -1.0, 1.0, 0.05);
  ASSERT_EQ(c.rows.size(), 41U);
  // At 0 the human eye keeps every stair frame and 99 of 100 non-stair ones: both above the
  // targets (worst: sensitivity, 0.02 above). At -0.05 specificity is 0.94 (0.01 above), at
  // 0.05 sensitivity 0.95 (below).
  EXPECT_NEAR(c.margin, 0.0, 1e-9);
  EXPECT_NEAR(c.rows[c.chosen].view[0].specificity(), 0.99, 1e-12);
  EXPECT_NEAR(c.rows[c.chosen].worst, 1.0 - app::kStairTargetSensitivity, 1e-12);
  EXPECT_NEAR(c.rows[c.chosen - 1].worst, 0.94 - app::kStairTargetSpecificity, 1e-12);
  EXPECT_LT(c.rows[c.chosen + 1].worst, 0.0);
  for (const app::StairMarginRow& r : c.rows) EXPECT_LE(r.worst, c.rows[c.chosen].worst + 1e-12);

  // Only human-eye frames, stairs at 1 and non-stairs at -1: every margin in [-1, 1) separates
  // them; the middle of that run is chosen.
  std::vector<app::StairFrameScore> g;
  for (int k = 0; k < 10; ++k) {
    g.push_back({true, app::StairView::kHuman, 1.0});
    g.push_back({false, app::StairView::kHuman, -1.0});
  }
  const app::StairMarginChoice d = app::choose_stair_margin(g, -1.5, 1.5, 0.25);
  EXPECT_NEAR(d.margin, -0.25, 1e-9);  // the run -1.0 .. 0.75 (eight candidates), lower middle
  // A frame with no group (-infinity) is never a stair.
  g.push_back({true, app::StairView::kHuman, -std::numeric_limits<double>::infinity()});
  const app::StairMarginChoice e = app::choose_stair_margin(g, -1.5, 1.5, 0.25);
  EXPECT_NEAR(e.rows[e.chosen].view[0].sensitivity(), 10.0 / 11.0, 1e-12);
}

TEST(StairDataset, LabelsAreReadAndBadLinesNamed) {
  const std::string dir = testing::TempDir() + "stairs_labels";
  std::filesystem::create_directories(dir);
  {
    std::ofstream cam(dir + "/camera.yaml");
    cam << "width: 640\nheight: 480\nfx: 615\nfy: 615\ncx: 320\ncy: 240\n";
    std::ofstream l(dir + "/labels.csv");
    l << "frame,stair,view\n0,1,human\n1,0,robot\n";  // the three required columns only
  }
  app::StairDataset d;
  std::string err;
  ASSERT_TRUE(app::read_stair_dataset(dir, d, &err)) << err;
  ASSERT_EQ(d.labels.size(), 2U);
  EXPECT_TRUE(d.labels[0].stair);
  EXPECT_EQ(d.labels[1].view, app::StairView::kRobot);
  EXPECT_EQ(d.labels[1].pitch_deg, 0.0);
  EXPECT_EQ(d.intrinsics.width, 640U);
  {
    std::ofstream l(dir + "/labels.csv");
    l << "frame,stair,view\n0,1,human\n1,2,robot\n";
  }
  EXPECT_FALSE(app::read_stair_dataset(dir, d, &err));
  EXPECT_NE(err.find("labels.csv:3: stair: expected 0 or 1"), std::string::npos) << err;
  {
    std::ofstream l(dir + "/labels.csv");
    l << "frame,stair,view\n0,1,drone\n";
  }
  EXPECT_FALSE(app::read_stair_dataset(dir, d, &err));
  EXPECT_NE(err.find("view: expected human or robot"), std::string::npos) << err;
  // A frame the labels name but the directory lacks.
  {
    std::ofstream l(dir + "/labels.csv");
    l << "frame,stair,view\n7,1,human\n";
  }
  ASSERT_TRUE(app::read_stair_dataset(dir, d, &err));
  std::vector<std::uint8_t> bgr;
  std::vector<std::uint16_t> depth;
  EXPECT_FALSE(app::load_stair_frame(d, 7, bgr, depth, &err));
  EXPECT_NE(err.find("0007_color.png"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

// The three commands on a small set: the dataset's files and balance, training twice gives
// the same model, and the evaluation prints its fractions over every frame.
TEST(StairCommands, DatasetTrainEvalEndToEnd) {
  const std::string dir = testing::TempDir() + "stairs_cli";
  std::filesystem::remove_all(dir);
  const Cli ds =
      run_cli({"dataset", "stairs", "--world", src("config/worlds/steps.yaml"), "--out", dir,
               "--frames", "24", "--seed", "5", "--robot", src("config/robot/p3at_sim.yaml")});
  ASSERT_EQ(ds.rc, 0) << ds.err;
  app::StairDataset d;
  std::string err;
  ASSERT_TRUE(app::read_stair_dataset(dir, d, &err)) << err;
  ASSERT_EQ(d.labels.size(), 24U);
  int stairs = 0, robot = 0;
  for (const app::StairFrameLabel& l : d.labels) {
    stairs += l.stair;
    robot += l.view == app::StairView::kRobot;
    if (l.stair) {
      EXPECT_GE(l.x1 - l.x0, app::StairScene::kMinStairWidthPx);
    }
    EXPECT_TRUE(std::filesystem::exists(dir + "/" +
                                        std::string(4 - std::to_string(l.frame).size(), '0') +
                                        std::to_string(l.frame) + "_depth.png"));
  }
  EXPECT_EQ(stairs, 12);
  EXPECT_EQ(robot, 12);

  const std::string m1 = dir + "/m1.yml", m2 = dir + "/m2.yml";
  for (const std::string& m : {m1, m2}) {
    const Cli tr = run_cli({"train", "stairs", "--data", dir, "--out", m, "--params",
                            src("config/default.yaml"), "--margin", "-0.5"});
    ASSERT_EQ(tr.rc, 0) << tr.err;
  }
  EXPECT_EQ(slurp(m1), slurp(m2));
  // The margin chosen on a validation set (here the same frames: only the mechanics are
  // checked): every candidate printed, one chosen, written into the model.
  const std::string m3 = dir + "/m3.yml";
  const Cli tv = run_cli({"train", "stairs", "--data", dir, "--out", m3, "--params",
                          src("config/default.yaml"), "--validation", dir});
  ASSERT_EQ(tv.rc, 0) << tv.err;
  const std::size_t chosen = tv.out.find(" chosen\n");
  ASSERT_NE(chosen, std::string::npos) << tv.out;
  EXPECT_EQ(tv.out.find(" chosen\n", chosen + 1), std::string::npos);
  double margin = 99;
  const std::size_t line = tv.out.rfind("validation margin=", chosen);
  ASSERT_NE(line, std::string::npos);
  ASSERT_EQ(std::sscanf(tv.out.c_str() + line, "validation margin=%lf", &margin), 1);
  const Cli ev3 = run_cli({"eval", "stairs", "--data", dir, "--model", m3});
  ASSERT_EQ(ev3.rc, 0) << ev3.err;
  char expect[32];
  std::snprintf(expect, sizeof expect, "margin=%g ", margin);
  EXPECT_NE(ev3.out.find(expect), std::string::npos) << ev3.out;
  const Cli thesis = run_cli(
      {"train", "stairs", "--data", dir, "--out", m3, "--variant", "thesis", "--validation", dir});
  EXPECT_EQ(thesis.rc, 2);  // the thesis' rule "both" has no margin to choose

  const Cli ev = run_cli(
      {"eval", "stairs", "--data", dir, "--model", src("config/models/stairs_geometric.yml")});
  ASSERT_EQ(ev.rc, 0) << ev.err;
  double sens = -1, spec = -1, fps = -1;
  unsigned frames = 0;
  ASSERT_EQ(
      std::sscanf(ev.out.c_str(), "stairs-vision sensitivity=%lf specificity=%lf frames=%u fps=%lf",
                  &sens, &spec, &frames, &fps),
      4)
      << ev.out;
  EXPECT_EQ(frames, 24U);
  EXPECT_GE(sens, 0.0);
  EXPECT_LE(sens, 1.0);
  EXPECT_GE(spec, 0.0);
  EXPECT_LE(spec, 1.0);
  EXPECT_GT(fps, 0.0);
  EXPECT_NE(ev.out.find("view=human"), std::string::npos);
  EXPECT_NE(ev.out.find("view=robot"), std::string::npos);

  // A model file that is not one: one message naming it.
  const Cli bad = run_cli({"eval", "stairs", "--data", dir, "--model", src("config/default.yaml")});
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("default.yaml"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}
