// SIMD kernels of the coverage path. AVX2: a box's rows with its four edges in the
// four lanes (coverage_box.hpp's draw_coverage_rows, without branching on which
// edges a row meets) and its partial columns four at a time. AVX-512: eight rows of a
// box set up at once, a row's left and right runs of partial columns in one
// eight-lane vector, masked loads and stores instead of branches on the runs'
// lengths, and the boxes that share no pixel with another of their class written
// straight into uint8 outputs (StoreU8). Both convert the accumulator to uint8 eight
// or sixteen pixels at a time. They evaluate the scalar kernels' formulas
// (ScalarCoverageKernels, piece_partial) lane by lane with the same operations in the
// same order (no FMA; min/max where the scalar code has the equivalent ternaries), so
// the output is bit-identical. Compiled with target attributes, never with -mavx2 for
// the whole translation unit; coverage.hpp calls them only on CPUs that have the
// instructions, the AVX2 ones for uint8 outputs only (on float outputs they measured
// no faster than the scalar kernels).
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

/// op(dst[i], a[i]) for the lanes of `mask`: CombineSum or CombineMax on float or
/// double pixels, with the scalar ops' operations (min/max for their ternaries).
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE void combine4(Acc* dst, __m256d a, __m256d mask, Op) {
  static_assert(std::is_same<Op, CombineSum>::value || std::is_same<Op, CombineMax>::value,
                "the AVX2 coverage kernels combine by sum or max");
  if constexpr (std::is_same<Acc, double>::value) {
    const __m256i m = _mm256_castpd_si256(mask);
    const __m256d d = _mm256_maskload_pd(dst, m);
    __m256d r;
    if constexpr (std::is_same<Op, CombineSum>::value)
      r = _mm256_min_pd(_mm256_add_pd(d, a), _mm256_set1_pd(1.0));  // s < 1 ? s : 1
    else
      r = _mm256_max_pd(a, d);  // v > dst ? v : dst
    _mm256_maskstore_pd(dst, m, r);
  } else {
    static_assert(std::is_same<Acc, float>::value, "float or double pixels");
    // The four 64-bit lane masks narrowed to 32-bit lanes.
    const __m128i m = _mm_castps_si128(_mm256_cvtpd_ps(_mm256_and_pd(mask, _mm256_set1_pd(1.0))));
    const __m128i m32 = _mm_cmpgt_epi32(m, _mm_setzero_si128());
    const __m128 d = _mm_maskload_ps(dst, m32), v = _mm256_cvtpd_ps(a);
    __m128 r;
    if constexpr (std::is_same<Op, CombineSum>::value)
      r = _mm_min_ps(_mm_add_ps(d, v), _mm_set1_ps(1.0f));
    else
      r = _mm_max_ps(v, d);
    _mm_maskstore_ps(dst, m32, r);
  }
}

/// A box's edges in the four lanes (edge k from corner k to corner k + 1 in lane
/// k), and which lanes hold its left (descending) and right (ascending) edges.
struct CoverageBoxLanes {
  __m256d vk, uk, slope, down, sloped, v_lo, v_hi, u_at_lo, u_at_hi;
  // Slots: the left and the right edges in edge order, -1 where a side has fewer
  // (a missing piece, which adds +0). A rectangle has at most two of each; when
  // rounding gives a side three, slots = 4 and slot k is edge k if it is of the side.
  int slots = 2;
  int left_edge[4] = {-1, -1, -1, -1}, right_edge[4] = {-1, -1, -1, -1};

  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE explicit CoverageBoxLanes(const CoverageQuad& q) {
    vk = _mm256_loadu_pd(q.v);
    uk = _mm256_loadu_pd(q.u);
    slope = _mm256_loadu_pd(q.slope);
    const __m256d vn = _mm256_permute4x64_pd(vk, 0x39), un = _mm256_permute4x64_pd(uk, 0x39);  // lanes 1, 2, 3, 0
    down = _mm256_cmp_pd(vn, vk, _CMP_GT_OQ);
    sloped = _mm256_cmp_pd(vk, vn, _CMP_NEQ_UQ);  // vk != vn
    v_lo = _mm256_blendv_pd(vn, vk, down);
    v_hi = _mm256_blendv_pd(vk, vn, down);
    u_at_lo = _mm256_blendv_pd(un, uk, down);
    u_at_hi = _mm256_blendv_pd(uk, un, down);
    const int left = _mm256_movemask_pd(_mm256_and_pd(down, sloped));
    const int right = _mm256_movemask_pd(_mm256_andnot_pd(down, sloped));
    slots = (__builtin_popcount(unsigned(left)) > 2 || __builtin_popcount(unsigned(right)) > 2) ? 4 : 2;
    int nl = 0, nr = 0;
    for (int k = 0; k < 4; ++k) {
      if (left >> k & 1) left_edge[slots == 4 ? k : nl++] = k;
      if (right >> k & 1) right_edge[slots == 4 ? k : nr++] = k;
    }
  }
};

