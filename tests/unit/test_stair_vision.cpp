// The RGB-D stair pipeline: each image stage against OpenCV's reference implementation, line
// grouping on synthetic line sets, depth-vector extraction, the decision rule, the SVM loader
// against OpenCV's predict, training determinism, and a frame without heap allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <vector>

#include "strider/core/rng.hpp"
#include "strider/perception/stair_classifier.hpp"
#include "strider/perception/stair_vision.hpp"

#if defined(STRIDER_COUNT_ALLOCATIONS)
#include "counting_allocator.hpp"
#endif

using namespace strider;
using perception::FeatureVector;
using perception::ImageLine;
using perception::StairVision;
using perception::StairVisionParams;

namespace {

hal::CameraIntrinsics intrinsics(std::uint32_t w = 640, std::uint32_t h = 480) {
  hal::CameraIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = 525.0F;
  k.cx = static_cast<float>(w) / 2.0F;
  k.cy = static_cast<float>(h) / 2.0F;
  return k;
}

// A textured test image: smooth shading, noise and a few bright bars.
cv::Mat test_image(int w, int h, std::uint64_t seed) {
  cv::Mat img(h, w, CV_8UC3);
  core::Rng rng(seed);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int base = 60 + (x * 80) / w + (y * 40) / h;
      for (int c = 0; c < 3; ++c) {
        img.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<std::uint8_t>(base + 30 * c + static_cast<int>(rng.normal() * 12));
      }
    }
  }
  for (int i = 0; i < 6; ++i) {
    cv::line(img, {40 + 10 * i, 60 + 60 * i}, {560 - 5 * i, 70 + 62 * i}, cv::Scalar(220, 220, 220),
             3);
  }
  return img;
}

struct Pipeline {
  core::Arena arena{"test"};
  StairVision vision;
  std::vector<std::uint8_t> colour;
  std::vector<std::uint16_t> depth;
  hal::RgbdFrame frame;
  explicit Pipeline(const StairVisionParams& p = {}, hal::CameraIntrinsics k = intrinsics()) {
    EXPECT_TRUE(vision.init(arena, k, p));
    colour.resize(static_cast<std::size_t>(k.width) * k.height * 3);
    depth.resize(static_cast<std::size_t>(k.width) * k.height, 2000);
    frame.color = colour;
    frame.depth = depth;
  }
  void set(const cv::Mat& bgr) { std::memcpy(colour.data(), bgr.data, colour.size()); }
};

ImageLine line(float x0, float y0, float x1, float y1) {
  ImageLine l;
  l.x0 = x0, l.y0 = y0, l.x1 = x1, l.y1 = y1;
  l.mx = 0.5F * (x0 + x1);
  l.my = 0.5F * (y0 + y1);
  l.length = std::hypot(x1 - x0, y1 - y0);
  l.angle_deg = static_cast<float>(std::atan2(y1 - y0, x1 - x0) * 180.0 / M_PI);
  return l;
}

}  // namespace

TEST(StairVision, GrayAndDilationMatchOpenCv) {
  Pipeline p;
  const cv::Mat img = test_image(640, 480, 5);
  p.set(img);
  p.vision.to_gray(p.colour.data());
  cv::Mat gray;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  int gray_off = 0;
  for (int i = 0; i < 640 * 480; ++i) gray_off += std::abs(gray.data[i] - p.vision.gray()[i]) > 1;
  EXPECT_EQ(gray_off, 0);  // within one grey level of OpenCV's rounding everywhere

  // Dilation is compared on OpenCV's own grey image, so it must match exactly.
  std::memcpy(const_cast<std::uint8_t*>(p.vision.gray()), gray.data, gray.total());
  p.vision.dilate();
  cv::Mat ref;
  cv::dilate(gray, ref, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(20, 10)));
  int diff = 0;
  for (int i = 0; i < 640 * 480; ++i) diff += ref.data[i] != p.vision.dilated()[i];
  EXPECT_EQ(diff, 0);
}

TEST(StairVision, OddKernelDilationMatchesOpenCv) {
  StairVisionParams params;
  params.dilate_width = 7;
  params.dilate_height = 5;
  Pipeline p(params, intrinsics(320, 240));
  const cv::Mat img = test_image(320, 240, 9);
  p.set(img);
  p.vision.to_gray(p.colour.data());
  cv::Mat gray(240, 320, CV_8U, const_cast<std::uint8_t*>(p.vision.gray()));
  cv::Mat ref;
  cv::dilate(gray, ref, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 5)));
  p.vision.dilate();
  int diff = 0;
  for (int i = 0; i < 320 * 240; ++i) diff += ref.data[i] != p.vision.dilated()[i];
  EXPECT_EQ(diff, 0);
}

