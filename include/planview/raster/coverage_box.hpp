// Exact coverage, stage 1 and 2: a rotated box becomes, row by row, the exact
// fraction of every pixel's area that it covers.
//
// Pixel units: u = (X - x0) / sx, v = (y1 - Y) / sy, so pixel (r, c) is the unit
// square [c, c + 1] x [r, r + 1]. The box is a quadrilateral in these units. Within
// row strip [r, r + 1], each of its four edges clipped to the strip is a piece of
// signed height h (+ for the descending, left, edges, - for the ascending, right,
// ones) over the u extent [umin, umin + w]. The area of the strip's part of the box
// left of the vertical line u = x is the sum over the pieces of h times the ramp
// integral (the font-rs / stb_truetype v2 accumulation, in closed form)
//   S(x) = (m - t) + t^2 / (2 w),  m = max(x - umin, 0),  t = min(m, w)
// (the part of the piece's height left of u rises linearly from 0 at umin to 1 at
// umin + w; a vertical piece, w = 0, has S(x) = m), so column c covers
// A(c + 1) - A(c) of the pixel, A being that sum. The columns between the left and
// the right pieces are filled with the row's height without any per-pixel work; a
// run of columns left of them sums the left pieces only, and a run right of them
// the height plus the right pieces' ramps. Geometry runs in double whatever the box
// scalar is.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/detail/sincos.hpp"
#include "planview/grid.hpp"
#include "planview/raster/coverage_combine.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

namespace detail {

/// What the coverage setup needs of a grid, in double, computed once per call.
struct CoverageGrid {
  double x0, x1, y0, y1;
  double sx, sy;         // pixel size in metres
  double rows, columns;  // H and W as double
  double disc;           // radius of the grid's circumscribed disc, a little widened
  std::int64_t height, width;

  template <typename T>
  explicit CoverageGrid(const PlanGrid<T>& g)
      : x0(double(g.x0)),
        x1(double(g.x1)),
        y0(double(g.y0)),
        y1(double(g.y1)),
        sx((double(g.x1) - double(g.x0)) / double(g.width)),
        sy((double(g.y1) - double(g.y0)) / double(g.height)),
        rows(double(g.height)),
        columns(double(g.width)),
        disc(0.5 * std::hypot(x1 - x0, y1 - y0) * (1 + 1e-9) + 1e-300),
        height(g.height),
        width(g.width) {}
};

/// A box in pixel units: its corners, their bounds and the rows it touches.
struct CoverageQuad {
  double u[4] = {0, 0, 0, 0}, v[4] = {0, 0, 0, 0};  // corners FR, FL, RL, RR
  double slope[4] = {0, 0, 0, 0};                   // du/dv of edge k (corner k to k + 1); 0 for a horizontal one
  double ramp[4] = {0, 0, 0, 0};  // kh of edge k's pieces: +-1 / (2 |slope|), + on a left edge; 0 if near vertical
  double umin = 0, umax = 0;
  std::int64_t row_begin = 0, row_end = 0;  // row_end <= row_begin: nothing to draw

