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
//
// In coverage mode each rectangle's exact coverage comes from the boxes' coverage
// integrator (coverage_box.hpp); a sweep over the rows keeps, per pixel, the largest
// over the polyline's segments (a joint counts once) and composites that into the
// channel once, by max or by the saturating sum, so that different polylines add.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/coverage_box.hpp"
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

#if defined(__SSE2__)
/// max_span for spans of at most 16 one-byte pixels that start 16 or more before the
/// row's end: 16 bytes are read, the span's composited and all written back, with no
/// branch on the span's length (which changes row by row along a slanted line and would
/// mispredict).
template <typename Out>
PLANVIEW_ALWAYS_INLINE void max_span16(Out* row, std::int64_t begin, std::int64_t end, Out value) {
  static_assert(sizeof(Out) == 1, "one-byte pixels");
  unsigned char v;
  std::memcpy(&v, &value, 1);
  const std::int64_t n = end > begin ? end - begin : 0;  // in [0, 16]
  const __m128i lanes = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i in_span = _mm_cmplt_epi8(lanes, _mm_set1_epi8(static_cast<char>(n)));
  __m128i* p = reinterpret_cast<__m128i*>(row + begin);
  const __m128i old = _mm_loadu_si128(p);
  const __m128i grown = _mm_max_epu8(old, _mm_set1_epi8(static_cast<char>(v)));
  _mm_storeu_si128(p, _mm_or_si128(_mm_and_si128(in_span, grown), _mm_andnot_si128(in_span, old)));
}
#endif

/// Draws one set-up box into channel with max compositing.
template <typename T, typename Out>
void max_box(const BoxSpans<T>& s, Out* channel, std::int64_t width, Out value) {
  for (std::int64_t r = s.row_begin; r < s.row_end; ++r) {
    std::int64_t begin, end;
    s.row_span(r, begin, end);
#if defined(__SSE2__)
    if constexpr (sizeof(Out) == 1) {
      if (end - begin <= 16 && begin + 16 <= width) {
        max_span16(channel + r * width, begin, end, value);
        continue;
      }
    }
#endif
    max_span(channel + r * width, begin, end, value);
  }
}

/// The length of (dx, dy): the square root of the squares, or hypot where they could
/// overflow or underflow (hypot is several times slower).
template <typename T>
T segment_length(T dx, T dy) {
  const T len = std::sqrt(dx * dx + dy * dy);
  const T tiny = std::sqrt(std::numeric_limits<T>::min()) * T(16),
          huge = std::sqrt(std::numeric_limits<T>::max()) / T(16);
  return len > tiny && len < huge ? len : std::hypot(dx, dy);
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
    // The capped rectangle lies within the segment's bounding box grown by thickness (its
    // corners are thickness / sqrt(2) beyond the ends): one that misses the grid is skipped
    // before its setup, which matters for map layers that reach far beyond the grid.
    if (std::max(x0, x1) + thickness < g.x0 || std::min(x0, x1) - thickness > g.x1 ||
        std::max(y0, y1) + thickness < g.y0 || std::min(y0, y1) - thickness > g.y1)
      continue;
    // The box's length axis is R(yaw) (0, 1) = (-sin yaw, cos yaw): along (dx, dy), so the
    // heading is (sin, cos) = (-dx, dy) / length, without an angle. Axis-aligned segments take
    // yaw 0 exactly (length and width swapped for a horizontal one), so that their edges are
    // exactly axis-aligned and ties follow the top-left rule exactly.
    const T cx = x0 + dx / T(2), cy = y0 + dy / T(2);
    BoxSpans<T> s;
    if (dx == T(0) || dy == T(0)) {
      s = setup_box_spans(dx == T(0) ? Box<T>{cx, cy, T(0), std::abs(dy) + thickness, thickness}
                                     : Box<T>{cx, cy, T(0), thickness, std::abs(dx) + thickness},
                          g);
    } else {
      const T len = segment_length(dx, dy);
      s = setup_box_spans_oriented(cx, cy, thickness / T(2), (len + thickness) / T(2), -dx / len, dy / len, g);
    }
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

namespace detail {

/// The exact coverage of quad q in the pixels of row r: calls f(c, a) for every column c
/// in [0, width) where a > 0, a clamped to 1. The same area as draw_coverage_rows (the
/// ramp integrals of the edges' pieces, coverage_box.hpp) up to rounding: every column sums
/// the pieces of the edges that reach the row (two along most of a thin rectangle), without
/// sorting them into left and right ones; for the narrow rows of thin rectangles that is
/// cheaper.
template <typename F>
PLANVIEW_ALWAYS_INLINE void quad_row_coverage(const CoverageQuad& q, std::int64_t r, std::int64_t width, F&& f) {
  const double top = double(r), bottom = top + 1;
  double umin[4], w[4], h[4], kh[4];  // the pieces of the edges that reach the row
  int np = 0;
  double lo_u = HUGE_VAL, hi_u = -HUGE_VAL;
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) & 3;
    const double vk = q.v[k], vn = q.v[n];
    const bool down = vn > vk;  // corners run clockwise in (u, v): descending edges are left edges
    const double v_lo = down ? vk : vn, v_hi = down ? vn : vk;
    const double lo = v_lo > top ? v_lo : top, hi = v_hi < bottom ? v_hi : bottom;
    const bool reaches = hi > lo;  // never for a horizontal edge
    // At a corner the corner itself, so that steep edges lose nothing to the slope.
    const double ua = lo == v_lo ? (down ? q.u[k] : q.u[n]) : q.u[k] + (lo - vk) * q.slope[k];
    const double ub = hi == v_hi ? (down ? q.u[n] : q.u[k]) : q.u[k] + (hi - vk) * q.slope[k];
    const double mn = ua < ub ? ua : ub, mx = ua < ub ? ub : ua;
    umin[np] = mn;  // kept only when it reaches: written always, counted then
    w[np] = mx - mn;
    h[np] = down ? hi - lo : lo - hi;
    kh[np] = q.ramp[k];
    np += reaches ? 1 : 0;
    lo_u = reaches && mn < lo_u ? mn : lo_u;
    hi_u = reaches && mx > hi_u ? mx : hi_u;
  }
  if (!(lo_u <= hi_u)) return;
  const double W = double(width);
  lo_u = lo_u > 0 ? (lo_u < W ? lo_u : W) : 0.0;
  hi_u = hi_u > 0 ? (hi_u < W ? hi_u : W) : 0.0;
  const std::int64_t c0 = floor_nonnegative(lo_u), c1 = ceil_nonnegative_d(hi_u);
  auto columns = [&](auto area_left_of) {
    double before = area_left_of(double(c0));
    for (std::int64_t c = c0; c < c1; ++c) {
      const double after = area_left_of(double(c + 1));
      const double a = after - before;
      if (a > 0) f(c, a < 1 ? a : 1.0);
      before = after;
    }
  };
  if (np == 2) {  // along most of a thin rectangle: its two long sides, unrolled
    columns([&](double x) {
      return piece_ramp(x, umin[0], w[0], h[0], kh[0]) + piece_ramp(x, umin[1], w[1], h[1], kh[1]);
    });
    return;
  }
  columns([&](double x) {
    double a = 0;
    for (int k = 0; k < np; ++k) a += piece_ramp(x, umin[k], w[k], h[k], kh[k]);
    return a;
  });
}

