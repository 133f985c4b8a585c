// Whole map layers in one call: many polygons or polylines given as one flat vertex
// array and offsets (the ragged layout of a vector map), each into its own channel,
// optionally in a world frame with the ego's pose.
//
// Shape i is the vertices xy_m2[offsets[i], offsets[i + 1]) (rows of plan X, Y in
// metres), drawn exactly as fill_polygon, fill_polygon_coverage, draw_polyline or
// draw_polyline_coverage draw one shape, into channel channels[i] of a C x H x W output
// that is drawn into, never zeroed. With a pose the vertices are in the world frame:
// one rigid motion (RigidTransform::world_to_grid: world_points_to_ego by the pose, then
// the grid's ego_heading turn) writes them into the scratch, which the shapes are drawn
// from; without one, only a nonzero ego_heading moves them. Every argument is checked,
// the moved vertices included, before anything is written. A LayerScratch reused across
// calls allocates only when it grows; nothing is allocated per shape.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/detail/ids.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/coverage_combine.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"
#include "planview/views.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

/// Scratch space of the layer functions: the shapes' edges and coverage buffers, and
/// the vertices moved into the grid's frame. Reuse one across calls.
template <typename T>
struct LayerScratch {
  PolygonScratch shapes;
  std::vector<T> points;
};

namespace detail {

/// "name[i]: vertex j" for vertex k of the flat array (offsets[0] <= k < offsets[count]).
inline std::string layer_vertex_name(const std::int64_t* offsets, std::size_t count, std::int64_t k,
                                     const std::string& name) {
  const std::int64_t* after = std::upper_bound(offsets, offsets + count + 1, k);  // skips empty shapes
  const std::size_t i = static_cast<std::size_t>(after - offsets) - 1;
  return name + "[" + std::to_string(i) + "]: vertex " + std::to_string(k - offsets[i]);
}

/// The number of vertices, offsets[count] (0 without shapes).
inline std::int64_t layer_vertex_count(const std::int64_t* offsets, std::size_t count) {
  return count > 0 ? offsets[count] : 0;
}

}  // namespace detail

/// Throws std::invalid_argument naming the argument unless: the grid is valid,
/// 1 <= num_classes <= 2^20, offsets holds count + 1 entries starting at 0 and never
/// decreasing (offsets may be null when count is 0), channels holds count ids in
/// [0, num_classes), every vertex xy_m2[0, offsets[count]) is finite, and pose (when not
/// null) is finite. `name` names the shapes in messages ("polygons[3]: vertex 1 is not
/// finite"). It reads the inputs only; the layer functions call it first.
template <typename T, typename Id>
void check_layer_args(const T* xy_m2, const std::int64_t* offsets, std::size_t count, const Id* channels,
                      const PlanGrid<T>& grid, int num_classes, const EgoPose<T>* pose, const std::string& name) {
  static_assert(std::is_integral<Id>::value, "channel ids must be integers");
  grid.validate();
  if (num_classes < 1) throw std::invalid_argument("num_classes: must be >= 1");
  if (num_classes > (1 << 20)) throw std::invalid_argument("num_classes: more than 2^20 channels");
  if (count == 0) {
    if (offsets && offsets[0] != 0) throw std::invalid_argument("offsets: must start at 0");
    if (pose) check_ego_pose(*pose);
    return;
  }
  if (offsets == nullptr || channels == nullptr) throw std::invalid_argument("offsets: null pointer with shapes");
  if (offsets[0] != 0) throw std::invalid_argument("offsets: must start at 0");
  for (std::size_t i = 0; i < count; ++i)
    if (offsets[i + 1] < offsets[i])
      throw std::invalid_argument("offsets: decreases at " + std::to_string(i + 1) + " (must be non-decreasing)");
  for (std::size_t i = 0; i < count; ++i)
    if (!detail::id_in_range(channels[i], std::uint64_t(num_classes)))
      throw std::invalid_argument("channels: id " + std::to_string(channels[i]) + " at " + std::to_string(i) +
                                  " is outside [0, num_classes)");
  if (pose) check_ego_pose(*pose);
  const std::int64_t m = offsets[count];
  if (m > 0 && xy_m2 == nullptr) throw std::invalid_argument(name + ": null pointer with vertices");
  for (std::int64_t k = 0; k < m; ++k)
    if (!std::isfinite(xy_m2[2 * k]) || !std::isfinite(xy_m2[2 * k + 1]))
      throw std::invalid_argument(detail::layer_vertex_name(offsets, count, k, name) + " is not finite");
}

