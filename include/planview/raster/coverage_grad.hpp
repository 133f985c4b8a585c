// Differentiable rendering: the gradient of a plan view with respect to the box
// parameters (x, y, yaw, length, width), and a soft (sigmoid-edged) forward.
//
// Both take an upstream gradient G (C x H x W, double) of a loss L and return
// dL/d(box) = d/d(box) sum_{c,r,k} G[c, r, k] * value[c, r, k] per box (N x 5).
//
// softness = 0, exact coverage: value = the fraction of each pixel covered, as
// render_coverage with CoverageCombine::sum, min(1, S) with S the per-class sum of
// the boxes' coverages. Where S > 1 the value is saturated and passes no gradient:
// when boxes of one class may overlap, S is rendered first and G is zeroed there
// (at S == 1 exactly, a measure-zero set, the unsaturated side is taken). By the Reynolds
// transport theorem (as in DiffVG) it is a boundary integral,
//   dL/dq = 1 / (sx * sy) * sum_edges integral_edge g(X) (dX/dq . n) dl,
// with g the piecewise-constant G of the pixel under X (0 outside the grid) and n
// the outward normal. Each edge is walked through the pixels it crosses
// (O(perimeter in pixels)) and the integrals of g and of g times the position
// along the edge are accumulated piece by piece, exactly.
//
// softness = tau > 0 (metres): the value of a box at a pixel centre P is
//   v = sigmoid(d_r / tau) * sigmoid(d_l / tau) * sigmoid(d_f / tau) * sigmoid(d_b / tau),
// with d_k the signed distances of P to the four edge lines, positive inside (for
// s, t the coordinates of P along the box's width and length axes, d = width/2 - s,
// width/2 + s, length/2 - t, length/2 + t). Boxes of a class combine by saturating
// sum min(1, sum v) (the gradient is again zero where sum v > 1). Pixels whose centre lies
// more than soft_cutoff * tau outside any edge line are skipped: their value is
// below sigmoid(-16) < 1.2e-7. The gradient is the exact analytic one over the same
// pixels.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/grid.hpp"
#include "planview/raster/coverage.hpp"
#include "planview/raster/render.hpp"
#include "planview/views.hpp"

