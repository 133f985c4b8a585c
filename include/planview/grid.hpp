// The plan-view raster: H x W pixels over the metric rectangle [x0, x1) x [y0, y1).
//
// Row 0 is the far edge (Y = y1), column 0 the left edge (X = x0). Pixel (r, c)
// covers X in [x0 + c sx, x0 + (c+1) sx), Y in (y1 - (r+1) sy, y1 - r sy] and its
// centre is X = x0 + (c + 1/2) sx, Y = y1 - (r + 1/2) sy, with sx = (x1 - x0) / W,
// sy = (y1 - y0) / H. Continuous pixel coordinates put pixel centres on integers
// (as OpenCV does): plan_to_pixel(centre of (r, c)) == (r, c).
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace planview {

/// Largest number of pixels in one channel (H * W): offsets stay within int32 range,
/// and larger requests fail with std::invalid_argument instead of allocating.
inline constexpr std::int64_t max_pixels_per_channel = (std::int64_t(1) << 31) - 1;

/// Largest ratio of a pixel's width to its height (or height to width) a grid may have.
inline constexpr double max_pixel_aspect = 1e6;

/// A plan-view raster grid. The default is the paper's: 512 x 512 px over
/// X in [-32, 32) m, Y in [0, 64) m, the ego at the bottom centre.
template <typename T>
struct PlanGrid {
  std::int64_t height = 512;  ///< H, rows
  std::int64_t width = 512;   ///< W, columns
  T x0 = T(-32), x1 = T(32);  ///< metric X range [x0, x1)
  T y0 = T(0), y1 = T(64);    ///< metric Y range [y0, y1)
  /// Turn (radians, counter-clockwise) from the ego frame into the grid: renderers
  /// draw ego-frame inputs turned by it about the ego origin (0, 0) (views.hpp), so
  /// the ego's heading gives the north-up view. 0 (the default) draws them as given.
  /// The ranges and the pixel maps below are in the grid's (turned) frame.
  T ego_heading = T(0);

  using Vec2 = Eigen::Matrix<T, 2, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;

  PlanGrid() = default;

  /// A grid of height x width pixels over [x0, x1) x [y0, y1), inputs turned by
  /// ego_heading_ (radians, counter-clockwise). Throws std::invalid_argument (naming
  /// the argument) for sizes < 1, more than max_pixels_per_channel pixels,
  /// non-finite, empty or inverted ranges, pixels more than max_pixel_aspect times
  /// longer than wide, a non-finite ego_heading.
  PlanGrid(std::int64_t height_, std::int64_t width_, T x0_, T x1_, T y0_, T y1_, T ego_heading_ = T(0))
      : height(height_), width(width_), x0(x0_), x1(x1_), y0(y0_), y1(y1_), ego_heading(ego_heading_) {
    validate();
  }

  /// Checks the preconditions listed at the constructor; throws std::invalid_argument.
  void validate() const {
    if (height < 1 || width < 1) throw std::invalid_argument("size: height and width must be >= 1");
    if (height > max_pixels_per_channel / width)
      throw std::invalid_argument("size: more than 2^31 - 1 pixels per channel");
    if (!(std::isfinite(x0) && std::isfinite(x1) && x1 > x0 && std::isfinite(x1 - x0)))
      throw std::invalid_argument("x_range: must be finite with x0 < x1 and a finite extent x1 - x0");
    if (!(std::isfinite(y0) && std::isfinite(y1) && y1 > y0 && std::isfinite(y1 - y0)))
      throw std::invalid_argument("y_range: must be finite with y0 < y1 and a finite extent y1 - y0");
    if (!(pixel_width() > T(0) && pixel_height() > T(0) && std::isfinite(T(1) / pixel_width()) &&
          std::isfinite(T(1) / pixel_height())))
      throw std::invalid_argument("size: pixel size underflows the scalar type");
    // A rotated box crossing a grid of needle-thin pixels reaches ~aspect x H pixels
    // sideways, past what the coverage arithmetic can hold; no plan view needs that.
    if (!(pixel_width() <= T(max_pixel_aspect) * pixel_height() &&
          pixel_height() <= T(max_pixel_aspect) * pixel_width()))
      throw std::invalid_argument("size: pixels more than 1e6 times longer than wide (x_range, y_range and size)");
    if (!std::isfinite(ego_heading)) throw std::invalid_argument("ego_heading: must be finite");
  }

  /// Metres per pixel along X.
  T pixel_width() const { return (x1 - x0) / T(width); }
  /// Metres per pixel along Y.
  T pixel_height() const { return (y1 - y0) / T(height); }
  /// Number of pixels per channel, H * W.
  std::int64_t num_pixels() const { return height * width; }

  /// Continuous (row, col) of plan point (X, Y); pixel centres sit on integers.
  Vec2 plan_to_pixel(T plan_x, T plan_y) const {
    return {(y1 - plan_y) / pixel_height() - T(0.5), (plan_x - x0) / pixel_width() - T(0.5)};
  }

  /// Plan point (X, Y) of continuous pixel coordinates (row, col); inverse of plan_to_pixel.
  Vec2 pixel_to_plan(T row, T col) const {
    return {x0 + (col + T(0.5)) * pixel_width(), y1 - (row + T(0.5)) * pixel_height()};
  }

  /// The affine map from homogeneous plan points (X, Y, 1) to homogeneous image
  /// points (col, row, 1), OpenCV's (x, y) order, e.g. for cv2.transform.
  Mat3 raster_from_plan() const {
    const T ix = T(1) / pixel_width(), iy = T(1) / pixel_height();
    Mat3 m;
    m << ix, T(0), -x0 * ix - T(0.5),  //
        T(0), -iy, y1 * iy - T(0.5),   //
        T(0), T(0), T(1);
    return m;
  }

  /// The inverse of raster_from_plan: image (col, row, 1) to plan (X, Y, 1).
  Mat3 plan_from_raster() const {
    const T sx = pixel_width(), sy = pixel_height();
    Mat3 m;
    m << sx, T(0), x0 + T(0.5) * sx,  //
        T(0), -sy, y1 - T(0.5) * sy,  //
        T(0), T(0), T(1);
    return m;
  }
};

using PlanGridf = PlanGrid<float>;
using PlanGridd = PlanGrid<double>;

}  // namespace planview
