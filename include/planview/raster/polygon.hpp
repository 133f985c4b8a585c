// Map layers: a filled simple polygon (convex or concave, either orientation) into
// one H x W channel.
//
// A pixel is set when its centre lies inside the polygon. The polygon's vertices
// go to continuous pixel coordinates (col, row), centres on integers, in double
// whatever T is; a scanline runs over the rows the polygon reaches, each edge
// (a, b) crossing row r when min(row_a, row_b) <= r < max(row_a, row_b) (half-open,
// so every row line crosses a closed polygon an even number of times, and a
// horizontal edge is never crossed); the crossings of a row are sorted and each
// pair [x0, x1) covers columns ceil(x0) .. ceil(x1) - 1. This is the box
// rasterizer's top-left rule: a centre exactly on a left edge is in, on a right
// edge out; on a horizontal top edge in, on a bottom edge out; so two polygons
// sharing an edge cover each pixel on it once. It is the even-odd rule, which is
// the nonzero rule for simple polygons (a self-intersecting one is filled even-odd).
//
// Pixels are composited by max: out = max(out, value), so a polygon never lowers
// a pixel and layers compose with pv.render's output. Memory: one scratch buffer of
// M edges and M crossings (PolygonScratch, reusable across calls; the overloads
// without one allocate it once per call); nothing is allocated per row.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/grid.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

namespace detail {

/// One non-horizontal polygon edge in pixel coordinates, for the scanline.
struct PolygonEdge {
  double u_a, v_a;     // the endpoint with the smaller row
  double u_b;          // the other endpoint's column
  double dv, du;       // v_b - v_a > 0 and u_b - u_a
  double slope;        // du / dv
  bool exact_slope;    // slope and du finite: crossings are u_a + (r - v_a) * slope
  std::int64_t first;  // first row crossed, ceil(v_a) clamped to [0, H]
  std::int64_t end;    // one past the last row crossed, ceil(v_b) clamped to [0, H]

  /// The column where the edge crosses row r (first <= r < end), possibly outside the grid.
  double crossing(std::int64_t r) const {
    const double dr = double(r) - v_a;
    if (exact_slope) return u_a + dr * slope;
    const double t = dr / dv;  // in [0, 1]: no overflow for far vertices
    return u_a * (1.0 - t) + u_b * t;
  }
};

/// ceil(x) for x already clamped into [-1, H + 1] (no overflow).
inline std::int64_t ceil_small(double x) { return static_cast<std::int64_t>(std::ceil(x)); }

/// The value composited by max: out = max(out, value).
template <typename Out>
PLANVIEW_ALWAYS_INLINE void max_span(Out* row, std::int64_t begin, std::int64_t end, Out value) {
  for (std::int64_t c = begin; c < end; ++c)
    if (row[c] < value) row[c] = value;
}

/// A clamp of x into [lo, hi] that also sends NaN to lo.
inline double clamp_nan_low(double x, double lo, double hi) { return x > lo ? (x < hi ? x : hi) : lo; }

}  // namespace detail

/// Scratch space of fill_polygon: M edges and M crossings. Reuse one across calls
/// (and polygons) to allocate only when a polygon has more vertices than any before.
struct PolygonScratch {
  std::vector<detail::PolygonEdge> edges;  // sorted by first row
  std::vector<std::size_t> active;         // indices into edges
  std::vector<double> crossings;           // of one row

  /// Makes room for a polygon of m vertices (the only place that allocates).
  void reserve(std::size_t m) {
    if (edges.capacity() < m) edges.reserve(m);
    if (active.capacity() < m) active.reserve(m);
    if (crossings.capacity() < m) crossings.reserve(m);
  }
};

/// Throws std::invalid_argument naming `name` unless every vertex coordinate
/// (m rows of X, Y) is finite and maps to a finite pixel coordinate on grid (the
/// grid is validated first). m may be anything, 0 included.
template <typename T>
void check_polygon_args(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, const std::string& name = "polygon") {
  grid.validate();
  if (m > 0 && xy_m2 == nullptr) throw std::invalid_argument(name + ": null pointer with m > 0");
  const double sx = (double(grid.x1) - double(grid.x0)) / double(grid.width);
  const double sy = (double(grid.y1) - double(grid.y0)) / double(grid.height);
  for (std::size_t i = 0; i < m; ++i) {
    const T x = xy_m2[2 * i], y = xy_m2[2 * i + 1];
    if (!std::isfinite(x) || !std::isfinite(y))
      throw std::invalid_argument(name + ": vertex " + std::to_string(i) + " is not finite");
    if (!std::isfinite((double(x) - double(grid.x0)) / sx) || !std::isfinite((double(grid.y1) - double(y)) / sy))
      throw std::invalid_argument(name + ": vertex " + std::to_string(i) + " is too far from the grid");
  }
}

