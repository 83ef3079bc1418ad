#pragma once
// 8-bit images to and from files for the robot's own outputs (occupancy maps, map.png): PGM
// by hand, PNG through libpng. The robot program links these instead of OpenCV's imgcodecs,
// whose dependency closure (GDAL, codecs, ICU: some 180 MB) a robot computer has no use for.
// Start-up / export only: these allocate.
#include <cstdint>
#include <string>
#include <vector>

namespace strider::app {

struct Image8 {
  int width = 0, height = 0, channels = 1;  // 1 grey, 3 BGR (OpenCV's order)
  std::vector<std::uint8_t> pixels;         // row-major, top row first
};

// By extension: .pgm (grey only) or .png. False with the reason in `why`.
[[nodiscard]] bool write_image(const std::string& path, const std::uint8_t* pixels, int width,
                               int height, int channels, std::size_t stride, std::string& why);
// A grey image from .pgm (P5, 8 bit) or .png (any colour type, converted to grey).
[[nodiscard]] bool read_grey_image(const std::string& path, Image8& out, std::string& why);

}  // namespace strider::app