namespace detail {

/// The checked vertices in the frame of the heading-0 grid: xy_m2 itself when nothing
/// moves them, else `moved` (grown to fit) holding them moved by the pose and the grid's
/// heading. Throws std::invalid_argument naming the vertex if one lies too far from the
/// grid for a finite pixel coordinate.
template <typename T>
const T* layer_points(const T* xy_m2, const std::int64_t* offsets, std::size_t count, const PlanGrid<T>& grid,
                      const EgoPose<T>* pose, std::vector<T>& moved, const std::string& name) {
  const std::int64_t m = layer_vertex_count(offsets, count);
  const T* points = xy_m2;
  if (m > 0 && (pose || grid.ego_heading != T(0))) {
    const RigidTransform<T> motion =
        pose ? RigidTransform<T>::world_to_grid(*pose, grid.ego_heading) : RigidTransform<T>::turn(grid.ego_heading);
    if (moved.size() < static_cast<std::size_t>(2 * m)) moved.resize(static_cast<std::size_t>(2 * m));
    motion.apply_points(xy_m2, static_cast<std::size_t>(m), moved.data());
    points = moved.data();
  }
  const double x0 = double(grid.x0), y1 = double(grid.y1);
  const double sx = (double(grid.x1) - x0) / double(grid.width), sy = (y1 - double(grid.y0)) / double(grid.height);
  auto near = [&](double x, double y) { return std::isfinite((x - x0) / sx) && std::isfinite((y1 - y) / sy); };
  // The extremes first (the pixel coordinates are monotone in X and Y): one vertex at a time
  // only to name one that is too far.
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0, nan_probe = 0;  // x * 0 is NaN for NaN and infinities
  for (std::int64_t k = 0; k < m; ++k) {
    const double x = double(points[2 * k]), y = double(points[2 * k + 1]);
    lo_x = k == 0 || x < lo_x ? x : lo_x;
    hi_x = k == 0 || x > hi_x ? x : hi_x;
    lo_y = k == 0 || y < lo_y ? y : lo_y;
    hi_y = k == 0 || y > hi_y ? y : hi_y;
    nan_probe += x * 0 + y * 0;
  }
  if (m == 0 || (nan_probe == 0 && near(lo_x, lo_y) && near(hi_x, hi_y))) return points;
  for (std::int64_t k = 0; k < m; ++k)
    if (!near(double(points[2 * k]), double(points[2 * k + 1])))
      throw std::invalid_argument(layer_vertex_name(offsets, count, k, name) + " is too far from the grid");
  return points;
}

/// Throws std::invalid_argument unless each of the count thicknesses is finite and > 0
/// and every segment's length plus its polyline's thickness is finite in T.
template <typename T>
void check_layer_segments(const T* points, const std::int64_t* offsets, std::size_t count, const T* thickness,
                          const std::string& name) {
  if (count > 0 && thickness == nullptr) throw std::invalid_argument("thickness: null pointer with polylines");
  for (std::size_t i = 0; i < count; ++i)
    if (!(thickness[i] > T(0)) || !std::isfinite(thickness[i]))
      throw std::invalid_argument("thickness: at " + std::to_string(i) + " is not finite and > 0");
  for (std::size_t i = 0; i < count; ++i)
    for (std::int64_t k = offsets[i]; k + 1 < offsets[i + 1]; ++k) {
      const T dx = points[2 * k + 2] - points[2 * k], dy = points[2 * k + 3] - points[2 * k + 1];
      if (!std::isfinite(segment_length(dx, dy) + thickness[i]))
        throw std::invalid_argument(name + "[" + std::to_string(i) + "]: segment " + std::to_string(k - offsets[i]) +
                                    " is too long for the scalar type");
    }
}

}  // namespace detail

/// Fills num_polygons simple polygons (shape i: vertices xy_m2[offsets[i], offsets[i + 1])),
/// polygon i into channel channels[i] of out (C x H x W, C = num_classes), as fill_polygon:
/// pixels whose centre lies inside become max(pixel, value). pose: null for ego-frame
/// vertices, else the ego's pose in the world frame of the vertices. Out may be uint8_t,
/// bool, float or double.
///
/// Preconditions are those of check_layer_args (name "polygons"), and every vertex moved
/// into the grid's frame lies within a finite pixel coordinate; all are checked first: on
/// std::invalid_argument nothing has been written. Allocates only when scratch grows.
template <typename T, typename Id, typename Out>
void fill_polygons(const T* xy_m2, const std::int64_t* offsets, std::size_t num_polygons, const Id* channels,
                   const PlanGrid<T>& grid, int num_classes, Out value, Out* out, const EgoPose<T>* pose,
                   LayerScratch<T>& scratch) {
  check_layer_args(xy_m2, offsets, num_polygons, channels, grid, num_classes, pose, "polygons");
  const T* points = detail::layer_points(xy_m2, offsets, num_polygons, grid, pose, scratch.points, "polygons");
  const PlanGrid<T> drawn = detail::heading_free(grid);
  const std::int64_t plane = grid.num_pixels();
  for (std::size_t i = 0; i < num_polygons; ++i)
    detail::fill_polygon_unchecked(points + 2 * offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i]),
                                   drawn, value, out + plane * static_cast<std::int64_t>(channels[i]), scratch.shapes);
}