/// One row of a box: its pieces lane by lane (draw_coverage_rows' clipping, with the
/// scalar code's operations: max/min for its ternaries), and the row's column ranges.
/// An edge that misses the row becomes a piece of height +0 with c0 = c1 = +inf,
/// which adds +0 to every column.
struct CoverageRowLanes {
  __m256d h, umin, umax, c0, c1, inv_w, vertical, valid, valid_down, valid_up;
  std::int64_t cmin, cmax, ib, ie;  // partial columns [cmin, ib) and [ie, cmax); [ib, ie) full
  double height;

  /// Sets up row r within columns [cb, ce); false when the row draws nothing.
  PLANVIEW_TARGET("avx2")
  PLANVIEW_ALWAYS_INLINE bool setup(const CoverageBoxLanes& e, std::int64_t r, double cbd, double ced) {
    const __m256d one = _mm256_set1_pd(1.0), inf = _mm256_set1_pd(HUGE_VAL), ninf = _mm256_set1_pd(-HUGE_VAL);
    const __m256d cb = _mm256_set1_pd(cbd), ce = _mm256_set1_pd(ced);
    const __m256d top = _mm256_set1_pd(double(r)), bottom = _mm256_add_pd(top, one);
    const __m256d lo = _mm256_max_pd(e.v_lo, top);     // v_lo > top ? v_lo : top
    const __m256d hi = _mm256_min_pd(e.v_hi, bottom);  // v_hi < bottom ? v_hi : bottom
    valid = _mm256_and_pd(e.sloped, _mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (_mm256_movemask_pd(valid) == 0) return false;
    const __m256d u_lo = _mm256_blendv_pd(_mm256_add_pd(e.uk, _mm256_mul_pd(_mm256_sub_pd(lo, e.vk), e.slope)),
                                          e.u_at_lo, _mm256_cmp_pd(lo, e.v_lo, _CMP_EQ_OQ));
    const __m256d u_hi = _mm256_blendv_pd(_mm256_add_pd(e.uk, _mm256_mul_pd(_mm256_sub_pd(hi, e.vk), e.slope)),
                                          e.u_at_hi, _mm256_cmp_pd(hi, e.v_hi, _CMP_EQ_OQ));
    h = _mm256_and_pd(_mm256_blendv_pd(_mm256_sub_pd(lo, hi), _mm256_sub_pd(hi, lo), e.down), valid);
    umin = _mm256_min_pd(u_lo, u_hi);  // u_lo < u_hi ? u_lo : u_hi
    umax = _mm256_max_pd(u_hi, u_lo);  // u_lo < u_hi ? u_hi : u_lo
    const __m256d lo_u = _mm256_blendv_pd(cb, _mm256_min_pd(umin, ce), _mm256_cmp_pd(umin, cb, _CMP_GT_OQ));
    const __m256d hi_u = _mm256_blendv_pd(cb, _mm256_min_pd(umax, ce), _mm256_cmp_pd(umax, cb, _CMP_GT_OQ));
    const __m256d c0r = _mm256_round_pd(lo_u, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);     // >= 0: floor
    const __m256d c1r = _mm256_round_pd(hi_u, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);  // ceil
    c0 = _mm256_blendv_pd(inf, c0r, valid);
    c1 = _mm256_blendv_pd(inf, c1r, valid);
    valid_down = _mm256_and_pd(valid, e.down);
    valid_up = _mm256_andnot_pd(e.down, valid);
    cmin = std::int64_t(std::min(ced, lane_min(c0)));
    cmax = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid))));
    if (cmin >= cmax) return false;
    const std::int64_t full_begin = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid_down))));
    const std::int64_t full_end = std::int64_t(std::min(ced, lane_min(_mm256_blendv_pd(inf, c0r, valid_up))));
    height = sum_in_order(_mm256_and_pd(h, valid_down));  // (0 + h) for each left piece, in order
    ib = std::min(std::max(full_begin, cmin), cmax);
    ie = std::min(std::max(full_end, ib), cmax);
    // set_piece_width, lane by lane.
    const __m256d w = _mm256_sub_pd(umax, umin);
    const __m256d wide = _mm256_cmp_pd(w, _mm256_set1_pd(coverage_min_width), _CMP_GT_OQ);
    inv_w = _mm256_and_pd(_mm256_div_pd(one, w), wide);
    vertical = _mm256_andnot_pd(wide, one);
    return true;
  }
  /// The pieces of one side (mask m) as height, c0, c1: the others become height +0
  /// from column +inf on.
  PLANVIEW_TARGET("avx2")
  PLANVIEW_ALWAYS_INLINE void side(__m256d m, __m256d& sh, __m256d& s0, __m256d& s1) const {
    const __m256d inf = _mm256_set1_pd(HUGE_VAL);
    sh = _mm256_and_pd(h, m);
    s0 = _mm256_blendv_pd(inf, c0, m);
    s1 = _mm256_blendv_pd(inf, c1, m);
  }
};