/// Adds the rectangle centred on (x, y), half sizes hw (across) and hl (along its
/// heading (-sn, cs)), to the shapes of a coverage sweep with the given value, unless it
/// misses the grid.
inline void add_coverage_rectangle(double x, double y, double hw, double hl, double sn, double cs, double value,
                                   const CoverageGrid& g, PolygonScratch& scratch) {
  CoverageFrame f;
  if (!coverage_circle_meets(x, y, hw + hl, g) || !coverage_frame_oriented(x, y, hw, hl, sn, cs, g, f)) return;
  CoverageShape shape{CoverageQuad{}, value};
  coverage_corners(f, g, shape.quad);
  if (!shape.quad.empty()) scratch.shapes.push_back(shape);
}

/// Draws scratch.shapes as one: each pixel takes b, the largest coverage_scaled(a_i,
/// value_i) over the rectangles (a_i its area fraction inside rectangle i, exact:
/// quad_row_coverage), and b is composited once into channel by combine. Rows that one
/// rectangle alone reaches are drawn straight into channel; where several meet (joints)
/// each row is gathered in scratch.row_best first, over the columns they reach. Leaves
/// scratch.row_best at -inf.
template <typename Out>
void sweep_coverage_shapes(const CoverageGrid& g, Out* channel, PolygonScratch& scratch, CoverageCombine combine) {
  auto& shapes = scratch.shapes;
  if (shapes.empty()) return;
  std::sort(shapes.begin(), shapes.end(),
            [](const CoverageShape& x, const CoverageShape& y) { return x.quad.row_begin < y.quad.row_begin; });
  const std::int64_t width = g.width, height = g.height;
  const double unset = -std::numeric_limits<double>::infinity();
  if (scratch.row_best.size() < static_cast<std::size_t>(width)) scratch.row_best.assign(std::size_t(width), unset);
  double* best = scratch.row_best.data();
  auto& active = scratch.active;
  active.clear();
  if (active.capacity() < shapes.size()) active.reserve(shapes.size());
  std::size_t next = 0;
  std::int64_t r = shapes.front().quad.row_begin;
  while (r < height) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < active.size(); ++k)
      if (shapes[active[k]].quad.row_end > r) active[kept++] = active[k];
    active.resize(kept);
    while (next < shapes.size() && shapes[next].quad.row_begin <= r) {
      if (shapes[next].quad.row_end > r) active.push_back(next);
      ++next;
    }
    if (active.empty()) {
      if (next == shapes.size()) break;
      r = shapes[next].quad.row_begin;
      continue;
    }
    // The rows up to the next rectangle's start or an active one's end share this active set.
    std::int64_t until = next < shapes.size() ? std::min(height, shapes[next].quad.row_begin) : height;
    for (std::size_t k : active) until = std::min(until, shapes[k].quad.row_end);
    if (active.size() == 1) {
      const CoverageShape& shape = shapes[active[0]];
      for (; r < until; ++r) {
        Out* row = channel + r * width;
        quad_row_coverage(shape.quad, r, width, [&](std::int64_t c, double a) {
          composite_coverage(row[c], coverage_scaled<Out>(a, shape.value), combine);
        });
      }
      continue;
    }
    for (; r < until; ++r) {
      std::int64_t lo = width, hi = 0;
      for (std::size_t k : active) {
        const double value = shapes[k].value;
        quad_row_coverage(shapes[k].quad, r, width, [&](std::int64_t c, double a) {
          const double x = coverage_scaled<Out>(a, value);
          if (best[c] < x) best[c] = x;
          lo = c < lo ? c : lo;
          hi = c >= hi ? c + 1 : hi;
        });
      }
      Out* row = channel + r * width;
      for (std::int64_t c = lo; c < hi; ++c) {
        if (best[c] == unset) continue;  // a column between the rectangles' parts of the row
        composite_coverage(row[c], best[c], combine);
        best[c] = unset;
      }
    }
  }
}

