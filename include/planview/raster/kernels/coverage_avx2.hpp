// AVX2 kernels of the coverage path: a box's rows with its four edges in the four
// lanes (coverage_box.hpp's draw_coverage_rows, without branching on which edges a
// row meets), and the uint8 conversion eight pixels at a time. They evaluate the
// scalar kernels' formulas (ScalarCoverageKernels) lane by lane with the same
// operations in the same order (no FMA; min/max where the scalar code has the
// equivalent ternaries), so the output is bit-identical. Compiled with target
// attributes, never with -mavx2 for the whole translation unit; coverage.hpp calls
// them only on CPUs that have AVX2, and for uint8 outputs only (on float outputs
// they measured slower than the scalar kernels, BENCHMARKS.md).
#pragma once

#include "planview/detail/config.hpp"

#if PLANVIEW_X86_SIMD

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "planview/raster/coverage_box.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {
namespace avx2 {

/// The sum ((t0 + t1) + t2) + t3 of the lanes, in lane order.
PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE double sum_in_order(__m256d t) {
  const __m128d lo = _mm256_castpd256_pd128(t), hi = _mm256_extractf128_pd(t, 1);
  __m128d s = _mm_add_sd(lo, _mm_unpackhi_pd(lo, lo));
  s = _mm_add_sd(s, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(hi, hi)));
}
/// The smallest and the largest lane.
PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE double lane_min(__m256d v) {
  const __m128d m = _mm_min_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_min_sd(m, _mm_unpackhi_pd(m, m)));
}
PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE double lane_max(__m256d v) {
  const __m128d m = _mm_max_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_max_sd(m, _mm_unpackhi_pd(m, m)));
}