/// piece_partial and ScalarCoverageKernels::partial's selection for one piece on
/// the columns cd (one per lane), as vectors of 4 (V = __m256d) lanes.
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE __m256d piece_terms(__m256d cd, __m256d umin, __m256d umax, __m256d inv, __m256d vert, __m256d h,
                                           __m256d c0, __m256d c1) {
  const __m256d one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5);
  const __m256d right = _mm256_add_pd(cd, one);
  const __m256d l = _mm256_max_pd(umin, cd),
                g = _mm256_min_pd(umax, right);  // umin > c ? umin : c; umax < r ? umax : r
  const __m256d before = _mm256_mul_pd(_mm256_sub_pd(l, umin), inv);
  const __m256d within = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(g, l), inv), vert);
  const __m256d mid = _mm256_mul_pd(_mm256_add_pd(l, g), half);
  __m256d t = _mm256_mul_pd(h, _mm256_add_pd(before, _mm256_mul_pd(within, _mm256_sub_pd(right, mid))));
  t = _mm256_blendv_pd(t, h, _mm256_cmp_pd(cd, c1, _CMP_GE_OQ));
  return _mm256_blendv_pd(t, _mm256_setzero_pd(), _mm256_cmp_pd(cd, c0, _CMP_LT_OQ));
}

/// One row's pieces in memory, for broadcasts: the shared fields, and per side
/// (0: left or all, 1: right) height, c0, c1.
struct CoverageRowFields {
  alignas(32) double umin[4], umax[4], inv_w[4], vertical[4];
  alignas(32) double h[2][4], c0[2][4], c1[2][4];

  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void store_shared(const CoverageRowLanes& row) {
    _mm256_store_pd(umin, row.umin);
    _mm256_store_pd(umax, row.umax);
    _mm256_store_pd(inv_w, row.inv_w);
    _mm256_store_pd(vertical, row.vertical);
  }
  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void store_side(int s, const CoverageRowLanes& row, __m256d m) {
    __m256d sh, s0, s1;
    row.side(m, sh, s0, s1);
    _mm256_store_pd(h[s], sh);
    _mm256_store_pd(c0[s], s0);
    _mm256_store_pd(c1[s], s1);
  }
};

/// ScalarCoverageKernels::partial over columns [from, to) of row, from `start`, four
/// columns per step: the pieces of side s of f, in the slots `lanes`, summed in order.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE void partial_run(const CoverageRowFields& f, Acc* row, std::int64_t from, std::int64_t to,
                                        double start, int s, const int* lanes, int slots, Op op) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d steps = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  const __m256d end = _mm256_set1_pd(double(to)), a0 = _mm256_set1_pd(start);
  for (std::int64_t c = from; c < to; c += 4) {
    const __m256d cd = _mm256_add_pd(_mm256_set1_pd(double(c)), steps);
    __m256d a = a0;
    for (int j = 0; j < slots; ++j) {
      const int k = lanes[j];
      if (k < 0) continue;  // a missing piece adds +0
      a = _mm256_add_pd(a, piece_terms(cd, _mm256_broadcast_sd(f.umin + k), _mm256_broadcast_sd(f.umax + k),
                                       _mm256_broadcast_sd(f.inv_w + k), _mm256_broadcast_sd(f.vertical + k),
                                       _mm256_broadcast_sd(f.h[s] + k), _mm256_broadcast_sd(f.c0[s] + k),
                                       _mm256_broadcast_sd(f.c1[s] + k)));
    }
    const __m256d mask = _mm256_and_pd(_mm256_cmp_pd(a, zero, _CMP_GT_OQ), _mm256_cmp_pd(cd, end, _CMP_LT_OQ));
    combine4(row + c, _mm256_min_pd(a, one), mask, op);  // a < 1 ? a : 1
  }
}

