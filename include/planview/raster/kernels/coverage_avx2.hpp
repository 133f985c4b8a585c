// SIMD kernels of the coverage path. AVX2: a box's rows with its four edges in the
// four lanes (coverage_box.hpp's draw_coverage_rows, without branching on which
// edges a row meets), its partial columns four at a time, and the box setup four
// boxes at a time. AVX-512: eight rows of a box set up at once (lanes = rows), their
// runs of partial columns evaluated with the rows in the lanes and written with one
// masked store per row, and the boxes that share no pixel with another of their class
// written straight into uint8 outputs (StoreU8). Both convert the accumulator to uint8
// eight or sixteen pixels at a time. They evaluate the scalar kernels' formulas
// (ScalarCoverageKernels, piece_ramp) lane by lane with the same operations in the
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
#include "planview/raster/dispatch.hpp"
#include "planview/raster/kernels/setup_avx2.hpp"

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

/// coverage_corners with the four corners in the lanes (the same operations lane by
/// lane; the minima and maxima of finite values do not depend on their order).
PLANVIEW_TARGET("avx2")
inline void coverage_corners(const CoverageFrame& f, const CoverageGrid& g, CoverageQuad& q) {
  const double uc = (f.cx - g.x0) / g.sx, vc = (g.y1 - f.cy) / g.sy;
  const __m256d a = _mm256_setr_pd(f.hw, -f.hw, -f.hw, f.hw), b = _mm256_setr_pd(f.hl, f.hl, -f.hl, -f.hl);
  const __m256d cs = _mm256_set1_pd(f.cs), sn = _mm256_set1_pd(f.sn);
  const __m256d u =
      _mm256_add_pd(_mm256_set1_pd(uc),
                    _mm256_div_pd(_mm256_sub_pd(_mm256_mul_pd(cs, a), _mm256_mul_pd(sn, b)), _mm256_set1_pd(g.sx)));
  const __m256d v =
      _mm256_sub_pd(_mm256_set1_pd(vc),
                    _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(sn, a), _mm256_mul_pd(cs, b)), _mm256_set1_pd(g.sy)));
  _mm256_storeu_pd(q.u, u);
  _mm256_storeu_pd(q.v, v);
  q.umin = lane_min(u);
  q.umax = lane_max(u);
  const double vmin = lane_min(v), vmax = lane_max(v);
  if (!(q.umax > 0 && q.umin < g.columns && vmax > 0 && vmin < g.rows)) return;            // outside, or NaN
  const __m256d un = _mm256_permute4x64_pd(u, 0x39), vn = _mm256_permute4x64_pd(v, 0x39);  // corners k + 1
  const __m256d zero = _mm256_setzero_pd(), half = _mm256_set1_pd(0.5);
  const __m256d dv = _mm256_sub_pd(vn, v);
  const __m256d slope = _mm256_and_pd(_mm256_div_pd(_mm256_sub_pd(un, u), dv), _mm256_cmp_pd(dv, zero, _CMP_NEQ_UQ));
  const __m256d steep = _mm256_andnot_pd(_mm256_set1_pd(-0.0), slope);
  const __m256d sign = _mm256_blendv_pd(_mm256_set1_pd(-0.5), half, _mm256_cmp_pd(dv, zero, _CMP_GT_OQ));
  const __m256d ramp =
      _mm256_and_pd(_mm256_div_pd(sign, steep), _mm256_cmp_pd(steep, _mm256_set1_pd(coverage_min_slope), _CMP_GT_OQ));
  _mm256_storeu_pd(q.slope, slope);
  _mm256_storeu_pd(q.ramp, ramp);
  q.row_begin = vmin > 0 ? floor_nonnegative(vmin) : 0;
  q.row_end = ceil_nonnegative_d(vmax < g.rows ? vmax : g.rows);
}

/// setup_coverage_quad with coverage_corners in AVX2: the same quad, bit for bit.
template <typename T>
PLANVIEW_TARGET("avx2")
CoverageQuad setup_coverage_quad(const Box<T>& box, const CoverageGrid& g) {
  CoverageQuad q;
  CoverageFrame f;
  if (coverage_frame(box, g, f)) avx2::coverage_corners(f, g, q);  // qualified: not detail:: by ADL
  return q;
}

