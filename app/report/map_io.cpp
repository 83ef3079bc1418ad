#include "map_io.hpp"

#include "runtime_parts.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include "image_file.hpp"

namespace strider::app {

namespace {
constexpr std::uint8_t kPixOccupied = 0, kPixFree = 254, kPixUnknown = 205;
}

bool write_map_server_cells(const std::uint8_t* cells, int nx, int ny, double resolution,
                            double origin_x, double origin_y, const std::string& dir,
                            const std::string& base, ErrorText& error, double occupied_thresh,
                            double free_thresh) {
  cv::Mat img(ny, nx, CV_8UC1);
  for (int j = 0; j < ny; ++j) {
    auto* row = img.ptr<std::uint8_t>(ny - 1 - j);  // the image's top row is the map's far y
    for (int i = 0; i < nx; ++i) {
      const std::uint8_t t = cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                                   static_cast<std::size_t>(i)];
      row[i] = t == perception::kMapOccupied ? kPixOccupied
               : t == perception::kMapFree   ? kPixFree
                                             : kPixUnknown;
    }
  }
  const std::string pgm = dir + "/" + base + ".pgm";
  const std::string png = dir + "/" + base + ".png";
  const std::string yaml = dir + "/" + base + ".yaml";
  for (const std::string& file : {pgm, png}) {
    std::string why;
    if (!write_image(file, img.data, img.cols, img.rows, 1, img.step, why)) {
      error.set("cannot write %s: %s", file.c_str(), why.c_str());
      return false;
    }
  }
  std::FILE* f = std::fopen(yaml.c_str(), "w");
  if (f == nullptr) {
    error.set("cannot write %s", yaml.c_str());
    return false;
  }
  std::fprintf(f,
               "image: %s.pgm\nmode: trinary\nresolution: %.6g\norigin: [%.6g, %.6g, 0.0]\n"
               "negate: 0\noccupied_thresh: %.6g\nfree_thresh: %.6g\n",
               base.c_str(), resolution, origin_x, origin_y, occupied_thresh, free_thresh);
  const bool ok = std::fclose(f) == 0;
  if (!ok) error.set("cannot write %s", yaml.c_str());
  return ok;
}

bool write_map_server(const perception::OccupancyMapper& map, const std::string& dir,
                      const std::string& base, ErrorText& error) {
  const int nx = map.nx(), ny = map.ny();
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i)
      cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
            static_cast<std::size_t>(i)] = map.at(i, j);
  }
  const perception::OccupancyParams& p = map.params();
  return write_map_server_cells(cells.data(), nx, ny, p.resolution, p.origin_x, p.origin_y, dir,
                                base, error, p.occupied_thresh, p.free_thresh);
}

bool load_map_server(const std::string& yaml_path, LoadedMap& out, ErrorText& error) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    error.set("%s: %s", yaml_path.c_str(), e.what());
    return false;
  }
  auto number = [&](const char* key, double& v, double lo, double hi) {
    const YAML::Node n = y[key];
    if (!n || !n.IsScalar() || !YAML::convert<double>::decode(n, v) || v < lo || v > hi) {
      error.set("%s: %s: expected a number in [%g, %g]", yaml_path.c_str(), key, lo, hi);
      return false;
    }
    return true;
  };
  double negate = 0.0;
  if (!y.IsMap() || !y["image"] || !y["image"].IsScalar()) {
    error.set("%s: image: expected the image file name", yaml_path.c_str());
    return false;
  }
  const YAML::Node origin = y["origin"];
  if (!origin || !origin.IsSequence() || origin.size() != 3) {
    error.set("%s: origin: expected [x, y, yaw]", yaml_path.c_str());
    return false;
  }
  double yaw = 0.0;
  if (!YAML::convert<double>::decode(origin[0], out.origin_x) ||
      !YAML::convert<double>::decode(origin[1], out.origin_y) ||
      !YAML::convert<double>::decode(origin[2], yaw) || yaw != 0.0) {
    error.set("%s: origin: expected [x, y, 0] in metres (rotated maps are not supported)",
              yaml_path.c_str());
    return false;
  }
  if (!number("resolution", out.resolution, 1e-4, 100.0) ||
      !number("occupied_thresh", out.occupied_thresh, 0.0, 1.0) ||
      !number("free_thresh", out.free_thresh, 0.0, 1.0)) {
    return false;
  }
  if (y["negate"] && !number("negate", negate, 0.0, 1.0)) return false;
  if (y["mode"] && y["mode"].as<std::string>("") != "trinary") {
    error.set("%s: mode: expected trinary", yaml_path.c_str());
    return false;
  }
  std::filesystem::path image = y["image"].Scalar();
  if (image.is_relative()) image = std::filesystem::path(yaml_path).parent_path() / image;
  Image8 img;
  std::string why;
  if (!read_grey_image(image.string(), img, why)) {
    error.set("%s: image: cannot read %s: %s", yaml_path.c_str(), image.string().c_str(),
              why.c_str());
    return false;
  }
  out.nx = img.width;
  out.ny = img.height;
  out.cells.assign(static_cast<std::size_t>(out.nx) * static_cast<std::size_t>(out.ny),
                   perception::kMapUnknown);
  for (int r = 0; r < img.height; ++r) {
    const std::uint8_t* row =
        img.pixels.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(img.width);
    const int j = out.ny - 1 - r;
    for (int i = 0; i < out.nx; ++i) {
      const double v = row[i] / 255.0;
      const double occ = negate != 0.0 ? v : 1.0 - v;
      std::uint8_t t = perception::kMapUnknown;
      if (occ > out.occupied_thresh) {
        t = perception::kMapOccupied;
      } else if (occ < out.free_thresh) {
        t = perception::kMapFree;
      }
      out.cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(out.nx) +
                static_cast<std::size_t>(i)] = t;
    }
  }
  return true;
}

bool Runtime::write_occupancy(const std::string& dir, ErrorText& error) const {
  if (!parts_->goals_mode) return true;
  return write_map_server(parts_->mapper, dir, "occupancy", error);
}

}  // namespace strider::app
