#pragma once
// The cells of a 2D grid line from (x0, y0) to (x1, y1), both included, in order (Bresenham):
// fn(x, y, is_end) for each. Shared by the occupancy mapper's rays and the costmap's clearing.
namespace strider::core {

template <class Fn>
void trace_grid_line(int x0, int y0, int x1, int y1, Fn&& fn) {
  const int dx = x1 > x0 ? x1 - x0 : x0 - x1;
  const int dy = -(y1 > y0 ? y1 - y0 : y0 - y1);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy, x = x0, y = y0;
  for (;;) {
    const bool end = x == x1 && y == y1;
    fn(x, y, end);
    if (end) return;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

}  // namespace strider::core
