#pragma once
// RGB-D stair detection, the multi-terrain robot's pipeline in fixed memory: grayscale,
// grey-level dilation with an elliptical kernel, Canny, the progressive probabilistic Hough
// transform, line filtering and de-duplication, grouping of stacked parallel lines, and one
// feature vector per group read from the aligned depth image. Every stage is Strider's own
// code on buffers taken from an arena at init (OpenCV allocates on every call), so a frame
// allocates nothing. The classifier that turns a group's vector into a decision is in
// stair_classifier.hpp.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/perception/structures.hpp"

namespace strider::perception {

// Which vector a group yields.
enum class StairFeatures : std::uint8_t {
  kThesisDepth,  // the thesis: depth at the sorted midpoints / max range, padded to 8
  kGeometric,    // the levelled depth profile's rise, run and riser / tread alternation
};

// Defaults: the thesis' pipeline. config/default.yaml departs from it where the data says so
// (docs/perception.md, "RGB-D stairs").
struct StairVisionParams {
  std::uint32_t dilate_width = 20, dilate_height = 10;  // elliptical kernel, px
  std::uint32_t canny_low = 25, canny_high = 40;        // L1 gradient magnitude
  double hough_rho = 1.0;                               // px
  double hough_theta_deg = 3.0;
  std::uint32_t hough_threshold = 75;  // votes
  std::uint32_t min_line_length = 40;  // px; Hough and the short-line filter
  std::uint32_t max_line_gap = 5;      // px
  std::uint32_t max_lines = 256;       // Hough output capacity
  bool hough_track_edges = false;      // follow edges across angle bins (false: OpenCV's walk)
  double max_line_angle_deg = 80.0;    // lines at or steeper than this are rejected
  double duplicate_px = 5.0;           // midpoints this close: keep the longer line
  double group_slope_deg = 1.5;        // parallel within this
  double group_window_px = 85.0;       // consecutive edges of a group at most this far apart
  std::uint32_t min_group_lines = 2;
  // Strider's additions (0: off, the thesis). An edge's depth is the nearest surface within
  // edge_depth_px rows of its midpoint: a nosing seen from below hides the tread behind it,
  // so its midpoint pixel reads either side, and image edges lie up to half the dilation
  // kernel off the boundary. Consecutive lines of a group differ in depth by at most
  // group_depth_gap_m: a floor line across the image lines up with a flight's edges in the
  // image, not in depth.
  std::uint32_t edge_depth_px = 0;
  double group_depth_gap_m = 0.0;
  float max_range_m = 10.0F;  // depth scale; groups with a depth beyond it are rejected
  // Depth edges, Strider's addition (off in the thesis' pipeline): rows where the depth,
  // averaged over depth_smooth_px columns, jumps between the rows above and below by more
  // than depth_jump_m + depth_jump_per_m2 z^2 (z the nearer side; the noise of a stereo or
  // structured-light sensor grows with z^2). Above a low camera every stair nosing hides the
  // next tread, so it is such a jump however alike the risers look; Hough's lines on these
  // edges join the image's where no parallel image line lies within depth_merge_px.
  bool depth_edges = false;
  std::uint32_t depth_smooth_px = 9;  // odd
  double depth_jump_m = 0.04;
  double depth_jump_per_m2 = 0.008;
  double depth_merge_px = 10.0;
  StairFeatures features = StairFeatures::kGeometric;
  std::uint64_t seed = 1;  // Hough's point order, reseeded every frame (deterministic)
};

struct ImageLine {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float mx = 0, my = 0;   // midpoint
  float length = 0;       // px
  float angle_deg = 0;    // from horizontal, (-90, 90]
  float depth_m = 0;      // at the midpoint, 0 when none
  float fwd = 0, up = 0;  // gravity-aligned camera frame: forward and height of the midpoint
};

struct LineGroup {
  std::uint32_t first = 0, count = 0;  // into group_lines(), bottom (nearest) edge first
  bool depth_ok = false;               // every midpoint had depth within range
};

// The camera's attitude when the frame was taken: pitch (positive looks down) and roll, rad,
// and its height above the floor (m; the mount's, on a ground robot).
struct CameraTilt {
  double pitch = 0.0, roll = 0.0;
  double height = 0.0;
};

struct StairVisionTimes {
  double gray_ms = 0, dilate_ms = 0, canny_ms = 0, depth_edges_ms = 0, hough_ms = 0, group_ms = 0;
};

inline constexpr std::size_t kStairFeatureDim = 16;
inline constexpr std::size_t kThesisDim = 8;

struct FeatureVector {
  float v[kStairFeatureDim] = {};
  std::uint32_t dim = 0;
};

class StairVision {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const hal::CameraIntrinsics& k,
                          const StairVisionParams& p);

  // Runs every stage on one frame; afterwards lines(), groups() and feature() describe it.
  // times, when given, receives each stage's duration (the benchmark's breakdown).
  void process(const hal::RgbdFrame& frame, const CameraTilt& tilt,
               StairVisionTimes* times = nullptr);

  // Stages, public so tests and the benchmark can drive them one by one.
  void to_gray(const std::uint8_t* bgr);
  void dilate();
  void canny();
  void find_depth_edges(const std::uint16_t* depth);  // when params().depth_edges
  void hough();  // on the image's edges, then (with depth edges) on the depth's
  // Filters, de-duplicates and groups the Hough lines, reads depth and makes the vectors.
  void group(const std::uint16_t* depth, const CameraTilt& tilt);