/// The 4 x 4 matrix whose rows are m[0..4), transposed into out[0..4) (4 doubles
/// each, unaligned): out[i][k] = lane i of m[k].
PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void store_transposed(const __m256d* m, double* const out[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(m[0], m[1]), t1 = _mm256_unpackhi_pd(m[0], m[1]);
  const __m256d t2 = _mm256_unpacklo_pd(m[2], m[3]), t3 = _mm256_unpackhi_pd(m[2], m[3]);
  _mm256_storeu_pd(out[0], _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_storeu_pd(out[1], _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_storeu_pd(out[2], _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_storeu_pd(out[3], _mm256_permute2f128_pd(t1, t3, 0x31));
}

/// setup_coverage_quad for the four boxes rows[0..4) (5 scalars each) into q[0..4),
/// with the boxes in the lanes: coverage_frame and coverage_corners operation for
/// operation (fast_sincos4; the bounds as the scalar code's running min and max), so
/// every quad is the scalar one bit for bit. Lanes the vector code cannot finish that
/// way (|yaw| >= 2^19 pi/2, or a box cut down to the grid's disc) are redone by the
/// scalar setup_coverage_quad.
template <typename T>
PLANVIEW_TARGET("avx2")
void setup_coverage_quads4(const T* const rows[4], const CoverageGrid& g, CoverageQuad* q) {
  __m256d in[5];
  for (int j = 0; j < 5; ++j)
    in[j] = _mm256_set_pd(double(rows[3][j]), double(rows[2][j]), double(rows[1][j]), double(rows[0][j]));
  const __m256d x = in[0], y = in[1], yaw = in[2], half = set(0.5);
  const __m256d hw = mul(in[4], half), hl = mul(in[3], half);  // x * 0.5 == x / 2 exactly
  // coverage_frame: the bounding circle, then the disc.
  const __m256d radius = add(hw, hl);
  const __m256d in_circle = all4(gt(add(x, radius), set(g.x0)), lt(sub(x, radius), set(g.x1)),
                                 gt(add(y, radius), set(g.y0)), lt(sub(y, radius), set(g.y1)));
  const int circle_bits = _mm256_movemask_pd(in_circle);
  if (circle_bits == 0) {
    for (int i = 0; i < 4; ++i) q[i] = CoverageQuad{};
    return;
  }
  __m256d sn, cs;
  const __m256d huge = fast_sincos4(yaw, sn, cs);
  const __m256d dx = sub(x, set(0.5 * (g.x0 + g.x1))), dy = sub(y, set(0.5 * (g.y0 + g.y1))), disc = set(g.disc);
  const __m256d s_c = add(mul(cs, dx), mul(sn, dy)), t_c = add(mul(neg(sn), dx), mul(cs, dy));
  const __m256d cut = _mm256_or_pd(gt(add(abs(s_c), hw), disc), gt(add(abs(t_c), hl), disc));
  const int special_bits = _mm256_movemask_pd(_mm256_or_pd(huge, cut));
  // coverage_corners: corner k at (a[k], b[k]) in the box's frame.
  const __m256d sx = set(g.sx), sy = set(g.sy);
  const __m256d uc = _mm256_div_pd(sub(x, set(g.x0)), sx), vc = _mm256_div_pd(sub(set(g.y1), y), sy);
  const __m256d a[4] = {hw, neg(hw), neg(hw), hw}, b[4] = {hl, hl, neg(hl), neg(hl)};
  __m256d u[4], v[4];
  for (int k = 0; k < 4; ++k) {
    u[k] = add(uc, _mm256_div_pd(sub(mul(cs, a[k]), mul(sn, b[k])), sx));
    v[k] = sub(vc, _mm256_div_pd(add(mul(sn, a[k]), mul(cs, b[k])), sy));
  }
  // std::min(m, u) is u < m ? u : m, as _mm256_min_pd(u, m); std::max likewise.
  __m256d umin = u[0], umax = u[0], vmin = v[0], vmax = v[0];
  for (int k = 1; k < 4; ++k) {
    umin = _mm256_min_pd(u[k], umin);
    umax = _mm256_max_pd(u[k], umax);
    vmin = _mm256_min_pd(v[k], vmin);
    vmax = _mm256_max_pd(v[k], vmax);
  }
  const __m256d zero = _mm256_setzero_pd();
  const int inside_bits =
      _mm256_movemask_pd(all4(gt(umax, zero), lt(umin, set(g.columns)), gt(vmax, zero), lt(vmin, set(g.rows))));
  __m256d slope[4], ramp[4];
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) & 3;
    const __m256d dv = sub(v[n], v[k]);
    slope[k] = _mm256_and_pd(_mm256_div_pd(sub(u[n], u[k]), dv), _mm256_cmp_pd(dv, zero, _CMP_NEQ_UQ));
    const __m256d steep = abs(slope[k]);
    const __m256d sign = pick(gt(dv, zero), half, set(-0.5));
    ramp[k] = _mm256_and_pd(_mm256_div_pd(sign, steep), gt(steep, set(coverage_min_slope)));
  }
  double* const us[4] = {q[0].u, q[1].u, q[2].u, q[3].u};
  double* const vs[4] = {q[0].v, q[1].v, q[2].v, q[3].v};
  double* const slopes[4] = {q[0].slope, q[1].slope, q[2].slope, q[3].slope};
  double* const ramps[4] = {q[0].ramp, q[1].ramp, q[2].ramp, q[3].ramp};
  store_transposed(u, us);
  store_transposed(v, vs);
  store_transposed(slope, slopes);
  store_transposed(ramp, ramps);
  alignas(32) double lo_u[4], hi_u[4], lo_v[4], hi_v[4];
  _mm256_store_pd(lo_u, umin);
  _mm256_store_pd(hi_u, umax);
  _mm256_store_pd(lo_v, vmin);
  _mm256_store_pd(hi_v, vmax);
  for (int i = 0; i < 4; ++i) {
    CoverageQuad& o = q[i];
    if (!(circle_bits >> i & 1)) {
      o = CoverageQuad{};
    } else if (special_bits >> i & 1) {
      o = detail::setup_coverage_quad(Box<T>{rows[i][0], rows[i][1], rows[i][2], rows[i][3], rows[i][4]}, g);
    } else {
      o.umin = lo_u[i];
      o.umax = hi_u[i];
      if (inside_bits >> i & 1) {
        o.row_begin = lo_v[i] > 0 ? floor_nonnegative(lo_v[i]) : 0;
        o.row_end = ceil_nonnegative_d(hi_v[i] < g.rows ? hi_v[i] : g.rows);
      } else {  // as coverage_corners leaves it: corners and bounds, no edges, no rows
        for (int k = 0; k < 4; ++k) o.slope[k] = o.ramp[k] = 0;
        o.row_begin = o.row_end = 0;
      }
    }
  }
}

/// A box's edges in the four lanes (edge k from corner k to corner k + 1 in lane
/// k), and which lanes hold its left (descending) and right (ascending) edges.
struct CoverageBoxLanes {
  __m256d vk, uk, slope, ramp, down, sloped, v_lo, v_hi, u_at_lo, u_at_hi;
  // Slots: the left and the right edges in edge order, -1 where a side has fewer
  // (a missing piece, which adds +0). A rectangle has at most two of each; when
  // rounding gives a side three, slots = 4 and slot k is edge k if it is of the side.
  int slots = 2;
  int left_edge[4] = {-1, -1, -1, -1}, right_edge[4] = {-1, -1, -1, -1};

  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE explicit CoverageBoxLanes(const CoverageQuad& q) {
    vk = _mm256_loadu_pd(q.v);
    uk = _mm256_loadu_pd(q.u);
    slope = _mm256_loadu_pd(q.slope);
    ramp = _mm256_loadu_pd(q.ramp);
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
/// An edge that misses the row becomes a piece of height +0 with umin = +inf and
/// w = kh = +0, which adds +0 to every column.
struct CoverageRowLanes {
  __m256d h, umin, w, kh;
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
    const __m256d valid = _mm256_and_pd(e.sloped, _mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (_mm256_movemask_pd(valid) == 0) return false;
    const __m256d u_lo = _mm256_blendv_pd(_mm256_add_pd(e.uk, _mm256_mul_pd(_mm256_sub_pd(lo, e.vk), e.slope)),
                                          e.u_at_lo, _mm256_cmp_pd(lo, e.v_lo, _CMP_EQ_OQ));
    const __m256d u_hi = _mm256_blendv_pd(_mm256_add_pd(e.uk, _mm256_mul_pd(_mm256_sub_pd(hi, e.vk), e.slope)),
                                          e.u_at_hi, _mm256_cmp_pd(hi, e.v_hi, _CMP_EQ_OQ));
    h = _mm256_and_pd(_mm256_blendv_pd(_mm256_sub_pd(lo, hi), _mm256_sub_pd(hi, lo), e.down), valid);
    umin = _mm256_min_pd(u_lo, u_hi);                // u_lo < u_hi ? u_lo : u_hi
    const __m256d umax = _mm256_max_pd(u_hi, u_lo);  // u_lo < u_hi ? u_hi : u_lo
    const __m256d lo_u = _mm256_blendv_pd(cb, _mm256_min_pd(umin, ce), _mm256_cmp_pd(umin, cb, _CMP_GT_OQ));
    const __m256d hi_u = _mm256_blendv_pd(cb, _mm256_min_pd(umax, ce), _mm256_cmp_pd(umax, cb, _CMP_GT_OQ));
    const __m256d c0r = _mm256_round_pd(lo_u, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);     // >= 0: floor
    const __m256d c1r = _mm256_round_pd(hi_u, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);  // ceil
    const __m256d valid_down = _mm256_and_pd(valid, e.down), valid_up = _mm256_andnot_pd(e.down, valid);
    cmin = std::int64_t(std::min(ced, lane_min(_mm256_blendv_pd(inf, c0r, valid))));
    cmax = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid))));
    if (cmin >= cmax) return false;
    const std::int64_t full_begin = std::int64_t(std::max(cbd, lane_max(_mm256_blendv_pd(ninf, c1r, valid_down))));
    const std::int64_t full_end = std::int64_t(std::min(ced, lane_min(_mm256_blendv_pd(inf, c0r, valid_up))));
    height = sum_in_order(_mm256_and_pd(h, valid_down));  // (0 + h) for each left piece, in order
    ib = std::min(std::max(full_begin, cmin), cmax);
    ie = std::min(std::max(full_end, ib), cmax);
    // The pieces' ramps, lane by lane; an edge that misses the row gets the ramp of no
    // piece (umin = +inf, w = h = kh = +0), which is +0 everywhere.
    kh = _mm256_and_pd(e.ramp, valid);
    w = _mm256_and_pd(_mm256_sub_pd(umax, umin), valid);
    umin = _mm256_blendv_pd(inf, umin, valid);
    return true;
  }
};

