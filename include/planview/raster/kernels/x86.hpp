// x86-64 SIMD kernels of the span stage: SSE2 (2 rows per step), AVX2 (4) and
// AVX-512 (8). Each evaluates BoxSpans::row_span's formulas lane by lane with the
// same operations in the same order (no FMA; max/min with the same NaN and
// signed-zero behaviour as the scalar ternaries), so the spans are bit-identical
// to the scalar kernel's. Compiled with target attributes, never with -mavx2 for
// the whole translation unit; dispatch.hpp calls them only on CPUs that have them.
#pragma once

#include "planview/detail/config.hpp"

#if PLANVIEW_X86_SIMD

#include <immintrin.h>

#include <cstdint>

#include "planview/raster/box_spans.hpp"
#include "planview/raster/span_fill.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {

namespace sse2 {

/// SSE2 kernel: two rows per step; ceil by truncation (the limits are clamped to [0, W]).
template <typename Out>
PLANVIEW_TARGET("sse2")
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  const __m128d l0 = _mm_set1_pd(s.left[0]), l1 = _mm_set1_pd(s.left[1]);
  const __m128d h0 = _mm_set1_pd(s.right[0]), h1 = _mm_set1_pd(s.right[1]);
  const __m128d k0 = _mm_set1_pd(s.slope[0]), k1 = _mm_set1_pd(s.slope[1]);
  const __m128d zero = _mm_setzero_pd(), cols = _mm_set1_pd(s.columns), one = _mm_set1_pd(1.0);
  const __m128d step = _mm_set1_pd(2.0);
  __m128d rv = _mm_set_pd(double(row_begin + 1), double(row_begin));
  alignas(16) std::int32_t b[4], e[4];
  for (std::int64_t r = row_begin; r < row_end; r += 2, rv = _mm_add_pd(rv, step)) {
    __m128d lo = _mm_max_pd(_mm_add_pd(l0, _mm_mul_pd(k0, rv)), _mm_add_pd(l1, _mm_mul_pd(k1, rv)));
    __m128d hi = _mm_min_pd(_mm_add_pd(h0, _mm_mul_pd(k0, rv)), _mm_add_pd(h1, _mm_mul_pd(k1, rv)));
    lo = _mm_min_pd(_mm_max_pd(lo, zero), cols);
    hi = _mm_max_pd(_mm_min_pd(hi, cols), zero);
    const __m128d lo_t = _mm_cvtepi32_pd(_mm_cvttpd_epi32(lo));
    const __m128d hi_t = _mm_cvtepi32_pd(_mm_cvttpd_epi32(hi));
    lo = _mm_add_pd(lo_t, _mm_and_pd(_mm_cmplt_pd(lo_t, lo), one));
    hi = _mm_add_pd(hi_t, _mm_and_pd(_mm_cmplt_pd(hi_t, hi), one));
    _mm_store_si128(reinterpret_cast<__m128i*>(b), _mm_cvttpd_epi32(lo));
    _mm_store_si128(reinterpret_cast<__m128i*>(e), _mm_cvttpd_epi32(hi));
    const int n = row_end - r < 2 ? int(row_end - r) : 2;
    for (int k = 0; k < n; ++k) fill_span(channel + (r + k) * width, b[k], e[k], block);
  }
}

}  // namespace sse2