TEST(StairVision, CannyAgreesWithOpenCv) {
  Pipeline p;
  const cv::Mat img = test_image(640, 480, 7);
  p.set(img);
  p.vision.to_gray(p.colour.data());
  p.vision.dilate();
  p.vision.canny();
  cv::Mat dil(480, 640, CV_8U, const_cast<std::uint8_t*>(p.vision.dilated()));
  cv::Mat ref;
  cv::Canny(dil, ref, 25, 40);
  int ours = 0, theirs = 0, both = 0;
  for (int i = 0; i < 640 * 480; ++i) {
    const bool a = p.vision.edges()[i] != 0, b = ref.data[i] != 0;
    ours += a;
    theirs += b;
    both += a && b;
  }
  ASSERT_GT(theirs, 1000);
  // The same rules: the edge maps agree but for a handful of pixels (OpenCV's border
  // handling and push order differ in detail).
  EXPECT_GE(both, theirs * 99 / 100);
  EXPECT_GE(both, ours * 99 / 100);
}

TEST(StairVision, HoughFindsDrawnSegments) {
  Pipeline p;
  cv::Mat edges = cv::Mat::zeros(480, 640, CV_8U);
  cv::line(edges, {100, 100}, {400, 100}, 255, 1);  // horizontal, 301 px
  cv::line(edges, {100, 300}, {300, 332}, 255, 1);  // 9.1° from horizontal (θ bins are 3°)
  cv::line(edges, {500, 50}, {500, 80}, 255, 1);    // too short (31 px)
  std::memcpy(const_cast<std::uint8_t*>(p.vision.edges()), edges.data, edges.total());
  p.vision.hough();
  ASSERT_EQ(p.vision.hough_count(), 2U);
  bool horizontal = false, sloped = false;
  for (std::size_t i = 0; i < p.vision.hough_count(); ++i) {
    const ImageLine& l = p.vision.hough_lines()[i];
    const float x0 = std::min(l.x0, l.x1), x1 = std::max(l.x0, l.x1);
    if (std::fabs(l.y0 - 100) < 1 && std::fabs(l.y1 - 100) < 1) {
      horizontal = std::fabs(x0 - 100) <= 1 && std::fabs(x1 - 400) <= 1;
    } else {
      sloped = std::fabs(x0 - 100) <= 2 && std::fabs(x1 - 300) <= 2;
    }
  }
  EXPECT_TRUE(horizontal);
  EXPECT_TRUE(sloped);
}

TEST(StairVision, GroupsStackedParallelLines) {
  Pipeline p;
  std::vector<ImageLine> lines = {
      line(100, 100, 300, 100),  // a: flight of four, 60 px apart
      line(100, 160, 300, 160), line(110, 220, 310, 220), line(90, 280, 290, 280),
      line(112, 221, 306, 221),  // near-duplicate of the third (shorter): dropped
      line(400, 200, 600, 200),  // beside the flight: not stacked on it
      line(400, 300, 600, 300),  // 100 px below: beyond the 85 px window
      line(120, 400, 320, 440),  // steep enough to differ by more than 1.5°
      line(300, 10, 310, 400),   // near vertical: rejected
      line(10, 470, 30, 470),    // short: rejected
  };
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {});
  ASSERT_EQ(p.vision.group_count(), 1U);
  const perception::LineGroup& g = p.vision.groups()[0];
  ASSERT_EQ(g.count, 4U);
  // Bottom (nearest) edge first.
  EXPECT_FLOAT_EQ(p.vision.group_lines()[g.first].my, 280.0F);
  EXPECT_FLOAT_EQ(p.vision.group_lines()[g.first + 3].my, 100.0F);
  EXPECT_FLOAT_EQ(p.vision.group_lines()[g.first + 1].x0, 110.0F);  // the longer duplicate

  // Two lines less than 1.5° apart join, more than 1.5° do not.
  std::vector<ImageLine> tilted = {line(100, 100, 300, 100), line(100, 150, 300, 154.5F),
                                   line(100, 200, 300, 200)};
  p.vision.group_lines_from(tilted.data(), tilted.size(), p.depth.data(), {});
  ASSERT_EQ(p.vision.group_count(), 1U);  // 1.29°: one group of three
  tilted[1] = line(100, 150, 300, 156);   // 1.72°
  p.vision.group_lines_from(tilted.data(), tilted.size(), p.depth.data(), {});
  EXPECT_EQ(p.vision.group_count(), 0U);  // the outer two are 100 px apart: no group of three
}

