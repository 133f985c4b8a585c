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
// a pixel and layers compose with pv.render's output. In coverage mode the exact
// area fraction a is composited by max, or by the saturating sum (CoverageCombine),
// which is exact where polygons tile without overlapping. Memory: one scratch
// buffer of M edges and M crossings (PolygonScratch, reusable across calls; the
// overloads without one allocate it once per call); nothing is allocated per row.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/grid.hpp"
#include "planview/raster/coverage_box.hpp"
#include "planview/raster/coverage_combine.hpp"
#include "planview/views.hpp"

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

/// One rectangle of a coverage sweep that draws several as one (a polyline's segments),
/// and the value it is drawn with.
struct CoverageShape {
  CoverageQuad quad;
  double value;
};

/// ceil(x) for x already clamped into [-1, H + 1] (no overflow).
inline std::int64_t ceil_small(double x) { return static_cast<std::int64_t>(std::ceil(x)); }

/// The value composited by max: out = max(out, value). Every pixel is stored (the same
/// value where it does not grow), which lets the compiler vectorize the loop.
template <typename Out>
PLANVIEW_ALWAYS_INLINE void max_span(Out* row, std::int64_t begin, std::int64_t end, Out value) {
  for (std::int64_t c = begin; c < end; ++c) row[c] = row[c] < value ? value : row[c];
}

/// A clamp of x into [lo, hi] that also sends NaN to lo.
inline double clamp_nan_low(double x, double lo, double hi) { return x > lo ? (x < hi ? x : hi) : lo; }

}  // namespace detail

/// Scratch space of fill_polygon: M edges and M crossings. Reuse one across calls
/// (and polygons) to allocate only when a polygon has more vertices than any before.
struct PolygonScratch {
  std::vector<detail::PolygonEdge> edges;     // sorted by first row
  std::vector<std::size_t> active;            // indices into edges (or shapes)
  std::vector<double> crossings;              // of one row
  std::vector<double> clip_a, clip_b;         // coverage mode: the polygon clipped to the grid
  std::vector<double> accumulator;            // coverage mode: one row's signed areas, W + 2; all 0 between uses
  std::vector<detail::CoverageShape> shapes;  // coverage polylines: the segments' rectangles
  std::vector<double> row_best;  // coverage polylines: one row's largest coverage per column, W; -inf between uses

  /// Makes room for a polygon of m vertices (with the coverage buffers, the only places
  /// that allocate).
  void reserve(std::size_t m) {
    if (edges.capacity() < m) edges.reserve(m);
    if (active.capacity() < m) active.reserve(m);
    if (crossings.capacity() < m) crossings.reserve(m);
  }
};

/// Throws std::invalid_argument naming `name` unless every vertex coordinate
/// (m rows of X, Y) is finite and maps to a finite pixel coordinate on grid once
/// turned by grid.ego_heading (the grid is validated first). m may be anything, 0
/// included.
template <typename T>
void check_polygon_args(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, const std::string& name = "polygon") {
  grid.validate();
  if (m > 0 && xy_m2 == nullptr) throw std::invalid_argument(name + ": null pointer with m > 0");
  const double sx = (double(grid.x1) - double(grid.x0)) / double(grid.width);
  const double sy = (double(grid.y1) - double(grid.y0)) / double(grid.height);
  const T cs = std::cos(grid.ego_heading), sn = std::sin(grid.ego_heading);
  for (std::size_t i = 0; i < m; ++i) {
    T x = xy_m2[2 * i], y = xy_m2[2 * i + 1];
    if (!std::isfinite(x) || !std::isfinite(y))
      throw std::invalid_argument(name + ": vertex " + std::to_string(i) + " is not finite");
    if (grid.ego_heading != T(0)) {  // as rotate_points turns it
      const T tx = cs * x - sn * y, ty = sn * x + cs * y;
      x = tx;
      y = ty;
    }
    if (!std::isfinite((double(x) - double(grid.x0)) / sx) || !std::isfinite((double(grid.y1) - double(y)) / sy))
      throw std::invalid_argument(name + ": vertex " + std::to_string(i) + " is too far from the grid");
  }
}