namespace avx2 {

/// AVX2 kernel: four rows per step.
template <typename Out>
PLANVIEW_TARGET("avx2")
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  const __m256d l0 = _mm256_set1_pd(s.left[0]), l1 = _mm256_set1_pd(s.left[1]);
  const __m256d h0 = _mm256_set1_pd(s.right[0]), h1 = _mm256_set1_pd(s.right[1]);
  const __m256d k0 = _mm256_set1_pd(s.slope[0]), k1 = _mm256_set1_pd(s.slope[1]);
  const __m256d zero = _mm256_setzero_pd(), cols = _mm256_set1_pd(s.columns);
  const __m256d step = _mm256_set1_pd(4.0);
  const double r0 = double(row_begin);
  __m256d rv = _mm256_set_pd(r0 + 3.0, r0 + 2.0, r0 + 1.0, r0);
  alignas(16) std::int32_t b[4], e[4];
  for (std::int64_t r = row_begin; r < row_end; r += 4, rv = _mm256_add_pd(rv, step)) {
    __m256d lo = _mm256_max_pd(_mm256_add_pd(l0, _mm256_mul_pd(k0, rv)), _mm256_add_pd(l1, _mm256_mul_pd(k1, rv)));
    __m256d hi = _mm256_min_pd(_mm256_add_pd(h0, _mm256_mul_pd(k0, rv)), _mm256_add_pd(h1, _mm256_mul_pd(k1, rv)));
    lo = _mm256_min_pd(_mm256_max_pd(lo, zero), cols);
    hi = _mm256_max_pd(_mm256_min_pd(hi, cols), zero);
    _mm_store_si128(reinterpret_cast<__m128i*>(b),
                    _mm256_cvttpd_epi32(_mm256_round_pd(lo, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)));
    _mm_store_si128(reinterpret_cast<__m128i*>(e),
                    _mm256_cvttpd_epi32(_mm256_round_pd(hi, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)));
    const int n = row_end - r < 4 ? int(row_end - r) : 4;
    for (int k = 0; k < n; ++k) fill_span(channel + (r + k) * width, b[k], e[k], block);
  }
}

}  // namespace avx2

namespace avx512 {

// GCC 12's _mm512_cvttpd_epi32 reads an undefined placeholder (harmless), which
// -Wmaybe-uninitialized reports at every instantiation.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

/// AVX-512 kernel: eight rows per step.
template <typename Out>
PLANVIEW_TARGET("avx512f")
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  const __m512d l0 = _mm512_set1_pd(s.left[0]), l1 = _mm512_set1_pd(s.left[1]);
  const __m512d h0 = _mm512_set1_pd(s.right[0]), h1 = _mm512_set1_pd(s.right[1]);
  const __m512d k0 = _mm512_set1_pd(s.slope[0]), k1 = _mm512_set1_pd(s.slope[1]);
  const __m512d zero = _mm512_setzero_pd(), cols = _mm512_set1_pd(s.columns);
  const __m512d step = _mm512_set1_pd(8.0);
  const double r0 = double(row_begin);
  __m512d rv = _mm512_set_pd(r0 + 7.0, r0 + 6.0, r0 + 5.0, r0 + 4.0, r0 + 3.0, r0 + 2.0, r0 + 1.0, r0);
  alignas(32) std::int32_t b[8], e[8];
  for (std::int64_t r = row_begin; r < row_end; r += 8, rv = _mm512_add_pd(rv, step)) {
    __m512d lo = _mm512_max_pd(_mm512_add_pd(l0, _mm512_mul_pd(k0, rv)), _mm512_add_pd(l1, _mm512_mul_pd(k1, rv)));
    __m512d hi = _mm512_min_pd(_mm512_add_pd(h0, _mm512_mul_pd(k0, rv)), _mm512_add_pd(h1, _mm512_mul_pd(k1, rv)));
    lo = _mm512_min_pd(_mm512_max_pd(lo, zero), cols);
    hi = _mm512_max_pd(_mm512_min_pd(hi, cols), zero);
    _mm256_store_si256(reinterpret_cast<__m256i*>(b),
                       _mm512_cvttpd_epi32(_mm512_roundscale_pd(lo, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)));
    _mm256_store_si256(reinterpret_cast<__m256i*>(e),
                       _mm512_cvttpd_epi32(_mm512_roundscale_pd(hi, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)));
    const int n = row_end - r < 8 ? int(row_end - r) : 8;
    for (int k = 0; k < n; ++k) fill_span(channel + (r + k) * width, b[k], e[k], block);
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace avx512

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