  bool empty() const { return row_end <= row_begin; }
};

/// Edges with |du/dv| at most this count as vertical (their pieces' ramps have no
/// quadratic part): a piece's width is |slope| times its height, so the part left
/// out, below 1e-200 of the pixel, is far below any rounding.
constexpr double coverage_min_slope = 1e-200;

/// floor(x) for finite 0 <= x < 2^62 without a libm call.
PLANVIEW_ALWAYS_INLINE std::int64_t floor_nonnegative(double x) { return static_cast<std::int64_t>(x); }
/// ceil(x) for finite 0 <= x < 2^62 without a libm call.
PLANVIEW_ALWAYS_INLINE std::int64_t ceil_nonnegative_d(double x) {
  const std::int64_t t = static_cast<std::int64_t>(x);
  return t + (double(t) < x ? 1 : 0);
}

/// A box's centre, half sizes and heading, in metres, as the coverage setup uses them.
struct CoverageFrame {
  double cx, cy, hw, hl, sn, cs;
};

/// coverage_frame of the box centred on (x, y) with half sizes hw (across) and hl
/// (along), heading given by its sine and cosine: false when it misses the grid's
/// circumscribed disc; a box far larger than the grid is cut down to its part within
/// that disc (the same intersection with the grid): corners ~1e100 px away would
/// otherwise cancel every pixel's area away. Boxes within the disc are unchanged.
inline bool coverage_frame_oriented(double x, double y, double hw, double hl, double sn, double cs,
                                    const CoverageGrid& g, CoverageFrame& f) {
  double cx = x, cy = y;
  const double gx = 0.5 * (g.x0 + g.x1), gy = 0.5 * (g.y0 + g.y1);
  const double disc = g.disc;
  const double s_c = cs * (x - gx) + sn * (y - gy), t_c = -sn * (x - gx) + cs * (y - gy);
  if (std::abs(s_c) + hw > disc || std::abs(t_c) + hl > disc) {
    const double s0 = std::max(s_c - hw, -disc), s1 = std::min(s_c + hw, disc);
    const double t0 = std::max(t_c - hl, -disc), t1 = std::min(t_c + hl, disc);
    if (!(s0 < s1 && t0 < t1)) return false;  // misses the disc, hence the grid
    const double sm = 0.5 * (s0 + s1), tm = 0.5 * (t0 + t1);
    cx = gx + cs * sm - sn * tm;
    cy = gy + sn * sm + cs * tm;
    hw = 0.5 * (s1 - s0);
    hl = 0.5 * (t1 - t0);
  }
  f = CoverageFrame{cx, cy, hw, hl, sn, cs};
  return true;
}

/// Whether a box centred on (x, y) with bounding circle radius `radius` may reach the grid.
PLANVIEW_ALWAYS_INLINE bool coverage_circle_meets(double x, double y, double radius, const CoverageGrid& g) {
  return x + radius > g.x0 && x - radius < g.x1 && y + radius > g.y0 && y - radius < g.y1;
}

/// The first part of setup_coverage_quad: false (the box is empty) when box's bounding
/// circle misses the grid, in O(1) and before any trigonometry, or as
/// coverage_frame_oriented.
template <typename T>
bool coverage_frame(const Box<T>& box, const CoverageGrid& g, CoverageFrame& f) {
  const double x = double(box.x), y = double(box.y);
  const double hw = double(box.width) / 2, hl = double(box.length) / 2;
  if (!coverage_circle_meets(x, y, hw + hl, g)) return false;
  double sn, cs;
  fast_sincos(double(box.yaw), sn, cs);
  return coverage_frame_oriented(x, y, hw, hl, sn, cs, g, f);
}

/// The second part of setup_coverage_quad: the corners in pixel units, their bounds,
/// the edges' slopes and ramps, and the rows (q stays empty when the box misses the
/// grid). The SIMD setup (kernels/coverage_avx2.hpp) evaluates the same operations.
inline void coverage_corners(const CoverageFrame& f, const CoverageGrid& g, CoverageQuad& q) {
  // Corners relative to the centre first: no cancellation for small boxes far from the origin.
  const double uc = (f.cx - g.x0) / g.sx, vc = (g.y1 - f.cy) / g.sy;
  const double a[4] = {f.hw, -f.hw, -f.hw, f.hw}, b[4] = {f.hl, f.hl, -f.hl, -f.hl};
  double vmin = 0, vmax = 0;
  for (int k = 0; k < 4; ++k) {
    q.u[k] = uc + (f.cs * a[k] - f.sn * b[k]) / g.sx;
    q.v[k] = vc - (f.sn * a[k] + f.cs * b[k]) / g.sy;
    if (k == 0) {
      q.umin = q.umax = q.u[0];
      vmin = vmax = q.v[0];
    } else {
      q.umin = std::min(q.umin, q.u[k]);
      q.umax = std::max(q.umax, q.u[k]);
      vmin = std::min(vmin, q.v[k]);
      vmax = std::max(vmax, q.v[k]);
    }
  }
  if (!(q.umax > 0 && q.umin < g.columns && vmax > 0 && vmin < g.rows)) return;  // outside, or NaN
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) & 3;
    const double dv = q.v[n] - q.v[k];
    q.slope[k] = dv != 0 ? (q.u[n] - q.u[k]) / dv : 0;
    // h / (2 w) of every piece of the edge, as w = |slope| |h|.
    const double steep = std::abs(q.slope[k]);
    q.ramp[k] = steep > coverage_min_slope ? (dv > 0 ? 0.5 : -0.5) / steep : 0.0;
  }
  q.row_begin = vmin > 0 ? floor_nonnegative(vmin) : 0;
  q.row_end = ceil_nonnegative_d(vmax < g.rows ? vmax : g.rows);
}

