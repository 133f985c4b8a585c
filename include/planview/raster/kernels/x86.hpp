// x86-64 SIMD kernels of the span stage: SSE2 (2 rows per step), AVX2 (4) and
// AVX-512 (4, with masked stores). Each evaluates BoxSpans::row_span's formulas lane by lane with the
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

/// BoxSpans::row_span for four rows at a time (AVX2): the same operations in the same
/// order as the scalar formulas, so the limits are bit-identical. Shared by the AVX2 and
/// AVX-512 kernels, which differ only in how they store the spans.
struct FourRowSpans {
  __m256d l0, l1, h0, h1, k0, k1, cols, rv;

  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE FourRowSpans(const BoxSpans<double>& s, std::int64_t row_begin) {
    l0 = _mm256_set1_pd(s.left[0]), l1 = _mm256_set1_pd(s.left[1]);
    h0 = _mm256_set1_pd(s.right[0]), h1 = _mm256_set1_pd(s.right[1]);
    k0 = _mm256_set1_pd(s.slope[0]), k1 = _mm256_set1_pd(s.slope[1]);
    cols = _mm256_set1_pd(s.columns);
    const double r0 = double(row_begin);
    rv = _mm256_set_pd(r0 + 3.0, r0 + 2.0, r0 + 1.0, r0);
  }

  /// The column limits [b, e) of the current four rows (lane k: row r + k), clamped to [0, W].
  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void limits(__m128i& b, __m128i& e) const {
    const __m256d zero = _mm256_setzero_pd();
    __m256d lo = _mm256_max_pd(_mm256_add_pd(l0, _mm256_mul_pd(k0, rv)), _mm256_add_pd(l1, _mm256_mul_pd(k1, rv)));
    __m256d hi = _mm256_min_pd(_mm256_add_pd(h0, _mm256_mul_pd(k0, rv)), _mm256_add_pd(h1, _mm256_mul_pd(k1, rv)));
    lo = _mm256_min_pd(_mm256_max_pd(lo, zero), cols);
    hi = _mm256_max_pd(_mm256_min_pd(hi, cols), zero);
    b = _mm256_cvttpd_epi32(_mm256_round_pd(lo, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
    e = _mm256_cvttpd_epi32(_mm256_round_pd(hi, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
  }

  /// The same limits, stored to b[0, 4) and e[0, 4).
  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void limits(std::int32_t* b, std::int32_t* e) const {
    __m128i vb, ve;
    limits(vb, ve);
    _mm_store_si128(reinterpret_cast<__m128i*>(b), vb);
    _mm_store_si128(reinterpret_cast<__m128i*>(e), ve);
  }

  /// Moves on to the next four rows.
  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void next() { rv = _mm256_add_pd(rv, _mm256_set1_pd(4.0)); }
};

/// 64 bytes 0xFF then 64 bytes 0: loadu(window_mask + 64 - n) and loadu(window_mask + 96 - n)
/// are the masks of the first n bytes (0 <= n <= 64) of a 64-byte window's two halves.
alignas(64) inline constexpr unsigned char window_mask[128] = {
    255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255,
    255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255,
    255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255, 255};

/// Sets row[begin, end) (end - begin <= 64, begin + 64 <= the row's length) of a one-byte
/// channel whose bytes there are 0 or value, without a branch on the span's length: the
/// 64-byte window at begin is OR-ed with value under the span's mask. The bytes outside
/// the span are rewritten unchanged, all within the row.
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE void or_window(unsigned char* row, std::int64_t begin, std::int64_t end, __m256i value) {
  const std::int64_t n = end > begin ? end - begin : 0;
  const __m256i m0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(window_mask + 64 - n));
  const __m256i m1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(window_mask + 96 - n));
  __m256i* p = reinterpret_cast<__m256i*>(row + begin);
  _mm256_storeu_si256(p, _mm256_or_si256(_mm256_loadu_si256(p), _mm256_and_si256(m0, value)));
  _mm256_storeu_si256(p + 1, _mm256_or_si256(_mm256_loadu_si256(p + 1), _mm256_and_si256(m1, value)));
}

/// AVX2 kernel: four rows per step. For one-byte outputs a row's span of up to 64
/// pixels that ends 64 or more bytes before the row's end is written by or_window
/// (no branch on its length, which mispredicts on rotated boxes); the caller
/// guarantees those pixels hold 0 or the block's value (render_frame zeroes first).
template <typename Out>
PLANVIEW_TARGET("avx2")
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  FourRowSpans spans(s, row_begin);
  alignas(16) std::int32_t b[4], e[4];
  for (std::int64_t r = row_begin; r < row_end; r += 4, spans.next()) {
    spans.limits(b, e);
    const int n = row_end - r < 4 ? int(row_end - r) : 4;
    if constexpr (sizeof(Out) == 1) {
      const __m256i value = _mm256_load_si256(reinterpret_cast<const __m256i*>(block.bytes));
      for (int k = 0; k < n; ++k) {
        unsigned char* row = reinterpret_cast<unsigned char*>(channel + (r + k) * width);
        if (e[k] - b[k] <= 64 && b[k] + 64 <= width)
          or_window(row, b[k], e[k], value);
        else
          fill_span(channel + (r + k) * width, b[k], e[k], block);
      }
    } else {
      for (int k = 0; k < n; ++k) fill_span(channel + (r + k) * width, b[k], e[k], block);
    }
  }
}

}  // namespace avx2

