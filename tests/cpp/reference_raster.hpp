// An independent brute-force rasterizer for the tests: every pixel centre is tested
// against the box's four edges in long double, from the corners of the paper's formula
// [x, y] + R(yaw) [+-width/2, +-length/2]. Centres within `band` pixels of an edge are
// reported as ambiguous: the exact answer there depends on rounding in the scalar type
// and on the top-left rule, which the tiling tests check exactly instead.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "planview/box.hpp"
#include "planview/grid.hpp"

namespace pvtest {

enum class Hit : std::uint8_t { outside = 0, inside = 1, ambiguous = 2 };

/// A box in continuous pixel coordinates (u = column, v = row; centres on integers).
struct PixelQuad {
  long double u[4], v[4];
  long double orient;      // +1 when the corners run counter-clockwise in (u, v), else -1
  long double inv_len[4];  // orient / |edge k|
  long double umin, umax, vmin, vmax;
};

template <typename T>
PixelQuad to_pixel_quad(const planview::Box<T>& b, const planview::PlanGrid<T>& g) {
  const long double x = b.x, y = b.y, yaw = b.yaw;
  const long double hw = static_cast<long double>(b.width) / 2, hl = static_cast<long double>(b.length) / 2;
  const long double c = std::cos(yaw), s = std::sin(yaw);
  const long double x0 = g.x0, x1 = g.x1, y0 = g.y0, y1 = g.y1;
  const long double sx = (x1 - x0) / static_cast<long double>(g.width);
  const long double sy = (y1 - y0) / static_cast<long double>(g.height);
  const long double a[4] = {hw, -hw, -hw, hw}, bb[4] = {hl, hl, -hl, -hl};
  PixelQuad q{};
  q.umin = q.vmin = std::numeric_limits<long double>::infinity();
  q.umax = q.vmax = -std::numeric_limits<long double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const long double X = x + c * a[k] - s * bb[k], Y = y + s * a[k] + c * bb[k];
    q.u[k] = (X - x0) / sx - 0.5L;
    q.v[k] = (y1 - Y) / sy - 0.5L;
    q.umin = std::min(q.umin, q.u[k]);
    q.umax = std::max(q.umax, q.u[k]);
    q.vmin = std::min(q.vmin, q.v[k]);
    q.vmax = std::max(q.vmax, q.v[k]);
  }
  long double twice_area = 0;
  for (int k = 0; k < 4; ++k) twice_area += q.u[k] * q.v[(k + 1) % 4] - q.u[(k + 1) % 4] * q.v[k];
  q.orient = twice_area >= 0 ? 1 : -1;
  for (int k = 0; k < 4; ++k)
    q.inv_len[k] = q.orient / std::hypot(q.u[(k + 1) % 4] - q.u[k], q.v[(k + 1) % 4] - q.v[k]);
  return q;
}

/// Where pixel centre (row, col) lies relative to the quad, with an ambiguity band in pixels.
inline Hit classify(const PixelQuad& q, long double row, long double col, long double band) {
  if (col < q.umin - band || col > q.umax + band || row < q.vmin - band || row > q.vmax + band) return Hit::outside;
  bool near = false;
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4;
    const long double eu = q.u[n] - q.u[k], ev = q.v[n] - q.v[k];
    // Signed distance of the centre from edge k, positive on the inner side.
    const long double d = (eu * (row - q.v[k]) - ev * (col - q.u[k])) * q.inv_len[k];
    if (d < -band) return Hit::outside;
    if (d <= band) near = true;
  }
  return near ? Hit::ambiguous : Hit::inside;
}

/// The ambiguity band for box b on grid g computed in T: at least `floor` pixels, and
/// 16 ulps of the largest pixel-space magnitude the computation goes through.
template <typename T>
long double ambiguity_band(const planview::Box<T>& b, const planview::PlanGrid<T>& g, long double floor) {
  const long double sx = (static_cast<long double>(g.x1) - g.x0) / static_cast<long double>(g.width);
  const long double sy = (static_cast<long double>(g.y1) - g.y0) / static_cast<long double>(g.height);
  const long double ext = static_cast<long double>(b.length) + b.width;
  const long double mag = (std::fabs(g.x0) + std::fabs(g.x1) + std::fabs(b.x) + ext) / sx +
                          (std::fabs(g.y0) + std::fabs(g.y1) + std::fabs(b.y) + ext) / sy +
                          static_cast<long double>(g.width + g.height);
  return std::max(floor, 16 * static_cast<long double>(std::numeric_limits<T>::epsilon()) * mag);
}

/// Reference states of one H x W channel for boxes (OR-ed): inside if any box surely
/// contains the centre, else ambiguous if any box is ambiguous there, else outside.
template <typename T>
std::vector<Hit> reference_channel(const std::vector<planview::Box<T>>& boxes, const planview::PlanGrid<T>& g,
                                   long double floor_band) {
  std::vector<Hit> out(static_cast<std::size_t>(g.num_pixels()), Hit::outside);
  for (const auto& b : boxes) {
    const PixelQuad q = to_pixel_quad(b, g);
    const long double band = ambiguity_band(b, g, floor_band);
    // Only the quad's bounding rectangle (plus a pixel) can hold non-outside centres.
    auto clamp_to = [](long double v, std::int64_t hi) {
      return static_cast<std::int64_t>(std::min(static_cast<long double>(hi), std::max(0.0L, v)));
    };
    const std::int64_t r0 = clamp_to(std::floor(q.vmin - band - 1), g.height);
    const std::int64_t r1 = clamp_to(std::ceil(q.vmax + band + 1), g.height);
    const std::int64_t c0 = clamp_to(std::floor(q.umin - band - 1), g.width);
    const std::int64_t c1 = clamp_to(std::ceil(q.umax + band + 1), g.width);
    for (std::int64_t r = r0; r < r1; ++r)
      for (std::int64_t c = c0; c < c1; ++c) {
        Hit& h = out[static_cast<std::size_t>(r * g.width + c)];
        if (h == Hit::inside) continue;
        const Hit k = classify(q, static_cast<long double>(r), static_cast<long double>(c), band);
        if (k != Hit::outside) h = k;
      }
  }
  return out;
}

}  // namespace pvtest