/// Sets up box (x, y, yaw, length, width) for coverage on grid g. A box wholly
/// outside the grid (or touching it only along a line) comes back empty, in O(1)
/// and before any trigonometry when its bounding circle misses the grid.
template <typename T>
CoverageQuad setup_coverage_quad(const Box<T>& box, const CoverageGrid& g) {
  CoverageQuad q;
  CoverageFrame f;
  if (coverage_frame(box, g, f)) coverage_corners(f, g, q);
  return q;
}

/// One edge of the box clipped to a row strip.
struct CoveragePiece {
  double h;             // signed height: + for a left (descending) edge, - for a right one
  double umin, umax;    // its column extent in pixel units
  double w;             // umax - umin
  double kh;            // h / (2 w) = +-1 / (2 |slope|) (CoverageQuad::ramp), or 0 for a vertical edge
  std::int64_t c0, c1;  // its partial columns: before c0 it adds 0, from c1 on its whole height h
};

/// h * S(x), the piece's share of the area left of u = x (see the file comment):
/// the SIMD kernels evaluate exactly these operations in this order (max and min
/// for the ternaries).
PLANVIEW_ALWAYS_INLINE double piece_ramp(double x, double umin, double w, double h, double kh) {
  const double d = x - umin;
  const double m = d > 0 ? d : 0.0, t = m < w ? m : w;
  return h * (m - t) + (t * kh) * t;
}
PLANVIEW_ALWAYS_INLINE double piece_ramp(const CoveragePiece& p, double x) {
  return piece_ramp(x, p.umin, p.w, p.h, p.kh);
}

/// Up to four column intervals [lo, hi) of one row that cover what boxes wrote (a
/// fifth is merged into the last; so is one that meets the last or nearly). They may
/// overlap and cover columns no box wrote (zeros): the stores write only where the
/// accumulator is > 0 and re-zero it, so a pixel is stored once.
/// A kernel may also record up to four saturated spans [full_lo, full_hi): full
/// columns of a row that lies wholly inside a box (height >= 1). Whatever else is
/// combined into such a pixel, in any order, it ends at exactly 1 (min(1, x + 1) =
/// max(x, 1) = 1 for x in [0, 1], and only values > 0 are combined), so the kernel
/// leaves the accumulator alone there and the store writes 255 after the intervals.
struct CoverageRowExtents {
  int n = 0;
  int n_full = 0;
  std::int64_t lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
  std::int64_t full_lo[4] = {0, 0, 0, 0}, full_hi[4] = {0, 0, 0, 0};

  void clear() {
    n = 0;
    n_full = 0;
  }
  /// Adds [a, b), merged into the last interval when they overlap or lie within 16 columns
  /// of each other (the store then reads each column once, the gap's zeros at most one step).
  void add(std::int64_t a, std::int64_t b) {
    if (n > 0 && a <= hi[n - 1] + 16 && b + 16 >= lo[n - 1]) {
      lo[n - 1] = std::min(lo[n - 1], a);
      hi[n - 1] = std::max(hi[n - 1], b);
    } else if (n < 4) {
      lo[n] = a;
      hi[n] = b;
      ++n;
    } else {
      lo[3] = std::min(lo[3], a);
      hi[3] = std::max(hi[3], b);
    }
  }
  /// Records the saturated span [a, b); false (nothing recorded) when four are.
  bool add_full(std::int64_t a, std::int64_t b) {
    if (n_full == 4) return false;
    full_lo[n_full] = a;
    full_hi[n_full] = b;
    ++n_full;
    return true;
  }
};