namespace planview {

/// Pixels whose centre is farther than soft_cutoff * softness outside an edge line
/// of a box get nothing from that box in the soft renderer.
constexpr double soft_cutoff = 16.0;

namespace detail {

/// A box's frame in metres: centre, width axis a = (cos, sin), length axis b = (-sin, cos).
struct GradFrame {
  double x, y, cs, sn, hw, hl;
  template <typename T>
  explicit GradFrame(const T* b)
      : x(double(b[0])),
        y(double(b[1])),
        cs(std::cos(double(b[2]))),
        sn(std::sin(double(b[2]))),
        hw(double(b[4]) / 2),
        hl(double(b[3]) / 2) {}
  double px(double s, double t) const { return x + cs * s - sn * t; }
  double py(double s, double t) const { return y + sn * s + cs * t; }
};

/// The parameters lambda in (lo, hi) at which a + lambda * d crosses an integer,
/// appended to out in increasing order (d != 0, e0 = a + lo * d, e1 = a + hi * d).
inline void integer_crossings(double a, double d, double lo, double hi, std::vector<double>& out) {
  const double e0 = a + lo * d, e1 = a + hi * d;
  const std::size_t first = out.size();
  const double emin = std::min(e0, e1), emax = std::max(e0, e1);
  for (double k = std::floor(emin) + 1; k < emax; k += 1) {
    const double l = (k - a) / d;
    if (l > lo && l < hi) out.push_back(l);
  }
  // k runs upwards: lambda increases with k for d > 0 and decreases for d < 0. Rounding
  // can leave neighbours out of order by an ulp; the merge below tolerates that.
  if (d < 0) std::reverse(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
}

/// Integrals along the segment (X0, Y0) -> (X1, Y1) in metres of g and of g * tau,
/// tau linear from tau0 to tau1 along it; g is channel `plane` (H x W, float or
/// double) of the grid, or its rows from row0 on when row0 > 0 (pixel (r, c) at
/// plane[(r - row0) * W + c]). The edge is cut at its column and row crossings (two
/// increasing sequences, merged in O(crossings)); each piece reads the pixel under
/// its midpoint.
template <typename GT>
void edge_integrals(double X0, double Y0, double X1, double Y1, double tau0, double tau1, const GT* plane,
                    const PlanGrid<double>& grid, std::vector<double>& lambdas, double& i0, double& i1,
                    std::int64_t row0 = 0) {
  i0 = i1 = 0;
  const double sx = grid.pixel_width(), sy = grid.pixel_height();
  const double W = double(grid.width), H = double(grid.height);
  const double u0 = (X0 - grid.x0) / sx, v0 = (grid.y1 - Y0) / sy;
  const double du = (X1 - X0) / sx, dv = (Y0 - Y1) / sy;
  const double len = std::hypot(X1 - X0, Y1 - Y0);
  if (!(len > 0)) return;
  // Liang-Barsky: the part of the edge within [0, W] x [0, H].
  double lo = 0, hi = 1;
  auto clip = [&](double p, double q) {  // keep lambda with p * lambda <= q
    if (p == 0) {
      if (q < 0) hi = -1;
      return;
    }
    const double r = q / p;
    if (p < 0)
      lo = std::max(lo, r);
    else
      hi = std::min(hi, r);
  };
  clip(-du, u0);
  clip(du, W - u0);
  clip(-dv, v0);
  clip(dv, H - v0);
  if (!(hi > lo)) return;
  lambdas.clear();
  if (du != 0) integer_crossings(u0, du, lo, hi, lambdas);
  const std::size_t nu = lambdas.size();
  if (dv != 0) integer_crossings(v0, dv, lo, hi, lambdas);
  const std::size_t nv = lambdas.size() - nu;
  const double* cu = lambdas.data();
  const double* cv = lambdas.data() + nu;
  std::size_t iu = 0, iv = 0;
  double a = lo;
  const double width_max = double(grid.width - 1), height_max = double(grid.height - 1);
  for (;;) {
    // The next cut: the smaller of the two sequences' heads, or hi after both.
    double b;
    if (iu < nu && (iv >= nv || cu[iu] <= cv[iv]))
      b = cu[iu++];
    else if (iv < nv)
      b = cv[iv++];
    else
      b = hi;
    if (b > a) {
      const double m = 0.5 * (a + b);
      // u0 + m du and v0 + m dv lie in [0, W] x [0, H] up to rounding: clamp, then truncate (= floor).
      const double uc = std::min(std::max(u0 + m * du, 0.0), width_max);
      const double vc = std::min(std::max(v0 + m * dv, 0.0), height_max);
      const std::int64_t c = static_cast<std::int64_t>(uc), r = static_cast<std::int64_t>(vc);
      const double g = double(plane[(r - row0) * grid.width + c]);
      if (g != 0) {
        const double piece = (b - a) * len * g;
        i0 += piece;
        i1 += piece * (tau0 + m * (tau1 - tau0));
      }
      a = b;
    }
    if (b == hi && iu >= nu && iv >= nv) break;
  }
}

PLANVIEW_ALWAYS_INLINE double sigmoid(double z) { return 1 / (1 + std::exp(-z)); }

/// The pixel rectangle [r0, r1) x [c0, c1) that the soft box reaches (within soft_cutoff * tau).
struct SoftWindow {
  std::int64_t r0 = 0, r1 = 0, c0 = 0, c1 = 0;
};

inline SoftWindow soft_window(const GradFrame& f, double tau, const PlanGrid<double>& grid) {
  SoftWindow w;
  const double ex = std::abs(f.cs) * f.hw + std::abs(f.sn) * f.hl, ey = std::abs(f.sn) * f.hw + std::abs(f.cs) * f.hl;
  const double m = soft_cutoff * tau * std::sqrt(2.0);  // a point within the cutoff of all lines lies in this margin
  const double sx = grid.pixel_width(), sy = grid.pixel_height();
  // Pixel (r, c) has its centre at u = c + 0.5, v = r + 0.5.
  const double umin = (f.x - ex - m - grid.x0) / sx - 0.5, umax = (f.x + ex + m - grid.x0) / sx - 0.5;
  const double vmin = (grid.y1 - (f.y + ey + m)) / sy - 0.5, vmax = (grid.y1 - (f.y - ey - m)) / sy - 0.5;
  const double W = double(grid.width), H = double(grid.height);
  auto lo = [](double a, double n) { return std::int64_t(std::min(std::max(std::ceil(a), 0.0), n)); };
  auto hi = [](double a, double n) { return std::int64_t(std::min(std::max(std::floor(a) + 1, 0.0), n)); };
  w.c0 = lo(umin, W);
  w.c1 = hi(umax, W);
  w.r0 = lo(vmin, H);
  w.r1 = hi(vmax, H);
  return w;
}

/// for_soft_pixels restricted to the pixels of window `clip`.
template <typename F>
void for_soft_pixels_within(const GradFrame& f, double tau, const PlanGrid<double>& grid, SoftWindow clip, F&& fn) {
  SoftWindow w = soft_window(f, tau, grid);
  w.r0 = std::max(w.r0, clip.r0);
  w.r1 = std::min(w.r1, clip.r1);
  w.c0 = std::max(w.c0, clip.c0);
  w.c1 = std::min(w.c1, clip.c1);
  const double sx = grid.pixel_width(), sy = grid.pixel_height(), cut = soft_cutoff * tau;
  for (std::int64_t r = w.r0; r < w.r1; ++r) {
    const double dy = grid.y1 - (double(r) + 0.5) * sy - f.y;
    for (std::int64_t c = w.c0; c < w.c1; ++c) {
      const double dx = grid.x0 + (double(c) + 0.5) * sx - f.x;
      const double s = f.cs * dx + f.sn * dy, t = -f.sn * dx + f.cs * dy;
      if (std::abs(s) > f.hw + cut || std::abs(t) > f.hl + cut) continue;
      fn(r, c, s, t);
    }
  }
}

/// Calls fn(r, c, s, t) for every pixel of the soft window of box f within the
/// cutoff of all four edge lines; s, t are the pixel centre's box coordinates.
template <typename F>
void for_soft_pixels(const GradFrame& f, double tau, const PlanGrid<double>& grid, F&& fn) {
  for_soft_pixels_within(f, tau, grid, soft_window(f, tau, grid), fn);
}

}  // namespace detail

/// The smallest positive softness (metres): below it 1 / tau and the sigmoids' slopes
/// overflow (a fuzzer found NaN gradients at tau = 3e-319), and it is far below any pixel.
inline constexpr double min_softness = 1e-9;

/// Soft forward (softness tau >= min_softness, metres): writes the C x H x W output (float or
/// double), see the file comment for the value. Throws std::invalid_argument as
/// check_render_args, or for a softness that is not finite and > 0.
template <typename T, typename Class, typename Out>
void render_soft(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid, int num_classes,
                 double softness, Out* out) {
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (!(softness >= min_softness) || !std::isfinite(softness))
    throw std::invalid_argument("softness: must be finite and >= 1e-9 (metres)");
  if (grid.ego_heading != T(0)) {  // turn the boxes into one temporary buffer (views.hpp)
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_soft(turned.data(), classes, n, turned.grid, num_classes, softness, out);
    return;
  }
  const PlanGrid<double> g(grid.height, grid.width, double(grid.x0), double(grid.x1), double(grid.y0), double(grid.y1));
  const std::int64_t plane = g.num_pixels();
  detail::zero_output(out, plane * num_classes);
  const double inv = 1 / softness;
  for (std::size_t i = 0; i < n; ++i) {
    const detail::GradFrame f(boxes_n5 + 5 * i);
    Out* dst = out + std::int64_t(classes[i]) * plane;
    detail::for_soft_pixels(f, softness, g, [&](std::int64_t r, std::int64_t c, double s, double t) {
      const double v = detail::sigmoid((f.hw - s) * inv) * detail::sigmoid((f.hw + s) * inv) *
                       detail::sigmoid((f.hl - t) * inv) * detail::sigmoid((f.hl + t) * inv);
      Out& o = dst[r * g.width + c];
      const double sum = double(o) + v;
      o = Out(sum < 1 ? sum : 1.0);
    });
  }
}

namespace detail {

/// dst += a: the unsaturated sum S of the coverages (for the gradient's mask).
struct CombinePlainSum {
  template <typename Acc>
  void operator()(Acc& dst, double a) const {
    dst = Acc(dst + Acc(a));
  }
  template <typename Acc>
  void fill(Acc* __restrict dst, std::int64_t n, double a) const {
    const Acc v = Acc(a);
    for (std::int64_t i = 0; i < n; ++i) dst[i] += v;
  }
};

/// Whether boxes a and b, each grown by `margin` metres on every side, overlap: their
/// bounding discs meet and no edge direction separates them.
inline bool grown_boxes_overlap(const GradFrame& a, const GradFrame& b, double margin) {
  const double awa = a.hw + margin, ala = a.hl + margin, awb = b.hw + margin, alb = b.hl + margin;
  const double dx = b.x - a.x, dy = b.y - a.y, r = std::hypot(awa, ala) + std::hypot(awb, alb);
  if (dx * dx + dy * dy >= r * r) return false;
  // Width axis (cos, sin), length axis (-sin, cos) of each box.
  const double axes[4][2] = {{a.cs, a.sn}, {-a.sn, a.cs}, {b.cs, b.sn}, {-b.sn, b.cs}};
  for (const auto& n : axes) {
    const double ra = awa * std::abs(a.cs * n[0] + a.sn * n[1]) + ala * std::abs(-a.sn * n[0] + a.cs * n[1]);
    const double rb = awb * std::abs(b.cs * n[0] + b.sn * n[1]) + alb * std::abs(-b.sn * n[0] + b.cs * n[1]);
    if (std::abs(dx * n[0] + dy * n[1]) > ra + rb) return false;
  }
  return true;
}

/// Marks (flag[i] = 1) the boxes that, grown by `margin` metres, overlap another box
/// of their class grown likewise; returns whether any is marked. Above 512 boxes
/// every box is marked without looking.
template <typename T, typename Class>
bool mark_overlapping_boxes(const T* boxes_n5, const Class* classes, std::size_t n, double margin,
                            std::vector<char>& flag) {
  flag.assign(n, n > 512 ? 1 : 0);
  if (n > 512) return true;
  std::vector<GradFrame> frames;
  frames.reserve(n);
  for (std::size_t i = 0; i < n; ++i) frames.emplace_back(boxes_n5 + 5 * i);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (classes[j] == classes[i] && grown_boxes_overlap(frames[i], frames[j], margin)) flag[i] = flag[j] = any = true;
  return any;
}

/// The pixels box f's gradient reads (its soft window, or its outline's for tau = 0),
/// grown by two pixels and clamped to the grid.
inline SoftWindow gradient_window(const GradFrame& f, double tau, const PlanGrid<double>& grid) {
  SoftWindow w = soft_window(f, tau, grid);
  w.r0 = std::max<std::int64_t>(w.r0 - 2, 0);
  w.c0 = std::max<std::int64_t>(w.c0 - 2, 0);
  w.r1 = std::min<std::int64_t>(w.r1 + 2, grid.height);
  w.c1 = std::min<std::int64_t>(w.c1 + 2, grid.width);
  return w;
}

/// G of box i's channel with the saturated pixels zeroed, within box i's gradient
/// window w: local[(r - w.r0) * W + c] = G where the unsaturated sum S of the marked
/// boxes of its class is <= 1, else 0 (other columns of local are not written; box i
/// reads none). With the margin of mark_overlapping_boxes (a pixel diagonal beyond
/// the soft cutoff, on each box), every box that reaches a pixel box i reads is marked too, so S
/// there is the whole sum; an unmarked box shares no pixel with another box of its
/// class, and its S never exceeds 1. S is rendered only where the window of another
/// marked box meets w: elsewhere box i alone reaches the pixel and S <= 1. Returns
/// false (local untouched) when no other box reaches w: then G itself is the answer.
template <typename T, typename Class, typename GT>
bool mask_saturated(const T* boxes_n5, const Class* classes, std::size_t n, std::size_t i, const CoverageGrid& cg,
                    const PlanGrid<double>& g, double tau, const std::vector<char>& flag,
                    const std::vector<SoftWindow>& windows, const GT* G, std::vector<double>& sum,
                    std::vector<GT>& local) {
  const SoftWindow w = windows[i];
  if (w.r1 <= w.r0 || w.c1 <= w.c0) return false;
  // s: the bounding rectangle of w's intersections with the other marked boxes' windows.
  SoftWindow s{w.r1, w.r0, w.c1, w.c0};
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i || !flag[j] || classes[j] != classes[i]) continue;
    const SoftWindow& v = windows[j];  // contains every pixel box j reaches
    const std::int64_t r0 = std::max(v.r0, w.r0), r1 = std::min(v.r1, w.r1);
    const std::int64_t c0 = std::max(v.c0, w.c0), c1 = std::min(v.c1, w.c1);
    if (r1 <= r0 || c1 <= c0) continue;
    s.r0 = std::min(s.r0, r0);
    s.r1 = std::max(s.r1, r1);
    s.c0 = std::min(s.c0, c0);
    s.c1 = std::max(s.c1, c1);
  }
  if (s.r1 <= s.r0 || s.c1 <= s.c0) return false;
  const std::int64_t sw = s.c1 - s.c0;
  sum.assign(static_cast<std::size_t>((s.r1 - s.r0) * sw), 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    if (!flag[j] || classes[j] != classes[i]) continue;
    const SoftWindow& v = windows[j];
    if (v.r1 <= s.r0 || v.r0 >= s.r1 || v.c1 <= s.c0 || v.c0 >= s.c1) continue;
    if (tau == 0) {
      const CoverageQuad q = setup_coverage_quad(coverage_box_at(boxes_n5, j), cg);
      if (!q.empty()) draw_coverage_rows(q, s.r0, s.r1, s.c0, s.c1, sum.data(), sw, s.r0, s.c0, CombinePlainSum{});
    } else {
      const GradFrame f(boxes_n5 + 5 * j);
      const double inv = 1 / tau;
      for_soft_pixels_within(f, tau, g, s, [&](std::int64_t r, std::int64_t c, double ps, double pt) {
        sum[static_cast<std::size_t>((r - s.r0) * sw + (c - s.c0))] +=
            sigmoid((f.hw - ps) * inv) * sigmoid((f.hw + ps) * inv) * sigmoid((f.hl - pt) * inv) *
            sigmoid((f.hl + pt) * inv);
      });
    }
  }
  const std::int64_t plane = g.num_pixels(), base = std::int64_t(classes[i]) * plane;
  if (local.size() < static_cast<std::size_t>((w.r1 - w.r0) * g.width))
    local.resize(static_cast<std::size_t>((w.r1 - w.r0) * g.width));
  for (std::int64_t r = w.r0; r < w.r1; ++r)
    std::copy(G + base + r * g.width + w.c0, G + base + r * g.width + w.c1,
              local.begin() + static_cast<std::ptrdiff_t>((r - w.r0) * g.width + w.c0));
  for (std::int64_t r = s.r0; r < s.r1; ++r)
    for (std::int64_t c = s.c0; c < s.c1; ++c)
      if (sum[static_cast<std::size_t>((r - s.r0) * sw + (c - s.c0))] > 1)
        local[static_cast<std::size_t>((r - w.r0) * g.width + c)] = GT(0);
  return true;
}

}  // namespace detail