  // Line grouping on a given line set (its midpoint, length and angle filled in), bypassing
  // the image stages: the unit tests' entry.
  void group_lines_from(const ImageLine* lines, std::size_t n, const std::uint16_t* depth,
                        const CameraTilt& tilt);

  [[nodiscard]] const std::uint8_t* gray() const { return gray_.data(); }
  [[nodiscard]] const std::uint8_t* dilated() const { return dilated_.data(); }
  [[nodiscard]] const std::uint8_t* edges() const { return edges_.data(); }  // 255 = edge
  [[nodiscard]] const std::uint8_t* depth_edges() const { return depth_edges_.data(); }
  [[nodiscard]] const ImageLine* hough_lines() const { return hough_.data(); }
  [[nodiscard]] std::size_t hough_count() const { return hough_.size(); }
  [[nodiscard]] const ImageLine* depth_hough_lines() const { return depth_hough_.data(); }
  [[nodiscard]] std::size_t depth_hough_count() const { return depth_hough_.size(); }
  [[nodiscard]] const ImageLine* group_lines() const { return grouped_.data(); }
  [[nodiscard]] const LineGroup* groups() const { return groups_.data(); }
  [[nodiscard]] std::size_t group_count() const { return groups_.size(); }
  [[nodiscard]] const FeatureVector& feature(std::size_t g) const { return features_[g]; }
  [[nodiscard]] const StairVisionParams& params() const { return p_; }
  [[nodiscard]] const hal::CameraIntrinsics& intrinsics() const { return k_; }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  // Groups dropped because a midpoint had no depth or one beyond max_range_m, since init.
  [[nodiscard]] std::uint64_t depth_rejected() const { return depth_rejected_; }

  // Depth in metres at (x, y): the pixel, else the nearest valid one in a 5 x 5 window; 0 when
  // none. Public for the projection of detections.
  [[nodiscard]] float depth_at(const std::uint16_t* depth, float x, float y) const;
  // An edge's depth at (x, y): see StairVisionParams::edge_depth_px; depth_at when it is 0.
  [[nodiscard]] float edge_depth_at(const std::uint16_t* depth, float x, float y) const;

 private:
  void hough_on(const std::uint8_t* edges, core::FixedVector<ImageLine>& out);
  void make_feature(const LineGroup& g, const std::uint16_t* depth, const CameraTilt& tilt,
                    FeatureVector& out) const;

  hal::CameraIntrinsics k_{};
  StairVisionParams p_{};
  std::uint32_t w_ = 0, h_ = 0;
  core::FixedVector<std::uint8_t> gray_, dilated_, edges_;
  // Dilation: one horizontal maximum per distinct kernel-row span, padded rows.
  struct Span {
    int a = 0, b = 0;  // columns relative to the anchor, inclusive
  };
  core::FixedVector<Span> row_span_;            // per kernel row
  core::FixedVector<std::uint8_t> span_index_;  // per kernel row: its distinct span
  core::FixedVector<Span> spans_;               // distinct spans
  core::FixedVector<std::uint8_t> hmax_;        // spans x h x w
  core::FixedVector<std::uint8_t> pyramid_;     // power-of-two maxima of one padded row
  int pad_ = 0;
  std::size_t pad_w_ = 0;
  // Canny: the dilated image with a replicated 1-px border, gradients, magnitude with a zero
  // border, and the hysteresis stack.
  core::FixedVector<std::uint8_t> padded_;
  core::FixedVector<std::int16_t> dx_, dy_, mag_;
  core::FixedVector<std::uint32_t> stack_;
  // Hough.
  core::FixedVector<std::int32_t> accum_;
  core::FixedVector<float> trig_;  // cos, sin per angle, divided by rho
  core::FixedVector<std::uint32_t> points_;
  core::FixedVector<std::uint8_t> mask_;
  core::FixedVector<std::uint32_t> path_;  // pixels of the segment being walked
  std::uint32_t num_angle_ = 0, num_rho_ = 0;
  // Depth edges: the row-smoothed depth (0 = none), the step across each row, the edge map.
  core::FixedVector<std::uint16_t> depth_smooth_;
  core::FixedVector<std::int32_t> depth_step_;
  core::FixedVector<std::uint8_t> depth_edges_;
  core::FixedVector<ImageLine> depth_hough_;
  core::Rng rng_{1};
  // Grouping.
  core::FixedVector<ImageLine> hough_, kept_, grouped_;
  core::FixedVector<std::uint32_t> order_;
  core::FixedVector<std::uint8_t> used_;
  core::FixedVector<LineGroup> groups_;
  core::FixedVector<FeatureVector> features_;
  std::uint64_t depth_rejected_ = 0;
  std::size_t bytes_ = 0;
};

// The attitude of a camera body frame (x forward, y left, z up) relative to level, and its
// height (z: the world's floor is z = 0).
[[nodiscard]] CameraTilt tilt_of(const core::Pose3& world_from_cam);

// A stair group in the world: its bottom and top edges from depth at points 10 % in from
// their ends, through the camera pose (camera body frame in the world). The edges give the
// width and the heading (across them, away from the camera); the vertical and horizontal
// distance between the bottom and top edges over the edge count gives rise, run and steps.
// false when an edge lacks depth or the geometry is degenerate.
[[nodiscard]] bool project_stairs(const StairVision& v, const LineGroup& g,
                                  const std::uint16_t* depth, const core::Pose3& world_from_cam,
                                  double score, Stairs& out);

}  // namespace strider::perception