/// The combining writes: dst = min(1, dst + a) or max(dst, a), for a in [0, 1].
struct CombineSum {
  template <typename Acc>
  PLANVIEW_ALWAYS_INLINE void operator()(Acc& dst, double a) const {
    const Acc s = Acc(dst + Acc(a));
    dst = s < Acc(1) ? s : Acc(1);
  }
  /// The same for the n pixels from dst on, all with value a (a loop that vectorizes).
  template <typename Acc>
  PLANVIEW_ALWAYS_INLINE void fill(Acc* __restrict dst, std::int64_t n, double a) const {
    const Acc v = Acc(a);
    for (std::int64_t i = 0; i < n; ++i) {
      const Acc s = dst[i] + v;
      dst[i] = s < Acc(1) ? s : Acc(1);
    }
  }
};
struct CombineMax {
  template <typename Acc>
  PLANVIEW_ALWAYS_INLINE void operator()(Acc& dst, double a) const {
    const Acc v = Acc(a);
    dst = v > dst ? v : dst;
  }
  /// The same for the n pixels from dst on, all with value a (a loop that vectorizes).
  template <typename Acc>
  PLANVIEW_ALWAYS_INLINE void fill(Acc* __restrict dst, std::int64_t n, double a) const {
    const Acc v = Acc(a);
    for (std::int64_t i = 0; i < n; ++i) dst[i] = v > dst[i] ? v : dst[i];
  }
};

/// The write of a box that alone reaches its pixels, into a zeroed uint8 output:
/// round(255 * a), as the uint8 path stores min(1, 0 + a) (or max(0, a)) of a in (0, 1].
struct StoreU8 {
  PLANVIEW_ALWAYS_INLINE void operator()(std::uint8_t& dst, double a) const {
    dst = static_cast<std::uint8_t>(a * 255.0 + 0.5);
  }
  PLANVIEW_ALWAYS_INLINE void fill(std::uint8_t* dst, std::int64_t n, double a) const {
    std::memset(dst, static_cast<std::uint8_t>(a * 255.0 + 0.5), static_cast<std::size_t>(n));
  }
};

/// Whether quads a and b may write a common pixel of row r: their u extents within
/// the row strip (over their edges clipped to it), widened by a column on each side
/// so that the kernels' rounding stays inside; true whenever an extent is not finite
/// (slivers with infinite slopes), so that such boxes accumulate.
inline bool rows_meet(const CoverageQuad& a, const CoverageQuad& b, std::int64_t r) {
  // Without a branch per edge (which edges reach the row changes row by row, and
  // mispredicts): an edge that misses the strip leaves the extent as it is. The
  // AVX-512 rows_meet8 evaluates the same operations for eight rows.
  double lo[2], hi[2];
  bool unsure = false;
  const double top = double(r), bottom = top + 1;
  const CoverageQuad* quads[2] = {&a, &b};
  for (int i = 0; i < 2; ++i) {
    const CoverageQuad& q = *quads[i];
    double l = HUGE_VAL, h = -HUGE_VAL;
    for (int k = 0; k < 4; ++k) {
      const int n = (k + 1) & 3;
      const double v0 = std::min(q.v[k], q.v[n]), v1 = std::max(q.v[k], q.v[n]);
      const double from = std::max(v0, top), to = std::min(v1, bottom);
      const bool reaches = from <= to;
      const double u_from = q.u[k] + (from - q.v[k]) * q.slope[k], u_to = q.u[k] + (to - q.v[k]) * q.slope[k];
      const int finite = int(std::abs(u_from) <= 1e300) & int(std::abs(u_to) <= 1e300);  // not 0 * inf, inf
      unsure |= (int(reaches) & (finite ^ 1)) != 0;
      l = reaches ? std::min(l, std::min(u_from, u_to)) : l;
      h = reaches ? std::max(h, std::max(u_from, u_to)) : h;
    }
    unsure |= !(l <= h);  // no extent found in a row both reach
    lo[i] = l;
    hi[i] = h;
  }
  if (unsure) return true;  // assume they meet
  return std::floor(lo[0]) - 1 < std::ceil(hi[1]) + 1 && std::floor(lo[1]) - 1 < std::ceil(hi[0]) + 1;
}