/// ScalarCoverageKernels::draw_rows (draw_coverage_rows), four columns at a time: each
/// row's pieces are clipped lane by lane (CoverageRowLanes), then each run of partial
/// columns is evaluated four columns per step, piece by piece in edge order (the
/// slots of the run's side), and written with masked stores where the sum is > 0.
/// No branch depends on a column's value.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
void draw_coverage_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents) {
  r_begin = std::max(r_begin, q.row_begin);
  r_end = std::min(r_end, q.row_end);
  if (r_begin >= r_end || c_begin >= c_end) return;
  if (!(q.umax > double(c_begin) && q.umin < double(c_end))) return;
  const CoverageBoxLanes box(q);
  const double cbd = double(c_begin), ced = double(c_end);
  CoverageRowFields f;
  CoverageRowLanes rl;
  for (std::int64_t r = r_begin; r < r_end; ++r) {
    if (!rl.setup(box, r, cbd, ced)) continue;
    Acc* row = base + (r - r_origin) * stride - c_origin;
    if (extents) extents[r - r_origin].add(rl.cmin, rl.cmax);
    f.store_shared(rl);
    static const int all_lanes[4] = {0, 1, 2, 3};
    if (rl.ie > rl.ib) {
      if (rl.cmin < rl.ib) {
        f.store_side(0, rl, rl.valid_down);
        partial_run(f, row, rl.cmin, rl.ib, 0.0, 0, box.left_edge, box.slots, op);
      }
      op.fill(row + rl.ib, rl.ie - rl.ib, rl.height < 1 ? rl.height : 1.0);
      if (rl.ie < rl.cmax) {
        f.store_side(1, rl, rl.valid_up);
        partial_run(f, row, rl.ie, rl.cmax, rl.height, 1, box.right_edge, box.slots, op);
      }
    } else {
      f.store_side(0, rl, rl.valid);
      partial_run(f, row, rl.cmin, rl.cmax, 0.0, 0, all_lanes, 4, op);
    }
  }
}

}  // namespace avx2

namespace avx512 {

PLANVIEW_AVX512_WARNINGS_BEGIN

/// avx2::piece_terms on eight columns.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512d piece_terms(__m512d cd, __m512d umin, __m512d umax, __m512d inv, __m512d vert, __m512d h,
                                           __m512d c0, __m512d c1) {
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d right = _mm512_add_pd(cd, one);
  const __m512d l = _mm512_max_pd(umin, cd), g = _mm512_min_pd(umax, right);
  const __m512d before = _mm512_mul_pd(_mm512_sub_pd(l, umin), inv);
  const __m512d within = _mm512_add_pd(_mm512_mul_pd(_mm512_sub_pd(g, l), inv), vert);
  const __m512d mid = _mm512_mul_pd(_mm512_add_pd(l, g), half);
  __m512d t = _mm512_mul_pd(h, _mm512_add_pd(before, _mm512_mul_pd(within, _mm512_sub_pd(right, mid))));
  t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(cd, c1, _CMP_GE_OQ), t, h);
  return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(cd, c0, _CMP_LT_OQ), t, _mm512_setzero_pd());
}

/// a[i] in the low four lanes, b[j] in the high four.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512d halves(const double* a, int i, const double* b, int j) {
  return _mm512_mask_mov_pd(_mm512_set1_pd(a[i]), 0xF0, _mm512_set1_pd(b[j]));
}

