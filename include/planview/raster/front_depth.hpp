// The front-view object depth map (the paper's FVD baseline): 2D image boxes filled
// with their objects' depths, the nearest object winning where boxes overlap.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "planview/grid.hpp"

namespace planview {

/// Throws std::invalid_argument, naming the argument, unless: 1 <= height, 1 <= width,
/// height * width <= max_pixels_per_channel; background is not NaN; no box coordinate
/// (rows of 4 scalars u0, v0, u1, v1) is NaN; every depth is finite, > 0 and finite as a
/// float. This is the whole precondition of render_front_depth; it reads the inputs only.
template <typename T>
void check_front_depth_args(const T* boxes2d_n4, const T* depths, std::size_t n, std::int64_t height,
                            std::int64_t width, T background) {
  if (height < 1 || width < 1) throw std::invalid_argument("size: height and width must be >= 1");
  if (height > max_pixels_per_channel / width)
    throw std::invalid_argument("size: more than max_pixels_per_channel (2^31 - 1) pixels");
  if (std::isnan(background)) throw std::invalid_argument("background: is NaN");
  if (n > 0 && (boxes2d_n4 == nullptr || depths == nullptr))
    throw std::invalid_argument("boxes2d: null pointer with n > 0");
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes2d_n4 + 4 * i;
    if (std::isnan(b[0]) || std::isnan(b[1]) || std::isnan(b[2]) || std::isnan(b[3]))
      throw std::invalid_argument("boxes2d: row " + std::to_string(i) + " contains NaN");
    const T d = depths[i];
    if (!(d > T(0)) || !std::isfinite(d))
      throw std::invalid_argument("depths: value at " + std::to_string(i) + " is not finite and > 0");
    if (!std::isfinite(static_cast<float>(d)))
      throw std::invalid_argument("depths: value at " + std::to_string(i) + " overflows float");
  }
}

namespace detail {

/// The first pixel index k in [0, count] whose centre k + 1/2 is >= e, i.e.
/// clamp(ceil(e - 1/2), 0, count). e is clamped first, so infinities and huge values are
/// safe and e - 1/2 is exact (|e| <= 2^31 + 1, well inside double's exact range).
template <typename T>
std::int64_t first_centre_at_or_after(T e, std::int64_t count) {
  double x = static_cast<double>(e);  // exact for float and double
  const double hi = static_cast<double>(count) + 1.0;
  x = x < -1.0 ? -1.0 : (x > hi ? hi : x);
  const double k = std::ceil(x - 0.5);
  return k < 0.0 ? 0 : (k > static_cast<double>(count) ? count : static_cast<std::int64_t>(k));
}

}  // namespace detail

/// Renders the front-view object depth map into out, an H x W row-major float buffer
/// (H = height rows, W = width columns). Box i, row (u0, v0, u1, v1) of boxes2d_n4 in
/// pixel coordinates (u the column, v the row; pixel (r, c) covers [c, c + 1) x [r, r + 1),
/// its centre is (c + 1/2, r + 1/2)), covers the pixels whose centre lies in the half-open
/// rectangle [u0, u1) x [v0, v1); those take depths[i], the smallest depth winning where
/// boxes overlap; pixels of no box take background. A box with u1 <= u0 or v1 <= v0
/// (inverted boxes included) covers nothing; boxes are clipped to the image, and
/// infinite coordinates are allowed. Depths are stored as float.
///
/// Preconditions are those of check_front_depth_args, checked first: on
/// std::invalid_argument nothing has been written. No heap allocation.
template <typename T>
void render_front_depth(const T* boxes2d_n4, const T* depths, std::size_t n, std::int64_t height, std::int64_t width,
                        T background, float* out) {
  check_front_depth_args(boxes2d_n4, depths, n, height, width, background);
  // +inf marks pixels no box covers (depths are finite), so a minimum over boxes works
  // whatever the background is; those pixels get the background at the end.
  constexpr float uncovered = std::numeric_limits<float>::infinity();
  std::fill(out, out + height * width, uncovered);
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes2d_n4 + 4 * i;
    const std::int64_t c0 = detail::first_centre_at_or_after(b[0], width);
    const std::int64_t c1 = detail::first_centre_at_or_after(b[2], width);
    const std::int64_t r0 = detail::first_centre_at_or_after(b[1], height);
    const std::int64_t r1 = detail::first_centre_at_or_after(b[3], height);
    const float d = static_cast<float>(depths[i]);
    for (std::int64_t r = r0; r < r1; ++r) {
      float* row = out + r * width;
      for (std::int64_t c = c0; c < c1; ++c) row[c] = d < row[c] ? d : row[c];
    }
  }
  const float bg = static_cast<float>(background);
  for (std::int64_t k = 0; k < height * width; ++k)
    if (out[k] == uncovered) out[k] = bg;
}

}  // namespace planview
