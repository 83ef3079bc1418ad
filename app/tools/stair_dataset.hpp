#pragma once
// Labelled RGB-D frames for the stair classifier, rendered from the simulated worlds, and the
// dataset format on disk (docs/perception.md, "Stair datasets"):
//   NNNN_color.png   BGR8
//   NNNN_depth.png   uint16 millimetres, 0 = no depth
//   labels.csv       frame,stair,view,pitch,roll,x0,y0,x1,y1,height
//   camera.yaml      the intrinsics
// view is human (eye height 1.4 m) or robot (0.3 m); pitch (positive looks down) and roll in
// degrees are the camera's attitude (what the IMU gives the robot); x0..y1 bound the stair's
// pixels in a stair frame (-1 otherwise); height is the camera's above the floor (m).
#include <cstdint>
#include <string>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/sim/sim_render.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::app {

enum class StairView : std::uint8_t { kHuman, kRobot };
const char* to_string(StairView v);

struct StairFrameLabel {
  std::uint32_t frame = 0;
  bool stair = false;
  StairView view = StairView::kHuman;
  double pitch_deg = 0, roll_deg = 0;
  int x0 = -1, y0 = -1, x1 = -1, y1 = -1;
  double height_m = 0;  // the camera's height above the floor
};

// What a rendered frame shows of the world's flights.
struct StairVisibility {
  std::uint32_t stair_pixels = 0;          // pixels on any flight
  int flight = -1;                         // the flight with most steps in view
  std::uint32_t steps = 0;                 // its steps with at least kStepPixels pixels
  int x0 = -1, y0 = -1, x1 = -1, y1 = -1;  // its pixels' bounds
};

// Renders colour and depth of a world with randomised lighting, albedo and surface textures
// (tiles, blinds, planks, speckle), drawn per frame and per solid.
class StairScene {
 public:
  static constexpr std::uint32_t kStepPixels = 400;  // a step counts as seen from this many
  static constexpr int kMinStairWidthPx = 100;       // and the flight's pixels this wide
  [[nodiscard]] bool init(core::Arena& arena, const hal::sim::SimWorld& world,
                          const hal::CameraIntrinsics& k);
  // world_from_cam: the camera body frame (x forward, y left, z up).
  void render(const core::Pose3& world_from_cam, core::Rng& rng, std::uint8_t* bgr,
              std::uint16_t* depth);
  [[nodiscard]] StairVisibility visibility(double max_range) const;

 private:
  struct FaceLook {
    float albedo[3] = {0.8F, 0.8F, 0.8F};
    std::uint8_t texture = 0;
    float period = 0.3F, phase = 0.0F;
  };
  const hal::sim::SimWorld* world_ = nullptr;
  hal::CameraIntrinsics k_{};
  hal::sim::DepthRenderer renderer_;
  std::vector<FaceLook> looks_;
  std::vector<double> stair_rise_, stair_top_;  // per flight
};

// Frame-level scores: sensitivity = stair frames called stair / stair frames, specificity =
// non-stair frames called non-stair / non-stair frames (0 when a class has no frames).
struct StairConfusion {
  std::size_t tp = 0, fn = 0, tn = 0, fp = 0;
  void add(bool truth, bool predicted) {
    if (truth) {
      ++(predicted ? tp : fn);
    } else {
      ++(predicted ? fp : tn);
    }
  }
  [[nodiscard]] double sensitivity() const {
    return tp + fn == 0 ? 0.0 : static_cast<double>(tp) / static_cast<double>(tp + fn);
  }
  [[nodiscard]] double specificity() const {
    return tn + fp == 0 ? 0.0 : static_cast<double>(tn) / static_cast<double>(tn + fp);
  }
  [[nodiscard]] std::size_t frames() const { return tp + fn + tn + fp; }
};

struct DatasetOptions {
  std::vector<std::string> worlds;
  std::string out;
  std::uint32_t frames = 400;
  std::uint64_t seed = 1;
};

// Renders `frames` frames, a quarter of each (view x stair / none), the stair frames from the
// worlds that have flights; false with a message on error.
[[nodiscard]] bool write_stair_dataset(const DatasetOptions& opt, const hal::CameraIntrinsics& k,
                                       std::string* error, std::FILE* progress);

struct StairDataset {
  std::string dir;
  hal::CameraIntrinsics intrinsics{};
  std::vector<StairFrameLabel> labels;
};
// Reads labels.csv and camera.yaml (the first three label columns are required, the rest
// optional); false with a message naming the file and line.
[[nodiscard]] bool read_stair_dataset(const std::string& dir, StairDataset& out,
                                      std::string* error);
// Loads one frame's images into the buffers (sized width * height [* 3]).
[[nodiscard]] bool load_stair_frame(const StairDataset& d, std::uint32_t frame,
                                    std::vector<std::uint8_t>& bgr,
                                    std::vector<std::uint16_t>& depth, std::string* error);

}  // namespace strider::app