/// draw_polyline_coverage after its checks, on a grid with ego_heading 0.
template <typename T, typename Out>
void draw_polyline_coverage_unchecked(const T* xy_m2, const double* values, std::size_t m, T thickness,
                                      const CoverageGrid& g, double value, Out* channel, PolygonScratch& scratch,
                                      CoverageCombine combine) {
  if (m == 0) return;
  scratch.shapes.clear();
  const double hw = double(thickness) / 2;
  bool any = false;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double ax = double(xy_m2[2 * i]), ay = double(xy_m2[2 * i + 1]);
    const double dx = double(xy_m2[2 * i + 2]) - ax, dy = double(xy_m2[2 * i + 3]) - ay;
    if (dx == 0 && dy == 0) continue;
    any = true;
    const double len = segment_length(dx, dy);
    // The box heading along the segment: R(yaw) (0, 1) = (-sin, cos) = (dx, dy) / len.
    add_coverage_rectangle(ax + dx / 2, ay + dy / 2, hw, len / 2 + hw, -dx / len, dy / len,
                           values ? std::max(values[i], values[i + 1]) * value : value, g, scratch);
  }
  if (!any) {  // a single point: one axis-aligned square
    const double v = values ? *std::max_element(values, values + m) * value : value;
    add_coverage_rectangle(double(xy_m2[0]), double(xy_m2[1]), hw, hw, 0.0, 1.0, v, g, scratch);
  }
  sweep_coverage_shapes(g, channel, scratch, combine);
}

}  // namespace detail

/// The coverage-mode draw_polyline: each segment's square-capped rectangle (as in
/// draw_polyline) is integrated exactly (as fill_polygon_coverage), each pixel takes
/// b = max over the segments i of value_i * a_i, a_i the fraction of the pixel inside
/// rectangle i, and b is composited into the pixel once: max(pixel, b) (combine max, the
/// default) or the saturating sum min(1, pixel + b) (combine sum). Where segments overlap
/// (at joints) b is the larger of their coverages, not the coverage of their union, so a
/// pixel on a joint's edge may read a little low, never double. values: one per vertex
/// (segment i gets max(values[i], values[i + 1])) or null for the constant value. Out:
/// uint8_t (round(255 * b), summed as min(255, pixel + round(255 * b))), float or double.
/// Same preconditions as draw_polyline, checked first; allocates only when scratch grows
/// (and once for the turned vertices when grid.ego_heading != 0, as draw_polyline).
/// Time: proportional to the rows times the columns each row's segments reach.
template <typename T, typename Out>
void draw_polyline_coverage(const T* xy_m2, const double* values, std::size_t m, T thickness, const PlanGrid<T>& grid,
                            double value, Out* channel, PolygonScratch& scratch,
                            CoverageCombine combine = CoverageCombine::max) {
  static_assert(!std::is_same<Out, bool>::value, "coverage needs a uint8, float or double output");
  check_polyline_args(xy_m2, m, thickness, grid);
  detail::check_layer_combine(combine);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    detail::draw_polyline_coverage_unchecked(turned.data(), values, m, thickness, detail::CoverageGrid(turned.grid),
                                             value, channel, scratch, combine);
    return;
  }
  detail::draw_polyline_coverage_unchecked(xy_m2, values, m, thickness, detail::CoverageGrid(grid), value, channel,
                                           scratch, combine);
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
