// The scalar kernel: the span stage one row at a time. Always present; the
// reference that every SIMD kernel must match bit for bit.
#pragma once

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

}  // namespace scalar
}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END
