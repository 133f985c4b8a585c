// AVX2 kernels of the coverage path: the partial pixels of a row four columns at a
// time, and the uint8 conversion eight pixels at a time. They evaluate
// ScalarCoverageKernels' formulas (coverage_box.hpp) lane by lane with the same
// operations in the same order (no FMA; min/max with the scalar ternaries' NaN
// behaviour), so the output is bit-identical to the scalar kernels'. Compiled with
// target attributes, never with -mavx2 for the whole translation unit; coverage.hpp
// calls them only on CPUs that have AVX2.
#pragma once

#include "planview/detail/config.hpp"

#if PLANVIEW_X86_SIMD

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "planview/raster/coverage_box.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {
namespace avx2 {

/// The exact coverage of columns [from, to) of one row with pieces p[0, np),
/// combined into row with op where it is > 0 (columns [from, limit) of the row are
/// this call's to read and rewrite): ScalarCoverageKernels::partial, four
/// columns per step. mean_clamp01's five branches are all evaluated and blended,
/// with one division: (a - 0.5) / (a - b) is computed as (2 (a - 0.5)) / (2 (a - b)),
/// the same correctly rounded quotient (scaling by 2 is exact). Columns whose piece
/// adds nothing add +0.0, which changes no value > 0 (only pixels with a > 0 are written).
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE void coverage_partial(const CoveragePiece* p, int np, std::int64_t from, std::int64_t to,
                                             std::int64_t limit, Acc* row, Op) {
  static_assert(std::is_same<Acc, float>::value || std::is_same<Acc, double>::value, "float or double rows");
  constexpr bool sum = std::is_same<Op, CombineSum>::value;
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d two = _mm256_set1_pd(2.0), lanes = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  const __m256d end = _mm256_set1_pd(double(to));
  for (std::int64_t c = from; c < to; c += 4) {
    const __m256d cv = _mm256_add_pd(_mm256_set1_pd(double(c)), lanes);  // exact: integers < 2^53
    const __m256d right = _mm256_add_pd(cv, one);
    __m256d a = zero;
    for (int i = 0; i < np; ++i) {
      const __m256d ua = _mm256_sub_pd(right, _mm256_set1_pd(p[i].umin));  // mean_clamp01's a
      const __m256d ub = _mm256_sub_pd(right, _mm256_set1_pd(p[i].umax));  // and b
      const __m256d b_nonneg = _mm256_cmp_pd(ub, zero, _CMP_GE_OQ);
      const __m256d a_le1 = _mm256_cmp_pd(ua, one, _CMP_LE_OQ);
      const __m256d r = _mm256_sub_pd(one, ub);
      // Numerators over 2 (a - b): r^2 (b >= 0, a > 1), a^2 (b < 0, a <= 1), 2 (a - 0.5) (b < 0, a > 1).
      const __m256d num_neg =
          _mm256_blendv_pd(_mm256_mul_pd(_mm256_sub_pd(ua, half), two), _mm256_mul_pd(ua, ua), a_le1);
      const __m256d num = _mm256_blendv_pd(num_neg, _mm256_mul_pd(r, r), b_nonneg);
      const __m256d q = _mm256_div_pd(num, _mm256_mul_pd(two, _mm256_sub_pd(ua, ub)));
      const __m256d m_nonneg =
          _mm256_blendv_pd(_mm256_sub_pd(one, q), _mm256_mul_pd(half, _mm256_add_pd(ua, ub)), a_le1);
      __m256d m = _mm256_blendv_pd(q, m_nonneg, b_nonneg);
      m = _mm256_blendv_pd(m, one, _mm256_cmp_pd(ub, one, _CMP_GE_OQ));
      m = _mm256_blendv_pd(m, zero, _mm256_cmp_pd(ua, zero, _CMP_LE_OQ));
      const __m256d h = _mm256_set1_pd(p[i].h);
      __m256d t = _mm256_mul_pd(h, m);
      t = _mm256_blendv_pd(t, h, _mm256_cmp_pd(cv, _mm256_set1_pd(double(p[i].c1)), _CMP_GE_OQ));
      t = _mm256_blendv_pd(t, zero, _mm256_cmp_pd(cv, _mm256_set1_pd(double(p[i].c0)), _CMP_LT_OQ));
      a = _mm256_add_pd(a, t);
    }
    const __m256d write = _mm256_and_pd(_mm256_cmp_pd(cv, end, _CMP_LT_OQ), _mm256_cmp_pd(a, zero, _CMP_GT_OQ));
    if (_mm256_movemask_pd(write) == 0) continue;
    const __m256d v = _mm256_min_pd(a, one);  // a < 1 ? a : 1
    const __m256i mask = _mm256_castpd_si256(write);
    // Within the row's own columns, plain loads and stores that write the other lanes
    // back unchanged: masked stores would stall the loads that follow (no store forwarding).
    const bool inside = c + 4 <= limit;
    if constexpr (std::is_same<Acc, double>::value) {
      const __m256d old = inside ? _mm256_loadu_pd(row + c) : _mm256_maskload_pd(row + c, mask);
      // sum: s < 1 ? s : 1 with s = old + v; max: v > old ? v : old.
      const __m256d res = sum ? _mm256_min_pd(_mm256_add_pd(old, v), one) : _mm256_max_pd(v, old);
      if (inside)
        _mm256_storeu_pd(row + c, _mm256_blendv_pd(old, res, write));
      else
        _mm256_maskstore_pd(row + c, mask, res);
    } else {
      const __m128i mask32 =
          _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(mask, _mm256_set_epi32(7, 5, 3, 1, 6, 4, 2, 0)));
      const __m128 vf = _mm256_cvtpd_ps(v);  // Acc(a), round to nearest
      const __m128 old = inside ? _mm_loadu_ps(row + c) : _mm_maskload_ps(row + c, mask32);
      const __m128 res = sum ? _mm_min_ps(_mm_add_ps(old, vf), _mm_set1_ps(1.0f)) : _mm_max_ps(vf, old);
      if (inside)
        _mm_storeu_ps(row + c, _mm_blendv_ps(old, res, _mm_castsi128_ps(mask32)));
      else
        _mm_maskstore_ps(row + c, mask32, res);
    }
  }
}

