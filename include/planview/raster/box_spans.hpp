// Stage 1 of the box rasterizer: a rotated box becomes one column span per row.
//
// A box is the intersection of two slabs, |u . (p - centre)| <= width / 2 and
// |v . (p - centre)| <= length / 2. At pixel centre (r, c) each slab value is
// linear, A c + B r + C, so on row r each slab admits the columns between two
// lines a + beta r; the span is the intersection of the two. Pixel (r, c) is
// inside when c lies in [ceil(left(r)), ceil(right(r))): left edges inclusive,
// right edges exclusive. A slab parallel to the rows (|A| negligible) bounds the
// rows instead, the top edge inclusive and the bottom exclusive. Together this is
// the top-left rule: two boxes sharing an edge cover each pixel on it once.
//
// Every kernel (scalar or SIMD) evaluates exactly these formulas, in this order
// and without fused multiply-adds, so that all produce bit-identical output.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/detail/sincos.hpp"
#include "planview/grid.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {

/// ceil(x) for 0 <= x < 2^62 (or -0) without a libm call, exactly as std::ceil:
/// baseline x86-64 has no rounding instruction, and this runs once per row.
template <typename T>
PLANVIEW_ALWAYS_INLINE std::int64_t ceil_nonnegative(T x) {
  const std::int64_t t = static_cast<std::int64_t>(x);  // truncation == floor for x >= 0
  return t + (T(t) < x ? 1 : 0);
}

/// Per-box setup for the span stage: rows [row_begin, row_end) and, for each of the
/// two slabs, the left and right column limits left[k] + slope[k] * r, right[k] + slope[k] * r.
template <typename T>
struct BoxSpans {
  std::int64_t row_begin = 0;
  std::int64_t row_end = 0;  // row_end <= row_begin: nothing to draw
  T left[2] = {T(0), T(0)};
  T right[2] = {T(0), T(0)};
  T slope[2] = {T(0), T(0)};
  T columns = T(0);  // W, the upper clamp

  bool empty() const { return row_end <= row_begin; }

  /// The columns [begin, end) of row r covered by the box; begin >= end when none.
  /// NaN-safe: any NaN limit clamps into [0, W] instead of reaching an integer cast.
  void row_span(std::int64_t r, std::int64_t& begin, std::int64_t& end) const {
    const T rr = T(r);
    T lo0 = left[0] + slope[0] * rr, lo1 = left[1] + slope[1] * rr;
    T hi0 = right[0] + slope[0] * rr, hi1 = right[1] + slope[1] * rr;
    T lo = lo0 > lo1 ? lo0 : lo1;
    T hi = hi0 < hi1 ? hi0 : hi1;
    lo = lo > T(0) ? lo : T(0);
    lo = lo < columns ? lo : columns;
    hi = hi < columns ? hi : columns;
    hi = hi > T(0) ? hi : T(0);
    begin = ceil_nonnegative(lo);
    end = ceil_nonnegative(hi);
  }
};

/// Slopes below this fraction of the row coefficient count as parallel to the rows:
/// the edge then moves less than 1e-20 rows per column, and the division stays finite.
template <typename T>
constexpr T parallel_threshold = T(1e-20);

/// What the setup needs of a grid, computed once per render call.
template <typename T>
struct GridSetup {
  T x0, x1, y0, y1;
  T sx, sy;          // pixel size
  T inv_sy;          // 1 / sy
  T col0_x, row0_y;  // plan X of column 0's centres, plan Y of row 0's
  T rows, columns;   // H and W as T
  std::int64_t height;

  explicit GridSetup(const PlanGrid<T>& g)
      : x0(g.x0),
        x1(g.x1),
        y0(g.y0),
        y1(g.y1),
        sx(g.pixel_width()),
        sy(g.pixel_height()),
        inv_sy(T(1) / sy),
        col0_x(g.x0 + T(0.5) * sx),
        row0_y(g.y1 - T(0.5) * sy),
        rows(T(g.height)),
        columns(T(g.width)),
        height(g.height) {}
};