TEST(StairVision, DepthVectorAtKnownMidpoints) {
  StairVisionParams params;
  params.features = perception::StairFeatures::kThesisDepth;
  params.min_group_lines = 3;
  Pipeline p(params);
  // Depth per row band: the lines' midpoints read 1.5, 2.0, 2.5 m; one pixel hole at a
  // midpoint falls back to its nearest neighbour.
  for (std::size_t y = 0; y < 480; ++y) {
    for (std::size_t x = 0; x < 640; ++x) {
      p.depth[y * 640 + x] = static_cast<std::uint16_t>(y < 130 ? 2500 : y < 190 ? 2000 : 1500);
    }
  }
  p.depth[220 * 640 + 200] = 0;
  std::vector<ImageLine> lines = {line(100, 100, 300, 100), line(100, 160, 300, 160),
                                  line(100, 220, 300, 220)};
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {});
  ASSERT_EQ(p.vision.group_count(), 1U);
  const FeatureVector& f = p.vision.feature(0);
  ASSERT_EQ(f.dim, 8U);
  EXPECT_FLOAT_EQ(f.v[0], 0.15F);  // bottom edge: 1.5 m / 10 m
  EXPECT_FLOAT_EQ(f.v[1], 0.20F);
  EXPECT_FLOAT_EQ(f.v[2], 0.25F);
  for (int i = 3; i < 8; ++i) EXPECT_EQ(f.v[i], 0.0F);  // padded

  // Beyond the maximum reliable range: the group is rejected and counted.
  for (auto& d : p.depth) d = 12000;
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {});
  EXPECT_EQ(p.vision.group_count(), 0U);
  EXPECT_EQ(p.vision.depth_rejected(), 1U);
}

// A flight seen from below: each nosing hides the tread behind it, so the depth steps back by
// a run at every edge while the risers, all one colour, give the image nothing.
void staircase_depth(std::vector<std::uint16_t>& depth, std::uint64_t seed) {
  core::Rng rng(seed);
  for (std::size_t y = 0; y < 480; ++y) {
    for (std::size_t x = 0; x < 640; ++x) {
      double z = 0.0;
      if (x < 320) {
        z = y < 100 ? 3.0 : y < 170 ? 2.7 : y < 240 ? 2.4 : 2.1;  // occlusion steps of 0.3 m
      } else {
        z = 2.0 + 0.06 * static_cast<double>(480 - y);  // a floor at a grazing angle
      }
      z += 0.003 * z * z * rng.normal();  // the noisiest sensor the datasets draw
      depth[y * 640 + x] = rng.uniform() < 0.05 ? 0 : static_cast<std::uint16_t>(z * 1000.0);
    }
  }
}

TEST(StairVision, DepthEdgesMarkOcclusionStepsNotSlopes) {
  StairVisionParams params;
  params.depth_edges = true;
  Pipeline p(params);
  staircase_depth(p.depth, 5);
  p.vision.find_depth_edges(p.depth.data());
  const std::uint8_t* e = p.vision.depth_edges();
  std::size_t at_steps = 0, elsewhere = 0, on_floor = 0;
  for (std::size_t y = 0; y < 480; ++y) {
    for (std::size_t x = 8; x < 632; ++x) {
      if (e[y * 640 + x] == 0) continue;
      if (x >= 316 && x < 324) continue;  // the two halves' boundary
      const bool near_step =
          (y >= 98 && y <= 100) || (y >= 168 && y <= 170) || (y >= 238 && y <= 240);
      if (x >= 324) {
        ++on_floor;
      } else if (near_step) {
        ++at_steps;
      } else {
        ++elsewhere;
      }
    }
  }
  // Every column of the flight marks each of its three steps once; the floor climbs 0.12 m
  // per two rows, above the threshold at 3 m, but as fast everywhere: no edge.
  EXPECT_GE(at_steps, 3U * 300U);
  EXPECT_LE(at_steps, 3U * 310U);
  EXPECT_EQ(elsewhere, 0U);
  EXPECT_EQ(on_floor, 0U);
}

