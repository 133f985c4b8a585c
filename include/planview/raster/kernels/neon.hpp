// AArch64 NEON kernel of the span stage: four rows per step in two float64x2
// registers. It evaluates BoxSpans::row_span's formulas lane by lane with the same
// operations in the same order (no FMA), so its spans are bit-identical to the
// scalar kernel's. NEON's own vmaxq/vminq return NaN for a NaN operand, unlike the
// scalar ternaries, so max and min are written as compare-and-select instead.
#pragma once

#include "planview/detail/config.hpp"

#if PLANVIEW_ARM_NEON

#include <arm_neon.h>

#include <cstdint>

#include "planview/raster/box_spans.hpp"
#include "planview/raster/span_fill.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {
namespace neon {

/// a > b ? a : b, lane by lane (the scalar kernel's max, NaN and -0 included).
PLANVIEW_ALWAYS_INLINE float64x2_t select_greater(float64x2_t a, float64x2_t b) {
  return vbslq_f64(vcgtq_f64(a, b), a, b);
}

/// a < b ? a : b, lane by lane.
PLANVIEW_ALWAYS_INLINE float64x2_t select_less(float64x2_t a, float64x2_t b) {
  return vbslq_f64(vcltq_f64(a, b), a, b);
}

/// The clamped column limits [begin, end) of the two rows in rv, as integers.
PLANVIEW_ALWAYS_INLINE void two_row_spans(const BoxSpans<double>& s, float64x2_t rv, std::int64_t* begin,
                                          std::int64_t* end) {
  const float64x2_t l0 = vdupq_n_f64(s.left[0]), l1 = vdupq_n_f64(s.left[1]);
  const float64x2_t h0 = vdupq_n_f64(s.right[0]), h1 = vdupq_n_f64(s.right[1]);
  const float64x2_t k0 = vdupq_n_f64(s.slope[0]), k1 = vdupq_n_f64(s.slope[1]);
  const float64x2_t zero = vdupq_n_f64(0.0), cols = vdupq_n_f64(s.columns);
  float64x2_t lo = select_greater(vaddq_f64(l0, vmulq_f64(k0, rv)), vaddq_f64(l1, vmulq_f64(k1, rv)));
  float64x2_t hi = select_less(vaddq_f64(h0, vmulq_f64(k0, rv)), vaddq_f64(h1, vmulq_f64(k1, rv)));
  lo = select_less(select_greater(lo, zero), cols);
  hi = select_greater(select_less(hi, cols), zero);
  // The limits lie in [0, W] (W < 2^31): rounding up then converting is exactly ceil.
  vst1q_s64(begin, vcvtq_s64_f64(vrndpq_f64(lo)));
  vst1q_s64(end, vcvtq_s64_f64(vrndpq_f64(hi)));
}

/// NEON kernel: fills rows [row_begin, row_end) of one set-up box, four rows per step.
template <typename Out>
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  const double r0 = double(row_begin);
  const double first_rows[2] = {r0, r0 + 1.0};
  float64x2_t rv_a = vld1q_f64(first_rows);
  float64x2_t rv_b = vaddq_f64(rv_a, vdupq_n_f64(2.0));
  const float64x2_t step = vdupq_n_f64(4.0);
  std::int64_t b[4], e[4];
  for (std::int64_t r = row_begin; r < row_end; r += 4) {
    two_row_spans(s, rv_a, b, e);
    two_row_spans(s, rv_b, b + 2, e + 2);
    rv_a = vaddq_f64(rv_a, step);
    rv_b = vaddq_f64(rv_b, step);
    const int n = row_end - r < 4 ? int(row_end - r) : 4;
    for (int k = 0; k < n; ++k) fill_span(channel + (r + k) * width, b[k], e[k], block);
  }
}

}  // namespace neon
}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_ARM_NEON