namespace detail {

/// fill_polygon after its checks, on a grid with ego_heading 0.
template <typename T, typename Out>
void fill_polygon_unchecked(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, Out value, Out* channel,
                            PolygonScratch& scratch) {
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
    PolygonEdge e;
    e.u_a = ua;
    e.v_a = va;
    e.u_b = ub;
    e.dv = vb - va;
    e.du = ub - ua;
    e.slope = e.du / e.dv;
    e.exact_slope = std::isfinite(e.du) && std::isfinite(e.slope);
    // Rows r with va <= r < vb are ceil(va) <= r < ceil(vb); clamped to [0, H].
    e.first = std::max<std::int64_t>(0, ceil_small(clamp_nan_low(va, -1.0, rows)));
    e.end = std::max<std::int64_t>(0, ceil_small(clamp_nan_low(vb, -1.0, rows)));
    if (e.first < e.end) edges.push_back(e);
  }
  if (edges.empty()) return;
  std::sort(edges.begin(), edges.end(), [](const PolygonEdge& a, const PolygonEdge& b) { return a.first < b.first; });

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
      const std::int64_t begin = ceil_small(clamp_nan_low(xs[k], 0.0, columns));
      const std::int64_t end = ceil_small(clamp_nan_low(xs[k + 1], 0.0, columns));
      max_span(row, begin, end, value);
    }
  }
}

}  // namespace detail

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
/// must grow; O(m log m + rows * (edges crossing a row)) time. With
/// grid.ego_heading != 0 the vertices are first turned by it (views.hpp) into one
/// temporary buffer (one allocation per call).
template <typename T, typename Out>
void fill_polygon(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, Out value, Out* channel,
                  PolygonScratch& scratch) {
  check_polygon_args(xy_m2, m, grid);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    detail::fill_polygon_unchecked(turned.data(), m, turned.grid, value, channel, scratch);
    return;
  }
  detail::fill_polygon_unchecked(xy_m2, m, grid, value, channel, scratch);
}

/// fill_polygon with a scratch buffer allocated for this call.
template <typename T, typename Out>
void fill_polygon(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, Out value, Out* channel) {
  PolygonScratch scratch;
  fill_polygon(xy_m2, m, grid, value, channel, scratch);
}

namespace detail {

/// Sutherland-Hodgman: the polygon `in` (interleaved u, v) clipped to the half-plane
/// sign * (coordinate k - bound) <= 0, into `out`. Concave input may leave zero-width
/// slivers along the boundary; they carry no area.
inline void clip_half_plane(const std::vector<double>& in, std::vector<double>& out, int k, double bound, double sign) {
  out.clear();
  const std::size_t n = in.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 < n ? i + 1 : 0;
    const double* a = &in[2 * i];
    const double* b = &in[2 * j];
    const double da = sign * (a[k] - bound), db = sign * (b[k] - bound);
    const bool ina = da <= 0, inb = db <= 0;
    if (ina) {
      out.push_back(a[0]);
      out.push_back(a[1]);
    }
    if (ina != inb) {
      const double t = da / (da - db);  // in [0, 1]
      double p[2] = {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])};
      p[k] = bound;  // exactly on the boundary
      out.push_back(p[0]);
      out.push_back(p[1]);
    }
  }
}

/// Adds the signed area that the piece from x = xa to x = xb (within one row strip,
/// 0 <= x <= W, signed height d) puts to the right of itself, font-rs style: the prefix
/// sums of acc over the columns are then the covered areas of the cells.
inline void accumulate_piece(double xa, double xb, double d, double* acc) {
  const double x0 = xa < xb ? xa : xb, x1 = xa < xb ? xb : xa;
  const std::int64_t x0i = floor_nonnegative(x0), x1i = ceil_nonnegative_d(x1);  // 0 <= x <= W: no libm call
  const double x0floor = double(x0i), x1ceil = double(x1i);
  if (x1i <= x0i + 1) {
    const double xmf = 0.5 * (xa + xb) - x0floor;
    acc[x0i] += d - d * xmf;
    acc[x0i + 1] += d * xmf;
    return;
  }
  const double s = 1.0 / (x1 - x0);
  const double x0f = x0 - x0floor;
  const double a0 = 0.5 * s * (1.0 - x0f) * (1.0 - x0f);
  const double x1f = x1 - x1ceil + 1.0;
  const double am = 0.5 * s * x1f * x1f;
  acc[x0i] += d * a0;
  if (x1i == x0i + 2) {
    acc[x0i + 1] += d * (1.0 - a0 - am);
  } else {
    const double a1 = s * (1.5 - x0f);
    acc[x0i + 1] += d * (a1 - a0);
    for (std::int64_t xi = x0i + 2; xi < x1i - 1; ++xi) acc[xi] += d * s;
    const double a2 = a1 + double(x1i - x0i - 3) * s;
    acc[x1i - 1] += d * (1.0 - a2 - am);
  }
  acc[x1i] += d * am;
}