TEST(StairVision, DepthEdgesFindAFlightTheImageDoesNotShow) {
  StairVisionParams params;
  params.depth_edges = true;
  params.edge_depth_px = 5;
  params.group_depth_gap_m = 1.0;
  params.hough_threshold = 40;
  params.hough_track_edges = true;
  Pipeline with(params);
  params.depth_edges = false;
  Pipeline without(params);
  for (Pipeline* p : {&with, &without}) {
    p->set(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
    staircase_depth(p->depth, 6);
    p->vision.process(p->frame, {});
  }
  EXPECT_EQ(without.vision.group_count(), 0U);
  ASSERT_EQ(with.vision.group_count(), 1U);
  const perception::LineGroup& g = with.vision.groups()[0];
  ASSERT_EQ(g.count, 3U);
  // Each edge's depth is the nearer side's, the nosing's: 2.1, 2.4, 2.7 m bottom up.
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(with.vision.group_lines()[g.first + i].depth_m, 2.1 + 0.3 * i, 0.12);
  }

  // An image edge along one of the nosings (a lighter riser above it) is the same stair edge:
  // the depth line beside it does not join as a fourth.
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  img(cv::Rect(0, 100, 300, 70)).setTo(cv::Scalar(160, 160, 160));
  with.set(img);
  with.vision.process(with.frame, {});
  ASSERT_EQ(with.vision.group_count(), 1U);
  EXPECT_EQ(with.vision.groups()[0].count, 3U);
}

TEST(StairVision, GroupsBreakAtDepthGaps) {
  StairVisionParams params;
  params.features = perception::StairFeatures::kThesisDepth;
  params.edge_depth_px = 5;
  params.group_depth_gap_m = 1.0;
  Pipeline p(params);
  // Three edges of a flight at 2.5, 2.0 and 1.5 m, and below them a floor line across the
  // image whose middle meets the far wall at 6 m.
  for (std::size_t y = 0; y < 480; ++y) {
    for (std::size_t x = 0; x < 640; ++x) {
      p.depth[y * 640 + x] = static_cast<std::uint16_t>(y < 130   ? 2500
                                                        : y < 190 ? 2000
                                                        : y < 250 ? 1500
                                                        : x < 300 ? 1400
                                                                  : 6000);
    }
  }
  // The second edge lies 2 rows above its surface, as a dilated image edge does: its own
  // pixel reads the surface behind (2.5 m), the nearest within 5 rows is its own (2.0 m).
  const std::vector<ImageLine> lines = {line(100, 100, 300, 100), line(100, 128, 300, 128),
                                        line(100, 200, 300, 200), line(0, 280, 639, 280)};
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {});
  ASSERT_EQ(p.vision.group_count(), 1U);
  ASSERT_EQ(p.vision.groups()[0].count, 3U);  // the floor line (6 m) stays out
  EXPECT_FLOAT_EQ(p.vision.feature(0).v[0], 0.15F);
  EXPECT_FLOAT_EQ(p.vision.feature(0).v[1], 0.20F);
  EXPECT_FLOAT_EQ(p.vision.feature(0).v[2], 0.25F);

  // The thesis' pipeline: the floor line joins and every edge reads its own pixel.
  params.edge_depth_px = 0;
  params.group_depth_gap_m = 0.0;
  Pipeline thesis(params);
  thesis.depth = p.depth;
  thesis.vision.group_lines_from(lines.data(), lines.size(), thesis.depth.data(), {});
  ASSERT_EQ(thesis.vision.group_count(), 1U);
  ASSERT_EQ(thesis.vision.groups()[0].count, 4U);
  EXPECT_FLOAT_EQ(thesis.vision.feature(0).v[0], 0.60F);
  EXPECT_FLOAT_EQ(thesis.vision.feature(0).v[1], 0.15F);
  EXPECT_FLOAT_EQ(thesis.vision.feature(0).v[2], 0.25F);
  EXPECT_FLOAT_EQ(thesis.vision.feature(0).v[3], 0.25F);
}

