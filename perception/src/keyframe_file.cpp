#include "strider/perception/keyframe_file.hpp"

#include <cmath>
#include <sstream>

namespace strider::perception {

bool pose_from_quaternion(double x, double y, double z, double qw, double qx, double qy, double qz,
                          core::Pose3& out) {
  const double n = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (!(n > 1e-9) || !std::isfinite(n)) return false;
  qw /= n;
  qx /= n;
  qy /= n;
  qz /= n;
  out.r[0] = 1 - 2 * (qy * qy + qz * qz);
  out.r[1] = 2 * (qx * qy - qw * qz);
  out.r[2] = 2 * (qx * qz + qw * qy);
  out.r[3] = 2 * (qx * qy + qw * qz);
  out.r[4] = 1 - 2 * (qx * qx + qz * qz);
  out.r[5] = 2 * (qy * qz - qw * qx);
  out.r[6] = 2 * (qx * qz - qw * qy);
  out.r[7] = 2 * (qy * qz + qw * qx);
  out.r[8] = 1 - 2 * (qx * qx + qy * qy);
  out.t = {x, y, z};
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

bool parse_keyframes(const std::string& text, const std::string& file, KeyframeFile& out,
                     std::string& error) {
  out = KeyframeFile{};
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  bool in_batch = false;
  auto fail = [&](const std::string& what) {
    error = file + ":" + std::to_string(number) + ": " + what;
    return false;
  };
  auto read_numbers = [](std::istringstream& s, double* v, int n) {
    for (int i = 0; i < n; ++i) {
      if (!(s >> v[i]) || !std::isfinite(v[i])) return i;
    }
    return n;
  };
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream s(line);
    std::string kind;
    if (!(s >> kind)) continue;
    double v[8] = {};
    std::string rest;
    if (kind == "keyframe" || kind == "correction") {
      long long id = -1;
      if (!(s >> id) || id < 0 || id > 0xFFFFFFFFLL) {
        return fail("expected a keyframe id (an integer 0..4294967295)");
      }
      if (read_numbers(s, v, 7) != 7) {
        return fail("expected " + kind + " ID X Y Z QW QX QY QZ (7 finite numbers after the id)");
      }
      if (s >> rest) return fail("unexpected '" + rest + "' after the pose");
      core::Pose3 pose;
      if (!pose_from_quaternion(v[0], v[1], v[2], v[3], v[4], v[5], v[6], pose)) {
        return fail("expected a non-zero quaternion");
      }
      const auto uid = static_cast<std::uint32_t>(id);
      if (kind == "keyframe") {
        for (const KeyframeRecord& k : out.keyframes) {
          if (k.id == uid) return fail("keyframe " + std::to_string(id) + " is defined twice");
        }
        out.keyframes.push_back({uid, pose, {}});
        out.steps.push_back({false, out.keyframes.size() - 1, {}});
        in_batch = false;
      } else {
        bool known = false;
        for (const KeyframeRecord& k : out.keyframes) known = known || k.id == uid;
        if (!known)
          return fail("correction of keyframe " + std::to_string(id) + ", not defined before");
        if (!in_batch) out.steps.push_back({true, 0, {}});
        out.steps.back().corrections.push_back({uid, pose});
        in_batch = true;
      }
    } else if (kind == "point") {
      if (out.keyframes.empty() || in_batch) {
        return fail("a point belongs after its keyframe line");
      }
      const int n = read_numbers(s, v, 6);
      if (n != 3 && n != 6) return fail("expected point X Y Z [NX NY NZ] (3 or 6 finite numbers)");
      if (s >> rest) return fail("unexpected '" + rest + "' after the point");
      KeyframePoint p{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
      if (n == 6) {
        const double len = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
        if (!(len > 1e-9)) return fail("expected a non-zero normal");
        p.nx = static_cast<float>(v[3] / len);
        p.ny = static_cast<float>(v[4] / len);
        p.nz = static_cast<float>(v[5] / len);
      }
      out.keyframes.back().points.push_back(p);
      ++out.points;
    } else {
      return fail("unknown record '" + kind + "' (expected keyframe, point or correction)");
    }
  }
  if (out.keyframes.empty()) {
    error = file + ": no keyframe records";
    return false;
  }
  return true;
}

}  // namespace strider::perception