/// The span stage of a box centred on (x, y) with half sizes hw (width) and hl (length),
/// heading given by its sine and cosine: setup_box_spans after its bounding circle check
/// and its trigonometry.
template <typename T>
PLANVIEW_ALWAYS_INLINE BoxSpans<T> box_spans_oriented(T x, T y, T hw, T hl, T sn, T cs, const GridSetup<T>& g) {
  BoxSpans<T> s;
  s.columns = g.columns;
  // Conservative row range from the box's extent in Y (one spare row each side).
  const T extent_y = std::abs(sn) * hw + std::abs(cs) * hl;
  const T extent_x = std::abs(cs) * hw + std::abs(sn) * hl;
  if (!(x + extent_x >= g.x0 && x - extent_x <= g.x1 && y + extent_y >= g.y0 && y - extent_y <= g.y1))
    return s;  // wholly outside (or NaN): empty
  const T row_top = (g.y1 - (y + extent_y)) * g.inv_sy - T(0.5);
  const T row_bottom = (g.y1 - (y - extent_y)) * g.inv_sy - T(0.5);
  // Clamped to [0, H] first, so the conversions cannot overflow.
  const T top = row_top > T(0) ? (row_top < g.rows ? row_top : g.rows) : T(0);
  const T bottom = row_bottom > T(0) ? (row_bottom < g.rows ? row_bottom : g.rows) : T(0);
  const std::int64_t r0 = ceil_nonnegative(top) - 1;
  const std::int64_t r1 = static_cast<std::int64_t>(bottom) + 2;  // floor + 2
  s.row_begin = r0 > 0 ? r0 : 0;
  s.row_end = r1 < g.height ? r1 : g.height;

  // Slab k: value A c + B r + C at pixel centre (r, c), bounded by +-half.
  const T ux[2] = {cs, -sn}, uy[2] = {sn, cs}, half[2] = {hw, hl};
  const T cx0 = g.col0_x - x;  // box-relative plan X of column 0's centres
  const T cy0 = g.row0_y - y;  // box-relative plan Y of row 0's centres
  for (int k = 0; k < 2; ++k) {
    const T a = ux[k] * g.sx;
    const T b = -uy[k] * g.sy;
    const T c = ux[k] * cx0 + uy[k] * cy0;
    // One division per slab; a subnormal a (pixels of 1e-20 m in float) would
    // overflow it, and such a slab is as good as parallel to the rows too.
    const T inv_a = T(1) / a;
    if (std::abs(a) <= std::abs(b) * parallel_threshold<T> || !std::isfinite(inv_a)) {
      // Parallel to the rows: the slab bounds rows; top (smaller r) edge inclusive.
      s.left[k] = T(-1);
      s.right[k] = s.columns + T(1);
      s.slope[k] = T(0);
      auto inside = [&](std::int64_t r) {
        const T v = b * T(r) + c;
        return b > T(0) ? (-half[k] <= v && v < half[k]) : (-half[k] < v && v <= half[k]);
      };
      std::int64_t rb = s.row_begin, re = s.row_end;
      while (rb < re && !inside(rb)) ++rb;
      while (re > rb && !inside(re - 1)) --re;
      s.row_begin = rb;
      s.row_end = re;
      continue;
    }
    // The limits are where the slab value is -half and +half (an infinite limit,
    // an edge beyond 3e38 pixels, still clamps correctly in row_span).
    const T lim_neg = (-half[k] - c) * inv_a;
    const T lim_pos = (half[k] - c) * inv_a;
    s.slope[k] = -b * inv_a;
    s.left[k] = a > T(0) ? lim_neg : lim_pos;
    s.right[k] = a > T(0) ? lim_pos : lim_neg;
  }
  return s;
}

/// Sets up the span stage for box (x, y, yaw, length, width) on a grid. A box wholly
/// outside the grid costs O(1) and comes back empty; one parallel to the rows costs
/// O(its rows) more to apply the row rule exactly. Never inlined, so that every
/// kernel calls the same compiled code (and the same sin and cos).
template <typename T>
PLANVIEW_NOINLINE BoxSpans<T> setup_box_spans(const Box<T>& box, const GridSetup<T>& g) {
  const T hw = box.width / T(2), hl = box.length / T(2);
  // Before any trigonometry: a box whose bounding circle (radius <= hw + hl) misses
  // the grid is empty.
  const T radius = hw + hl;
  if (!(box.x + radius >= g.x0 && box.x - radius <= g.x1 && box.y + radius >= g.y0 && box.y - radius <= g.y1)) {
    BoxSpans<T> s;
    s.columns = g.columns;
    return s;
  }
  T sn, cs;
  fast_sincos(box.yaw, sn, cs);
  return box_spans_oriented(box.x, box.y, hw, hl, sn, cs, g);
}

/// setup_box_spans for a box given by its centre, half sizes and the sine and cosine of
/// its yaw, for callers that have those without the angle (a polyline's segments).
template <typename T>
PLANVIEW_NOINLINE BoxSpans<T> setup_box_spans_oriented(T x, T y, T hw, T hl, T sn, T cs, const GridSetup<T>& g) {
  const T radius = hw + hl;
  if (!(x + radius >= g.x0 && x - radius <= g.x1 && y + radius >= g.y0 && y - radius <= g.y1)) {
    BoxSpans<T> s;
    s.columns = g.columns;
    return s;
  }
  return box_spans_oriented(x, y, hw, hl, sn, cs, g);
}

/// setup_box_spans for a single box and grid (computes the grid constants).
template <typename T>
BoxSpans<T> setup_box_spans(const Box<T>& box, const PlanGrid<T>& grid) {
  return setup_box_spans(box, GridSetup<T>(grid));
}

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END