/// piece_ramp on four lanes.
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE __m256d piece_ramp4(__m256d x, __m256d umin, __m256d w, __m256d h, __m256d kh) {
  const __m256d m = _mm256_max_pd(_mm256_sub_pd(x, umin), _mm256_setzero_pd());  // d > 0 ? d : 0
  const __m256d t = _mm256_min_pd(m, w);                                         // m < w ? m : w
  return _mm256_add_pd(_mm256_mul_pd(h, _mm256_sub_pd(m, t)), _mm256_mul_pd(_mm256_mul_pd(t, kh), t));
}

/// One row's pieces in memory, for broadcasts: their ramps, edge by edge.
struct CoverageRowFields {
  alignas(32) double umin[4], w[4], h[4], kh[4];

  PLANVIEW_TARGET("avx2") PLANVIEW_ALWAYS_INLINE void store(const CoverageRowLanes& row) {
    _mm256_store_pd(umin, row.umin);
    _mm256_store_pd(w, row.w);
    _mm256_store_pd(h, row.h);
    _mm256_store_pd(kh, row.kh);
  }
};

/// ScalarCoverageKernels::partial over columns [from, to) of row, from `start`, four
/// columns per step: A(c) and A(c + 1) sum the ramps of the pieces in the slots
/// `edges` (-1: none), in order.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2")
PLANVIEW_ALWAYS_INLINE void partial_run(const CoverageRowFields& f, Acc* row, std::int64_t from, std::int64_t to,
                                        double start, const int* edges, int n, Op op) {
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d steps = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
  const __m256d end = _mm256_set1_pd(double(to)), a0 = _mm256_set1_pd(start);
  for (std::int64_t c = from; c < to; c += 4) {
    const __m256d x = _mm256_add_pd(_mm256_set1_pd(double(c)), steps), x1 = _mm256_add_pd(x, one);
    __m256d before = zero, after = zero;
    for (int j = 0; j < n; ++j) {
      const int k = edges[j];
      if (k < 0) continue;  // a missing piece adds +0
      const __m256d umin = _mm256_broadcast_sd(f.umin + k), w = _mm256_broadcast_sd(f.w + k);
      const __m256d h = _mm256_broadcast_sd(f.h + k), kh = _mm256_broadcast_sd(f.kh + k);
      before = _mm256_add_pd(before, piece_ramp4(x, umin, w, h, kh));
      after = _mm256_add_pd(after, piece_ramp4(x1, umin, w, h, kh));
    }
    const __m256d a = _mm256_add_pd(a0, _mm256_sub_pd(after, before));
    const __m256d mask = _mm256_and_pd(_mm256_cmp_pd(a, zero, _CMP_GT_OQ), _mm256_cmp_pd(x, end, _CMP_LT_OQ));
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
  // The run of a row without full columns sums the left pieces, then the right ones.
  int both[8];
  for (int s = 0; s < box.slots; ++s) {
    both[s] = box.left_edge[s];
    both[box.slots + s] = box.right_edge[s];
  }
  for (std::int64_t r = r_begin; r < r_end; ++r) {
    if (!rl.setup(box, r, cbd, ced)) continue;
    Acc* row = base + (r - r_origin) * stride - c_origin;
    if (extents) extents[r - r_origin].add(rl.cmin, rl.cmax);
    f.store(rl);
    if (rl.ie > rl.ib) {
      if (rl.cmin < rl.ib) partial_run(f, row, rl.cmin, rl.ib, 0.0, box.left_edge, box.slots, op);
      op.fill(row + rl.ib, rl.ie - rl.ib, rl.height < 1 ? rl.height : 1.0);
      if (rl.ie < rl.cmax) partial_run(f, row, rl.ie, rl.cmax, rl.height, box.right_edge, box.slots, op);
    } else {
      partial_run(f, row, rl.cmin, rl.cmax, 0.0, both, 2 * box.slots, op);
    }
  }
}

}  // namespace avx2

