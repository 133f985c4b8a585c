// Per-box values: each box writes its own value (speed, height, instance id, score)
// instead of 1, composited by max or by overwrite in input order.
//
// The pixels a box covers are exactly those of render_boxes (the same span stage,
// box_spans.hpp); the boxes are drawn one after another in input order, so
// "overwrite" means the last box covering a pixel wins.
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

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/render.hpp"
#include "planview/views.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

/// How per-box values combine where boxes of one class overlap.
enum class ValueCombine {
  max,        ///< the largest value wins (the background is 0, so values <= 0 never show)
  overwrite,  ///< the last box in input order wins
};

/// Throws std::invalid_argument (naming `values`) unless every value is finite and
/// representable in Out: integers in [0, 255] for uint8_t, 0 or 1 for bool, within
/// float's range for float (rounded to nearest), any finite value for double.
template <typename Out, typename V>
void check_values(const V* values, std::size_t n) {
  if (n > 0 && values == nullptr) throw std::invalid_argument("values: null pointer with n > 0");
  for (std::size_t i = 0; i < n; ++i) {
    const V v = values[i];
    const std::string at = " at " + std::to_string(i);
    if (!std::isfinite(v)) throw std::invalid_argument("values: not finite" + at);
    if (std::is_same<Out, bool>::value) {
      if (!(v == V(0) || v == V(1))) throw std::invalid_argument("values: a bool output takes 0 or 1 only" + at);
    } else if (std::is_integral<Out>::value) {
      if (!(v >= V(0) && v <= V(std::numeric_limits<Out>::max()) && v == std::floor(v)))
        throw std::invalid_argument("values: not an integer in [0, " +
                                    std::to_string(int(std::numeric_limits<Out>::max())) + "] for this output" + at);
    } else if (std::abs(v) > V(std::numeric_limits<Out>::max())) {
      throw std::invalid_argument("values: outside the output type's range" + at);
    }
  }
}

/// Renders n boxes into out (C x H x W, zeroed first) with box i writing values[i]
/// (converted to Out) on the pixels render_boxes would set, combined by `combine`.
/// Preconditions: those of check_render_args and check_values, checked before
/// anything is written. No heap allocation, except one temporary buffer of turned
/// boxes when grid.ego_heading != 0 (views.hpp).
template <typename T, typename Class, typename Out, typename V>
void render_box_values(const T* boxes_n5, const Class* classes, const V* values, std::size_t n, const PlanGrid<T>& grid,
                       int num_classes, Out* out, ValueCombine combine = ValueCombine::max) {
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  check_values<Out>(values, n);
  if (combine != ValueCombine::max && combine != ValueCombine::overwrite)
    throw std::invalid_argument("combine: unknown value");
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_box_values(turned.data(), classes, values, n, turned.grid, num_classes, out, combine);
    return;
  }
  const std::int64_t plane = grid.num_pixels(), width = grid.width;
  detail::zero_output(out, plane * num_classes);
  const detail::GridSetup<T> g(grid);
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    const detail::BoxSpans<T> s = detail::setup_box_spans(Box<T>{b[0], b[1], b[2], b[3], b[4]}, g);
    Out* channel = out + plane * static_cast<std::int64_t>(classes[i]);
    const Out value = static_cast<Out>(values[i]);
    for (std::int64_t r = s.row_begin; r < s.row_end; ++r) {
      std::int64_t begin, end;
      s.row_span(r, begin, end);
      Out* row = channel + r * width;
      if (combine == ValueCombine::overwrite) {
        for (std::int64_t c = begin; c < end; ++c) row[c] = value;
      } else {
        for (std::int64_t c = begin; c < end; ++c) row[c] = row[c] < value ? value : row[c];
      }
    }
  }
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
