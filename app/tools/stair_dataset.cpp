#include "stair_dataset.hpp"

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "strider/app/config.hpp"
#include "strider/core/geometry.hpp"

namespace strider::app {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

enum Texture : std::uint8_t { kPlain, kTiles, kBlinds, kPlanks, kSpeckle };

double frac(double v) {
  return v - std::floor(v);
}

std::uint32_t hash(std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = a * 0x9E3779B97F4A7C15ULL ^ (b + 0x632BE59BD9B4E019ULL);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ULL;
  x ^= x >> 29;
  return static_cast<std::uint32_t>(x);
}

// Picks from weights (summing to 1) with u in [0, 1).
std::uint8_t pick(double u, std::initializer_list<std::pair<Texture, double>> w) {
  double acc = 0;
  for (const auto& [t, p] : w) {
    acc += p;
    if (u < acc) return t;
  }
  return w.begin()->first;
}

}  // namespace

const char* to_string(StairView v) {
  return v == StairView::kHuman ? "human" : "robot";
}

bool StairScene::init(core::Arena& arena, const hal::sim::SimWorld& world,
                      const hal::CameraIntrinsics& k) {
  world_ = &world;
  k_ = k;
  if (!renderer_.init(arena, k, world)) return false;
  looks_.resize(renderer_.face_count());
  // Each flight's rise (its lowest step's height) and top, for the corner shading.
  for (std::size_t i = 0; i < world.solid_count(); ++i) {
    const hal::sim::Solid& s = world.solid(i);
    if (s.kind != hal::sim::Surface::kStair) continue;
    if (stair_rise_.size() <= s.item) {
      stair_rise_.resize(s.item + 1U, 1e9);
      stair_top_.resize(s.item + 1U, 0.0);
    }
    stair_rise_[s.item] = std::min(stair_rise_[s.item], s.z1);
    stair_top_[s.item] = std::max(stair_top_[s.item], s.z1);
  }
  return true;
}