/// Fills the simple polygon with vertices xy_m2 (m rows of plan X, Y in metres,
/// either orientation, implicitly closed: the first vertex need not be repeated)
/// into channel, an H x W row-major buffer: every pixel whose centre lies inside
/// (top-left rule on edges, see the file comment) becomes max(pixel, value); the
/// polygon is clipped to the grid. Fewer than 3 vertices, zero area, repeated or
/// collinear vertices draw only what the centre rule says (usually nothing) and
/// never fail. Out may be uint8_t, bool, float or double.
///
/// Preconditions are those of check_polygon_args, checked first: on
/// std::invalid_argument nothing has been written. Allocates only when scratch
/// must grow; O(m log m + rows * (edges crossing a row)) time.
template <typename T, typename Out>
void fill_polygon(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, Out value, Out* channel,
                  PolygonScratch& scratch) {
  check_polygon_args(xy_m2, m, grid);
  if (m < 3) return;  // no area: the centre rule sets nothing
  scratch.reserve(m);
  auto& edges = scratch.edges;
  edges.clear();
  const double x0 = double(grid.x0), y1 = double(grid.y1);
  const double sx = (double(grid.x1) - x0) / double(grid.width);
  const double sy = (y1 - double(grid.y0)) / double(grid.height);
  const double rows = double(grid.height);
  auto col_of = [&](std::size_t i) { return (double(xy_m2[2 * i]) - x0) / sx - 0.5; };
  auto row_of = [&](std::size_t i) { return (y1 - double(xy_m2[2 * i + 1])) / sy - 0.5; };
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = i + 1 < m ? i + 1 : 0;
    double ua = col_of(i), va = row_of(i), ub = col_of(j), vb = row_of(j);
    if (va == vb) continue;  // horizontal (or zero-length): never crossed
    if (va > vb) {
      std::swap(ua, ub);
      std::swap(va, vb);
    }
    detail::PolygonEdge e;
    e.u_a = ua;
    e.v_a = va;
    e.u_b = ub;
    e.dv = vb - va;
    e.du = ub - ua;
    e.slope = e.du / e.dv;
    e.exact_slope = std::isfinite(e.du) && std::isfinite(e.slope);
    // Rows r with va <= r < vb are ceil(va) <= r < ceil(vb); clamped to [0, H].
    e.first = std::max<std::int64_t>(0, detail::ceil_small(detail::clamp_nan_low(va, -1.0, rows)));
    e.end = std::max<std::int64_t>(0, detail::ceil_small(detail::clamp_nan_low(vb, -1.0, rows)));
    if (e.first < e.end) edges.push_back(e);
  }
  if (edges.empty()) return;
  std::sort(edges.begin(), edges.end(),
            [](const detail::PolygonEdge& a, const detail::PolygonEdge& b) { return a.first < b.first; });

  auto& active = scratch.active;
  auto& xs = scratch.crossings;
  active.clear();
  const double columns = double(grid.width);
  const std::int64_t width = grid.width;
  std::size_t next = 0;
  for (std::int64_t r = edges.front().first; r < grid.height; ++r) {
    // Drop the edges that ended, add those that begin on this row.
    std::size_t kept = 0;
    for (std::size_t k = 0; k < active.size(); ++k)
      if (edges[active[k]].end > r) active[kept++] = active[k];
    active.resize(kept);
    while (next < edges.size() && edges[next].first <= r) {
      if (edges[next].end > r) active.push_back(next);  // within capacity m: no allocation
      ++next;
    }
    if (active.empty()) {
      if (next == edges.size()) break;
      r = edges[next].first - 1;  // skip rows no edge crosses
      continue;
    }
    xs.clear();
    for (std::size_t k : active) xs.push_back(edges[k].crossing(r));
    if (xs.size() <= 8) {  // insertion sort: rows usually cross two edges
      for (std::size_t a = 1; a < xs.size(); ++a)
        for (std::size_t b = a; b > 0 && xs[b - 1] > xs[b]; --b) std::swap(xs[b - 1], xs[b]);
    } else {
      std::sort(xs.begin(), xs.end());
    }
    Out* row = channel + r * width;
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Columns c with xs[k] <= c < xs[k + 1]: [ceil(lo), ceil(hi)), clamped to [0, W].
      const std::int64_t begin = detail::ceil_small(detail::clamp_nan_low(xs[k], 0.0, columns));
      const std::int64_t end = detail::ceil_small(detail::clamp_nan_low(xs[k + 1], 0.0, columns));
      detail::max_span(row, begin, end, value);
    }
  }
}

/// fill_polygon with a scratch buffer allocated for this call.
template <typename T, typename Out>
void fill_polygon(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, Out value, Out* channel) {
  PolygonScratch scratch;
  fill_polygon(xy_m2, m, grid, value, channel, scratch);
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
