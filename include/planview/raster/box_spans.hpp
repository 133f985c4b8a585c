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
#include "planview/grid.hpp"

namespace planview {
namespace detail {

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
    begin = static_cast<std::int64_t>(std::ceil(lo));
    end = static_cast<std::int64_t>(std::ceil(hi));
  }
};

/// Slopes below this fraction of the row coefficient count as parallel to the rows:
/// the edge then moves less than 1e-20 rows per column, and the division stays finite.
template <typename T>
constexpr T parallel_threshold = T(1e-20);

/// Sets up the span stage for box (x, y, yaw, length, width) on grid. A box wholly
/// outside the grid costs O(1) and comes back empty; one parallel to the rows costs
/// O(its rows) more to apply the row rule exactly.
template <typename T>
BoxSpans<T> setup_box_spans(const Box<T>& box, const PlanGrid<T>& grid) {
  BoxSpans<T> s;
  s.columns = T(grid.width);
  const T sx = grid.pixel_width(), sy = grid.pixel_height();
  const T cs = std::cos(box.yaw), sn = std::sin(box.yaw);
  const T hw = box.width / T(2), hl = box.length / T(2);

  // Conservative row range from the box's extent in Y (one spare row each side).
  const T extent_y = std::abs(sn) * hw + std::abs(cs) * hl;
  const T extent_x = std::abs(cs) * hw + std::abs(sn) * hl;
  if (!(box.x + extent_x >= grid.x0 && box.x - extent_x <= grid.x1 && box.y + extent_y >= grid.y0 &&
        box.y - extent_y <= grid.y1))
    return s;  // wholly outside (or NaN): empty
  const T row_top = (grid.y1 - (box.y + extent_y)) / sy - T(0.5);
  const T row_bottom = (grid.y1 - (box.y - extent_y)) / sy - T(0.5);
  const T rows = T(grid.height);
  std::int64_t r0 = static_cast<std::int64_t>(std::ceil(std::max(row_top, T(0)))) - 1;
  std::int64_t r1 = static_cast<std::int64_t>(std::floor(std::min(row_bottom, rows))) + 2;
  s.row_begin = std::max<std::int64_t>(r0, 0);
  s.row_end = std::min<std::int64_t>(r1, grid.height);

  // Slab k: value A c + B r + C at pixel centre (r, c), bounded by +-half.
  const T ux[2] = {cs, -sn}, uy[2] = {sn, cs}, half[2] = {hw, hl};
  const T cx0 = grid.x0 + T(0.5) * sx - box.x;  // plan X of column 0's centre, box-relative
  const T cy0 = grid.y1 - T(0.5) * sy - box.y;  // plan Y of row 0's centre, box-relative
  for (int k = 0; k < 2; ++k) {
    const T a = ux[k] * sx;
    const T b = -uy[k] * sy;
    const T c = ux[k] * cx0 + uy[k] * cy0;
    if (std::abs(a) <= std::abs(b) * parallel_threshold<T>) {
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
    const T slope = -b / a;
    const T lim_neg = (-half[k] - c) / a;  // where the slab value is -half
    const T lim_pos = (half[k] - c) / a;   // where it is +half
    s.slope[k] = slope;
    s.left[k] = a > T(0) ? lim_neg : lim_pos;
    s.right[k] = a > T(0) ? lim_pos : lim_neg;
  }
  return s;
}

}  // namespace detail
}  // namespace planview