namespace avx512 {

PLANVIEW_AVX512_WARNINGS_BEGIN

/// piece_ramp on eight lanes.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512d piece_ramp8(__m512d x, __m512d umin, __m512d w, __m512d h, __m512d kh) {
  const __m512d m = _mm512_max_pd(_mm512_sub_pd(x, umin), _mm512_setzero_pd());  // d > 0 ? d : 0
  const __m512d t = _mm512_min_pd(m, w);                                         // m < w ? m : w
  return _mm512_add_pd(_mm512_mul_pd(h, _mm512_sub_pd(m, t)), _mm512_mul_pd(_mm512_mul_pd(t, kh), t));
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

/// dst[0, n) = value, 64 bytes per masked store (short spans: no call, no tail loop).
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
inline void fill_bytes(std::uint8_t* dst, std::int64_t n, std::uint8_t value) {
  const __m512i b = _mm512_set1_epi8(char(value));
  for (std::int64_t x = 0; x < n; x += 64)
    _mm512_mask_storeu_epi8(dst + x, n - x >= 64 ? ~__mmask64(0) : _bzhi_u64(~0ull, unsigned(n - x)), b);
}

/// op.fill(dst, n, a) for n >= 1, eight pixels per step (64 for StoreU8).
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE void fill8(Acc* dst, std::int64_t n, double a, Op op) {
  if constexpr (std::is_same<Op, StoreU8>::value) {
    fill_bytes(dst, n, static_cast<std::uint8_t>(a * 255.0 + 0.5));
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
/// each edge k that meets the block (draw_coverage_rows' clipping and ramp, lane by
/// lane) and each row's column ranges. The per-row minima, maxima and sums over the
/// pieces become vertical ones over the four edges, in the same order.
struct CoverageRowBlock {
  // Per edge k of `present` and row i: the piece's ramp; a row the edge misses has
  // umin = +inf and w = h = kh = +0, whose ramp is +0 everywhere.
  alignas(64) double umin[4][8], w[4][8], h[4][8], kh[4][8];
  alignas(64) double cmin[8], cmax[8], ib[8], ie[8], height[8];
  unsigned draw = 0;       // bit i: row i draws something
  unsigned present = 0;    // bit k: edge k meets some row of the block
  unsigned unclamped = 0;  // bit i: row i's cmin is the floor of its pieces' least umin (not cb)

  PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
  PLANVIEW_ALWAYS_INLINE void setup(const double* vk, const double* uk, const double* slope, const double* ramp,
                                    const double* v_lo, const double* v_hi, const double* u_at_lo,
                                    const double* u_at_hi, int down, int sloped, std::int64_t r0, int rows, double cbd,
                                    double ced) {
    const __m512d one = _mm512_set1_pd(1.0), inf = _mm512_set1_pd(HUGE_VAL), ninf = _mm512_set1_pd(-HUGE_VAL);
    const __m512d cb = _mm512_set1_pd(cbd), ce = _mm512_set1_pd(ced), zero = _mm512_setzero_pd();
    const __m512d top = _mm512_add_pd(_mm512_set1_pd(double(r0)), _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0));
    const __m512d bottom = _mm512_add_pd(top, one);
    const __mmask8 in_block = __mmask8(_bzhi_u32(0xFF, unsigned(rows)));
    __m512d lane_c0 = inf, lane_c1 = ninf, down_c1 = ninf, up_c0 = inf, hsum = zero;
    __mmask8 any = 0;
    present = 0;
    for (int k = 0; k < 4; ++k) {
      // All lanes or none, as masks: which kind of edge k is.
      const __mmask8 is_down = __mmask8(-((down >> k) & 1)), is_sloped = __mmask8(-((sloped >> k) & 1));
      const __m512d lo = _mm512_max_pd(_mm512_set1_pd(v_lo[k]), top);
      const __m512d hi = _mm512_min_pd(_mm512_set1_pd(v_hi[k]), bottom);
      const __mmask8 valid = _mm512_cmp_pd_mask(hi, lo, _CMP_GT_OQ) & in_block & is_sloped;
      any |= valid;
      present |= unsigned(valid != 0) << k;
      if (!valid) continue;  // adds +0 everywhere: no run sums it, so its fields stay unset
      const __m512d vkk = _mm512_set1_pd(vk[k]), ukk = _mm512_set1_pd(uk[k]), sk = _mm512_set1_pd(slope[k]);
      const __m512d u_lo = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(lo, _mm512_set1_pd(v_lo[k]), _CMP_EQ_OQ),
                                                _mm512_add_pd(ukk, _mm512_mul_pd(_mm512_sub_pd(lo, vkk), sk)),
                                                _mm512_set1_pd(u_at_lo[k]));
      const __m512d u_hi = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(hi, _mm512_set1_pd(v_hi[k]), _CMP_EQ_OQ),
                                                _mm512_add_pd(ukk, _mm512_mul_pd(_mm512_sub_pd(hi, vkk), sk)),
                                                _mm512_set1_pd(u_at_hi[k]));
      // down ? hi - lo : lo - hi, as (hi - lo) * +-1 (the same bits: hi > lo where valid).
      const __m512d hk =
          _mm512_maskz_mul_pd(valid, _mm512_sub_pd(hi, lo), _mm512_mask_blend_pd(is_down, _mm512_set1_pd(-1.0), one));
      const __m512d mn = _mm512_min_pd(u_lo, u_hi), mx = _mm512_max_pd(u_hi, u_lo);
      // floor and ceil of the extent; the clamp to [cb, ce] that the scalar code applies
      // first is applied to the minima and maxima below (the same integers: cb, ce are).
      const __m512d c0r = _mm512_roundscale_pd(mn, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
      const __m512d c1r = _mm512_roundscale_pd(mx, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
      _mm512_store_pd(umin[k], _mm512_mask_mov_pd(inf, valid, mn));
      _mm512_store_pd(w[k], _mm512_maskz_sub_pd(valid, mx, mn));
      _mm512_store_pd(h[k], hk);
      _mm512_store_pd(kh[k], _mm512_maskz_mov_pd(valid, _mm512_set1_pd(ramp[k])));
      lane_c0 = _mm512_mask_min_pd(lane_c0, valid, lane_c0, c0r);
      lane_c1 = _mm512_mask_max_pd(lane_c1, valid, lane_c1, c1r);
      down_c1 = _mm512_mask_max_pd(down_c1, valid & is_down, down_c1, c1r);
      up_c0 = _mm512_mask_min_pd(up_c0, valid & ~is_down, up_c0, c0r);
      hsum = _mm512_mask_add_pd(hsum, is_down, hsum, hk);  // (0 + h) for each left piece, in edge order
    }
    // The scalar code's c0 = floor(clamp(umin)) is clamp(floor(umin)), and the clamp
    // commutes with the minima and maxima over the pieces; its start values (c_end,
    // c_begin) are where an empty minimum (+inf) or maximum (-inf) clamps to.
    const __m512d vcmin = _mm512_min_pd(_mm512_max_pd(lane_c0, cb), ce);
    const __m512d vcmax = _mm512_min_pd(_mm512_max_pd(lane_c1, cb), ce);
    const __m512d full_begin = _mm512_min_pd(_mm512_max_pd(down_c1, cb), ce);
    const __m512d full_end = _mm512_min_pd(_mm512_max_pd(up_c0, cb), ce);
    const __m512d vib = _mm512_min_pd(_mm512_max_pd(full_begin, vcmin), vcmax);
    const __m512d vie = _mm512_min_pd(_mm512_max_pd(full_end, vib), vcmax);
    draw = unsigned(any & _mm512_cmp_pd_mask(vcmin, vcmax, _CMP_LT_OQ));
    unclamped = unsigned(_mm512_cmp_pd_mask(lane_c0, cb, _CMP_GE_OQ));
    _mm512_store_pd(cmin, vcmin);
    _mm512_store_pd(cmax, vcmax);
    _mm512_store_pd(ib, vib);
    _mm512_store_pd(ie, vie);
    _mm512_store_pd(height, hsum);
  }
};

/// Transposes the 8 x 8 matrix whose rows are m[0..8): afterwards lane j of m[i] is
/// what lane i of m[j] was.
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE void transpose8x8(__m512d (&m)[8]) {
  const __m512d t0 = _mm512_unpacklo_pd(m[0], m[1]), t1 = _mm512_unpackhi_pd(m[0], m[1]);
  const __m512d t2 = _mm512_unpacklo_pd(m[2], m[3]), t3 = _mm512_unpackhi_pd(m[2], m[3]);
  const __m512d t4 = _mm512_unpacklo_pd(m[4], m[5]), t5 = _mm512_unpackhi_pd(m[4], m[5]);
  const __m512d t6 = _mm512_unpacklo_pd(m[6], m[7]), t7 = _mm512_unpackhi_pd(m[6], m[7]);
  const __m512d s0 = _mm512_shuffle_f64x2(t0, t2, 0x88), s1 = _mm512_shuffle_f64x2(t1, t3, 0x88);
  const __m512d s2 = _mm512_shuffle_f64x2(t0, t2, 0xDD), s3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d s4 = _mm512_shuffle_f64x2(t4, t6, 0x88), s5 = _mm512_shuffle_f64x2(t5, t7, 0x88);
  const __m512d s6 = _mm512_shuffle_f64x2(t4, t6, 0xDD), s7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  m[0] = _mm512_shuffle_f64x2(s0, s4, 0x88);
  m[4] = _mm512_shuffle_f64x2(s0, s4, 0xDD);
  m[1] = _mm512_shuffle_f64x2(s1, s5, 0x88);
  m[5] = _mm512_shuffle_f64x2(s1, s5, 0xDD);
  m[2] = _mm512_shuffle_f64x2(s2, s6, 0x88);
  m[6] = _mm512_shuffle_f64x2(s2, s6, 0xDD);
  m[3] = _mm512_shuffle_f64x2(s3, s7, 0x88);
  m[7] = _mm512_shuffle_f64x2(s3, s7, 0xDD);
}

/// Steps (one to eight) of eight lanes of doubles x to bytes round(255 x) (as x * 255 +
/// 0.5 truncated; 0 for x <= 0), transposed: byte 8 i + j of the result is lane i of
/// step j (0 past Steps), so the 64 bits of lane i are row i's bytes. No shuffles:
/// each step is floored into the low bits of a double (adding 2^52, rounding down:
/// the truncation, the value being >= 0) and shifted into its byte of the lane.
template <int Steps>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512i packed_bytes(const __m512d* m) {
  static_assert(Steps >= 1 && Steps <= 8, "one to eight steps");
  const __m512d scale = _mm512_set1_pd(255.0), half = _mm512_set1_pd(0.5), zero = _mm512_setzero_pd();
  const __m512d magic = _mm512_set1_pd(4503599627370496.0);  // 2^52: its ulp is 1
  const __m512i low = _mm512_set1_epi64(0xFF);
  __m512i t = _mm512_setzero_si512();
  for (int j = 0; j < Steps; ++j) {
    const __m512d d = _mm512_max_pd(_mm512_add_pd(_mm512_mul_pd(m[j], scale), half), zero);  // in [0, 256)
    const __m512i bits = _mm512_castpd_si512(
        _mm512_add_round_pd(d, magic, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));  // 2^52 + floor(d)
    // t |= (bits & 0xFF) << 8 j, as t | (bits << 8 j & 0xFF << 8 j)
    t = _mm512_ternarylogic_epi64(t, _mm512_slli_epi64(bits, unsigned(8 * j)), _mm512_slli_epi64(low, unsigned(8 * j)),
                                  0xF8);  // a | (b & c)
  }
  return t;
}

/// One run of partial columns in each row of a block (lanes = rows): row i's run
/// starts at column start[i] and has len[i] columns, each base[i] + (A(c + 1) -
/// A(c)), A summing the ramps of the edges first[0, n_first) (all lanes), then of
/// the edges second[0, n_second) (the lanes of `second_lanes`), each in edge order.
struct CoverageRun {
  alignas(32) std::int32_t start[8], len[8];  // columns < 2^31
  __m512d start_d, base;
  int first[4], second[4];
  int n_first = 0, n_second = 0;
  __mmask8 second_lanes = 0;
  bool with_base = false;  // false: base is +0, which adds nothing to a value that is drawn (> 0)
  // true: A(start) is +-0 in every lane (the run starts at or left of every piece's umin, where
  // each ramp is +-0); d = A(start + 1) - A(start) then has the bits of A(start + 1) wherever it
  // is nonzero, and a zero is never drawn.
  bool starts_at_zero = false;
  std::int32_t longest = 0;

  /// Sets start and len from their lanes (len 0 outside `lanes`), and longest.
  PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
  PLANVIEW_ALWAYS_INLINE void set_columns(__m512d from, __m512d to, __mmask8 lanes) {
    start_d = from;
    const __m512d n_cols = _mm512_maskz_sub_pd(lanes, to, from);
    _mm256_store_si256(reinterpret_cast<__m256i*>(start), _mm512_cvttpd_epi32(from));
    _mm256_store_si256(reinterpret_cast<__m256i*>(len), _mm512_cvttpd_epi32(n_cols));
    longest = std::int32_t(_mm512_reduce_max_pd(n_cols));
  }
};

/// A(start + j) of run `run` in every lane (functions, not lambdas: clang does not
/// give lambdas their enclosing function's target).
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512d run_area(const CoverageRowBlock& blk, const CoverageRun& run, std::int32_t j) {
  const __m512d x = _mm512_add_pd(run.start_d, _mm512_set1_pd(double(j)));
  // The sum starts from the first ramp, not 0 + it: they differ only in the sign of a
  // zero, which no value that is drawn (> 0) can tell.
  __m512d a = _mm512_setzero_pd();
  for (int s = 0; s < run.n_first; ++s) {
    const int k = run.first[s];
    const __m512d t = piece_ramp8(x, _mm512_load_pd(blk.umin[k]), _mm512_load_pd(blk.w[k]), _mm512_load_pd(blk.h[k]),
                                  _mm512_load_pd(blk.kh[k]));
    a = s == 0 ? t : _mm512_add_pd(a, t);
  }
  for (int s = 0; s < run.n_second; ++s) {
    const int k = run.second[s];
    a = _mm512_mask_add_pd(a, run.second_lanes, a,
                           piece_ramp8(x, _mm512_load_pd(blk.umin[k]), _mm512_load_pd(blk.w[k]),
                                       _mm512_load_pd(blk.h[k]), _mm512_load_pd(blk.kh[k])));
  }
  return a;
}

/// The value min(1, base + (A(c + 1) - A(c))) of column c = start + j in every lane
/// (without the min when !Clamp: uint8 stores round 1 + a few ulps to 255 too),
/// given before = A(c); leaves A(c + 1) in before.
template <bool Clamp>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
PLANVIEW_ALWAYS_INLINE __m512d
    run_value(const CoverageRowBlock& blk, const CoverageRun& run, std::int32_t j, __m512d& before) {
  const __m512d after = run_area(blk, run, j + 1);
  const __m512d d = _mm512_sub_pd(after, before);
  before = after;
  const __m512d a = run.with_base ? _mm512_add_pd(run.base, d) : d;
  return Clamp ? _mm512_min_pd(a, _mm512_set1_pd(1.0)) : a;  // a < 1 ? a : 1
}

/// Run `run` of every row of block blk, up to eight columns of each row per step (two
/// or four when no row's run is longer): the ramps are evaluated with the rows in
/// the lanes (piece_ramp8, in ScalarCoverageKernels::partial's order), the values are
/// brought to one row per lane (packed_bytes for StoreU8, transpose8x8 for the
/// others), and each row's columns are written with one masked operation: StoreU8
/// stores the nonzero bytes (a value that rounds to 0 leaves the zero already there),
/// the others combine where the value is > 0.
/// Inlined into both runs' calls (0.7 µs faster than one shared copy on the
/// paper scene, and no slower after a gap, when the instruction caches are cold).
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,avx512vl,bmi2")
PLANVIEW_ALWAYS_INLINE void draw_run(const CoverageRowBlock& blk, const CoverageRun& run, Acc* const* rows, Op op) {
  const __m512d zero = _mm512_setzero_pd();
  __m512d before = run.starts_at_zero ? zero : run_area(blk, run, 0);
  // StoreU8: rows 2 h and 2 h + 1 store from the 16 bytes [16 h, 16 h + 16) of the
  // step's bytes (AVX-512VL masked stores, which split cache lines far less often than
  // 64-byte ones): row i's store of step j0 goes to row_at[i] + j0, 8 (i % 2) bytes
  // before its columns, and its byte mask comes from one 64-bit mask for all rows.
  alignas(64) std::uint64_t row_at[8];
  __m256i len = _mm256_setzero_si256();
  if constexpr (std::is_same<Op, StoreU8>::value) {
    static_assert(sizeof(Acc*) == 8, "the row pointers are loaded as 64-bit lanes");
    len = _mm256_load_si256(reinterpret_cast<const __m256i*>(run.len));
    const __m512i at = _mm512_sub_epi64(
        _mm512_add_epi64(_mm512_loadu_si512(rows),
                         _mm512_cvtepi32_epi64(_mm256_load_si256(reinterpret_cast<const __m256i*>(run.start)))),
        _mm512_set_epi64(8, 0, 8, 0, 8, 0, 8, 0));
    _mm512_store_si512(row_at, at);
  }
  for (std::int32_t j0 = 0; j0 < run.longest; j0 += 8) {
    __m512d m[8];
    constexpr bool clamp = !std::is_same<Op, StoreU8>::value;
    // Two, four or eight columns of each row (most runs have two or fewer).
    const std::int32_t rest = run.longest - j0;
    const int steps = rest <= 2 ? 2 : rest <= 4 ? 4 : 8;
    for (int j = 0; j < 2; ++j) m[j] = run_value<clamp>(blk, run, j0 + j, before);
    for (int j = 2; j < 8; ++j) m[j] = zero;
    if (steps > 2)
      for (int j = 2; j < 4; ++j) m[j] = run_value<clamp>(blk, run, j0 + j, before);
    if (steps > 4)
      for (int j = 4; j < 8; ++j) m[j] = run_value<clamp>(blk, run, j0 + j, before);
    if constexpr (std::is_same<Op, StoreU8>::value) {
      // Row i's bytes are bytes [8 i, 8 i + 8) of t: one masked store per row from
      // 8 i bytes before its columns (the masked-off bytes are not accessed).
      const __m512i t = steps == 2 ? packed_bytes<2>(m) : steps == 4 ? packed_bytes<4>(m) : packed_bytes<8>(m);
      // Zero bytes are not written (the output holds zero there already): a sliver whose
      // coverage rounds to 0 everywhere then writes nothing at all.
      // Row i's columns left in this step, min(max(len - j0, 0), 8), in each byte of
      // lane i: byte b of lane i is kept when b < that.
      const __m256i left = _mm256_min_epi32(
          _mm256_max_epi32(_mm256_sub_epi32(len, _mm256_set1_epi32(j0)), _mm256_setzero_si256()), _mm256_set1_epi32(8));
      const long long lane1 = 0x0808080808080808ll;  // pshufb: every byte of a 64-bit lane from its byte 0
      const __m512i left_bytes =
          _mm512_shuffle_epi8(_mm512_cvtepu32_epi64(left), _mm512_set_epi64(lane1, 0, lane1, 0, lane1, 0, lane1, 0));
      const std::uint64_t keep = std::uint64_t(
          _mm512_cmpgt_epi8_mask(left_bytes, _mm512_set1_epi64(0x0706050403020100ll)) & _mm512_test_epi8_mask(t, t));
      const __m128i pairs[4] = {_mm512_castsi512_si128(t), _mm512_extracti32x4_epi32(t, 1),
                                _mm512_extracti32x4_epi32(t, 2), _mm512_extracti32x4_epi32(t, 3)};
      for (int i = 0; i < 8; ++i)
        _mm_mask_storeu_epi8(reinterpret_cast<void*>(row_at[i] + std::uint64_t(j0)),
                             __mmask16((keep >> (16 * (i / 2))) & (0xFFu << (8 * (i % 2)))), pairs[i / 2]);
    } else {
      transpose8x8(m);
      for (int i = 0; i < 8; ++i) {
        const std::int32_t left = std::min(std::max(run.len[i] - j0, 0), 8);
        const __mmask8 cols = __mmask8(_bzhi_u32(0xFF, unsigned(left)));
        combine8(rows[i] + run.start[i] + j0, m[i], __mmask8(cols & _mm512_cmp_pd_mask(m[i], zero, _CMP_GT_OQ)), op);
      }
    }
  }
}

/// The first two set bits of a 4-bit mask of edges, in order; 4 (no edge) past them.
inline constexpr std::int8_t first_two_edges[16][2] = {{4, 4}, {0, 4}, {1, 4}, {0, 1}, {2, 4}, {0, 2}, {1, 2}, {0, 1},
                                                       {3, 4}, {0, 3}, {1, 3}, {0, 1}, {2, 3}, {0, 2}, {1, 2}, {0, 1}};

/// avx2::draw_coverage_rows eight rows at a time: each block of rows is set up at
/// once (CoverageRowBlock) and its partial columns are evaluated with the rows in
/// the lanes (draw_run): the left runs (in rows without full columns, the run of all
/// pieces), then the right runs. Masked stores write exactly the runs' columns, and
/// few branches depend on the rows. Same operations per lane as the scalar kernels,
/// so the same bits.
template <typename Acc, typename Op>
PLANVIEW_TARGET("avx2,avx512f,avx512bw,avx512vl,bmi2")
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
  const double* ramp = q.ramp;
  _mm256_store_pd(vk, box.vk);
  _mm256_store_pd(uk, box.uk);
  _mm256_store_pd(slope, box.slope);
  _mm256_store_pd(v_lo, box.v_lo);
  _mm256_store_pd(v_hi, box.v_hi);
  _mm256_store_pd(u_at_lo, box.u_at_lo);
  _mm256_store_pd(u_at_hi, box.u_at_hi);
  const int down = _mm256_movemask_pd(box.down), sloped = _mm256_movemask_pd(box.sloped);
  const double cbd = double(c_begin), ced = double(c_end);
  CoverageRowBlock blocks[2];  // this block and the next, set up one block ahead
  // The slots of each side's edges (CoverageBoxLanes' left_edge and right_edge), a missing
  // one as edge 4, which is never present. From the sides' edge masks by table: branches on
  // them, and 4-byte stores read back as one 8-byte load, stalled every call.
  int left_slot[4], right_slot[4];
  const int left_edges = down & sloped, right_edges = ~down & sloped & 15;
  if (box.slots == 2) {
    left_slot[0] = first_two_edges[left_edges][0];
    left_slot[1] = first_two_edges[left_edges][1];
    right_slot[0] = first_two_edges[right_edges][0];
    right_slot[1] = first_two_edges[right_edges][1];
  } else {
    for (int k = 0; k < 4; ++k) {
      left_slot[k] = (left_edges >> k & 1) ? k : 4;
      right_slot[k] = (right_edges >> k & 1) ? k : 4;
    }
  }
  CoverageRun left, right;
  right.with_base = true;
  // A right run starts at ie, the floor of the least umin of its row's right pieces (the only
  // ones it sums): its start's area is +-0. (Where that floor is below cb, ie clamps to ib
  // and the row has no right run.)
  right.starts_at_zero = true;
  left.base = _mm512_setzero_pd();
  // The block's row pointers, written with one vector store: draw_run reads them as one
  // vector, which eight scalar stores could not forward to (a stall per run).
  alignas(64) Acc* rows[8];
  static_assert(sizeof(Acc*) == 8, "the row pointers are 64-bit lanes");
  const std::int64_t row_bytes = stride * std::int64_t(sizeof(Acc));
  const __m512i row_offsets = _mm512_set_epi64(7 * row_bytes, 6 * row_bytes, 5 * row_bytes, 4 * row_bytes,
                                               3 * row_bytes, 2 * row_bytes, row_bytes, 0);
  const __m512i lane_index = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  alignas(64) std::uint8_t fill_byte[64];
  blocks[0].setup(vk, uk, slope, ramp, v_lo, v_hi, u_at_lo, u_at_hi, down, sloped, r_begin,
                  int(std::min<std::int64_t>(8, r_end - r_begin)), cbd, ced);
  int current = 0;
  for (std::int64_t r0 = r_begin; r0 < r_end; r0 += 8, current ^= 1) {
    const int n_rows = int(std::min<std::int64_t>(8, r_end - r0));
    // The next block's setup comes first: independent of this block's runs, it fills
    // their latencies.
    if (r0 + 8 < r_end)
      blocks[current ^ 1].setup(vk, uk, slope, ramp, v_lo, v_hi, u_at_lo, u_at_hi, down, sloped, r0 + 8,
                                int(std::min<std::int64_t>(8, r_end - r0 - 8)), cbd, ced);
    const CoverageRowBlock& blk = blocks[current];
    if (!blk.draw) continue;
    const __mmask8 draw = __mmask8(blk.draw);
    const __m512d cmin = _mm512_load_pd(blk.cmin), cmax = _mm512_load_pd(blk.cmax);
    const __m512d ib = _mm512_load_pd(blk.ib), ie = _mm512_load_pd(blk.ie);
    // Rows with full columns [ib, ie): a left run [cmin, ib) of the left pieces and a
    // right run [ie, cmax) of the row's height plus the right pieces. Rows without:
    // one run [cmin, cmax) of the left, then the right pieces.
    const __mmask8 full = draw & _mm512_cmp_pd_mask(ie, ib, _CMP_GT_OQ);
    left.set_columns(cmin, _mm512_mask_mov_pd(cmax, full, ib), draw);
    left.second_lanes = __mmask8(draw & ~full);
    // Each run sums the edges of its slots that meet the block (the others add +0).
    // (Each slot is stored on its own: a copy of the array would read two 4-byte stores
    // back as one 8-byte load, which stalls.)
    int n_left = 0, n_right = 0;
    for (int s = 0; s < box.slots; ++s) {
      left.first[n_left] = left_slot[s];
      n_left += (blk.present >> left_slot[s]) & 1;
      right.first[n_right] = right_slot[s];
      left.second[n_right] = right_slot[s];
      n_right += (blk.present >> right_slot[s]) & 1;
    }
    left.n_first = n_left;
    left.n_second = left.second_lanes ? n_right : 0;
    // A left run starts at cmin, the floor of the least umin of its row's pieces, unless
    // clamped to cb; its start's area is then +-0.
    left.starts_at_zero = (blk.unclamped & blk.draw) == blk.draw;
    right.n_first = n_right;
    right.set_columns(ie, cmax, full);
    right.base = _mm512_load_pd(blk.height);
    // Rows past the block's end point at its last row and draw nothing.
    // (Integer arithmetic on the addresses: base + ((r0 + min(i, n_rows - 1) - r_origin) * stride - c_origin).)
    const std::int64_t first_row = std::int64_t(reinterpret_cast<std::uintptr_t>(base)) +
                                   ((r0 - r_origin) * stride - c_origin) * std::int64_t(sizeof(Acc));
    const __m512i last = _mm512_set1_epi64(n_rows - 1);
    _mm512_store_si512(reinterpret_cast<void*>(rows),
                       _mm512_add_epi64(_mm512_set1_epi64(first_row),
                                        _mm512_permutexvar_epi64(_mm512_min_epi64(lane_index, last), row_offsets)));
    if constexpr (std::is_same<Op, StoreU8>::value) {
      // The full columns, up to 64 per row at once (a length <= 0 writes nothing).
      const __m512d h1 = _mm512_min_pd(_mm512_load_pd(blk.height), _mm512_set1_pd(1.0));
      const __m256i hb =
          _mm512_cvttpd_epi32(_mm512_add_pd(_mm512_mul_pd(h1, _mm512_set1_pd(255.0)), _mm512_set1_pd(0.5)));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(fill_byte), _mm512_cvtepi32_epi8(_mm512_castsi256_si512(hb)));
      alignas(32) std::int32_t fb[8], fn[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(fb), _mm512_cvttpd_epi32(ib));
      _mm256_store_si256(reinterpret_cast<__m256i*>(fn), _mm512_maskz_cvttpd_epi32(full, _mm512_sub_pd(ie, ib)));
      bool longer = false;
      for (int i = 0; i < 8; ++i) {
        const std::int32_t n = std::min(fn[i], 64);
        longer |= fn[i] > 64;
        const __mmask64 cols = fill_byte[i] ? _bzhi_u64(~0ull, unsigned(n)) : __mmask64(0);  // 0: nothing to write
        _mm512_mask_storeu_epi8(rows[i] + fb[i], cols, _mm512_set1_epi8(char(fill_byte[i])));
      }
      if (longer)
        for (int i = 0; i < 8; ++i)
          if (fn[i] > 64 && fill_byte[i])
            fill8(rows[i] + fb[i] + 64, fn[i] - 64, blk.height[i] < 1 ? blk.height[i] : 1.0, op);
    } else {
      for (unsigned todo = blk.draw; todo; todo &= todo - 1) {
        const int i = __builtin_ctz(todo);
        const std::int64_t fb = std::int64_t(blk.ib[i]), fe = std::int64_t(blk.ie[i]);
        if (extents) {
          CoverageRowExtents& e = extents[r0 + i - r_origin];
          e.add(std::int64_t(blk.cmin[i]), std::int64_t(blk.cmax[i]));
          // A row wholly inside the box: its full columns end at 1, stored as 255 after the
          // accumulator (CoverageRowExtents), which they leave alone.
          if (fe > fb && blk.height[i] >= 1 && e.add_full(fb, fe)) continue;
        }
        if (fe > fb) fill8(rows[i] + fb, fe - fb, blk.height[i] < 1 ? blk.height[i] : 1.0, op);
      }
    }
    draw_run(blk, left, rows, op);
    if (right.longest > 0) draw_run(blk, right, rows, op);
  }
}