/// ScalarCoverageKernels::draw_rows (draw_coverage_rows) with the four edges in the
/// four lanes, without branching on which pieces a row has: each row's pieces are
/// clipped lane by lane with the scalar code's operations (max/min for its
/// ternaries); an edge that misses the row becomes a piece of height +0 with
/// c0 = c1 = +inf, which adds +0 to every column (no value > 0 changes, and only
/// values > 0 are written), so the sums run over the same terms in the same order.
/// A partial pixel evaluates mean_clamp01 for the four pieces at once (all branches,
/// one division: (a - 0.5) / (a - b) as (2 (a - 0.5)) / (2 (a - b)), the same
/// correctly rounded quotient) and sums them in edge order.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
void draw_coverage_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents) {
  r_begin = std::max(r_begin, q.row_begin);
  r_end = std::min(r_end, q.row_end);
  if (r_begin >= r_end || c_begin >= c_end) return;
  if (!(q.umax > double(c_begin) && q.umin < double(c_end))) return;
  // Edge k runs from corner k to corner k + 1 (lane k).
  const __m256d vk = _mm256_loadu_pd(q.v), uk = _mm256_loadu_pd(q.u), slope = _mm256_loadu_pd(q.slope);
  const __m256d vn = _mm256_permute4x64_pd(vk, 0x39), un = _mm256_permute4x64_pd(uk, 0x39);  // lanes 1, 2, 3, 0
  const __m256d down = _mm256_cmp_pd(vn, vk, _CMP_GT_OQ);
  const __m256d sloped = _mm256_cmp_pd(vk, vn, _CMP_NEQ_UQ);  // vk != vn
  const __m256d v_lo = _mm256_blendv_pd(vn, vk, down), v_hi = _mm256_blendv_pd(vk, vn, down);
  const __m256d u_at_lo = _mm256_blendv_pd(un, uk, down), u_at_hi = _mm256_blendv_pd(uk, un, down);
  const double cbd = double(c_begin), ced = double(c_end);
  const __m256d cb = _mm256_set1_pd(cbd), ce = _mm256_set1_pd(ced);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d two = _mm256_set1_pd(2.0), inf = _mm256_set1_pd(HUGE_VAL), ninf = _mm256_set1_pd(-HUGE_VAL);
  for (std::int64_t r = r_begin; r < r_end; ++r) {
    const __m256d top = _mm256_set1_pd(double(r)), bottom = _mm256_add_pd(top, one);
    const __m256d lo = _mm256_max_pd(v_lo, top);     // v_lo > top ? v_lo : top
    const __m256d hi = _mm256_min_pd(v_hi, bottom);  // v_hi < bottom ? v_hi : bottom
    const __m256d valid = _mm256_and_pd(sloped, _mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (_mm256_movemask_pd(valid) == 0) continue;
    const __m256d u_lo = _mm256_blendv_pd(_mm256_add_pd(uk, _mm256_mul_pd(_mm256_sub_pd(lo, vk), slope)), u_at_lo,
                                          _mm256_cmp_pd(lo, v_lo, _CMP_EQ_OQ));
    const __m256d u_hi = _mm256_blendv_pd(_mm256_add_pd(uk, _mm256_mul_pd(_mm256_sub_pd(hi, vk), slope)), u_at_hi,
                                          _mm256_cmp_pd(hi, v_hi, _CMP_EQ_OQ));
    const __m256d h = _mm256_and_pd(_mm256_blendv_pd(_mm256_sub_pd(lo, hi), _mm256_sub_pd(hi, lo), down), valid);
    const __m256d umin = _mm256_min_pd(u_lo, u_hi);  // u_lo < u_hi ? u_lo : u_hi
    const __m256d umax = _mm256_max_pd(u_hi, u_lo);  // u_lo < u_hi ? u_hi : u_lo
    const __m256d lo_u = _mm256_blendv_pd(cb, _mm256_min_pd(umin, ce), _mm256_cmp_pd(umin, cb, _CMP_GT_OQ));
    const __m256d hi_u = _mm256_blendv_pd(cb, _mm256_min_pd(umax, ce), _mm256_cmp_pd(umax, cb, _CMP_GT_OQ));
    const __m256d c0r = _mm256_round_pd(lo_u, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);     // >= 0: floor
    const __m256d c1r = _mm256_round_pd(hi_u, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);  // ceil
    const __m256d c0 = _mm256_blendv_pd(inf, c0r, valid), c1 = _mm256_blendv_pd(inf, c1r, valid);
    const __m256d valid_down = _mm256_and_pd(valid, down), valid_up = _mm256_andnot_pd(down, valid);
    const std::int64_t cmin = std::int64_t(std::min(ced, lane_min(c0)));
    const std::int64_t cmax = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid))));
    if (cmin >= cmax) continue;
    const std::int64_t full_begin = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid_down))));
    const std::int64_t full_end = std::int64_t(std::min(ced, lane_min(_mm256_blendv_pd(inf, c0r, valid_up))));
    const double height = sum_in_order(_mm256_and_pd(h, valid_down));  // (0 + h) for each left piece, in order
    Acc* row = base + (r - r_origin) * stride - c_origin;
    if (extents) extents[r - r_origin].add(cmin, cmax);
    auto partial = [&](std::int64_t from, std::int64_t to) {
      for (std::int64_t c = from; c < to; ++c) {
        const __m256d cv = _mm256_set1_pd(double(c)), right = _mm256_set1_pd(double(c) + 1);
        const __m256d ua = _mm256_sub_pd(right, umin), ub = _mm256_sub_pd(right, umax);  // mean_clamp01's a, b
        const __m256d b_nonneg = _mm256_cmp_pd(ub, zero, _CMP_GE_OQ);
        const __m256d a_le1 = _mm256_cmp_pd(ua, one, _CMP_LE_OQ);
        const __m256d rr = _mm256_sub_pd(one, ub);
        // Numerators over 2 (a - b): r^2 (b >= 0, a > 1), a^2 (b < 0, a <= 1), 2 (a - 0.5) (b < 0, a > 1).
        const __m256d num_neg =
            _mm256_blendv_pd(_mm256_mul_pd(_mm256_sub_pd(ua, half), two), _mm256_mul_pd(ua, ua), a_le1);
        const __m256d num = _mm256_blendv_pd(num_neg, _mm256_mul_pd(rr, rr), b_nonneg);
        const __m256d qt = _mm256_div_pd(num, _mm256_mul_pd(two, _mm256_sub_pd(ua, ub)));
        const __m256d m_nonneg =
            _mm256_blendv_pd(_mm256_sub_pd(one, qt), _mm256_mul_pd(half, _mm256_add_pd(ua, ub)), a_le1);
        __m256d m = _mm256_blendv_pd(qt, m_nonneg, b_nonneg);
        m = _mm256_blendv_pd(m, one, _mm256_cmp_pd(ub, one, _CMP_GE_OQ));
        m = _mm256_blendv_pd(m, zero, _mm256_cmp_pd(ua, zero, _CMP_LE_OQ));
        __m256d t = _mm256_mul_pd(h, m);
        t = _mm256_blendv_pd(t, h, _mm256_cmp_pd(cv, c1, _CMP_GE_OQ));
        t = _mm256_blendv_pd(t, zero, _mm256_cmp_pd(cv, c0, _CMP_LT_OQ));
        const double a = sum_in_order(t);
        if (a > 0) op(row[c], a < 1 ? a : 1.0);
      }
    };
    const std::int64_t ib = std::min(std::max(full_begin, cmin), cmax);
    const std::int64_t ie = std::min(std::max(full_end, ib), cmax);
    if (ie > ib) {
      partial(cmin, ib);
      op.fill(row + ib, ie - ib, height < 1 ? height : 1.0);
      partial(ie, cmax);
    } else {
      partial(cmin, cmax);
    }
  }
}

/// dst[x] = round(255 * src[x]) (as src[x] * 255 + 0.5, truncated) for x in [lo, hi), eight per step.
PLANVIEW_TARGET("avx2")
inline void coverage_store_u8(std::uint8_t* dst, const double* src, std::int64_t lo, std::int64_t hi) {
  const __m256d scale = _mm256_set1_pd(255.0), half = _mm256_set1_pd(0.5);
  std::int64_t x = lo;
  for (; x + 8 <= hi; x += 8) {
    const __m128i i0 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(src + x), scale), half));
    const __m128i i1 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(src + x + 4), scale), half));
    const __m128i w = _mm_packus_epi32(i0, i1);  // values in [0, 255]: no saturation
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + x), _mm_packus_epi16(w, w));
  }
  for (; x < hi; ++x) dst[x] = static_cast<std::uint8_t>(src[x] * 255.0 + 0.5);
}

}  // namespace avx2

/// The AVX2 kernels of the coverage path (used by the avx2 and avx512 backends).
struct Avx2CoverageKernels {
  template <typename Acc, typename Op>
  static void draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr) {
    avx2::draw_coverage_rows<Acc, Op>(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op, extents);
  }
  static void store_u8(std::uint8_t* dst, const double* src, std::int64_t lo, std::int64_t hi) {
    avx2::coverage_store_u8(dst, src, lo, hi);
  }
};

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
