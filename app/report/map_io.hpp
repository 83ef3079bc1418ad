#pragma once
// Occupancy maps in the ROS map_server format: an 8-bit image (PGM, or PNG) and a YAML file
// with image, resolution, origin, negate, occupied_thresh and free_thresh. Written as trinary
// (occupied 0, free 254, unknown 205, as map_saver writes them); read in trinary mode with
// either polarity. Start-up / export only: these allocate.
#include <cstdint>
#include <string>
#include <vector>

#include "strider/app/runtime.hpp"
#include "strider/perception/occupancy_map.hpp"

namespace strider::app {

struct LoadedMap {
  double resolution = 0.05;
  double origin_x = 0.0, origin_y = 0.0;  // the lower-left pixel's corner, world frame
  int nx = 0, ny = 0;
  double occupied_thresh = 0.65, free_thresh = 0.196;
  std::vector<std::uint8_t> cells;  // row-major from the bottom row: kMapFree / Occupied / Unknown
  [[nodiscard]] std::uint8_t at(int i, int j) const {
    return cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                 static_cast<std::size_t>(i)];
  }
};

// Writes DIR/BASE.pgm, DIR/BASE.yaml and DIR/BASE.png.
[[nodiscard]] bool write_map_server(const perception::OccupancyMapper& map, const std::string& dir,
                                    const std::string& base, ErrorText& error);
// The same from trinary cells (kMapFree / kMapOccupied / kMapUnknown, bottom row first).
[[nodiscard]] bool write_map_server_cells(const std::uint8_t* cells, int nx, int ny,
                                          double resolution, double origin_x, double origin_y,
                                          const std::string& dir, const std::string& base,
                                          ErrorText& error, double occupied_thresh = 0.65,
                                          double free_thresh = 0.196);
// Reads a map_server YAML and its image; errors name the file and the key.
[[nodiscard]] bool load_map_server(const std::string& yaml_path, LoadedMap& out, ErrorText& error);

}  // namespace strider::app