/// rows_meet (coverage_box.hpp) for the rows r0 + i in the lanes i, the same
/// operations lane by lane (max_pd(x, y) for std::max(y, x), min_pd likewise): bit i
/// of the result is rows_meet(a, b, r0 + i).
PLANVIEW_TARGET("avx2,avx512f,avx512bw,bmi2")
inline unsigned rows_meet8(const CoverageQuad& a, const CoverageQuad& b, std::int64_t r0) {
  const __m512d top = _mm512_add_pd(_mm512_set1_pd(double(r0)), _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0));
  const __m512d bottom = _mm512_add_pd(top, _mm512_set1_pd(1.0)), limit = _mm512_set1_pd(1e300);
  const __m512d one = _mm512_set1_pd(1.0);
  __m512d lo[2], hi[2];
  __mmask8 unsure = 0;
  const CoverageQuad* quads[2] = {&a, &b};
  for (int i = 0; i < 2; ++i) {
    const CoverageQuad& q = *quads[i];
    __m512d l = _mm512_set1_pd(HUGE_VAL), h = _mm512_set1_pd(-HUGE_VAL);
    for (int k = 0; k < 4; ++k) {
      const int n = (k + 1) & 3;
      const double v0 = std::min(q.v[k], q.v[n]), v1 = std::max(q.v[k], q.v[n]);
      const __m512d from = _mm512_max_pd(top, _mm512_set1_pd(v0)), to = _mm512_min_pd(bottom, _mm512_set1_pd(v1));
      const __mmask8 reaches = _mm512_cmp_pd_mask(from, to, _CMP_LE_OQ);
      const __m512d vk = _mm512_set1_pd(q.v[k]), uk = _mm512_set1_pd(q.u[k]), sk = _mm512_set1_pd(q.slope[k]);
      const __m512d u_from = _mm512_add_pd(uk, _mm512_mul_pd(_mm512_sub_pd(from, vk), sk));
      const __m512d u_to = _mm512_add_pd(uk, _mm512_mul_pd(_mm512_sub_pd(to, vk), sk));
      const __mmask8 finite = _mm512_cmp_pd_mask(_mm512_abs_pd(u_from), limit, _CMP_LE_OQ) &
                              _mm512_cmp_pd_mask(_mm512_abs_pd(u_to), limit, _CMP_LE_OQ);
      unsure |= __mmask8(reaches & ~finite);
      l = _mm512_mask_min_pd(l, reaches, _mm512_min_pd(u_to, u_from), l);
      h = _mm512_mask_max_pd(h, reaches, _mm512_max_pd(u_to, u_from), h);
    }
    unsure |= __mmask8(~_mm512_cmp_pd_mask(l, h, _CMP_LE_OQ));
    lo[i] = l;
    hi[i] = h;
  }
  const __m512d lo0 = _mm512_sub_pd(_mm512_roundscale_pd(lo[0], _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC), one);
  const __m512d lo1 = _mm512_sub_pd(_mm512_roundscale_pd(lo[1], _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC), one);
  const __m512d hi0 = _mm512_add_pd(_mm512_roundscale_pd(hi[0], _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC), one);
  const __m512d hi1 = _mm512_add_pd(_mm512_roundscale_pd(hi[1], _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC), one);
  const __mmask8 meet = _mm512_cmp_pd_mask(lo0, hi1, _CMP_LT_OQ) & _mm512_cmp_pd_mask(lo1, hi0, _CMP_LT_OQ);
  return unsigned(__mmask8(unsure | meet));
}

