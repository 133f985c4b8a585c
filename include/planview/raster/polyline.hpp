// Map layers and the ego history: a polyline of given thickness into one H x W channel.
//
// The polyline is the union of its segments' rectangles, each drawn by the box
// rasterizer (box_spans.hpp: the centre rule with the top-left tie rule). Segment
// (p_i, p_i+1) becomes the box centred on its midpoint, heading along it, of width
// `thickness` and length |p_i+1 - p_i| + thickness: square caps, each end extended
// by thickness / 2. At a joint the two extended rectangles overlap and cover the
// square-capped corner, so there is no gap between segments at any angle (the
// outer corner of a turn is bevelled-square, never a spike; in shapely terms the
// union of buffer(segment, thickness / 2, cap_style="square") per segment).
//
// Zero-length segments (repeated vertices) are skipped; a polyline with no segment
// of nonzero length (one vertex, or all vertices equal) draws one axis-aligned
// square of side `thickness` around its first vertex. Horizontal and vertical
// segments are drawn as yaw-0 boxes, so their edges are exactly axis-aligned and a
// centre exactly on one follows the top-left rule exactly. Pixels are composited by
// max, out = max(out, value); with per-vertex values segment i gets
// max(values[i], values[i + 1]), which for values increasing along the line (the
// ego history, oldest first) is the value of its newer endpoint. No heap allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/polygon.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

/// Throws std::invalid_argument naming the argument unless the grid is valid,
/// thickness is finite and > 0, and every vertex (m rows of X, Y) is finite, maps
/// to a finite pixel coordinate and every segment's length plus thickness is finite
/// in T. The whole precondition of draw_polyline (values are not checked: any value
/// of Out is drawn as given); it reads the inputs only.
template <typename T>
void check_polyline_args(const T* xy_m2, std::size_t m, T thickness, const PlanGrid<T>& grid,
                         const std::string& name = "polyline") {
  check_polygon_args(xy_m2, m, grid, name);
  if (!(thickness > T(0)) || !std::isfinite(thickness))
    throw std::invalid_argument("thickness: must be finite and > 0");
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const T dx = xy_m2[2 * i + 2] - xy_m2[2 * i], dy = xy_m2[2 * i + 3] - xy_m2[2 * i + 1];
    if (!std::isfinite(std::hypot(dx, dy) + thickness))
      throw std::invalid_argument(name + ": segment " + std::to_string(i) + " is too long for the scalar type");
  }
}

namespace detail {

/// Draws one set-up box into channel with max compositing.
template <typename T, typename Out>
void max_box(const BoxSpans<T>& s, Out* channel, std::int64_t width, Out value) {
  for (std::int64_t r = s.row_begin; r < s.row_end; ++r) {
    std::int64_t begin, end;
    s.row_span(r, begin, end);
    max_span(channel + r * width, begin, end, value);
  }
}

/// draw_polyline after its checks; values may be null (then every segment gets value).
template <typename T, typename Out>
void draw_polyline_unchecked(const T* xy_m2, std::size_t m, T thickness, const GridSetup<T>& g, const Out* values,
                             Out value, Out* channel, std::int64_t width) {
  if (m == 0) return;
  bool any = false;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const T x0 = xy_m2[2 * i], y0 = xy_m2[2 * i + 1], x1 = xy_m2[2 * i + 2], y1 = xy_m2[2 * i + 3];
    const T dx = x1 - x0, dy = y1 - y0;
    if (dx == T(0) && dy == T(0)) continue;
    any = true;
    // The box's length axis is R(yaw) (0, 1) = (-sin yaw, cos yaw): along (dx, dy). Axis-aligned
    // segments take yaw 0 exactly (length and width swapped for a horizontal one), so that their
    // edges are exactly axis-aligned and ties follow the top-left rule exactly.
    const T cx = x0 + dx / T(2), cy = y0 + dy / T(2);
    const Box<T> box = dx == T(0)   ? Box<T>{cx, cy, T(0), std::abs(dy) + thickness, thickness}
                       : dy == T(0) ? Box<T>{cx, cy, T(0), thickness, std::abs(dx) + thickness}
                                    : Box<T>{cx, cy, std::atan2(-dx, dy), std::hypot(dx, dy) + thickness, thickness};
    const BoxSpans<T> s = setup_box_spans(box, g);
    if (s.empty()) continue;
    Out v = value;
    if (values) v = values[i] < values[i + 1] ? values[i + 1] : values[i];
    max_box(s, channel, width, v);
  }
  if (!any) {  // a single point: one axis-aligned square
    const BoxSpans<T> s = setup_box_spans(Box<T>{xy_m2[0], xy_m2[1], T(0), thickness, thickness}, g);
    Out v = value;
    if (values) {
      v = values[0];
      for (std::size_t i = 1; i < m; ++i)
        if (v < values[i]) v = values[i];
    }
    if (!s.empty()) max_box(s, channel, width, v);
  }
}

}  // namespace detail