/// op(dst[i], v[i]) for the lanes i of mask k (CombineSum or CombineMax, float or
/// double pixels, the scalar ops' operations); lanes outside k are not accessed.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE void combine8(Acc* dst, __m512d v, __mmask8 k, Op) {
  static_assert(
      std::is_same<Op, CombineSum>::value || std::is_same<Op, CombineMax>::value || std::is_same<Op, StoreU8>::value,
      "the AVX-512 coverage kernels combine by sum or max, or store uint8");
  if constexpr (std::is_same<Op, StoreU8>::value) {
    static_assert(std::is_same<Acc, std::uint8_t>::value, "StoreU8 writes uint8 pixels");
    const __m256i i = _mm512_cvttpd_epi32(_mm512_add_pd(_mm512_mul_pd(v, _mm512_set1_pd(255.0)), _mm512_set1_pd(0.5)));
    const __m128i bytes = _mm512_cvtepi32_epi8(_mm512_castsi256_si512(i));  // in [0, 255]; lanes 8..15 unused
    _mm512_mask_storeu_epi8(dst, __mmask64(k), _mm512_castsi128_si512(bytes));
  } else if constexpr (std::is_same<Acc, double>::value) {
    const __m512d d = _mm512_maskz_loadu_pd(k, dst);
    __m512d r;
    if constexpr (std::is_same<Op, CombineSum>::value)
      r = _mm512_min_pd(_mm512_add_pd(d, v), _mm512_set1_pd(1.0));  // s < 1 ? s : 1
    else
      r = _mm512_max_pd(v, d);  // v > dst ? v : dst
    _mm512_mask_storeu_pd(dst, k, r);
  } else {
    static_assert(std::is_same<Acc, float>::value, "float or double pixels");
    const __mmask16 k16 = __mmask16(k);
    const __m512 d = _mm512_maskz_loadu_ps(k16, dst), f = _mm512_castps256_ps512(_mm512_cvtpd_ps(v));
    __m512 r;
    if constexpr (std::is_same<Op, CombineSum>::value)
      r = _mm512_min_ps(_mm512_add_ps(d, f), _mm512_set1_ps(1.0f));
    else
      r = _mm512_max_ps(f, d);
    _mm512_mask_storeu_ps(dst, k16, r);
  }
}

/// op.fill(dst, n, a) for n >= 1, eight pixels per step (64 for StoreU8).
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE void fill8(Acc* dst, std::int64_t n, double a, Op op) {
  if constexpr (std::is_same<Op, StoreU8>::value) {
    const __m512i b = _mm512_set1_epi8(char(static_cast<std::uint8_t>(a * 255.0 + 0.5)));
    std::int64_t x = 0;
    do {
      const std::int64_t left = n - x;
      _mm512_mask_storeu_epi8(dst + x, left >= 64 ? ~__mmask64(0) : _bzhi_u64(~0ull, unsigned(left)), b);
      x += 64;
    } while (x < n);
    return;
  }
  const __m512d v = _mm512_set1_pd(a);
  std::int64_t x = 0;
  do {
    const std::int64_t left = n - x;
    combine8(dst + x, v, left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1), op);
    x += 8;
  } while (x < n);
}

/// Eight consecutive rows of a box, set up together (lanes = rows): the pieces of
/// each edge k (CoverageRowLanes::setup's operations, lane by lane) and each row's
/// column ranges. The horizontal reductions of the one-row setup become vertical
/// min / max / sums over the four edges, in the same order.
struct CoverageRowBlock {
  // Per edge k and row i: piece fields (a missing piece: h = +0, c0 = c1 = +inf).
  alignas(64) double h[4][8], umin[4][8], umax[4][8], inv_w[4][8], vertical[4][8], c0[4][8], c1[4][8];
  alignas(64) double cmin[8], cmax[8], ib[8], ie[8], height[8];
  unsigned draw = 0;  // bit i: row i draws something

  PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
  PLANVIEW_ALWAYS_INLINE void setup(const double* vk, const double* uk, const double* slope, const double* v_lo,
                                    const double* v_hi, const double* u_at_lo, const double* u_at_hi, int down,
                                    int sloped, std::int64_t r0, int rows, double cbd, double ced) {
    const __m512d one = _mm512_set1_pd(1.0), inf = _mm512_set1_pd(HUGE_VAL), ninf = _mm512_set1_pd(-HUGE_VAL);
    const __m512d cb = _mm512_set1_pd(cbd), ce = _mm512_set1_pd(ced), zero = _mm512_setzero_pd();
    const __m512d min_width = _mm512_set1_pd(coverage_min_width);
    const __m512d top = _mm512_add_pd(_mm512_set1_pd(double(r0)), _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0));
    const __m512d bottom = _mm512_add_pd(top, one);
    const __mmask8 in_block = __mmask8((1u << rows) - 1);
    __m512d lane_c0 = inf, lane_c1 = ninf, down_c1 = ninf, up_c0 = inf, hsum = zero;
    __mmask8 any = 0;
    for (int k = 0; k < 4; ++k) {
      const bool is_down = (down >> k) & 1;
      const __m512d lo = _mm512_max_pd(_mm512_set1_pd(v_lo[k]), top);
      const __m512d hi = _mm512_min_pd(_mm512_set1_pd(v_hi[k]), bottom);
      const __mmask8 valid = ((sloped >> k) & 1) ? _mm512_cmp_pd_mask(hi, lo, _CMP_GT_OQ) & in_block : __mmask8(0);
      any |= valid;
      const __m512d vkk = _mm512_set1_pd(vk[k]), ukk = _mm512_set1_pd(uk[k]), sk = _mm512_set1_pd(slope[k]);
      const __m512d u_lo = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(lo, _mm512_set1_pd(v_lo[k]), _CMP_EQ_OQ),
                                                _mm512_add_pd(ukk, _mm512_mul_pd(_mm512_sub_pd(lo, vkk), sk)),
                                                _mm512_set1_pd(u_at_lo[k]));
      const __m512d u_hi = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(hi, _mm512_set1_pd(v_hi[k]), _CMP_EQ_OQ),
                                                _mm512_add_pd(ukk, _mm512_mul_pd(_mm512_sub_pd(hi, vkk), sk)),
                                                _mm512_set1_pd(u_at_hi[k]));
      const __m512d hk = _mm512_maskz_mov_pd(valid, is_down ? _mm512_sub_pd(hi, lo) : _mm512_sub_pd(lo, hi));
      const __m512d mn = _mm512_min_pd(u_lo, u_hi), mx = _mm512_max_pd(u_hi, u_lo);
      const __m512d lo_u = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(mn, cb, _CMP_GT_OQ), cb, _mm512_min_pd(mn, ce));
      const __m512d hi_u = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(mx, cb, _CMP_GT_OQ), cb, _mm512_min_pd(mx, ce));
      const __m512d c0r = _mm512_roundscale_pd(lo_u, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);     // >= 0: floor
      const __m512d c1r = _mm512_roundscale_pd(hi_u, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);  // ceil
      const __m512d w = _mm512_sub_pd(mx, mn);
      const __mmask8 wide = _mm512_cmp_pd_mask(w, min_width, _CMP_GT_OQ);
      _mm512_store_pd(h[k], hk);
      _mm512_store_pd(umin[k], mn);
      _mm512_store_pd(umax[k], mx);
      _mm512_store_pd(inv_w[k], _mm512_maskz_div_pd(wide, one, w));
      _mm512_store_pd(vertical[k], _mm512_mask_mov_pd(one, wide, zero));
      _mm512_store_pd(c0[k], _mm512_mask_mov_pd(inf, valid, c0r));
      _mm512_store_pd(c1[k], _mm512_mask_mov_pd(inf, valid, c1r));
      lane_c0 = _mm512_mask_min_pd(lane_c0, valid, lane_c0, c0r);
      lane_c1 = _mm512_mask_max_pd(lane_c1, valid, lane_c1, c1r);
      if (is_down) {
        down_c1 = _mm512_mask_max_pd(down_c1, valid, down_c1, c1r);
        hsum = _mm512_add_pd(hsum, hk);  // (0 + h) for each left piece, in edge order
      } else {
        up_c0 = _mm512_mask_min_pd(up_c0, valid, up_c0, c0r);
        hsum = _mm512_add_pd(hsum, zero);
      }
    }
    // std::min(ced, x) is x < ced ? x : ced, std::max(cbd, x) is cbd < x ? x : cbd.
    const __m512d vcmin = _mm512_min_pd(lane_c0, ce), vcmax = _mm512_max_pd(lane_c1, cb);
    const __m512d full_begin = _mm512_max_pd(down_c1, cb), full_end = _mm512_min_pd(up_c0, ce);
    const __m512d vib = _mm512_min_pd(_mm512_max_pd(full_begin, vcmin), vcmax);
    const __m512d vie = _mm512_min_pd(_mm512_max_pd(full_end, vib), vcmax);
    draw = unsigned(any & _mm512_cmp_pd_mask(vcmin, vcmax, _CMP_LT_OQ));
    _mm512_store_pd(cmin, vcmin);
    _mm512_store_pd(cmax, vcmax);
    _mm512_store_pd(ib, vib);
    _mm512_store_pd(ie, vie);
    _mm512_store_pd(height, hsum);
  }
};

