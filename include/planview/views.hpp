// Views: turning ego-frame inputs by a heading (the north-up view) and taking
// world-frame inputs to the ego frame.
//
// Conventions: R(a) = [[cos a, -sin a], [sin a, cos a]] turns counter-clockwise by
// a. The ego frame has the ego at the origin heading +Y. In a world frame of the
// same handedness the ego pose (x, y, psi) is the ego's position and heading, psi
// measured like a box yaw (counter-clockwise from the world's +Y). Turning
// ego-frame inputs by psi about the ego gives the north-up view (the world's +Y
// up, the ego still at the origin).
//
// A PlanGrid with ego_heading != 0 asks every renderer for that turn: the public
// entry points (render_boxes, render_batch, render_coverage, render_box_values,
// render_soft, render_grad, fill_polygon, draw_polyline and their coverage forms)
// turn their inputs once per call into a temporary buffer (one heap allocation
// per call) with the functions below, then run the heading-0 code on it. Inputs
// are transformed and drawn, never drawn and then rotated (no resampling).
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "planview/angles.hpp"
#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/grid.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

/// An ego pose in a world frame: position (metres) and heading psi (radians,
/// counter-clockwise from the world's +Y, like a box yaw).
template <typename T>
struct EgoPose {
  T x = T(0);        ///< world X of the ego, metres
  T y = T(0);        ///< world Y of the ego, metres
  T heading = T(0);  ///< psi, radians, counter-clockwise from the world's +Y
};

/// Writes m points (rows of X, Y) turned counter-clockwise by heading about the
/// origin: (x, y) -> R(heading) (x, y) = (c x - s y, s x + c y). out_m2 may be xy_m2
/// (in place). Example: heading pi/2 takes (1, 0) to (0, 1) (up to rounding of cos).
template <typename T>
void rotate_points(const T* xy_m2, std::size_t m, T heading, T* out_m2) {
  const T c = std::cos(heading), s = std::sin(heading);
  for (std::size_t i = 0; i < m; ++i) {
    const T x = xy_m2[2 * i], y = xy_m2[2 * i + 1];
    out_m2[2 * i] = c * x - s * y;
    out_m2[2 * i + 1] = s * x + c * y;
  }
}

/// Writes n boxes (rows of x, y, yaw, length, width) turned counter-clockwise by
/// heading about the origin: centre R(heading) (x, y), yaw wrap_angle(yaw + heading)
/// in [0, 2 pi), length and width unchanged. out_n5 may be boxes_n5 (in place). For
/// ego-frame boxes and the ego's heading psi this is the north-up view.
template <typename T>
void rotate_boxes(const T* boxes_n5, std::size_t n, T heading, T* out_n5) {
  const T c = std::cos(heading), s = std::sin(heading);
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    T* o = out_n5 + 5 * i;
    const T x = b[0], y = b[1], yaw = b[2], length = b[3], width = b[4];
    o[0] = c * x - s * y;
    o[1] = s * x + c * y;
    o[2] = wrap_angle(yaw + heading);
    o[3] = length;
    o[4] = width;
  }
}

/// One box turned by heading, as rotate_boxes.
template <typename T>
Box<T> rotate_box(const Box<T>& box, T heading) {
  const T in[5] = {box.x, box.y, box.yaw, box.length, box.width};
  T o[5];
  rotate_boxes(in, 1, heading, o);
  return {o[0], o[1], o[2], o[3], o[4]};
}

/// Writes m world points (rows of X, Y) in the ego frame of an ego at `pose`:
/// (x, y) -> R(-psi) (x - pose.x, y - pose.y). out_m2 may be xy_m2 (in place).
template <typename T>
void world_points_to_ego(const T* xy_m2, std::size_t m, const EgoPose<T>& pose, T* out_m2) {
  const T c = std::cos(pose.heading), s = std::sin(pose.heading);
  for (std::size_t i = 0; i < m; ++i) {
    const T dx = xy_m2[2 * i] - pose.x, dy = xy_m2[2 * i + 1] - pose.y;
    out_m2[2 * i] = c * dx + s * dy;  // R(-psi) = [[c, s], [-s, c]]
    out_m2[2 * i + 1] = -s * dx + c * dy;
  }
}