TEST(StairVision, GeometricVectorIsGravityAligned) {
  // A camera 0.5 m above two edges 0.2 m apart in height and 0.3 m in distance, pitched down
  // 20°: the levelled vector reads rise 0.2 and run 0.3 whatever the pitch.
  const hal::CameraIntrinsics k = intrinsics();
  Pipeline p;
  const double pitch = 20.0 * M_PI / 180.0;
  struct Pt {
    double fwd, up;
  } pts[3] = {{2.0, -0.5}, {2.3, -0.3}, {2.6, -0.1}};
  std::vector<ImageLine> lines;
  for (const Pt& q : pts) {
    // Level frame -> camera body frame (inverse of the pitch), then the optical projection.
    const double bf = std::cos(pitch) * q.fwd - std::sin(pitch) * q.up;
    const double bu = std::sin(pitch) * q.fwd + std::cos(pitch) * q.up;
    const double v = k.cy - k.fy * bu / bf;
    lines.push_back(line(220, static_cast<float>(v), 420, static_cast<float>(v)));
    for (int dy = -2; dy <= 2; ++dy) {
      for (int x = 318; x <= 322; ++x) {
        p.depth[static_cast<std::size_t>(std::lround(v) + dy) * 640 + x] =
            static_cast<std::uint16_t>(std::lround(bf * 1000));
      }
    }
  }
  // Keep the rows apart enough for the grouping window but the midpoints exact.
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {pitch, 0.0});
  ASSERT_EQ(p.vision.group_count(), 1U);
  const FeatureVector& f = p.vision.feature(0);
  ASSERT_EQ(f.dim, 16U);
  EXPECT_NEAR(f.v[0], 3.0 / 8.0, 1e-6);
  EXPECT_NEAR(f.v[10] / 4.0, 0.2, 0.01);  // mean rise from edge to edge
  EXPECT_NEAR(f.v[11] / 3.0, 0.3, 0.01);  // mean run
  EXPECT_NEAR(f.v[12], 0.0, 0.02);        // a regular flight: no spread in the rises

  // The same edges on a wall 2.5 m ahead (level distance): the profile up the group's middle
  // climbs without moving away.
  for (std::size_t v = 0; v < 480; ++v) {
    const double fwd_per_metre = std::cos(pitch) - std::sin(pitch) * (v + 0.0 - k.cy) / k.fy;
    const auto z = static_cast<std::uint16_t>(std::lround(2500.0 / fwd_per_metre));
    for (std::size_t u = 0; u < 640; ++u) p.depth[v * 640 + u] = z;
  }
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), {pitch, 0.0});
  ASSERT_EQ(p.vision.group_count(), 1U);
  const FeatureVector& w = p.vision.feature(0);
  EXPECT_GT(w.v[7], 0.8F);               // vertical share of the profile's path
  EXPECT_NEAR(w.v[3] / 2.0, 0.0, 0.02);  // no distance gained bottom to top
  EXPECT_GT(w.v[2] / 2.0, 0.2);          // but height
}