void StairScene::render(const core::Pose3& world_from_cam, core::Rng& rng, std::uint8_t* bgr,
                        std::uint16_t* depth) {
  using hal::sim::Surface;
  renderer_.render(world_from_cam);
  // This frame's look: a light from a random direction above, ambient, exposure, a tint; per
  // solid an albedo and a texture with its period.
  const double el = (25.0 + 60.0 * rng.uniform()) * kDeg, az = 2 * kPi * rng.uniform();
  const core::Vec3 light{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double ambient = 0.25 + 0.3 * rng.uniform();
  const double exposure = 0.6 + 0.7 * rng.uniform();
  const double tint[3] = {0.9 + 0.2 * rng.uniform(), 1.0, 0.9 + 0.2 * rng.uniform()};
  const double sensor_noise = 1.0 + 4.0 * rng.uniform();  // grey levels
  const double depth_k = 0.001 + 0.002 * rng.uniform();   // sigma = k z^2
  const std::uint64_t frame_seed = rng.next();
  const std::uint32_t faces = renderer_.face_count();
  for (std::uint32_t f = 0; f < faces; ++f) {
    FaceLook& l = looks_[f];
    l = FaceLook{};
    if (f == renderer_.no_face()) continue;
    const bool floor = f == renderer_.floor_face(), ceiling = f == renderer_.floor_face() + 1;
    const Surface kind = floor     ? Surface::kFloor
                         : ceiling ? Surface::kCeiling
                                   : world_->solid(f / 6).kind;
    // One draw per solid (all its faces alike), another per face for the shade jitter.
    const std::uint32_t solid_key = floor || ceiling ? f : f / 6;
    const std::uint32_t h = hash(frame_seed, solid_key);
    const double u0 = (h & 0xffff) / 65536.0, u1 = (h >> 16) / 65536.0;
    const double u2 = (hash(frame_seed ^ 0x55, solid_key) & 0xffff) / 65536.0;
    double base[3] = {0.8, 0.8, 0.8};
    switch (kind) {
      case Surface::kFloor:
        base[0] = 0.35 + 0.3 * u1, base[1] = 0.4 + 0.25 * u1, base[2] = 0.45 + 0.2 * u2;
        l.texture = pick(u0, {{kPlain, 0.4}, {kTiles, 0.4}, {kPlanks, 0.2}});
        break;
      case Surface::kCeiling:
        base[0] = base[1] = base[2] = 0.85;
        l.texture = pick(u0, {{kPlain, 0.7}, {kTiles, 0.3}});
        break;
      case Surface::kStair:
        base[0] = base[1] = base[2] = 0.4 + 0.45 * u1;
        base[2] += 0.1 * (u2 - 0.5);
        l.texture = pick(u0, {{kPlain, 0.6}, {kSpeckle, 0.4}});
        break;
      case Surface::kBox:
        base[0] = 0.2 + 0.6 * u1, base[1] = 0.3 + 0.5 * u2, base[2] = 0.4 + 0.5 * (1 - u1);
        l.texture = pick(u0, {{kPlain, 0.4}, {kPlanks, 0.3}, {kBlinds, 0.1}, {kSpeckle, 0.2}});
        break;
      default:  // walls, door frames, recesses
        base[0] = 0.6 + 0.3 * u1, base[1] = 0.65 + 0.3 * u2, base[2] = 0.7 + 0.25 * u1;
        l.texture = pick(u0, {{kPlain, 0.4}, {kTiles, 0.2}, {kBlinds, 0.2}, {kPlanks, 0.2}});
        break;
    }
    l.period = static_cast<float>(l.texture == kBlinds  ? 0.03 + 0.07 * u2
                                  : l.texture == kTiles ? 0.15 + 0.3 * u2
                                                        : 0.1 + 0.15 * u2);
    l.phase = static_cast<float>(u1);
    const core::Vec3 n = renderer_.face_normal(f);
    const double shade = ambient + (1.0 - ambient) * std::max(0.0, n.dot(light));
    for (int c = 0; c < 3; ++c) l.albedo[c] = static_cast<float>(base[c] * shade * tint[c]);
  }

  const float* inv = renderer_.inverse_depth();
  const std::uint32_t* face = renderer_.faces();
  const double* r = world_from_cam.r;
  const core::Vec3 t = world_from_cam.t;
  for (std::uint32_t v = 0; v < k_.height; ++v) {
    for (std::uint32_t u = 0; u < k_.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * k_.width + u;
      std::uint8_t* px = bgr + 3 * i;
      const std::uint32_t f = face[i];
      if (inv[i] <= 0.0F || f >= renderer_.no_face()) {
        depth[i] = 0;
        for (int c = 0; c < 3; ++c) {
          px[c] =
              static_cast<std::uint8_t>(std::clamp(20.0 + sensor_noise * rng.normal(), 0.0, 255.0));
        }
        continue;
      }
      const double z = 1.0 / inv[i];
      // The point in the camera body frame, then the world.
      const double bx = z, by = -(u + 0.5 - k_.cx) / k_.fx * z, bz = -(v + 0.5 - k_.cy) / k_.fy * z;
      const core::Vec3 p{r[0] * bx + r[1] * by + r[2] * bz + t.x,
                         r[3] * bx + r[4] * by + r[5] * bz + t.y,
                         r[6] * bx + r[7] * by + r[8] * bz + t.z};
      const FaceLook& l = looks_[f];
      // Texture coordinates: along the face and up for a vertical face, x and y otherwise.
      double s = p.x, q = p.y;
      const std::uint32_t side = f % 6;
      if (f < renderer_.floor_face() && side < 4) {
        const hal::sim::Solid& so = world_->solid(f / 6);
        const double tx = side < 2 ? -so.s : so.c, ty = side < 2 ? so.c : so.s;
        s = (p.x - so.cx) * tx + (p.y - so.cy) * ty;
        q = p.z;
      }
      double m = 1.0;
      const double per = l.period;
      switch (l.texture) {
        case kTiles: {
          const double a = frac(s / per + l.phase), b = frac(q / per + l.phase);
          const double grout = 0.012 / per;
          m = (a < grout || b < grout)
                  ? 0.55
                  : 0.95 +
                        0.1 *
                            (hash(static_cast<std::uint64_t>(std::floor(s / per + l.phase)) * 131 +
                                      static_cast<std::uint64_t>(std::floor(q / per + l.phase)),
                                  f) %
                             100) /
                            100.0;
          break;
        }
        case kBlinds:
          m = frac(q / per + l.phase) < 0.25 ? 0.6 : 1.0;
          break;
        case kPlanks:
          m = frac(q / per + l.phase) < 0.06 ? 0.5 : 1.0;
          break;
        case kSpeckle:
          m = 1.0 + 0.05 * rng.normal();
          break;
        default:
          break;
      }
      // Ambient occlusion in the concave corners, where a face meets the surface it stands
      // on: the floor for walls and boxes, the tread below for a riser, the next riser for a
      // tread. It is what makes step edges read in real images as much as the shading does.
      if (f < renderer_.floor_face()) {
        const hal::sim::Solid& so = world_->solid(f / 6);
        double gap = 1e9;
        if (side < 4) {
          gap = so.kind == Surface::kStair ? std::fmod(p.z, stair_rise_[so.item]) : p.z - so.z0;
        } else if (side == 4 && so.kind == Surface::kStair && so.z1 < stair_top_[so.item] - 1e-6) {
          gap = so.hx - ((p.x - so.cx) * so.c + (p.y - so.cy) * so.s);
        }
        m *= 1.0 - 0.4 * std::exp(-std::max(gap, 0.0) / 0.04);
      }
      const double falloff = exposure / (1.0 + 0.05 * z);
      for (int c = 0; c < 3; ++c) {
        const double val = 255.0 * l.albedo[c] * m * falloff + sensor_noise * rng.normal();
        px[c] = static_cast<std::uint8_t>(std::clamp(val, 0.0, 255.0));
      }
      const double zn = z + depth_k * z * z * rng.normal();
      depth[i] = zn < 0.1 || zn > 10.0 ? 0 : static_cast<std::uint16_t>(std::lround(zn * 1000.0));
    }
  }
}

StairVisibility StairScene::visibility(double max_range) const {
  using hal::sim::Surface;
  StairVisibility out;
  const std::size_t solids = world_->solid_count();
  std::vector<std::uint32_t> count(solids, 0);
  const float* inv = renderer_.inverse_depth();
  const std::uint32_t* face = renderer_.faces();
  const std::size_t px = static_cast<std::size_t>(k_.width) * k_.height;
  for (std::size_t i = 0; i < px; ++i) {
    if (face[i] >= renderer_.floor_face() || inv[i] <= 0.0F) continue;
    const hal::sim::Solid& s = world_->solid(face[i] / 6);
    if (s.kind != Surface::kStair) continue;
    ++out.stair_pixels;
    if (1.0 / inv[i] <= max_range) ++count[face[i] / 6];
  }
  std::vector<std::uint32_t> steps;
  for (std::size_t s = 0; s < solids; ++s) {
    if (count[s] < kStepPixels) continue;
    const std::size_t item = world_->solid(s).item;
    if (steps.size() <= item) steps.resize(item + 1, 0);
    ++steps[item];
  }
  for (std::size_t f = 0; f < steps.size(); ++f) {
    if (steps[f] > out.steps) {
      out.steps = steps[f];
      out.flight = static_cast<int>(f);
    }
  }
  if (out.flight < 0) return out;
  int x0 = static_cast<int>(k_.width), y0 = static_cast<int>(k_.height), x1 = -1, y1 = -1;
  for (std::size_t i = 0; i < px; ++i) {
    if (face[i] >= renderer_.floor_face() || inv[i] <= 0.0F) continue;
    const hal::sim::Solid& s = world_->solid(face[i] / 6);
    if (s.kind != Surface::kStair || s.item != out.flight) continue;
    const int x = static_cast<int>(i % k_.width), y = static_cast<int>(i / k_.width);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  out.x0 = x0, out.y0 = y0, out.x1 = x1, out.y1 = y1;
  return out;
}

namespace {

struct LoadedWorld {
  WorldConfig config;
  core::Arena arena{"dataset"};
  hal::sim::SimWorld world;
  StairScene scene;
  hal::sim::CastScratch scratch;
};

// A camera position is usable when it stands clear of every solid and inside the building
// (walls in every horizontal direction).
bool usable(LoadedWorld& w, double x, double y, double height) {
  hal::sim::Footprint f;
  f.cx = x, f.cy = y, f.half_length = f.half_width = 0.2;
  if (w.world.collides(f, height + 0.1)) return false;
  for (int k = 0; k < 8; ++k) {
    const double a = k * kPi / 4;
    const hal::sim::Hit h =
        w.world.cast({x, y, height}, {std::cos(a), std::sin(a), 0.0}, 40.0, w.scratch);
    if (!h.valid() || h.range < 0.3) return false;
  }
  return true;
}

}  // namespace

bool write_stair_dataset(const DatasetOptions& opt, const hal::CameraIntrinsics& k,
                         std::string* error, std::FILE* progress) {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (opt.worlds.empty()) return fail("--world: at least one world file is required");
  if (opt.frames < 4) return fail("--frames: expected at least 4");
  std::vector<std::unique_ptr<LoadedWorld>> worlds;
  std::vector<std::size_t> with_stairs;
  for (const std::string& path : opt.worlds) {
    auto w = std::make_unique<LoadedWorld>();
    try {
      w->config = load_world(path);
    } catch (const ConfigError& e) {
      return fail(e.what());
    }
    hal::sim::SpecError se;
    if (!w->world.init(w->arena, w->config.spec, &se) || !w->scene.init(w->arena, w->world, k) ||
        !w->scratch.init(w->arena, w->world.solid_count(), 1)) {
      return fail(path + ": cannot build the world (" + se.key + " " + se.what + ")");
    }
    if (!w->config.spec.stairs.empty()) with_stairs.push_back(worlds.size());
    worlds.push_back(std::move(w));
  }
  if (with_stairs.empty()) return fail("--world: no world has a flight of stairs to render");
  std::error_code ec;
  std::filesystem::create_directories(opt.out, ec);
  if (ec) return fail(opt.out + ": cannot create the directory (" + ec.message() + ")");

  core::Rng rng(opt.seed);
  cv::Mat colour(static_cast<int>(k.height), static_cast<int>(k.width), CV_8UC3);
  cv::Mat depth(static_cast<int>(k.height), static_cast<int>(k.width), CV_16U);
  std::ofstream labels(opt.out + "/labels.csv");
  labels << "frame,stair,view,pitch,roll,x0,y0,x1,y1,height\n";
  std::uint32_t attempts = 0;
  for (std::uint32_t frame = 0; frame < opt.frames; ++frame) {
    // Quotas in a fixed rotation: human stair, human none, robot stair, robot none.
    const StairView view = (frame % 4) < 2 ? StairView::kHuman : StairView::kRobot;
    const bool want_stair = frame % 2 == 0;
    for (;;) {
      if (++attempts > opt.frames * 400U) return fail("could not find enough usable viewpoints");
      const double height =
          view == StairView::kHuman ? 1.4 + 0.05 * rng.normal() : 0.3 + 0.02 * rng.normal();
      const double pitch =
          (view == StairView::kHuman ? 8.0 + 27.0 * rng.uniform() : -8.0 + 20.0 * rng.uniform()) *
          kDeg;
      const double roll = (rng.uniform() - 0.5) * 6.0 * kDeg;
      LoadedWorld* w = nullptr;
      double x = 0, y = 0, yaw = 0, axis = 0;
      bool has_axis = false;
      if (want_stair) {
        w = worlds[with_stairs[rng.next() % with_stairs.size()]].get();
        const auto& flights = w->config.spec.stairs;
        const hal::sim::StairSpec& s = flights[rng.next() % flights.size()];
        const double d =
            (view == StairView::kHuman ? 1.0 + 4.5 * rng.uniform() : 0.6 + 4.0 * rng.uniform());
        const double lat = (rng.uniform() - 0.5) * 0.8 * s.width;
        const double ca = std::cos(s.yaw), sa = std::sin(s.yaw);
        x = s.base[0] - ca * d - sa * lat;
        y = s.base[1] - sa * d + ca * lat;
        yaw = s.yaw + (rng.uniform() - 0.5) * 60.0 * kDeg;
        axis = s.yaw;
        has_axis = true;
      } else {
        w = worlds[rng.next() % worlds.size()].get();
        x = w->world.min_x() + rng.uniform() * (w->world.max_x() - w->world.min_x());
        y = w->world.min_y() + rng.uniform() * (w->world.max_y() - w->world.min_y());
        yaw = 2 * kPi * rng.uniform();
        // Half the negatives face the nearest clutter box, door or recess (the hard ones).
        const auto& spec = w->config.spec;
        const std::size_t targets = spec.boxes.size() + spec.doors.size() + spec.recesses.size();
        if (targets > 0 && rng.uniform() < 0.5) {
          std::size_t t = rng.next() % targets;
          double tx = 0, ty = 0;
          if (t < spec.boxes.size()) {
            tx = spec.boxes[t].center[0], ty = spec.boxes[t].center[1];
          } else if ((t -= spec.boxes.size()) < spec.doors.size()) {
            tx = spec.doors[t].center[0], ty = spec.doors[t].center[1];
          } else {
            t -= spec.doors.size();
            tx = spec.recesses[t].center[0], ty = spec.recesses[t].center[1];
          }
          const double d = 0.8 + 3.5 * rng.uniform(), a = 2 * kPi * rng.uniform();
          x = tx + d * std::cos(a), y = ty + d * std::sin(a);
          yaw = std::atan2(ty - y, tx - x) + (rng.uniform() - 0.5) * 20.0 * kDeg;
        }
      }
      if (!usable(*w, x, y, height)) continue;
      const core::Pose3 cam = core::Pose3::from_xyz_rpy(x, y, height, roll, pitch, yaw);
      w->scene.render(cam, rng, colour.data, reinterpret_cast<std::uint16_t*>(depth.data));
      const StairVisibility vis = w->scene.visibility(8.0);
      StairFrameLabel label;
      label.frame = frame;
      label.view = view;
      label.pitch_deg = pitch / kDeg;
      label.roll_deg = roll / kDeg;
      label.height_m = height;
      if (want_stair) {
        // A stair frame shows three or more steps of one flight (400 px each, the flight at
        // least 100 px wide) from within 45° of its axis; anything less is ambiguous and not
        // emitted either way.
        if (vis.steps < 3 || vis.x1 - vis.x0 < StairScene::kMinStairWidthPx || !has_axis ||
            std::fabs(core::wrap_angle(yaw - axis)) > 45.0 * kDeg) {
          continue;
        }
        label.stair = true;
        label.x0 = vis.x0, label.y0 = vis.y0, label.x1 = vis.x1, label.y1 = vis.y1;
      } else if (vis.stair_pixels > 30) {
        continue;  // no stairs at all in a negative frame
      }
      char name[64];
      std::snprintf(name, sizeof name, "/%04u_color.png", frame);
      if (!cv::imwrite(opt.out + name, colour)) return fail(opt.out + name + ": cannot write");
      std::snprintf(name, sizeof name, "/%04u_depth.png", frame);
      if (!cv::imwrite(opt.out + name, depth)) return fail(opt.out + name + ": cannot write");
      char line[160];
      std::snprintf(line, sizeof line, "%u,%d,%s,%.2f,%.2f,%d,%d,%d,%d,%.3f\n", frame,
                    label.stair ? 1 : 0, to_string(view), label.pitch_deg, label.roll_deg, label.x0,
                    label.y0, label.x1, label.y1, label.height_m);
      labels << line;
      break;
    }
    if (progress != nullptr && (frame + 1) % 100 == 0) {
      std::fprintf(progress, "dataset: %u / %u frames\n", frame + 1, opt.frames);
    }
  }
  std::ofstream cam(opt.out + "/camera.yaml");
  cam << "# Intrinsics of every frame in this directory (pixels; depth in millimetres).\n"
      << "width: " << k.width << "\nheight: " << k.height << "\nfx: " << k.fx << "\nfy: " << k.fy
      << "\ncx: " << k.cx << "\ncy: " << k.cy << "\ndepth_scale: " << k.depth_scale << "\n";
  if (!labels || !cam) return fail(opt.out + ": cannot write labels.csv or camera.yaml");
  return true;
}

bool read_stair_dataset(const std::string& dir, StairDataset& out, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  out = StairDataset{};
  out.dir = dir;
  const std::string cam_path = dir + "/camera.yaml";
  hal::CameraIntrinsics& k = out.intrinsics;
  try {
    const YAML::Node n = YAML::LoadFile(cam_path);
    k.width = n["width"].as<std::uint32_t>();
    k.height = n["height"].as<std::uint32_t>();
    k.fx = n["fx"].as<float>();
    k.fy = n["fy"].as<float>();
    k.cx = n["cx"].as<float>();
    k.cy = n["cy"].as<float>();
    k.depth_scale = n["depth_scale"] ? n["depth_scale"].as<float>() : 0.001F;
  } catch (const std::exception& e) {
    return fail(cam_path + ": expected width, height, fx, fy, cx, cy (" + e.what() + ")");
  }
  if (k.width < 8 || k.height < 8 || k.width > 8192 || k.height > 8192 || !(k.fx > 0) ||
      !(k.fy > 0) || !(k.depth_scale > 0)) {
    return fail(cam_path + ": expected width, height (8-8192), fx, fy > 0, cx, cy");
  }
  const std::string path = dir + "/labels.csv";
  std::ifstream in(path);
  if (!in) return fail(path + ": cannot open");
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;  // header
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    StairFrameLabel l;
    char* end = nullptr;
    const auto bad = [&](const char* what) {
      return fail(path + ":" + std::to_string(n) + ": " + what);
    };
    if (f.size() < 3) return bad("expected frame,stair,view[,pitch,roll,x0,y0,x1,y1,height]");
    const unsigned long frame = std::strtoul(f[0].c_str(), &end, 10);
    if (end == f[0].c_str() || *end != '\0' || frame > 99999999UL)
      return bad("frame: expected a frame number");
    l.frame = static_cast<std::uint32_t>(frame);
    if (f[1] != "0" && f[1] != "1") return bad("stair: expected 0 or 1");
    l.stair = f[1] == "1";
    if (f[2] == "human") {
      l.view = StairView::kHuman;
    } else if (f[2] == "robot") {
      l.view = StairView::kRobot;
    } else {
      return bad("view: expected human or robot");
    }
    if (f.size() >= 5) {
      l.pitch_deg = std::strtod(f[3].c_str(), &end);
      if (end == f[3].c_str() || std::fabs(l.pitch_deg) > 90)
        return bad("pitch: expected degrees in [-90, 90]");
      l.roll_deg = std::strtod(f[4].c_str(), &end);
      if (end == f[4].c_str() || std::fabs(l.roll_deg) > 90)
        return bad("roll: expected degrees in [-90, 90]");
    }
    if (f.size() >= 9) {
      l.x0 = std::atoi(f[5].c_str()), l.y0 = std::atoi(f[6].c_str());
      l.x1 = std::atoi(f[7].c_str()), l.y1 = std::atoi(f[8].c_str());
    }
    // Without a height column the view's nominal eye height.
    l.height_m = l.view == StairView::kHuman ? 1.4 : 0.3;
    if (f.size() >= 10) {
      l.height_m = std::strtod(f[9].c_str(), &end);
      if (end == f[9].c_str() || l.height_m < 0 || l.height_m > 10) {
        return bad("height: expected metres in [0, 10]");
      }
    }
    out.labels.push_back(l);
  }
  if (out.labels.empty()) return fail(path + ": no frames");
  return true;
}

bool load_stair_frame(const StairDataset& d, std::uint32_t frame, std::vector<std::uint8_t>& bgr,
                      std::vector<std::uint16_t>& depth, std::string* error) {
  char name[64];
  std::snprintf(name, sizeof name, "/%04u_color.png", frame);
  const std::string cp = d.dir + name;
  std::snprintf(name, sizeof name, "/%04u_depth.png", frame);
  const std::string dp = d.dir + name;
  const cv::Mat c = cv::imread(cp, cv::IMREAD_COLOR);
  const cv::Mat z = cv::imread(dp, cv::IMREAD_ANYDEPTH);
  const auto w = static_cast<int>(d.intrinsics.width), h = static_cast<int>(d.intrinsics.height);
  if (c.empty() || c.cols != w || c.rows != h || c.type() != CV_8UC3) {
    if (error != nullptr)
      *error = cp + ": expected a " + std::to_string(w) + " x " + std::to_string(h) + " colour PNG";
    return false;
  }
  if (z.empty() || z.cols != w || z.rows != h || z.type() != CV_16U) {
    if (error != nullptr)
      *error = dp + ": expected a " + std::to_string(w) + " x " + std::to_string(h) +
               " 16-bit depth PNG";
    return false;
  }
  const std::size_t px = static_cast<std::size_t>(w) * h;
  bgr.resize(px * 3);
  depth.resize(px);
  for (int y = 0; y < h; ++y) {
    std::memcpy(bgr.data() + static_cast<std::size_t>(y) * w * 3, c.ptr(y),
                static_cast<std::size_t>(w) * 3);
    std::memcpy(depth.data() + static_cast<std::size_t>(y) * w, z.ptr(y),
                static_cast<std::size_t>(w) * 2);
  }
  return true;
}

}  // namespace strider::app
