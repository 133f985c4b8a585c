// The scalar kernel: the span stage one row at a time. Always present; the
// reference that every SIMD kernel must match bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

#include "planview/detail/config.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/span_fill.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {
namespace scalar {

/// Fills rows [row_begin, row_end) (within the box's own rows) of one set-up box
/// into an H x W channel with the block's value.
template <typename T, typename Out>
void fill_box(const BoxSpans<T>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  for (std::int64_t r = row_begin; r < row_end; ++r) {
    std::int64_t begin, end;
    s.row_span(r, begin, end);
    fill_span(channel + r * width, begin, end, block);
  }
}

/// Stage 1 for boxes order[0, n) (or 0..n when order is null) into out[0, n), one at a time.
template <typename T>
void setup_boxes(const T* boxes_n5, const std::size_t* order, std::size_t n, const GridSetup<T>& g, BoxSpans<T>* out) {
  for (std::size_t k = 0; k < n; ++k) {
    const T* b = boxes_n5 + 5 * (order ? order[k] : k);
    out[k] = setup_box_spans(Box<T>{b[0], b[1], b[2], b[3], b[4]}, g);
  }
}

}  // namespace scalar
}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END