/// Writes n world-frame boxes in the ego frame of an ego at `pose`: centre
/// R(-psi) (x - pose.x, y - pose.y), yaw wrap_angle(yaw - psi), sizes unchanged.
/// out_n5 may be boxes_n5. Example: an ego at (10, 5) heading pi/2 (towards the
/// world's -X) sees a box at world (7, 5) with yaw pi/2 at (0, 3) with yaw 0.
template <typename T>
void world_to_ego(const T* boxes_n5, std::size_t n, const EgoPose<T>& pose, T* out_n5) {
  const T c = std::cos(pose.heading), s = std::sin(pose.heading);
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    T* o = out_n5 + 5 * i;
    const T dx = b[0] - pose.x, dy = b[1] - pose.y, yaw = b[2], length = b[3], width = b[4];
    o[0] = c * dx + s * dy;
    o[1] = -s * dx + c * dy;
    o[2] = wrap_angle(yaw - pose.heading);
    o[3] = length;
    o[4] = width;
  }
}

/// One world-frame box in the ego frame, as world_to_ego.
template <typename T>
Box<T> world_box_to_ego(const Box<T>& box, const EgoPose<T>& pose) {
  const T in[5] = {box.x, box.y, box.yaw, box.length, box.width};
  T o[5];
  world_to_ego(in, 1, pose, o);
  return {o[0], o[1], o[2], o[3], o[4]};
}

/// A rigid motion of the plane, p -> R(angle) (p - origin): a shift, then a turn about
/// the origin. It is the one map a renderer applies to world-frame inputs: shifting
/// first (in double) keeps world coordinates far from 0 from cancelling in large
/// products. Build it with world_to_grid or turn.
template <typename T>
struct RigidTransform {
  double origin_x = 0, origin_y = 0;  ///< subtracted first, metres
  T angle = T(0);                     ///< then turned counter-clockwise by this, radians
  double c = 1, s = 0;                ///< cos(angle), sin(angle)

  /// World points to the frame of a grid with ego_heading `heading`: world_points_to_ego
  /// by pose, then rotate_points by heading, as one motion: R(heading) R(-psi) (p - t) =
  /// R(heading - psi) (p - t). Example: pose (10, 5, pi/2), heading 0 takes the world
  /// point (10, 6) to (1, 0): one metre towards the world's +Y is to the right of an ego
  /// heading towards -X.
  static RigidTransform world_to_grid(const EgoPose<T>& pose, T heading) {
    RigidTransform m;
    m.origin_x = double(pose.x);
    m.origin_y = double(pose.y);
    m.set_angle(heading - pose.heading);
    return m;
  }

  /// The turn by heading about the origin (rotate_points).
  static RigidTransform turn(T heading) {
    RigidTransform m;
    m.set_angle(heading);
    return m;
  }

  /// Writes m points (rows of X, Y) moved; out_m2 may be xy_m2 (in place).
  void apply_points(const T* xy_m2, std::size_t m, T* out_m2) const {
    for (std::size_t i = 0; i < m; ++i) {
      const double dx = double(xy_m2[2 * i]) - origin_x, dy = double(xy_m2[2 * i + 1]) - origin_y;
      out_m2[2 * i] = static_cast<T>(c * dx - s * dy);
      out_m2[2 * i + 1] = static_cast<T>(s * dx + c * dy);
    }
  }

  /// Writes n boxes (rows of x, y, yaw, length, width) moved: centre as apply_points,
  /// yaw wrap_angle(yaw + angle), sizes unchanged. out_n5 may be boxes_n5.
  void apply_boxes(const T* boxes_n5, std::size_t n, T* out_n5) const {
    for (std::size_t i = 0; i < n; ++i) {
      const T* b = boxes_n5 + 5 * i;
      T* o = out_n5 + 5 * i;
      const T yaw = b[2], length = b[3], width = b[4];
      apply_points(b, 1, o);
      o[2] = wrap_angle(yaw + angle);
      o[3] = length;
      o[4] = width;
    }
  }

 private:
  void set_angle(T a) {
    angle = a;
    c = std::cos(double(a));
    s = std::sin(double(a));
  }
};