/// avx2::draw_coverage_rows eight rows at a time: each block of rows is set up at
/// once (CoverageRowBlock), then each row's left run of partial columns goes in the
/// low four lanes and its right run in the high four (the left pieces' slots against
/// the right pieces' slots), or eight columns of one run when the left and the right
/// pieces share columns; masked loads and stores write exactly the run's columns, so
/// no branch depends on a column's value. Same operations per lane as the scalar
/// kernels, so the same bits.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
void draw_coverage_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents) {
  r_begin = std::max(r_begin, q.row_begin);
  r_end = std::min(r_end, q.row_end);
  if (r_begin >= r_end || c_begin >= c_end) return;
  if (!(q.umax > double(c_begin) && q.umin < double(c_end))) return;
  // The box's edges as in avx2::CoverageBoxLanes, spilled for broadcasts.
  const avx2::CoverageBoxLanes box(q);
  alignas(32) double vk[4], uk[4], slope[4], v_lo[4], v_hi[4], u_at_lo[4], u_at_hi[4];
  _mm256_store_pd(vk, box.vk);
  _mm256_store_pd(uk, box.uk);
  _mm256_store_pd(slope, box.slope);
  _mm256_store_pd(v_lo, box.v_lo);
  _mm256_store_pd(v_hi, box.v_hi);
  _mm256_store_pd(u_at_lo, box.u_at_lo);
  _mm256_store_pd(u_at_hi, box.u_at_hi);
  const int down = _mm256_movemask_pd(box.down), sloped = _mm256_movemask_pd(box.sloped);
  const double cbd = double(c_begin), ced = double(c_end);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d steps = _mm512_set_pd(3.0, 2.0, 1.0, 0.0, 3.0, 2.0, 1.0, 0.0);
  const __m512d steps8 = _mm512_set_pd(7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0);
  // A missing piece for the slots of a side with fewer than two edges.
  alignas(64) static const double none_h[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  alignas(64) static const double none_c[8] = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL,
                                               HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};
  CoverageRowBlock blk;
  const int slots = box.slots;
  const int* left_edge = box.left_edge;
  const int* right_edge = box.right_edge;
  auto field = [&](const double(*f)[8], int edge, const double* none) { return edge >= 0 ? f[edge] : none; };
  for (std::int64_t r0 = r_begin; r0 < r_end; r0 += 8) {
    const int rows = int(std::min<std::int64_t>(8, r_end - r0));
    blk.setup(vk, uk, slope, v_lo, v_hi, u_at_lo, u_at_hi, down, sloped, r0, rows, cbd, ced);
    for (unsigned todo = blk.draw; todo; todo &= todo - 1) {
      const int i = __builtin_ctz(todo);
      const std::int64_t r = r0 + i;
      const std::int64_t cmin = std::int64_t(blk.cmin[i]), cmax = std::int64_t(blk.cmax[i]);
      const std::int64_t ib = std::int64_t(blk.ib[i]), ie = std::int64_t(blk.ie[i]);
      const double height = blk.height[i];
      Acc* row = base + (r - r_origin) * stride - c_origin;
      if (extents) extents[r - r_origin].add(cmin, cmax);
      if (ie > ib) {
        fill8(row + ib, ie - ib, height < 1 ? height : 1.0, op);
        const std::int64_t nl = ib - cmin, nr = cmax - ie;
        const __m512d a0 = _mm512_mask_mov_pd(zero, 0xF0, _mm512_set1_pd(height));
        const __m512d end = _mm512_mask_mov_pd(_mm512_set1_pd(double(ib)), 0xF0, _mm512_set1_pd(double(cmax)));
        // Four columns of each run per step: one step for runs of up to four columns.
        std::int64_t j = 0;
        do {
          const __m512d cd = _mm512_add_pd(
              _mm512_mask_mov_pd(_mm512_set1_pd(double(cmin + j)), 0xF0, _mm512_set1_pd(double(ie + j))), steps);
          __m512d a = a0;
          for (int s = 0; s < slots; ++s) {
            const int kl = left_edge[s], kr = right_edge[s];
            const int el = kl >= 0 ? kl : 0, er = kr >= 0 ? kr : 0;  // any edge's geometry; h masks a missing piece
            a = _mm512_add_pd(
                a, piece_terms(cd, halves(blk.umin[el], i, blk.umin[er], i), halves(blk.umax[el], i, blk.umax[er], i),
                               halves(blk.inv_w[el], i, blk.inv_w[er], i),
                               halves(blk.vertical[el], i, blk.vertical[er], i),
                               halves(field(blk.h, kl, none_h), i, field(blk.h, kr, none_h), i),
                               halves(field(blk.c0, kl, none_c), i, field(blk.c0, kr, none_c), i),
                               halves(field(blk.c1, kl, none_c), i, field(blk.c1, kr, none_c), i)));
          }
          const __mmask8 k = _mm512_cmp_pd_mask(a, zero, _CMP_GT_OQ) & _mm512_cmp_pd_mask(cd, end, _CMP_LT_OQ);
          const __m512d v = _mm512_min_pd(a, one);  // a < 1 ? a : 1
          combine8(row + cmin + j, v, __mmask8(k & 0x0F), op);
          combine8(row + ie + j - 4, v, __mmask8(k & 0xF0), op);  // lanes 4..7 at columns ie + j + 0..3
          j += 4;
        } while (j < nl || j < nr);
      } else {
        const __m512d end = _mm512_set1_pd(double(cmax));
        std::int64_t c = cmin;
        do {
          const __m512d cd = _mm512_add_pd(_mm512_set1_pd(double(c)), steps8);
          __m512d a = zero;
          for (int e = 0; e < 4; ++e)
            a = _mm512_add_pd(a, piece_terms(cd, _mm512_set1_pd(blk.umin[e][i]), _mm512_set1_pd(blk.umax[e][i]),
                                             _mm512_set1_pd(blk.inv_w[e][i]), _mm512_set1_pd(blk.vertical[e][i]),
                                             _mm512_set1_pd(blk.h[e][i]), _mm512_set1_pd(blk.c0[e][i]),
                                             _mm512_set1_pd(blk.c1[e][i])));
          const __mmask8 k = _mm512_cmp_pd_mask(a, zero, _CMP_GT_OQ) & _mm512_cmp_pd_mask(cd, end, _CMP_LT_OQ);
          combine8(row + c, _mm512_min_pd(a, one), k, op);
          c += 8;
        } while (c < cmax);
      }
    }
  }
}