/// rows_meet for rows r0, ..., r0 + 7 as bits 0 to 7.
inline unsigned rows_meet8(const CoverageQuad& a, const CoverageQuad& b, std::int64_t r0) {
  unsigned meet = 0;
  for (int i = 0; i < 8; ++i) meet |= unsigned(rows_meet(a, b, r0 + i)) << i;
  return meet;
}

/// The scalar kernels of the coverage path, the reference that every SIMD kernel
/// (kernels/coverage_avx2.hpp) matches bit for bit.
struct ScalarCoverageKernels {
  /// The reference accumulates every box (no direct uint8 writes).
  static constexpr bool direct_u8 = false;
  /// setup_coverage_quad, which the SIMD kernels' setups match bit for bit.
  template <typename T>
  static CoverageQuad setup_quad(const Box<T>& box, const CoverageGrid& g) {
    return setup_coverage_quad(box, g);
  }
  /// Sorts the head's keys (distinct).
  static void sort_keys(std::uint64_t* keys, std::size_t n) { std::sort(keys, keys + n); }
  /// setup_quad for the four boxes rows[0..4) (5 scalars each) into q[0..4).
  template <typename T>
  static void setup_quads4(const T* const rows[4], const CoverageGrid& g, CoverageQuad* q) {
    for (int i = 0; i < 4; ++i)
      q[i] = setup_coverage_quad(Box<T>{rows[i][0], rows[i][1], rows[i][2], rows[i][3], rows[i][4]}, g);
  }
  /// The exact coverage of the columns [from, to) of one row whose pieces are
  /// p[0, np), combined into row[c] with op where it is > 0: start + (A(c + 1) -
  /// A(c)), A(x) summing from 0 piece_ramp of each piece of the given side (side > 0:
  /// the left pieces, h > 0; side < 0: the right ones; 0: the left ones, then the
  /// right ones), each side in edge order. Columns between the left and the right
  /// pieces take the left pieces' whole heights as start and the right pieces only.
  template <typename Acc, typename Op>
  static void partial(const CoveragePiece* p, int np, std::int64_t from, std::int64_t to, double start, int side,
                      Acc* row, Op op) {
    auto area_left_of = [&](double x) {
      double a = 0;
      if (side >= 0)
        for (int i = 0; i < np; ++i)
          if (p[i].h > 0) a += piece_ramp(p[i], x);
      if (side <= 0)
        for (int i = 0; i < np; ++i)
          if (!(p[i].h > 0)) a += piece_ramp(p[i], x);
      return a;
    };
    double before = area_left_of(double(from));
    for (std::int64_t c = from; c < to; ++c) {
      const double after = area_left_of(double(c + 1));
      const double a = start + (after - before);
      if (a > 0) op(row[c], a < 1 ? a : 1.0);
      before = after;
    }
  }
  /// dst[x] = round(255 * src[x]) where src[x] > 0, for x in [lo, hi), src in [0, 1];
  /// then src[x] = 0.
  static void store_u8(std::uint8_t* dst, double* src, std::int64_t lo, std::int64_t hi) {
    for (std::int64_t x = lo; x < hi; ++x) {
      if (src[x] > 0) dst[x] = static_cast<std::uint8_t>(src[x] * 255.0 + 0.5);
      src[x] = 0;
    }
  }
  /// dst[0, n) = 255 (a saturated span, CoverageRowExtents).
  static void fill_u8(std::uint8_t* dst, std::int64_t n) { std::memset(dst, 255, static_cast<std::size_t>(n)); }
  /// draw_coverage_rows (below), the scalar reference.
  template <typename Acc, typename Op>
  static void draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr);
};