/// dst[x] = round(255 * src[x]) (as src[x] * 255 + 0.5, truncated) where src[x] > 0,
/// for x in [lo, hi), sixteen per step, the last step masked; then src[x] = 0.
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
    const __mmask16 drawn =
        __mmask16(_mm512_cmp_pd_mask(a, zero, _CMP_GT_OQ) | (unsigned(_mm512_cmp_pd_mask(b, zero, _CMP_GT_OQ)) << 8));
    _mm512_mask_storeu_epi8(dst + x, __mmask64(k & drawn), _mm512_castsi128_si512(bytes));
    _mm512_mask_storeu_pd(src + x, __mmask8(k), zero);
    _mm512_mask_storeu_pd(src + x + 8, __mmask8(k >> 8), zero);
  }
}

PLANVIEW_AVX512_WARNINGS_END

}  // namespace avx512

namespace avx2 {

/// dst[x] = round(255 * src[x]) (as src[x] * 255 + 0.5, truncated) where src[x] > 0,
/// for x in [lo, hi), eight per step (the other bytes of a step are kept); then
/// src[x] = 0.
PLANVIEW_TARGET("avx2")
inline void coverage_store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
  const __m256d scale = _mm256_set1_pd(255.0), half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  std::int64_t x = lo;
  for (; x + 8 <= hi; x += 8) {
    const __m256d a = _mm256_loadu_pd(src + x), b = _mm256_loadu_pd(src + x + 4);
    const __m128i i0 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(a, scale), half));
    const __m128i i1 = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(b, scale), half));
    const __m128i w = _mm_packus_epi32(i0, i1);  // values in [0, 255]: no saturation
    // Lanes with src > 0 as bytes: the 32-bit halves of the 64-bit compare masks.
    const __m128i m0 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        _mm256_castpd_si256(_mm256_cmp_pd(a, zero, _CMP_GT_OQ)), _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7)));
    const __m128i m1 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        _mm256_castpd_si256(_mm256_cmp_pd(b, zero, _CMP_GT_OQ)), _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7)));
    const __m128i mw = _mm_packs_epi32(m0, m1);  // -1 or 0 per pixel, as 16 bits
    const __m128i old = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(dst + x));
    const __m128i bytes = _mm_blendv_epi8(old, _mm_packus_epi16(w, w), _mm_packs_epi16(mw, mw));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + x), bytes);
    _mm256_storeu_pd(src + x, zero);
    _mm256_storeu_pd(src + x + 4, zero);
  }
  for (; x < hi; ++x) {
    if (src[x] > 0) dst[x] = static_cast<std::uint8_t>(src[x] * 255.0 + 0.5);
    src[x] = 0;
  }
}

}  // namespace avx2

