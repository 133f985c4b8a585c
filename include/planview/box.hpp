// Plan-view boxes: (x, y, yaw, length, width) in metres and radians.
//
// Corners are [x, y] + R(yaw) [+-width/2, +-length/2] (the paper's formula): at
// yaw 0 the width lies along X and the length along Y, the box heading +Y.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "planview/angles.hpp"
#include "planview/camera.hpp"

namespace planview {

/// A rotated rectangle on the ground plane, in the plan-view (ego) frame.
template <typename T>
struct Box {
  T x = T(0);       ///< centre X (right), metres
  T y = T(0);       ///< centre Y (forward), metres
  T yaw = T(0);     ///< heading, counter-clockwise from +Y, radians
  T length = T(0);  ///< extent along the heading, metres
  T width = T(0);   ///< extent across the heading, metres

  using Vec2 = Eigen::Matrix<T, 2, 1>;

  /// Unit vector across the box (its local +X axis): R(yaw) [1, 0].
  Vec2 width_axis() const { return {std::cos(yaw), std::sin(yaw)}; }
  /// Unit vector along the heading (its local +Y axis): R(yaw) [0, 1].
  Vec2 length_axis() const { return {-std::sin(yaw), std::cos(yaw)}; }

  /// The four corners, counter-clockwise seen from above: front-right, front-left, rear-left, rear-right.
  std::array<Vec2, 4> corners() const {
    const T c = std::cos(yaw), s = std::sin(yaw);
    const T hw = width / T(2), hl = length / T(2);
    auto corner = [&](T a, T b) { return Vec2(x + c * a - s * b, y + s * a + c * b); };
    return {corner(hw, hl), corner(-hw, hl), corner(-hw, -hl), corner(hw, -hl)};
  }

  /// Area length * width, square metres.
  T area() const { return length * width; }

  /// True when plan point (px, py) lies inside the box or on its boundary (closed test).
  bool contains(T px, T py) const {
    const T c = std::cos(yaw), s = std::sin(yaw);
    const T dx = px - x, dy = py - y;
    const T across = c * dx + s * dy;
    const T along = -s * dx + c * dy;
    return std::abs(across) <= width / T(2) && std::abs(along) <= length / T(2);
  }
};

using Boxf = Box<float>;
using Boxd = Box<double>;

/// The paper's box from a monocular detection: image column u, depth, local yaw, size.
/// yaw = compose_yaw(local_yaw, u - cx, f), centre = camera.plan_position(u, depth).
template <typename T>
Box<T> box_from_detection(const Camera<T>& camera, T u, T depth, T local_yaw_, T length, T width) {
  const auto p = camera.plan_position(u, depth);
  return {p.x(), p.y(), compose_yaw(local_yaw_, camera.horizontal_offset(u), camera.f), length, width};
}

}  // namespace planview