TEST(StairVision, ProjectionAgainstAKnownCameraPose) {
  // Three nosings of a flight rising along yaw 0.3 from (4, 2): rise 0.17, run 0.28, 1 m wide,
  // seen by a camera at (1, 1.5, 0.6) looking along yaw 0.35, pitched down 0.15 rad.
  const hal::CameraIntrinsics k = intrinsics();
  Pipeline p;
  for (auto& d : p.depth) d = 0;
  const core::Pose3 cam = core::Pose3::from_xyz_rpy(1.0, 1.5, 0.6, 0.0, 0.15, 0.35);
  const double yaw = 0.3, ax = std::cos(yaw), ay = std::sin(yaw);
  const double px = -ay, py = ax;  // across the flight
  auto project = [&](const core::Vec3& w, double& u, double& v, double& z) {
    // world -> camera body: R^T (w - t)
    const core::Vec3 d{w.x - cam.t.x, w.y - cam.t.y, w.z - cam.t.z};
    const double* r = cam.r;
    const double bx = r[0] * d.x + r[3] * d.y + r[6] * d.z;
    const double by = r[1] * d.x + r[4] * d.y + r[7] * d.z;
    const double bz = r[2] * d.x + r[5] * d.y + r[8] * d.z;
    z = bx;
    u = k.cx - k.fx * by / bx;
    v = k.cy - k.fy * bz / bx;
  };
  auto stamp = [&](const core::Vec3& w) {
    double u, v, z;
    project(w, u, v, z);
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const long x = std::lround(u) + dx, y = std::lround(v) + dy;
        p.depth[static_cast<std::size_t>(y) * 640 + static_cast<std::size_t>(x)] =
            static_cast<std::uint16_t>(std::lround(z * 1000.0));
      }
    }
  };
  std::vector<ImageLine> lines;
  for (int e = 0; e < 3; ++e) {
    const core::Vec3 c{4.0 + ax * e * 0.28, 2.0 + ay * e * 0.28, (e + 1) * 0.17};
    const core::Vec3 a{c.x - 0.5 * px, c.y - 0.5 * py, c.z}, b{c.x + 0.5 * px, c.y + 0.5 * py, c.z};
    double ua, va, za, ub, vb, zb;
    project(a, ua, va, za);
    project(b, ub, vb, zb);
    lines.push_back(
        line(static_cast<float>(std::min(ua, ub)), static_cast<float>(ua < ub ? va : vb),
             static_cast<float>(std::max(ua, ub)), static_cast<float>(ua < ub ? vb : va)));
    // Depth where the projection reads it: the midpoint and 10 % in from each end of the
    // image line, each the edge's own point on that pixel's ray (found by bisection along the
    // edge, whose projection runs monotonically across the image).
    const ImageLine& l = lines.back();
    for (const double f : {0.1, 0.5, 0.9}) {
      const double u_want = l.x0 + f * (l.x1 - l.x0);
      const core::Vec3& lo_end = ua < ub ? a : b;
      const core::Vec3& hi_end = ua < ub ? b : a;
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        const core::Vec3 q{lo_end.x + mid * (hi_end.x - lo_end.x),
                           lo_end.y + mid * (hi_end.y - lo_end.y), c.z};
        double uq, vq, zq;
        project(q, uq, vq, zq);
        (uq < u_want ? lo : hi) = mid;
      }
      stamp({lo_end.x + lo * (hi_end.x - lo_end.x), lo_end.y + lo * (hi_end.y - lo_end.y), c.z});
    }
  }
  p.vision.group_lines_from(lines.data(), lines.size(), p.depth.data(), perception::tilt_of(cam));
  ASSERT_EQ(p.vision.group_count(), 1U);
  ASSERT_EQ(p.vision.groups()[0].count, 3U);
  perception::Stairs s;
  ASSERT_TRUE(
      perception::project_stairs(p.vision, p.vision.groups()[0], p.depth.data(), cam, 1.5, s));
  EXPECT_NEAR(s.yaw, yaw, 0.03);
  EXPECT_NEAR(s.width, 1.0, 0.05);  // 80 % of the image line, scaled back: perspective
  EXPECT_NEAR(s.rise, 0.17, 0.01);
  EXPECT_NEAR(s.run, 0.28, 0.01);
  EXPECT_EQ(s.steps, 2U);
  EXPECT_NEAR(s.length, 3 * 0.28, 0.03);
  // Footprint centre: half a run beyond the bottom nosing.
  EXPECT_NEAR(s.x, 4.0 + ax * 0.14, 0.03);
  EXPECT_NEAR(s.y, 2.0 + ay * 0.14, 0.03);
  EXPECT_EQ(s.score, 1.5);
  const perception::CameraTilt t = perception::tilt_of(cam);
  EXPECT_NEAR(t.pitch, 0.15, 1e-9);
  EXPECT_NEAR(t.roll, 0.0, 1e-9);
}

TEST(StairVision, DecisionRule) {
  using perception::decide;
  using perception::StairRule;
  using perception::StairVariant;
  const auto t = StairVariant::kThesis;
  EXPECT_TRUE(decide(t, StairRule::kBoth, 0, 0.5, -0.2));
  EXPECT_FALSE(decide(t, StairRule::kBoth, 0, 0.5, 0.2));    // both claim it
  EXPECT_FALSE(decide(t, StairRule::kBoth, 0, -0.5, -0.2));  // neither
  EXPECT_TRUE(decide(t, StairRule::kPositive, 0, 0.5, 0.2));
  EXPECT_FALSE(decide(t, StairRule::kPositive, 0, -0.1, -0.2));
  EXPECT_TRUE(decide(t, StairRule::kNegative, 0, -0.5, -0.2));
  EXPECT_FALSE(decide(t, StairRule::kNegative, 0, 0.5, 0.2));
  EXPECT_TRUE(decide(t, StairRule::kMargin, 0.1, 0.3, 0.1));
  EXPECT_FALSE(decide(t, StairRule::kMargin, 0.3, 0.3, 0.1));
  const auto g = StairVariant::kGeometric;
  EXPECT_TRUE(decide(g, StairRule::kBoth, 0, 0.1, 5.0));  // one SVM: its value alone
  EXPECT_FALSE(decide(g, StairRule::kBoth, 0.2, 0.1, 0.0));
}