/// The gradient (N x 5, rows dL/d(x, y, yaw, length, width)) of L = sum G * value,
/// value the exact coverage (softness 0) or the soft render (softness > 0); G is
/// C x H x W, float or double (read as double). Pixels where the class's unsaturated
/// sum exceeds 1 pass no gradient (see the file comment); finding them costs, for each
/// box that may overlap another of its class, a render of those boxes where their
/// windows meet. The softness-0 cost is O(perimeter in pixels) per box otherwise.
template <typename T, typename Class, typename GT>
void render_grad(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid, int num_classes,
                 const GT* grad_out, double softness, double* grad_boxes) {
  static_assert(std::is_same<GT, float>::value || std::is_same<GT, double>::value, "grad_out is float or double");
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (!(softness == 0 || softness >= min_softness) || !std::isfinite(softness))
    throw std::invalid_argument("softness: must be 0 or finite and >= 1e-9 (metres)");
  if (grid.ego_heading != T(0)) {
    // The gradient at the turned boxes (one temporary buffer, views.hpp), chain-ruled
    // back to the boxes as given: d/dx, d/dy by R(heading)^T, the rest unchanged.
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_grad(turned.data(), classes, n, turned.grid, num_classes, grad_out, softness, grad_boxes);
    unrotate_box_gradients(grad_boxes, n, double(grid.ego_heading));
    return;
  }
  const PlanGrid<double> g(grid.height, grid.width, double(grid.x0), double(grid.x1), double(grid.y0), double(grid.y1));
  const std::int64_t plane = g.num_pixels();
  std::vector<double> lambdas;
  // Saturated pixels (S > 1) pass no gradient: a box that may share pixels with
  // another of its class reads a masked copy of G around itself.
  std::vector<char> overlapping;
  std::vector<detail::SoftWindow> windows;
  std::vector<double> sum;
  std::vector<GT> local;
  const detail::CoverageGrid cg(grid);
  const double margin = soft_cutoff * softness * std::sqrt(2.0) + std::hypot(g.pixel_width(), g.pixel_height());
  const bool any_overlap = detail::mark_overlapping_boxes(boxes_n5, classes, n, margin, overlapping);
  if (any_overlap) {
    windows.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      if (overlapping[i]) windows[i] = detail::gradient_window(detail::GradFrame(boxes_n5 + 5 * i), softness, g);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const detail::GradFrame f(boxes_n5 + 5 * i);
    const GT* G = grad_out + std::int64_t(classes[i]) * plane;
    std::int64_t row0 = 0;  // G holds rows from row0 on
    if (any_overlap && overlapping[i] &&
        detail::mask_saturated(boxes_n5, classes, n, i, cg, g, softness, overlapping, windows, grad_out, sum, local)) {
      G = local.data();
      row0 = windows[i].r0;
    }
    double* out = grad_boxes + 5 * i;
    for (int k = 0; k < 5; ++k) out[k] = 0;
    if (softness == 0) {
      const double hw = f.hw, hl = f.hl;
      // Edges: front (t = hl, s: hw -> -hw, n = b, yaw term +s), left (s = -hw, t: hl -> -hl,
      // n = -a, +t), rear (t = -hl, s: -hw -> hw, n = -b, -s), right (s = hw, t: -hl -> hl, n = a, -t).
      const double s0[4] = {hw, -hw, -hw, hw}, t0[4] = {hl, hl, -hl, -hl};
      const double s1[4] = {-hw, -hw, hw, hw}, t1[4] = {hl, -hl, -hl, hl};
      const double nx[4] = {-f.sn, -f.cs, f.sn, f.cs}, ny[4] = {f.cs, -f.sn, -f.cs, f.sn};
      const double yaw_sign[4] = {1, 1, -1, -1};
      double I0[4], I1[4];
      for (int e = 0; e < 4; ++e) {
        const bool side = e == 1 || e == 3;  // the tangential coordinate: t on the sides, s on front and rear
        detail::edge_integrals(f.px(s0[e], t0[e]), f.py(s0[e], t0[e]), f.px(s1[e], t1[e]), f.py(s1[e], t1[e]),
                               side ? t0[e] : s0[e], side ? t1[e] : s1[e], G, g, lambdas, I0[e], I1[e], row0);
      }
      const double inv_area = 1 / (g.pixel_width() * g.pixel_height());
      for (int e = 0; e < 4; ++e) {
        out[0] += nx[e] * I0[e];
        out[1] += ny[e] * I0[e];
        out[2] += yaw_sign[e] * I1[e];
      }
      out[3] = 0.5 * (I0[0] + I0[2]);
      out[4] = 0.5 * (I0[1] + I0[3]);
      for (int k = 0; k < 5; ++k) out[k] *= inv_area;
    } else {
      const double inv = 1 / softness;
      double ds_x = 0, dt_x = 0, dyaw = 0, dhw = 0, dhl = 0;  // dL/ds and dL/dt summed, and the rest
      detail::for_soft_pixels(f, softness, g, [&](std::int64_t r, std::int64_t c, double s, double t) {
        const double Gp = double(G[(r - row0) * g.width + c]);
        if (Gp == 0) return;
        const double zr = (f.hw - s) * inv, zl = (f.hw + s) * inv, zf = (f.hl - t) * inv, zb = (f.hl + t) * inv;
        const double v = detail::sigmoid(zr) * detail::sigmoid(zl) * detail::sigmoid(zf) * detail::sigmoid(zb);
        const double gv = Gp * v * inv;
        // d sigmoid(z) / dz = sigmoid(z) (1 - sigmoid(z)) = sigmoid(z) sigmoid(-z).
        const double wr = detail::sigmoid(-zr), wl = detail::sigmoid(-zl), wf = detail::sigmoid(-zf),
                     wb = detail::sigmoid(-zb);
        const double dLds = gv * (wl - wr), dLdt = gv * (wb - wf);
        ds_x += dLds;
        dt_x += dLdt;
        dyaw += dLds * t - dLdt * s;  // ds/dyaw = t, dt/dyaw = -s
        dhw += gv * (wr + wl);
        dhl += gv * (wf + wb);
      });
      // s = (P - c) . a, t = (P - c) . b: ds/dx = -cos, ds/dy = -sin, dt/dx = sin, dt/dy = -cos.
      out[0] = -f.cs * ds_x + f.sn * dt_x;
      out[1] = -f.sn * ds_x - f.cs * dt_x;
      out[2] = dyaw;
      out[3] = 0.5 * dhl;
      out[4] = 0.5 * dhw;
    }
  }
}

}  // namespace planview