/// The polygon in a (interleaved u, v pixel units) clipped to [0, W] x [0, H], b being
/// workspace; a polygon already inside is left as it is.
inline void clip_to_grid(std::vector<double>& a, std::vector<double>& b, double W, double H) {
  bool inside = true;  // false for NaN too
  for (std::size_t i = 0; inside && i + 1 < a.size(); i += 2)
    inside = a[i] >= 0.0 && a[i] <= W && a[i + 1] >= 0.0 && a[i + 1] <= H;
  if (inside) return;
  clip_half_plane(a, b, 0, 0.0, -1.0);  // u >= 0
  clip_half_plane(b, a, 0, W, 1.0);     // u <= W
  clip_half_plane(a, b, 1, 0.0, -1.0);  // v >= 0
  clip_half_plane(b, a, 1, H, 1.0);     // v <= H
}

/// Coverage a of a shape drawn with value v in the output's units: 255 a v for uint8
/// (rounded when stored), a v otherwise.
template <typename Out>
PLANVIEW_ALWAYS_INLINE double coverage_scaled(double a, double v) {
  if constexpr (std::is_same<Out, std::uint8_t>::value) {
    return 255.0 * a * v;
  } else {
    return a * v;
  }
}

/// Composites x = coverage_scaled(a, v) into a pixel. max: max(pixel, x). sum, the
/// saturating sum: min(255, pixel + round(x)) for uint8, min(1, pixel + x) for floats (in
/// the output's precision), never lowering a pixel (one already above 1, or a negative x,
/// leaves it as it is).
template <typename Out>
PLANVIEW_ALWAYS_INLINE void composite_coverage(Out& pixel, double x, CoverageCombine combine) {
  if constexpr (std::is_same<Out, std::uint8_t>::value) {
    const int q = static_cast<int>(std::lround(x < 0 ? 0 : (x > 255 ? 255 : x)));
    const int t = combine == CoverageCombine::sum ? pixel + q : (q > pixel ? q : pixel);
    pixel = static_cast<std::uint8_t>(t > 255 ? 255 : t);
  } else if (combine == CoverageCombine::sum) {  // in the output's precision
    const Out t = pixel + static_cast<Out>(x) < Out(1) ? pixel + static_cast<Out>(x) : Out(1);
    if (pixel < t) pixel = t;
  } else {
    const Out v = static_cast<Out>(x);
    if (pixel < v) pixel = v;
  }
}

/// composite_coverage of the same x into n pixels, in loops that vectorize.
template <typename Out>
void composite_run(Out* pixels, std::int64_t n, double x, CoverageCombine combine) {
  if constexpr (std::is_same<Out, std::uint8_t>::value) {
    const int q = static_cast<int>(std::lround(x < 0 ? 0 : (x > 255 ? 255 : x)));
    if (combine == CoverageCombine::sum) {
      for (std::int64_t i = 0; i < n; ++i) {
        const int t = pixels[i] + q;
        pixels[i] = static_cast<std::uint8_t>(t > 255 ? 255 : t);
      }
    } else {
      const std::uint8_t v = static_cast<std::uint8_t>(q);
      for (std::int64_t i = 0; i < n; ++i) pixels[i] = pixels[i] < v ? v : pixels[i];
    }
  } else if (combine == CoverageCombine::sum) {
    const Out v = static_cast<Out>(x);
    for (std::int64_t i = 0; i < n; ++i) {  // as composite_coverage, storing every pixel
      const Out t = pixels[i] + v < Out(1) ? pixels[i] + v : Out(1);
      pixels[i] = pixels[i] < t ? t : pixels[i];
    }
  } else {
    const Out v = static_cast<Out>(x);
    for (std::int64_t i = 0; i < n; ++i) pixels[i] = pixels[i] < v ? v : pixels[i];
  }
}

/// Appends the non-horizontal edges of the closed polygon a (interleaved u, v pixel
/// units, inside [0, W] x [0, H]) to edges, top endpoint first, each touching rows
/// floor(v_a) .. ceil(v_b) - 1 (below height); exact_slope holds the edge's direction,
/// the sign of its area.
inline void append_coverage_edges(const std::vector<double>& a, std::int64_t height, std::vector<PolygonEdge>& edges) {
  const std::size_t n = a.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 < n ? i + 1 : 0;
    double ua = a[2 * i], va = a[2 * i + 1], ub = a[2 * j], vb = a[2 * j + 1];
    if (va == vb) continue;  // horizontal: no area to its right
    const bool down = va < vb;
    if (!down) {
      std::swap(ua, ub);
      std::swap(va, vb);
    }
    PolygonEdge e;
    e.u_a = ua;
    e.v_a = va;
    e.u_b = ub;
    e.dv = vb - va;
    e.du = ub - ua;
    e.slope = e.du / e.dv;
    e.exact_slope = down;
    e.first = floor_nonnegative(va);  // 0 <= v <= H once clipped
    e.end = std::min<std::int64_t>(height, ceil_nonnegative_d(vb));
    if (e.first < e.end) edges.push_back(e);
  }
}