/// The box setup of the AVX2 and AVX-512 kernel sets: AVX2, one box or four at a time.
struct Avx2CoverageSetup {
  template <typename T>
  static CoverageQuad setup_quad(const Box<T>& box, const CoverageGrid& g) {
    return avx2::setup_coverage_quad(box, g);
  }
  template <typename T>
  static void setup_quads4(const T* const rows[4], const CoverageGrid& g, CoverageQuad* q) {
    avx2::setup_coverage_quads4(rows, g, q);
  }
};

/// The AVX-512 kernels of the coverage path: avx512::draw_coverage_rows and the
/// uint8 conversion.
struct Avx512CoverageKernels : Avx2CoverageSetup {
  /// Boxes alone on their pixels are written straight into uint8 outputs.
  static constexpr bool direct_u8 = true;
  /// Sorts the head's keys (distinct) by rank.
  static void sort_keys(std::uint64_t* keys, std::size_t n) { detail::sort_keys(SimdBackend::avx512, keys, n); }
  /// rows_meet for rows r0 .. r0 + 7 (bits 0 to 7), the rows in the lanes.
  static unsigned rows_meet8(const CoverageQuad& a, const CoverageQuad& b, std::int64_t r0) {
    return avx512::rows_meet8(a, b, r0);
  }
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
  /// dst[0, n) = 255 (a saturated span, CoverageRowExtents), 64 bytes per masked store.
  static void fill_u8(std::uint8_t* dst, std::int64_t n) { avx512::fill_bytes(dst, n, 255); }
};

/// The AVX2 kernels of the coverage path.
struct Avx2CoverageKernels : Avx2CoverageSetup {
  static constexpr bool direct_u8 = false;
  /// Sorts the head's keys (distinct) by rank.
  static void sort_keys(std::uint64_t* keys, std::size_t n) { detail::sort_keys(SimdBackend::avx2, keys, n); }
  template <typename Acc, typename Op>
  static void draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr) {
    avx2::draw_coverage_rows<Acc, Op>(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op, extents);
  }
  static void store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
    avx2::coverage_store_u8(dst, src, lo, hi);
  }
  /// dst[0, n) = 255 (a saturated span, CoverageRowExtents).
  static void fill_u8(std::uint8_t* dst, std::int64_t n) { ScalarCoverageKernels::fill_u8(dst, n); }
};

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END

#endif  // PLANVIEW_X86_SIMD