/// The coverage-mode fill_polygons: polygon i is drawn as fill_polygon_coverage draws it,
/// into channel channels[i], composited by combine (sum: min(1, pixel + value * a), exact
/// where polygons tile without overlapping; max: max(pixel, value * a)). Out: uint8_t,
/// float or double. Preconditions as fill_polygons, and combine one of CoverageCombine's
/// values; checked first.
template <typename T, typename Id, typename Out>
void fill_polygons_coverage(const T* xy_m2, const std::int64_t* offsets, std::size_t num_polygons, const Id* channels,
                            const PlanGrid<T>& grid, int num_classes, double value, Out* out, CoverageCombine combine,
                            const EgoPose<T>* pose, LayerScratch<T>& scratch) {
  static_assert(!std::is_same<Out, bool>::value, "coverage needs a uint8, float or double output");
  check_layer_args(xy_m2, offsets, num_polygons, channels, grid, num_classes, pose, "polygons");
  detail::check_layer_combine(combine);
  const T* points = detail::layer_points(xy_m2, offsets, num_polygons, grid, pose, scratch.points, "polygons");
  const PlanGrid<T> drawn = detail::heading_free(grid);
  const std::int64_t plane = grid.num_pixels();
  for (std::size_t i = 0; i < num_polygons; ++i)
    detail::fill_polygon_coverage_unchecked(
        points + 2 * offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i]), drawn, value,
        out + plane * static_cast<std::int64_t>(channels[i]), scratch.shapes, combine);
}

/// Draws num_polylines polylines (shape i: vertices xy_m2[offsets[i], offsets[i + 1])),
/// polyline i with thickness[i] metres into channel channels[i] of out, as draw_polyline:
/// with value, or with values (null, or one per vertex of the flat array: segment j of
/// polyline i gets max(values[offsets[i] + j], values[offsets[i] + j + 1])). pose as for
/// fill_polygons. Preconditions: those of fill_polygons (name "polylines"), every
/// thickness finite and > 0, every segment's length plus thickness finite in T; checked
/// first. No heap allocation unless scratch grows.
template <typename T, typename Id, typename Out>
void draw_polylines(const T* xy_m2, const std::int64_t* offsets, std::size_t num_polylines, const Id* channels,
                    const T* thickness, const Out* values, const PlanGrid<T>& grid, int num_classes, Out value,
                    Out* out, const EgoPose<T>* pose, LayerScratch<T>& scratch) {
  check_layer_args(xy_m2, offsets, num_polylines, channels, grid, num_classes, pose, "polylines");
  const T* points = detail::layer_points(xy_m2, offsets, num_polylines, grid, pose, scratch.points, "polylines");
  detail::check_layer_segments(points, offsets, num_polylines, thickness, "polylines");
  const PlanGrid<T> drawn = detail::heading_free(grid);
  const detail::GridSetup<T> setup(drawn);
  const std::int64_t plane = grid.num_pixels();
  for (std::size_t i = 0; i < num_polylines; ++i)
    detail::draw_polyline_unchecked(points + 2 * offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i]),
                                    thickness[i], setup, values ? values + offsets[i] : values, value,
                                    out + plane * static_cast<std::int64_t>(channels[i]), grid.width);
}

/// The coverage-mode draw_polylines: polyline i is drawn as draw_polyline_coverage draws
/// it (its segments combined by max, so joints never count twice), and composited into
/// channel channels[i] by combine: sum, min(1, pixel + b) (different polylines add,
/// saturating), or max, max(pixel, b); b is value times the polyline's coverage, times
/// the segment's value when values (one per vertex, finite) is not null. Out: uint8_t,
/// float or double. Preconditions as draw_polylines, and combine one of CoverageCombine's
/// values; checked first. Time: proportional to the pixels the polylines reach.
template <typename T, typename Id, typename Out>
void draw_polylines_coverage(const T* xy_m2, const std::int64_t* offsets, std::size_t num_polylines, const Id* channels,
                             const T* thickness, const double* values, const PlanGrid<T>& grid, int num_classes,
                             double value, Out* out, CoverageCombine combine, const EgoPose<T>* pose,
                             LayerScratch<T>& scratch) {
  static_assert(!std::is_same<Out, bool>::value, "coverage needs a uint8, float or double output");
  check_layer_args(xy_m2, offsets, num_polylines, channels, grid, num_classes, pose, "polylines");
  detail::check_layer_combine(combine);
  const T* points = detail::layer_points(xy_m2, offsets, num_polylines, grid, pose, scratch.points, "polylines");
  detail::check_layer_segments(points, offsets, num_polylines, thickness, "polylines");
  const detail::CoverageGrid units(grid);
  const std::int64_t plane = grid.num_pixels();
  for (std::size_t i = 0; i < num_polylines; ++i)
    detail::draw_polyline_coverage_unchecked(points + 2 * offsets[i], values ? values + offsets[i] : values,
                                             static_cast<std::size_t>(offsets[i + 1] - offsets[i]), thickness[i], units,
                                             value, out + plane * static_cast<std::int64_t>(channels[i]),
                                             scratch.shapes, combine);
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