/// Accumulates the piece of edge e inside row strip r (e.first <= r < e.end) into acc and
/// widens [lo, hi] to its columns; an edge that only touches the strip adds nothing.
PLANVIEW_ALWAYS_INLINE void accumulate_edge_in_row(const PolygonEdge& e, std::int64_t r, double W, double* acc,
                                                   double& lo, double& hi) {
  const double v_end = e.v_a + e.dv;
  const double top = std::max(double(r), e.v_a), bottom = std::min(double(r + 1), v_end);
  if (!(bottom > top)) return;
  auto at = [&](double v) { return clamp_nan_low(v >= v_end ? e.u_b : e.u_a + (v - e.v_a) * e.slope, 0.0, W); };
  const double xa = at(top), xb = at(bottom);
  lo = std::min(lo, std::min(xa, xb));
  hi = std::max(hi, std::max(xa, xb));
  accumulate_piece(xa, xb, e.exact_slope ? bottom - top : top - bottom, acc);
}

/// The coverage of a prefix sum of signed areas: 0 below 1e-12 (the rounding residue of
/// areas that cancel), 1 above 1 - 1e-12.
PLANVIEW_ALWAYS_INLINE double coverage_of_sum(double sum) {
  const double a = std::fabs(sum);
  return a < 1e-12 ? 0.0 : (a > 1.0 - 1e-12 ? 1.0 : a);
}

/// Reads one row's coverages off acc, whose prefix sums are the covered areas, over the
/// columns [floor(lo), ceil(hi) + 2) that its pieces reached (right of them the signed
/// areas sum to zero), zeroing acc there again: pixel(c, a) for each column c < width
/// with coverage a > 0 (coverage_of_sum), except that runs of 8 or more columns where acc
/// holds no area (the inside of a wide polygon) go to run(c, n, a) at once, a being the
/// same for all of them.
template <typename Pixel, typename Run>
PLANVIEW_ALWAYS_INLINE void resolve_row(double* acc, double lo, double hi, std::int64_t width, Pixel&& pixel,
                                        Run&& run) {
  constexpr std::int64_t block = 8;
  const std::int64_t stop = std::min<std::int64_t>(width + 2, ceil_nonnegative_d(hi) + 2);
  const std::int64_t last = std::min(stop, width);
  double sum = 0.0;
  std::int64_t c = floor_nonnegative(lo);
  while (c < stop) {
    std::int64_t n = 0;  // columns from c on in blocks without area
    for (;;) {
      if (c + n + block > last) break;
      std::uint64_t bits = 0;  // of the block's magnitudes: 0 when all are +-0 (a loop that vectorizes)
      for (std::int64_t k = 0; k < block; ++k) {
        std::uint64_t b;
        std::memcpy(&b, acc + c + n + k, sizeof b);
        bits |= b << 1;
      }
      if (bits != 0) break;
      n += block;
    }
    if (n > 0) {
      const double a = coverage_of_sum(sum);
      if (a > 0) run(c, n, a);
      c += n;
      continue;
    }
    const std::int64_t until = std::min(stop, c + block);
    for (; c < until; ++c) {
      sum += acc[c];
      acc[c] = 0.0;
      const double a = coverage_of_sum(sum);
      if (c < width && a > 0) pixel(c, a);
    }
  }
}

/// scratch.accumulator with room for a row of width columns (all zeros).
inline double* row_accumulator(PolygonScratch& scratch, std::int64_t width) {
  const std::size_t n = static_cast<std::size_t>(width) + 2;
  if (scratch.accumulator.size() < n) scratch.accumulator.assign(n, 0.0);
  return scratch.accumulator.data();
}

