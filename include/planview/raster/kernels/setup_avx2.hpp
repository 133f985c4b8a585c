// Stage 1 (per-box setup) for four double boxes at once, AVX2. It mirrors
// setup_box_spans (box_spans.hpp, with fast_sincos from detail/sincos.hpp)
// operation for operation, without FMA, so each lane is bit-identical to the scalar
// setup; lanes it cannot finish that way (|yaw| >= 2^19 pi/2, where fast_sincos
// uses libm, and slabs parallel to the rows) are redone by the scalar setup. The
// AVX2 and AVX-512 kernels both use it.
#pragma once

#include "planview/detail/config.hpp"

#if PLANVIEW_X86_SIMD

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "planview/raster/box_spans.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {
namespace avx2 {

// Small always-inlined AVX2 helpers (lambdas would not inherit the target attribute).
#define PLANVIEW_AVX2_INLINE PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE
PLANVIEW_AVX2_INLINE __m256d set(double v) { return _mm256_set1_pd(v); }
PLANVIEW_AVX2_INLINE __m256d add(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
PLANVIEW_AVX2_INLINE __m256d sub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
PLANVIEW_AVX2_INLINE __m256d mul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
PLANVIEW_AVX2_INLINE __m256d neg(__m256d v) { return _mm256_xor_pd(v, _mm256_set1_pd(-0.0)); }
PLANVIEW_AVX2_INLINE __m256d abs(__m256d v) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), v); }  // == std::abs
PLANVIEW_AVX2_INLINE __m256d ge(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
PLANVIEW_AVX2_INLINE __m256d le(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
PLANVIEW_AVX2_INLINE __m256d lt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
PLANVIEW_AVX2_INLINE __m256d gt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
/// mask ? yes : no, lane by lane.
PLANVIEW_AVX2_INLINE __m256d pick(__m256d mask, __m256d yes, __m256d no) { return _mm256_blendv_pd(no, yes, mask); }
PLANVIEW_AVX2_INLINE __m256d all4(__m256d a, __m256d b, __m256d c, __m256d d) {
  return _mm256_and_pd(_mm256_and_pd(a, b), _mm256_and_pd(c, d));
}
#undef PLANVIEW_AVX2_INLINE

/// fast_sincos (detail/sincos.hpp) in the four lanes, operation for operation, so each
/// lane is bit-identical to it; returns the lanes it cannot do that way (|yaw| >=
/// 2^19 pi/2, where fast_sincos uses libm, or NaN), which hold sin 0 and cos 0 and
/// must be redone by the scalar code.
PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE __m256d fast_sincos4(__m256d yaw, __m256d& sn, __m256d& cs) {
  const __m256d zero = _mm256_setzero_pd(), one = set(1.0), half = set(0.5);
  const __m256d huge = _mm256_xor_pd(lt(abs(yaw), set(823549.6)), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  const __m256d t = pick(huge, _mm256_setzero_pd(), yaw);
  const __m128i ki =
      _mm256_cvttpd_epi32(add(mul(t, set(6.36619772367581382433e-01)), pick(lt(t, zero), neg(half), half)));
  const __m256d k = _mm256_cvtepi32_pd(ki);
  const __m256d r = sub(sub(t, mul(k, set(1.57079632673412561417e+00))), mul(k, set(6.07710050650619224932e-11)));
  const __m256d z = mul(r, r);
  __m256d ps = add(set(-2.50507602534068634195e-08), mul(z, set(1.58969099521155010221e-10)));
  ps = add(set(2.75573137070700676789e-06), mul(z, ps));
  ps = add(set(-1.98412698298579493134e-04), mul(z, ps));
  ps = add(set(8.33333333332248946124e-03), mul(z, ps));
  ps = add(set(-1.66666666666666324348e-01), mul(z, ps));
  const __m256d sp = add(r, mul(mul(r, z), ps));
  __m256d pc = add(set(2.08757232129817482790e-09), mul(z, set(-1.13596475577881948265e-11)));
  pc = add(set(-2.75573143513906633035e-07), mul(z, pc));
  pc = add(set(2.48015872894767294178e-05), mul(z, pc));
  pc = add(set(-1.38888888888741095749e-03), mul(z, pc));
  pc = add(set(4.16666666666666019037e-02), mul(z, pc));
  const __m256d hz = mul(half, z), w = sub(one, hz);
  const __m256d cp = add(w, add(sub(sub(one, w), hz), mul(mul(z, z), pc)));
  const __m256i quadrant = _mm256_cvtepi32_epi64(_mm_and_si128(ki, _mm_set1_epi32(3)));
  const __m256d q1 = _mm256_castsi256_pd(_mm256_cmpeq_epi64(quadrant, _mm256_set1_epi64x(1)));
  const __m256d q2 = _mm256_castsi256_pd(_mm256_cmpeq_epi64(quadrant, _mm256_set1_epi64x(2)));
  const __m256d q3 = _mm256_castsi256_pd(_mm256_cmpeq_epi64(quadrant, _mm256_set1_epi64x(3)));
  sn = pick(q1, cp, pick(q2, neg(sp), pick(q3, neg(cp), sp)));
  cs = pick(q1, neg(sp), pick(q2, neg(cp), pick(q3, sp, cp)));
  return huge;
}

/// Sets up the four boxes rows[0..4) (5 doubles each) into out[0..4).
PLANVIEW_TARGET("avx2")
inline void setup_four(const double* const rows[4], const GridSetup<double>& g, BoxSpans<double>* out) {
  __m256d in[5];
  for (int j = 0; j < 5; ++j) in[j] = _mm256_set_pd(rows[3][j], rows[2][j], rows[1][j], rows[0][j]);
  const __m256d x = in[0], y = in[1], yaw = in[2], length = in[3], width = in[4];
  const __m256d zero = _mm256_setzero_pd(), one = set(1.0), half = set(0.5);
  const __m256d hw = mul(width, half), hl = mul(length, half);  // x * 0.5 == x / 2 exactly
  const __m256d radius = add(hw, hl);
  const __m256d x0 = set(g.x0), x1 = set(g.x1), y0 = set(g.y0), y1 = set(g.y1);
  const __m256d in_circle =
      all4(ge(add(x, radius), x0), le(sub(x, radius), x1), ge(add(y, radius), y0), le(sub(y, radius), y1));

  __m256d sn, cs;
  const __m256d huge = fast_sincos4(yaw, sn, cs);

  const __m256d extent_y = add(mul(abs(sn), hw), mul(abs(cs), hl));
  const __m256d extent_x = add(mul(abs(cs), hw), mul(abs(sn), hl));
  const __m256d inside = _mm256_and_pd(in_circle, all4(ge(add(x, extent_x), x0), le(sub(x, extent_x), x1),
                                                       ge(add(y, extent_y), y0), le(sub(y, extent_y), y1)));
  const __m256d inv_sy = set(g.inv_sy), rows_d = set(g.rows);
  const __m256d row_top = sub(mul(sub(y1, add(y, extent_y)), inv_sy), half);
  const __m256d row_bottom = sub(mul(sub(y1, sub(y, extent_y)), inv_sy), half);
  const __m256d top = pick(gt(row_top, zero), pick(lt(row_top, rows_d), row_top, rows_d), zero);
  const __m256d bottom = pick(gt(row_bottom, zero), pick(lt(row_bottom, rows_d), row_bottom, rows_d), zero);

  // The slabs: 0 across (ux = cos, uy = sin), 1 along (ux = -sin, uy = cos).
  const __m256d cx0 = sub(set(g.col0_x), x), cy0 = sub(set(g.row0_y), y);
  const __m256d sx = set(g.sx), sy = set(g.sy), threshold = set(parallel_threshold<double>);
  const __m256d infinity = set(__builtin_inf());
  alignas(32) double left[2][4], right[2][4], slope[2][4];
  __m256d parallel = zero;
  for (int s = 0; s < 2; ++s) {
    const __m256d ux = s == 0 ? cs : neg(sn), uy = s == 0 ? sn : cs, h = s == 0 ? hw : hl;
    const __m256d a = mul(ux, sx);
    const __m256d b = mul(neg(uy), sy);
    const __m256d c = add(mul(ux, cx0), mul(uy, cy0));
    const __m256d inv_a = _mm256_div_pd(one, a);
    parallel = _mm256_or_pd(
        parallel, _mm256_or_pd(le(abs(a), mul(abs(b), threshold)), _mm256_cmp_pd(abs(inv_a), infinity, _CMP_NLT_UQ)));
    const __m256d lim_neg = mul(sub(neg(h), c), inv_a);
    const __m256d lim_pos = mul(sub(h, c), inv_a);
    const __m256d positive = gt(a, zero);
    _mm256_store_pd(slope[s], mul(neg(b), inv_a));
    _mm256_store_pd(left[s], pick(positive, lim_neg, lim_pos));
    _mm256_store_pd(right[s], pick(positive, lim_pos, lim_neg));
  }
  const int circle_bits = _mm256_movemask_pd(in_circle), inside_bits = _mm256_movemask_pd(inside);
  const int special_bits = _mm256_movemask_pd(huge) | (inside_bits & _mm256_movemask_pd(parallel));
  alignas(32) double tops[4], bottoms[4];
  _mm256_store_pd(tops, top);
  _mm256_store_pd(bottoms, bottom);
  for (int i = 0; i < 4; ++i) {
    BoxSpans<double>& s = out[i];
    s = BoxSpans<double>();
    s.columns = g.columns;
    const int bit = 1 << i;
    if (!(circle_bits & bit)) continue;
    if (special_bits & bit) {
      s = setup_box_spans(Box<double>{rows[i][0], rows[i][1], rows[i][2], rows[i][3], rows[i][4]}, g);
      continue;
    }
    if (!(inside_bits & bit)) continue;
    const std::int64_t r0 = ceil_nonnegative(tops[i]) - 1;
    const std::int64_t r1 = static_cast<std::int64_t>(bottoms[i]) + 2;  // floor + 2
    s.row_begin = r0 > 0 ? r0 : 0;
    s.row_end = r1 < g.height ? r1 : g.height;
    for (int k = 0; k < 2; ++k) {
      s.left[k] = left[k][i];
      s.right[k] = right[k][i];
      s.slope[k] = slope[k][i];
    }
  }
}

/// Stage 1 for boxes order[0, n) (or 0..n when order is null) into out[0, n), four at a time.
PLANVIEW_TARGET("avx2")
inline void setup_boxes(const double* boxes_n5, const std::size_t* order, std::size_t n, const GridSetup<double>& g,
                        BoxSpans<double>* out) {
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const double* rows[4];
    for (int i = 0; i < 4; ++i) rows[i] = boxes_n5 + 5 * (order ? order[k + i] : k + i);
    setup_four(rows, g, out + k);
  }
  for (; k < n; ++k) {
    const double* b = boxes_n5 + 5 * (order ? order[k] : k);
    out[k] = setup_box_spans(Box<double>{b[0], b[1], b[2], b[3], b[4]}, g);
  }
}

}  // namespace avx2
}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