namespace {

// Separable synthetic vectors: stairs rise and run, the rest do one or the other.
void synthetic_set(std::size_t n, std::size_t dim, std::uint64_t seed, std::vector<float>& x,
                   std::vector<int>& y) {
  core::Rng rng(seed);
  x.assign(n * dim, 0.0F);
  y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = static_cast<int>(i % 2);
    for (std::size_t d = 0; d < dim; ++d) {
      const double centre = y[i] == 1 ? 0.6 : 0.2 + 0.2 * static_cast<double>(d % 2);
      x[i * dim + d] = static_cast<float>(centre + 0.08 * rng.normal());
    }
  }
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(StairClassifier, LoaderMatchesOpenCvAndTrainingRepeats) {
  for (const auto variant :
       {perception::StairVariant::kGeometric, perception::StairVariant::kThesis}) {
    const std::size_t dim = variant == perception::StairVariant::kThesis ? 8 : 16;
    std::vector<float> x;
    std::vector<int> y;
    synthetic_set(200, dim, 3, x, y);
    perception::StairTrainOptions opt;
    opt.variant = variant;
    opt.pipeline.features = variant == perception::StairVariant::kThesis
                                ? perception::StairFeatures::kThesisDepth
                                : perception::StairFeatures::kGeometric;
    opt.c = 1.0;
    opt.gamma = 0.5;
    if (variant == perception::StairVariant::kGeometric) {  // Strider's pipeline additions
      opt.pipeline.depth_edges = true;
      opt.pipeline.depth_jump_m = 0.05;
      opt.pipeline.edge_depth_px = 4;
      opt.pipeline.group_depth_gap_m = 0.8;
    }
    const std::string a = testing::TempDir() + "stairs_a.yml";
    const std::string b = testing::TempDir() + "stairs_b.yml";
    std::string err;
    ASSERT_TRUE(perception::train_stair_classifier(x.data(), y.data(), 200, dim, opt, a, &err))
        << err;
    ASSERT_TRUE(perception::train_stair_classifier(x.data(), y.data(), 200, dim, opt, b, &err))
        << err;
    EXPECT_EQ(slurp(a), slurp(b));  // training determinism

    // The operating point is chosen after training: the same trained model written again
    // with another margin differs from the first file in the margin line alone.
    perception::TrainedStairModel trained;
    ASSERT_TRUE(trained.train(x.data(), y.data(), 200, dim, opt, &err)) << err;
    ASSERT_TRUE(trained.write(b, opt.rule, opt.margin, &err)) << err;
    EXPECT_EQ(slurp(b), slurp(a));
    ASSERT_TRUE(trained.write(b, opt.rule, 0.25, &err)) << err;
    {
      std::istringstream la(slurp(a)), lb(slurp(b));
      std::string ra, rb;
      std::vector<std::string> changed;
      while (std::getline(la, ra) && std::getline(lb, rb)) {
        if (ra != rb) changed.push_back(rb);
      }
      ASSERT_EQ(changed.size(), 1U);
      EXPECT_EQ(changed[0].rfind("margin:", 0), 0U) << changed[0];
      core::Arena arena("model");
      perception::StairClassifier chosen;
      ASSERT_TRUE(chosen.load(arena, b, &err)) << err;
      EXPECT_DOUBLE_EQ(chosen.margin(), 0.25);
    }

    core::Arena arena("model");
    perception::StairClassifier clf;
    ASSERT_TRUE(clf.load(arena, a, &err)) << err;
    EXPECT_EQ(clf.variant(), variant);
    // The model carries the pipeline it was trained with.
    EXPECT_EQ(perception::pipeline_difference(clf.pipeline(), opt.pipeline, nullptr), nullptr);
    // Fresh vectors: our decision function against OpenCV's predict on the same models.
    std::vector<float> tx;
    std::vector<int> ty;
    synthetic_set(100, dim, 11, tx, ty);
    cv::FileStorage fs(a, cv::FileStorage::READ);
    const char* names[2] = {variant == perception::StairVariant::kThesis ? "positive" : "binary",
                            "negative"};
    const int models = variant == perception::StairVariant::kThesis ? 2 : 1;
    int correct = 0;
    for (int m = 0; m < models; ++m) {
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->read(fs[names[m]]);
      const perception::SvmFunction& f = m == 0 ? clf.positive() : clf.negative();
      for (std::size_t i = 0; i < 100; ++i) {
        cv::Mat row(1, static_cast<int>(dim), CV_32F, tx.data() + i * dim);
        const bool theirs = svm->predict(row) > 0.5F;
        const double v = f.value(tx.data() + i * dim);
        if (std::fabs(v) > 1e-6) {
          EXPECT_EQ(v > 0, theirs) << "model " << m << " vector " << i;
        }
      }
    }
    for (std::size_t i = 0; i < 100; ++i) {
      FeatureVector f;
      f.dim = static_cast<std::uint32_t>(dim);
      std::memcpy(f.v, tx.data() + i * dim, dim * sizeof(float));
      correct += clf.is_stair(f) == (ty[i] == 1);
    }
    // The one-class pair only describes each class; the two-class SVM separates them.
    EXPECT_GE(correct, variant == perception::StairVariant::kThesis ? 90 : 97)
        << perception::to_string(variant);
    std::remove(a.c_str());
    std::remove(b.c_str());
  }
}

TEST(StairClassifier, PipelineDifferenceNamesTheKey) {
  StairVisionParams a, b;
  EXPECT_EQ(perception::pipeline_difference(a, b, nullptr), nullptr);
  b.hough_track_edges = true;
  EXPECT_STREQ(perception::pipeline_difference(a, b, nullptr), "hough.track_edges");
  b = a;
  b.edge_depth_px = 5;
  EXPECT_STREQ(perception::pipeline_difference(a, b, nullptr), "edge_depth_px");
  b = a;
  b.group_depth_gap_m = 1.0;
  EXPECT_STREQ(perception::pipeline_difference(a, b, nullptr), "group_depth_gap");
  b = a;
  b.depth_edges = true;
  EXPECT_STREQ(perception::pipeline_difference(a, b, nullptr), "depth_edges.enabled");
  a.depth_edges = true;
  b.depth_jump_m = 0.05;
  std::string what;
  EXPECT_STREQ(perception::pipeline_difference(a, b, &what), "depth_edges.jump");
  EXPECT_NE(what.find("0.05"), std::string::npos);
  b = a;
  b.depth_smooth_px = 7;
  EXPECT_STREQ(perception::pipeline_difference(a, b, nullptr), "depth_edges.smooth_px");
  // Without depth edges their other parameters mean nothing.
  a.depth_edges = b.depth_edges = false;
  EXPECT_EQ(perception::pipeline_difference(a, b, nullptr), nullptr);
}

TEST(StairClassifier, RefusesBadModelFiles) {
  core::Arena arena("model");
  perception::StairClassifier clf;
  std::string err;
  EXPECT_FALSE(clf.load(arena, "/nonexistent/model.yml", &err));
  EXPECT_NE(err.find("/nonexistent/model.yml"), std::string::npos);
  const std::string path = testing::TempDir() + "bad_model.yml";
  {
    std::ofstream f(path);
    f << "%YAML:1.0\nstrider_stairs_model: 1\nvariant: fancy\n";
  }
  EXPECT_FALSE(clf.load(arena, path, &err));
  EXPECT_NE(err.find("variant: expected thesis or geometric"), std::string::npos) << err;
  std::remove(path.c_str());
}

#if defined(STRIDER_COUNT_ALLOCATIONS)
TEST(StairVision, FrameAllocatesNothing) {
  Pipeline p;
  p.set(test_image(640, 480, 13));
  p.vision.process(p.frame, {0.3, 0.0});  // warm
  test::g_allocations = 0;
  test::g_count_allocations = true;
  for (int i = 0; i < 3; ++i) p.vision.process(p.frame, {0.3, 0.0});
  test::g_count_allocations = false;
  EXPECT_EQ(test::g_allocations.load(), 0U);
  EXPECT_GT(p.vision.hough_count(), 0U);
}
#endif