/// Exact coverage of the polygon in scratch.clip_a, given in pixel units (u = (X - x0) / sx,
/// v = (y1 - Y) / sy; pixel (r, c) is [c, c + 1] x [r, r + 1]), composited into channel.
template <typename Out>
void coverage_fill_pixel_units(std::int64_t height, std::int64_t width, double value, Out* channel,
                               PolygonScratch& scratch, CoverageCombine combine) {
  const double W = double(width);
  clip_to_grid(scratch.clip_a, scratch.clip_b, W, double(height));
  if (scratch.clip_a.size() < 6) return;
  auto& edges = scratch.edges;
  edges.clear();
  append_coverage_edges(scratch.clip_a, height, edges);
  if (edges.empty()) return;
  std::sort(edges.begin(), edges.end(), [](const PolygonEdge& x, const PolygonEdge& y) { return x.first < y.first; });
  double* acc = row_accumulator(scratch, width);
  auto& active = scratch.active;
  active.clear();
  std::size_t next = 0;
  for (std::int64_t r = edges.front().first; r < height; ++r) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < active.size(); ++k)
      if (edges[active[k]].end > r) active[kept++] = active[k];
    active.resize(kept);
    while (next < edges.size() && edges[next].first <= r) {
      if (edges[next].end > r) active.push_back(next);
      ++next;
    }
    if (active.empty()) {
      if (next == edges.size()) break;
      r = edges[next].first - 1;
      continue;
    }
    double lo = W, hi = 0.0;
    for (std::size_t k : active) accumulate_edge_in_row(edges[k], r, W, acc, lo, hi);
    if (lo > hi) continue;
    Out* row = channel + r * width;
    resolve_row(
        acc, lo, hi, width,
        [&](std::int64_t c, double a) { composite_coverage(row[c], coverage_scaled<Out>(a, value), combine); },
        [&](std::int64_t c, std::int64_t n, double a) {
          composite_run(row + c, n, coverage_scaled<Out>(a, value), combine);
        });
  }
}

/// fill_polygon_coverage after its checks, on a grid with ego_heading 0.
template <typename T, typename Out>
void fill_polygon_coverage_unchecked(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, double value, Out* channel,
                                     PolygonScratch& scratch, CoverageCombine combine) {
  if (m < 3) return;
  const double x0 = double(grid.x0), y1 = double(grid.y1);
  const double sx = (double(grid.x1) - x0) / double(grid.width);
  const double sy = (y1 - double(grid.y0)) / double(grid.height);
  auto& a = scratch.clip_a;
  a.clear();
  for (std::size_t i = 0; i < m; ++i) {
    a.push_back((double(xy_m2[2 * i]) - x0) / sx);
    a.push_back((y1 - double(xy_m2[2 * i + 1])) / sy);
  }
  scratch.reserve(4 * m + 8);
  coverage_fill_pixel_units(grid.height, grid.width, value, channel, scratch, combine);
}

/// Throws std::invalid_argument unless combine is one of CoverageCombine's values.
inline void check_layer_combine(CoverageCombine combine) {
  if (combine != CoverageCombine::sum && combine != CoverageCombine::max)
    throw std::invalid_argument("combine: must be CoverageCombine::sum or CoverageCombine::max");
}

}  // namespace detail

/// The coverage-mode fill_polygon: every pixel becomes max(pixel, value * a) (combine max,
/// the default) or the saturating sum min(1, pixel + value * a) (combine sum; see
/// detail::composite_coverage), a the exact fraction of its area inside the polygon
/// (float and double outputs; uint8 stores round(255 * value * a), and sums as
/// min(255, pixel + round(255 * value * a)); bool is not supported). The polygon is
/// clipped to the grid (Sutherland-Hodgman) and integrated row by row with a signed-area
/// accumulator (font-rs style): exact up to rounding, about 1e-12 for vertices within a
/// few grid extents (residues below 1e-12 count as 0, above 1 - 1e-12 as 1). Same
/// preconditions as fill_polygon, checked first; allocates only when scratch must grow
/// (and once for the turned vertices when grid.ego_heading != 0, as fill_polygon).
template <typename T, typename Out>
void fill_polygon_coverage(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, double value, Out* channel,
                           PolygonScratch& scratch, CoverageCombine combine = CoverageCombine::max) {
  static_assert(!std::is_same<Out, bool>::value, "coverage needs a uint8, float or double output");
  check_polygon_args(xy_m2, m, grid);
  detail::check_layer_combine(combine);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedPoints<T> turned(xy_m2, m, grid);
    detail::fill_polygon_coverage_unchecked(turned.data(), m, turned.grid, value, channel, scratch, combine);
    return;
  }
  detail::fill_polygon_coverage_unchecked(xy_m2, m, grid, value, channel, scratch, combine);
}

/// fill_polygon_coverage with a scratch buffer allocated for this call.
template <typename T, typename Out>
void fill_polygon_coverage(const T* xy_m2, std::size_t m, const PlanGrid<T>& grid, double value, Out* channel,
                           CoverageCombine combine = CoverageCombine::max) {
  PolygonScratch scratch;
  fill_polygon_coverage(xy_m2, m, grid, value, channel, scratch, combine);
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