/// ScalarCoverageKernels::draw_rows (draw_coverage_rows) with the four edges in the
/// four lanes: each row's pieces are clipped lane by lane with the scalar code's
/// operations (max/min for its ternaries), the pieces that exist are compacted in
/// edge order, and the partial pixels go through coverage_partial.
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
  const int sloped = _mm256_movemask_pd(_mm256_cmp_pd(vk, vn, _CMP_NEQ_UQ));  // vk != vn
  const __m256d v_lo = _mm256_blendv_pd(vn, vk, down), v_hi = _mm256_blendv_pd(vk, vn, down);
  const __m256d u_at_lo = _mm256_blendv_pd(un, uk, down), u_at_hi = _mm256_blendv_pd(uk, un, down);
  const __m256d cb = _mm256_set1_pd(double(c_begin)), ce = _mm256_set1_pd(double(c_end));
  const int down_bits = _mm256_movemask_pd(down);
  for (std::int64_t r = r_begin; r < r_end; ++r) {
    const __m256d top = _mm256_set1_pd(double(r)), bottom = _mm256_add_pd(top, _mm256_set1_pd(1.0));
    const __m256d lo = _mm256_max_pd(v_lo, top);     // v_lo > top ? v_lo : top
    const __m256d hi = _mm256_min_pd(v_hi, bottom);  // v_hi < bottom ? v_hi : bottom
    const int valid = sloped & _mm256_movemask_pd(_mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (valid == 0) continue;
    const __m256d u_lo = _mm256_blendv_pd(_mm256_add_pd(uk, _mm256_mul_pd(_mm256_sub_pd(lo, vk), slope)), u_at_lo,
                                          _mm256_cmp_pd(lo, v_lo, _CMP_EQ_OQ));
    const __m256d u_hi = _mm256_blendv_pd(_mm256_add_pd(uk, _mm256_mul_pd(_mm256_sub_pd(hi, vk), slope)), u_at_hi,
                                          _mm256_cmp_pd(hi, v_hi, _CMP_EQ_OQ));
    const __m256d h = _mm256_blendv_pd(_mm256_sub_pd(lo, hi), _mm256_sub_pd(hi, lo), down);
    const __m256d umin = _mm256_min_pd(u_lo, u_hi);  // u_lo < u_hi ? u_lo : u_hi
    const __m256d umax = _mm256_max_pd(u_hi, u_lo);  // u_lo < u_hi ? u_hi : u_lo
    const __m256d lo_u = _mm256_blendv_pd(cb, _mm256_min_pd(umin, ce), _mm256_cmp_pd(umin, cb, _CMP_GT_OQ));
    const __m256d hi_u = _mm256_blendv_pd(cb, _mm256_min_pd(umax, ce), _mm256_cmp_pd(umax, cb, _CMP_GT_OQ));
    const __m256d c0 = _mm256_round_pd(lo_u, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);     // >= 0: floor
    const __m256d c1 = _mm256_round_pd(hi_u, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);  // ceil
    alignas(32) double hs[4], mins[4], maxs[4], c0s[4], c1s[4];
    _mm256_store_pd(hs, h);
    _mm256_store_pd(mins, umin);
    _mm256_store_pd(maxs, umax);
    _mm256_store_pd(c0s, c0);
    _mm256_store_pd(c1s, c1);
    CoveragePiece p[4];
    int np = 0;
    double height = 0;
    std::int64_t cmin = c_end, cmax = c_begin, full_begin = c_begin, full_end = c_end;
    for (int k = 0; k < 4; ++k) {
      if (!((valid >> k) & 1)) continue;
      CoveragePiece& piece = p[np++];
      piece.h = hs[k];
      piece.umin = mins[k];
      piece.umax = maxs[k];
      piece.c0 = static_cast<std::int64_t>(c0s[k]);
      piece.c1 = static_cast<std::int64_t>(c1s[k]);
      cmin = std::min(cmin, piece.c0);
      cmax = std::max(cmax, piece.c1);
      if ((down_bits >> k) & 1) {
        height += piece.h;
        full_begin = std::max(full_begin, piece.c1);
      } else {
        full_end = std::min(full_end, piece.c0);
      }
    }
    if (cmin >= cmax) continue;
    Acc* row = base + (r - r_origin) * stride - c_origin;
    if (extents) extents[r - r_origin].add(cmin, cmax);
    const std::int64_t ib = std::min(std::max(full_begin, cmin), cmax);
    const std::int64_t ie = std::min(std::max(full_end, ib), cmax);
    if (ie > ib) {
      if (cmin < ib) coverage_partial<Acc, Op>(p, np, cmin, ib, c_end, row, op);
      op.fill(row + ib, ie - ib, height < 1 ? height : 1.0);
      if (ie < cmax) coverage_partial<Acc, Op>(p, np, ie, cmax, c_end, row, op);
    } else {
      coverage_partial<Acc, Op>(p, np, cmin, cmax, c_end, row, op);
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
    avx2::draw_coverage_rows<Acc, Op>(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op,
                                      extents);
  }
  static void store_u8(std::uint8_t* dst, const double* src, std::int64_t lo, std::int64_t hi) {
    avx2::coverage_store_u8(dst, src, lo, hi);
  }
};

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