/// Draws the exact coverage of quad q into the pixels (r, c) with r in [r_begin,
/// r_end), c in [c_begin, c_end), combining with op; pixel (r, c) is
/// base[(r - r_origin) * stride + (c - c_origin)]. Touches only pixels that the box
/// covers in part or whole (plus, on its outline, some pixels it covers by 0). When
/// extents is given, extents[r - r_origin] receives the columns written in row r (a SIMD
/// kernel may record some full columns there as saturated spans instead of writing them:
/// see CoverageRowExtents; the uint8 path stores them).
template <typename Acc, typename Op>
void draw_coverage_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end, std::int64_t c_begin,
                        std::int64_t c_end, Acc* base, std::int64_t stride, std::int64_t r_origin,
                        std::int64_t c_origin, Op op, CoverageRowExtents* extents = nullptr) {
  r_begin = std::max(r_begin, q.row_begin);
  r_end = std::min(r_end, q.row_end);
  if (r_begin >= r_end || c_begin >= c_end) return;
  if (!(q.umax > double(c_begin) && q.umin < double(c_end))) return;
  const double cb = double(c_begin), ce = double(c_end);
  const double* slope = q.slope;
  for (std::int64_t r = r_begin; r < r_end; ++r) {
    const double top = double(r), bottom = top + 1;
    CoveragePiece p[4];
    int np = 0;
    double height = 0;  // the row's covered height: the sum of the left pieces' heights
    std::int64_t cmin = c_end, cmax = c_begin;
    std::int64_t full_begin = c_begin, full_end = c_end;  // columns wholly between left and right pieces
    for (int k = 0; k < 4; ++k) {
      const int n = (k + 1) & 3;
      const double vk = q.v[k], vn = q.v[n];
      if (vk == vn) continue;
      const bool down = vn > vk;  // corners run clockwise in (u, v): descending edges are left edges
      const double v_lo = down ? vk : vn, v_hi = down ? vn : vk;
      const double lo = v_lo > top ? v_lo : top, hi = v_hi < bottom ? v_hi : bottom;
      if (!(hi > lo)) continue;
      const double u_lo = lo == v_lo ? (down ? q.u[k] : q.u[n]) : q.u[k] + (lo - vk) * slope[k];
      const double u_hi = hi == v_hi ? (down ? q.u[n] : q.u[k]) : q.u[k] + (hi - vk) * slope[k];
      CoveragePiece& piece = p[np++];
      piece.h = down ? hi - lo : lo - hi;
      piece.umin = u_lo < u_hi ? u_lo : u_hi;
      piece.umax = u_lo < u_hi ? u_hi : u_lo;
      piece.w = piece.umax - piece.umin;
      piece.kh = q.ramp[k];
      // Its partial columns [c0, c1), clamped to [c_begin, c_end]: left of c0 it
      // contributes 0, from c1 on its whole height.
      const double lo_u = piece.umin > cb ? (piece.umin < ce ? piece.umin : ce) : cb;
      const double hi_u = piece.umax > cb ? (piece.umax < ce ? piece.umax : ce) : cb;
      const std::int64_t c0 = floor_nonnegative(lo_u), c1 = ceil_nonnegative_d(hi_u);
      piece.c0 = c0;
      piece.c1 = c1;
      cmin = std::min(cmin, c0);
      cmax = std::max(cmax, c1);
      if (down) {
        height += piece.h;
        full_begin = std::max(full_begin, c1);
      } else {
        full_end = std::min(full_end, c0);
      }
    }
    if (np == 0 || cmin >= cmax) continue;
    Acc* row = base + (r - r_origin) * stride - c_origin;
    if (extents) extents[r - r_origin].add(cmin, cmax);
    const std::int64_t ib = std::min(std::max(full_begin, cmin), cmax);
    const std::int64_t ie = std::min(std::max(full_end, ib), cmax);
    if (ie > ib) {
      ScalarCoverageKernels::partial(p, np, cmin, ib, 0.0, 1, row, op);
      op.fill(row + ib, ie - ib, height < 1 ? height : 1.0);
      ScalarCoverageKernels::partial(p, np, ie, cmax, height, -1, row, op);
    } else {
      ScalarCoverageKernels::partial(p, np, cmin, cmax, 0.0, 0, row, op);
    }
  }
}

template <typename Acc, typename Op>
void ScalarCoverageKernels::draw_rows(const CoverageQuad& q, std::int64_t r_begin, std::int64_t r_end,
                                      std::int64_t c_begin, std::int64_t c_end, Acc* base, std::int64_t stride,
                                      std::int64_t r_origin, std::int64_t c_origin, Op op,
                                      CoverageRowExtents* extents) {
  draw_coverage_rows(q, r_begin, r_end, c_begin, c_end, base, stride, r_origin, c_origin, op, extents);
}

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END