/// dst[x] = round(255 * src[x]) (as src[x] * 255 + 0.5, truncated) for x in [lo, hi),
/// sixteen per step, the last step masked; then src[x] = 0.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
inline void coverage_store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
  const __m512d scale = _mm512_set1_pd(255.0), half = _mm512_set1_pd(0.5), zero = _mm512_setzero_pd();
  for (std::int64_t x = lo; x < hi; x += 16) {
    const std::int64_t n = hi - x;
    const __mmask16 k = n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1);
    const __m512d a = _mm512_maskz_loadu_pd(__mmask8(k), src + x);
    const __m512d b = _mm512_maskz_loadu_pd(__mmask8(k >> 8), src + x + 8);
    const __m256i ia = _mm512_cvttpd_epi32(_mm512_add_pd(_mm512_mul_pd(a, scale), half));
    const __m256i ib = _mm512_cvttpd_epi32(_mm512_add_pd(_mm512_mul_pd(b, scale), half));
    const __m128i bytes = _mm512_cvtepi32_epi8(_mm512_inserti64x4(_mm512_castsi256_si512(ia), ib, 1));  // in [0, 255]
    _mm512_mask_storeu_epi8(dst + x, __mmask64(k), _mm512_castsi128_si512(bytes));
    _mm512_mask_storeu_pd(src + x, __mmask8(k), zero);
    _mm512_mask_storeu_pd(src + x + 8, __mmask8(k >> 8), zero);
  }
}

PLANVIEW_AVX512_WARNINGS_END

}  // namespace avx512

namespace avx2 {

/// dst[x] = round(255 * src[x]) (as src[x] * 255 + 0.5, truncated) for x in [lo, hi),
/// eight per step; then src[x] = 0.
PLANVIEW_TARGET("avx2")
inline void coverage_store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
  const __m256d scale = _mm256_set1_pd(255.0), half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  std::int64_t x = lo;
  for (; x + 8 <= hi; x += 8) {
    const __m128i i0 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(src + x), scale), half));
    const __m128i i1 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(src + x + 4), scale), half));
    const __m128i w = _mm_packus_epi32(i0, i1);  // values in [0, 255]: no saturation
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + x), _mm_packus_epi16(w, w));
    _mm256_storeu_pd(src + x, zero);
    _mm256_storeu_pd(src + x + 4, zero);
  }
  for (; x < hi; ++x) {
    dst[x] = static_cast<std::uint8_t>(src[x] * 255.0 + 0.5);
    src[x] = 0;
  }
}

}  // namespace avx2

/// The AVX-512 kernels of the coverage path: avx512::draw_coverage_rows and the
/// uint8 conversion.
struct Avx512CoverageKernels {
  /// Boxes alone on their pixels are written straight into uint8 outputs.
  static constexpr bool direct_u8 = true;
  template <typename Acc, typename Op>
  static void draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr) {
    avx512::draw_coverage_rows<Acc, Op>(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op,
                                        extents);
  }
  static void store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
    avx512::coverage_store_u8(dst, src, lo, hi);
  }
};

/// The AVX2 kernels of the coverage path.
struct Avx2CoverageKernels {
  static constexpr bool direct_u8 = false;
  template <typename Acc, typename Op>
  static void draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr) {
    avx2::draw_coverage_rows<Acc, Op>(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op, extents);
  }
  static void store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
    avx2::coverage_store_u8(dst, src, lo, hi);
  }
};

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
