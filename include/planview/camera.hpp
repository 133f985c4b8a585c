// Pinhole camera intrinsics and the paper's monocular plan-view projection.
//
// Camera frame as in KITTI: x right, y down, z forward. The plan position of an
// object at depth d whose image column is u is X = d * (u - cx) / f, Y = d.
#pragma once

#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "planview/angles.hpp"

namespace planview {

/// Pinhole intrinsics: focal length f (pixels, > 0) and principal point (cx, cy).
template <typename T>
struct Camera {
  T f = T(1);
  T cx = T(0);
  T cy = T(0);

  /// A camera with focal length f > 0 and principal point (cx, cy).
  /// Throws std::invalid_argument if f is not finite and positive.
  Camera(T f_, T cx_, T cy_) : f(f_), cx(cx_), cy(cy_) {
    if (!(std::isfinite(f) && f > T(0))) throw std::invalid_argument("f: must be finite and > 0");
    if (!std::isfinite(cx)) throw std::invalid_argument("cx: must be finite");
    if (!std::isfinite(cy)) throw std::invalid_argument("cy: must be finite");
  }

  /// A camera for an image width pixels wide with horizontal field of view hfov (radians):
  /// f = (width / 2) / tan(hfov / 2), cx = width / 2, cy = height / 2 (0 when height <= 0).
  static Camera from_fov(T width, T hfov_radians, T height = T(0)) {
    if (!(std::isfinite(width) && width > T(0))) throw std::invalid_argument("width: must be finite and > 0");
    if (!(hfov_radians > T(0) && hfov_radians < pi_v<T>))
      throw std::invalid_argument("hfov: must lie in (0, 180) degrees");
    if (!std::isfinite(height)) throw std::invalid_argument("height: must be finite");
    T f = (width / T(2)) / std::tan(hfov_radians / T(2));
    return Camera(f, width / T(2), height > T(0) ? height / T(2) : T(0));
  }

  /// Horizontal offset x = u - cx of an image column u from the principal point.
  T horizontal_offset(T u) const { return u - cx; }

  /// The paper's plan position of an object at image column u and depth d: (d (u - cx) / f, d).
  Eigen::Matrix<T, 2, 1> plan_position(T u, T depth) const { return {depth * (u - cx) / f, depth}; }

  /// Inverse of plan_position: the image column cx + f X / Y of plan point (X, Y), Y > 0.
  T image_column(T plan_x, T plan_y) const { return cx + f * plan_x / plan_y; }
};

using Cameraf = Camera<float>;
using Camerad = Camera<double>;

}  // namespace planview