/// Throws std::invalid_argument naming `ego_pose` unless x, y and heading are finite.
template <typename T>
void check_ego_pose(const EgoPose<T>& pose) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.heading))
    throw std::invalid_argument("ego_pose: is not finite");
}

/// Writes n world-frame boxes in the frame of grid, drawn with ego_heading 0: centre
/// R(grid.ego_heading - psi) (c - t), yaw wrap_angle(yaw + grid.ego_heading - psi), as
/// world_to_ego followed by rotate_boxes in one motion (RigidTransform::world_to_grid).
/// Throws std::invalid_argument naming `ego_pose` when the pose is not finite, or
/// `boxes` when a finite box's centre overflows; non-finite boxes stay non-finite (for
/// check_render_args to name). out_n5 may be boxes_n5.
template <typename T>
void world_boxes_to_grid(const T* boxes_n5, std::size_t n, const EgoPose<T>& pose, const PlanGrid<T>& grid, T* out_n5) {
  check_ego_pose(pose);
  const RigidTransform<T> motion = RigidTransform<T>::world_to_grid(pose, grid.ego_heading);
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(boxes_n5[5 * i]) && std::isfinite(boxes_n5[5 * i + 1]);
    motion.apply_boxes(boxes_n5 + 5 * i, 1, out_n5 + 5 * i);
    if (finite && !(std::isfinite(out_n5[5 * i]) && std::isfinite(out_n5[5 * i + 1])))
      throw std::invalid_argument("boxes: row " + std::to_string(i) + " is not finite once taken to the ego frame");
  }
}

/// Turns a gradient with respect to turned boxes (rows dL/d(x', y', yaw', length,
/// width), boxes turned by heading as rotate_boxes) into one with respect to the
/// boxes before the turn, in place: (dL/dx, dL/dy) = R(heading)^T (dL/dx', dL/dy'),
/// the rest unchanged (yaw' = yaw + heading).
template <typename T>
void unrotate_box_gradients(T* grad_n5, std::size_t n, T heading) {
  const T c = std::cos(heading), s = std::sin(heading);
  for (std::size_t i = 0; i < n; ++i) {
    T* g = grad_n5 + 5 * i;
    const T gx = g[0], gy = g[1];
    g[0] = c * gx + s * gy;
    g[1] = -s * gx + c * gy;
  }
}

namespace detail {

/// The grid with ego_heading 0 (the frame the heading-0 renderers draw in).
template <typename T>
PlanGrid<T> heading_free(const PlanGrid<T>& grid) {
  PlanGrid<T> g = grid;
  g.ego_heading = T(0);
  return g;
}

/// Boxes turned by grid.ego_heading into a buffer owned by this object (one
/// allocation), and the heading-0 grid to draw them on. Throws std::invalid_argument
/// (naming `boxes`) when a turned centre overflows to infinity.
template <typename T>
struct TurnedBoxes {
  std::vector<T> boxes;
  PlanGrid<T> grid;
  TurnedBoxes(const T* boxes_n5, std::size_t n, const PlanGrid<T>& g) : boxes(5 * n), grid(heading_free(g)) {
    if (n > 0) rotate_boxes(boxes_n5, n, g.ego_heading, boxes.data());
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(boxes[5 * i]) || !std::isfinite(boxes[5 * i + 1]))
        throw std::invalid_argument("boxes: row " + std::to_string(i) + " is not finite once turned by ego_heading");
  }
  const T* data() const { return boxes.data(); }
};

/// Points turned by grid.ego_heading into a buffer owned by this object (one
/// allocation), and the heading-0 grid to draw them on. Inputs are checked first by
/// the caller; the heading-0 call checks the turned points again.
template <typename T>
struct TurnedPoints {
  std::vector<T> points;
  PlanGrid<T> grid;
  TurnedPoints(const T* xy_m2, std::size_t m, const PlanGrid<T>& g) : points(2 * m), grid(heading_free(g)) {
    if (m > 0) rotate_points(xy_m2, m, g.ego_heading, points.data());
  }
  const T* data() const { return points.data(); }
};

}  // namespace detail

}  // namespace planview

PLANVIEW_FP_EXACT_END