/// Draws the polyline xy_m2 (m rows of plan X, Y in metres) of the given thickness
/// (metres) into channel, an H x W row-major buffer: every pixel whose centre lies
/// in one of the segments' square-capped rectangles (see the file comment; top-left
/// rule on edges) becomes max(pixel, value). Clipped to the grid; Out may be
/// uint8_t, bool, float or double.
///
/// Preconditions are those of check_polyline_args, checked first: on
/// std::invalid_argument nothing has been written. No heap allocation, except one
/// temporary buffer of turned vertices when grid.ego_heading != 0 (views.hpp).
template <typename T, typename Out>
void draw_polyline(const T* xy_m2, std::size_t m, T thickness, const PlanGrid<T>& grid, Out value, Out* channel) {
  check_polyline_args(xy_m2, m, thickness, grid);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    draw_polyline(turned.data(), m, thickness, turned.grid, value, channel);
    return;
  }
  detail::draw_polyline_unchecked(xy_m2, m, thickness, detail::GridSetup<T>(grid), static_cast<const Out*>(nullptr),
                                  value, channel, grid.width);
}

/// draw_polyline with one value per vertex (values[0, m)): segment i is drawn with
/// max(values[i], values[i + 1]), and where segments overlap the larger value wins;
/// a polyline without a segment of nonzero length draws its square with the largest value.
template <typename T, typename Out>
void draw_polyline(const T* xy_m2, const Out* values, std::size_t m, T thickness, const PlanGrid<T>& grid,
                   Out* channel) {
  check_polyline_args(xy_m2, m, thickness, grid);
  if (m > 0 && values == nullptr) throw std::invalid_argument("values: null pointer with m > 0");
  if (grid.ego_heading != T(0)) {  // one temporary buffer of turned vertices
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    draw_polyline(turned.data(), values, m, thickness, turned.grid, channel);
    return;
  }
  detail::draw_polyline_unchecked(xy_m2, m, thickness, detail::GridSetup<T>(grid), values, Out(0), channel, grid.width);
}

/// The coverage-mode draw_polyline: each segment's square-capped rectangle (as in
/// draw_polyline) is integrated exactly (fill_polygon_coverage), and every pixel becomes
/// max(pixel, value_i * a_i) over the segments i, a_i the fraction of the pixel inside
/// rectangle i. Where two segments overlap (at joints) this is the larger of their
/// coverages, not the coverage of their union, so a pixel on a joint's edge may read a
/// little low. values: one per vertex (segment i gets max(values[i], values[i + 1])) or
/// null for the constant value. Out: uint8_t (round(255 * value * a)), float or double.
/// Same preconditions as draw_polyline, checked first; allocates only when scratch grows
/// (and once for the turned vertices when grid.ego_heading != 0, as draw_polyline).
template <typename T, typename Out>
void draw_polyline_coverage(const T* xy_m2, const double* values, std::size_t m, T thickness, const PlanGrid<T>& grid,
                            double value, Out* channel, PolygonScratch& scratch) {
  static_assert(!std::is_same<Out, bool>::value, "coverage needs a uint8, float or double output");
  check_polyline_args(xy_m2, m, thickness, grid);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    draw_polyline_coverage(turned.data(), values, m, thickness, turned.grid, value, channel, scratch);
    return;
  }
  if (m == 0) return;
  const double x0 = double(grid.x0), y1 = double(grid.y1);
  const double sx = (double(grid.x1) - x0) / double(grid.width);
  const double sy = (y1 - double(grid.y0)) / double(grid.height);
  const double h = double(thickness) / 2;
  scratch.reserve(32);
  auto draw = [&](const double(&corners)[8], double v) {
    auto& a = scratch.clip_a;
    a.clear();
    for (int k = 0; k < 4; ++k) {
      a.push_back((corners[2 * k] - x0) / sx);
      a.push_back((y1 - corners[2 * k + 1]) / sy);
    }
    detail::coverage_fill_pixel_units(grid.height, grid.width, v, channel, scratch);
  };
  bool any = false;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double ax = double(xy_m2[2 * i]), ay = double(xy_m2[2 * i + 1]);
    const double bx = double(xy_m2[2 * i + 2]), by = double(xy_m2[2 * i + 3]);
    const double len = std::hypot(bx - ax, by - ay);
    if (len == 0) continue;
    any = true;
    const double dx = (bx - ax) / len * h, dy = (by - ay) / len * h;  // along, length h
    // corners: a - d - n, b + d - n, b + d + n, a - d + n with n = (-dy, dx)
    const double corners[8] = {ax - dx + dy, ay - dy - dx, bx + dx + dy, by + dy - dx,
                               bx + dx - dy, by + dy + dx, ax - dx - dy, ay - dy + dx};
    draw(corners, values ? std::max(values[i], values[i + 1]) * value : value);
  }
  if (!any) {
    const double ax = double(xy_m2[0]), ay = double(xy_m2[1]);
    double v = value;
    if (values) {
      double best = values[0];
      for (std::size_t i = 1; i < m; ++i) best = std::max(best, values[i]);
      v = best * value;
    }
    const double corners[8] = {ax - h, ay - h, ax + h, ay - h, ax + h, ay + h, ax - h, ay + h};
    draw(corners, v);
  }
}

/// The fading values of an ego history of n poses, oldest first: value i is
/// (i + 1) / n, so 1 at the newest pose and 1 / n at the oldest, decreasing linearly
/// with age. Writes values[0, n).
template <typename V>
void history_fade_values(std::size_t n, V* values) {
  for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<V>(double(i + 1) / double(n));
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
