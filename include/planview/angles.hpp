// Yaw angles: wrapping, differences, the paper's global-from-local yaw, KITTI conversions.
//
// Plan-view yaw is counter-clockwise seen from above, 0 when the object heads
// the same way as the ego (+Y). KITTI's rotation_y (and alpha) turn about the
// camera's y axis (down), 0 heading along camera +x; yaw = wrap(-ry - pi/2).
#pragma once

#include <cmath>

namespace planview {

/// pi and 2*pi in the scalar type T.
template <typename T>
constexpr T pi_v = T(3.14159265358979323846264338327950288L);
template <typename T>
constexpr T two_pi_v = T(6.28318530717958647692528676655900577L);

/// Wraps an angle in radians to [0, 2*pi). NaN and infinities give NaN.
template <typename T>
T wrap_angle(T angle) {
  T wrapped = std::fmod(angle, two_pi_v<T>);
  if (wrapped < T(0)) wrapped += two_pi_v<T>;
  // fmod is exact, but the addition above can round up to exactly 2*pi.
  if (wrapped >= two_pi_v<T>) wrapped = T(0);
  return wrapped;
}

/// The shortest signed angle from b to a, in (-pi, pi]: a == b + angle_difference(a, b) modulo 2*pi.
template <typename T>
T angle_difference(T a, T b) {
  T d = wrap_angle(a - b);
  return d > pi_v<T> ? d - two_pi_v<T> : d;
}

/// The paper's global yaw from the local (viewing-ray relative) yaw theta_l of an object
/// whose box centre lies x pixels right of the principal point, for focal length f > 0:
/// wrap(theta_l - atan2(x, f)).
template <typename T>
T compose_yaw(T local_yaw, T x, T f) {
  return wrap_angle(local_yaw - std::atan2(x, f));
}

/// Inverse of compose_yaw: the local yaw wrap(theta + atan2(x, f)).
template <typename T>
T local_yaw(T yaw, T x, T f) {
  return wrap_angle(yaw + std::atan2(x, f));
}

/// Plan-view yaw (or local yaw) from a KITTI angle (rotation_y or alpha): wrap(-angle - pi/2).
template <typename T>
T yaw_from_kitti(T kitti_angle) {
  return wrap_angle(-kitti_angle - pi_v<T> / T(2));
}

/// KITTI angle (rotation_y or alpha) from a plan-view yaw, in KITTI's range [-pi, pi).
template <typename T>
T yaw_to_kitti(T yaw) {
  T a = wrap_angle(-yaw - pi_v<T> / T(2) + pi_v<T>) - pi_v<T>;
  return a;
}

}  // namespace planview