namespace avx512 {

PLANVIEW_AVX512_WARNINGS_BEGIN

/// fill_box for one-byte outputs: each step computes its four rows' store masks and
/// offsets together in vector registers, then writes each row with one 64-byte masked
/// store. There is no branch on a span's length or emptiness, nor on how many of the
/// four rows lie before row_end (rows past it get mask 0): those branches mispredicted
/// at the ends of every box. A step with a span longer than 64 bytes stores row by row.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE void fill_box_bytes(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end,
                                           unsigned char* channel, std::int64_t width, __m512i value) {
  avx2::FourRowSpans spans(s, row_begin);
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0), one = _mm256_set1_epi64x(1), full = _mm256_set1_epi64x(64);
  __m256i row_offset =
      _mm256_add_epi64(_mm256_set1_epi64x(row_begin * width), _mm256_set_epi64x(3 * width, 2 * width, width, 0));
  const __m256i step = _mm256_set1_epi64x(4 * width);
  alignas(32) std::uint64_t masks[4], offsets[4];
  for (std::int64_t r = row_begin; r < row_end; r += 4, spans.next(), row_offset = _mm256_add_epi64(row_offset, step)) {
    __m128i b, e;
    spans.limits(b, e);
    const __m256i length = _mm256_cvtepi32_epi64(_mm_max_epi32(_mm_sub_epi32(e, b), _mm_setzero_si128()));
    // Rows past row_end: mask 0 and offset 0 (the channel's first byte, never written).
    const __m256i live = _mm256_cmpgt_epi64(_mm256_set1_epi64x(row_end - r), lane);
    const __m256i offset = _mm256_and_si256(_mm256_add_epi64(row_offset, _mm256_cvtepi32_epi64(b)), live);
    _mm256_store_si256(reinterpret_cast<__m256i*>(offsets), offset);
    if (_mm256_movemask_pd(_mm256_castsi256_pd(_mm256_and_si256(_mm256_cmpgt_epi64(length, full), live)))) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(masks), _mm256_and_si256(length, live));  // lengths here
      for (int k = 0; k < 4; ++k) {
        unsigned char* p = channel + offsets[k];
        std::uint64_t bytes = masks[k];
        for (; bytes > 64; p += 64, bytes -= 64) _mm512_storeu_si512(p, value);
        _mm512_mask_storeu_epi8(p, _bzhi_u64(~0ull, unsigned(bytes)), value);
      }
      continue;
    }
    // (1 << n) - 1 is the mask of the first n bytes; n = 64 shifts out to 0, giving all ones.
    _mm256_store_si256(reinterpret_cast<__m256i*>(masks),
                       _mm256_and_si256(_mm256_sub_epi64(_mm256_sllv_epi64(one, length), one), live));
    _mm512_mask_storeu_epi8(channel + offsets[0], masks[0], value);
    _mm512_mask_storeu_epi8(channel + offsets[1], masks[1], value);
    _mm512_mask_storeu_epi8(channel + offsets[2], masks[2], value);
    _mm512_mask_storeu_epi8(channel + offsets[3], masks[3], value);
  }
}

/// The AVX-512 kernel: the AVX2 kernel's row arithmetic (four rows per step, which
/// measured faster than eight on short boxes), with each span written by 64-byte
/// masked stores (AVX-512BW): one store for a span of up to 64 bytes, with no branch
/// on its length and no byte outside the span touched.
template <typename Out>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
void fill_box(const BoxSpans<double>& s, std::int64_t row_begin, std::int64_t row_end, Out* channel, std::int64_t width,
              const ConstantBlock<Out>& block) {
  // 64 bytes of the value: the block repeated; every span starts on an element boundary.
  const __m512i value = _mm512_broadcast_i64x4(_mm256_load_si256(reinterpret_cast<const __m256i*>(block.bytes)));
  if constexpr (sizeof(Out) == 1) {
    fill_box_bytes(s, row_begin, row_end, reinterpret_cast<unsigned char*>(channel), width, value);
    return;
  }
  avx2::FourRowSpans spans(s, row_begin);
  alignas(16) std::int32_t b[4], e[4];
  for (std::int64_t r = row_begin; r < row_end; r += 4, spans.next()) {
    spans.limits(b, e);
    const int n = row_end - r < 4 ? int(row_end - r) : 4;
    for (int k = 0; k < n; ++k) {
      unsigned char* p = reinterpret_cast<unsigned char*>(channel + (r + k) * width + b[k]);
      std::int64_t bytes = e[k] > b[k] ? std::int64_t(e[k] - b[k]) * std::int64_t(sizeof(Out)) : 0;
      // The mask keeps every store inside the span (an empty span's mask is 0: no byte written).
      for (; bytes > 64; p += 64, bytes -= 64) _mm512_storeu_si512(p, value);
      _mm512_mask_storeu_epi8(p, _bzhi_u64(~0ull, unsigned(bytes)), value);
    }
  }
}

PLANVIEW_AVX512_WARNINGS_END

}  // namespace avx512

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
