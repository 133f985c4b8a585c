// box.hpp: corners, area, contains, box_from_detection.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "planview/box.hpp"
#include "test_support.hpp"

using pvtest::kPi;

namespace {
template <typename T>
void check_corner(const Eigen::Matrix<T, 2, 1>& got, long double x, long double y, long double tol) {
  INFO("corner (" << got.x() << ", " << got.y() << ") expected (" << x << ", " << y << ")");
  CHECK(std::fabs(got.x() - x) <= tol);
  CHECK(std::fabs(got.y() - y) <= tol);
}
template <typename T>
long double tol() {
  return 64 * pvtest::eps<T>();
}
}  // namespace

TEMPLATE_TEST_CASE("Box corners at yaw 0: width along X, length along Y, CCW from front-right", "[box]", float,
                   double) {
  using T = TestType;
  const planview::Box<T> b{T(1), T(2), T(0), T(4), T(2)};  // x, y, yaw, length, width
  const auto c = b.corners();
  // The box heads +Y, so the front is y + 2 and its right is x + 1.
  check_corner<T>(c[0], 2, 4, 0);  // front-right
  check_corner<T>(c[1], 0, 4, 0);  // front-left
  check_corner<T>(c[2], 0, 0, 0);  // rear-left
  check_corner<T>(c[3], 2, 0, 0);  // rear-right
}

TEMPLATE_TEST_CASE("Box corners at yaw pi/2: heading -X, its right side towards +Y", "[box]", float, double) {
  using T = TestType;
  const planview::Box<T> b{T(1), T(2), T(kPi / 2), T(4), T(2)};
  const auto c = b.corners();
  const long double t = 8 * tol<T>();
  check_corner<T>(c[0], -1, 3, t);  // front-right: 2 m along -X, 1 m along +Y
  check_corner<T>(c[1], -1, 1, t);  // front-left
  check_corner<T>(c[2], 3, 1, t);   // rear-left
  check_corner<T>(c[3], 3, 3, t);   // rear-right
  // Axis helpers.
  CHECK(std::fabs(b.length_axis().x() - -1) <= t);
  CHECK(std::fabs(b.length_axis().y()) <= t);
  CHECK(std::fabs(b.width_axis().x()) <= t);
  CHECK(std::fabs(b.width_axis().y() - 1) <= t);
}

TEMPLATE_TEST_CASE("Box corners at yaw pi/4", "[box]", float, double) {
  using T = TestType;
  // A 2 x 2 square rotated by 45 degrees about the origin has its corners on the axes at sqrt(2).
  const planview::Box<T> b{T(0), T(0), T(kPi / 4), T(2), T(2)};
  const auto c = b.corners();
  const long double r = std::sqrt(2.0L), t = 8 * tol<T>();
  check_corner<T>(c[0], 0, r, t);   // front-right (1, 1) turned 45 deg CCW
  check_corner<T>(c[1], -r, 0, t);  // front-left (-1, 1)
  check_corner<T>(c[2], 0, -r, t);  // rear-left (-1, -1)
  check_corner<T>(c[3], r, 0, t);   // rear-right (1, -1)
}

TEMPLATE_TEST_CASE("Box corners: a CCW rectangle of the right size for random boxes", "[box][property]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<long double> pos(-50, 50), yawd(-10, 10), size(0.1L, 20);
  for (int i = 0; i < 2000; ++i) {
    const planview::Box<T> b{T(pos(rng)), T(pos(rng)), T(yawd(rng)), T(size(rng)), T(size(rng))};
    const auto c = b.corners();
    INFO("box " << b.x << " " << b.y << " " << b.yaw << " " << b.length << " " << b.width);
    const long double scale = 100 * tol<T>() * (std::fabs(b.x) + std::fabs(b.y) + b.length + b.width);
    // Shoelace area: positive (CCW) and equal to length * width.
    long double twice = 0;
    for (int k = 0; k < 4; ++k) {
      const long double x0 = c[k].x(), y0 = c[k].y(), x1 = c[(k + 1) % 4].x(), y1 = c[(k + 1) % 4].y();
      twice += x0 * y1 - x1 * y0;
    }
    CHECK(std::fabs(twice / 2 - static_cast<long double>(b.length) * b.width) <= scale * (b.length + b.width));
    CHECK(twice > 0);
    // Front edge (0 -> 1) is `width` long, side edge (1 -> 2) is `length` long.
    CHECK(std::fabs((c[1] - c[0]).template cast<long double>().norm() - b.width) <= scale);
    CHECK(std::fabs((c[2] - c[1]).template cast<long double>().norm() - b.length) <= scale);
    // The front edge's midpoint lies length/2 ahead along the heading (-sin yaw, cos yaw).
    const long double yaw = b.yaw;
    const long double mx = (static_cast<long double>(c[0].x()) + c[1].x()) / 2;
    const long double my = (static_cast<long double>(c[0].y()) + c[1].y()) / 2;
    CHECK(std::fabs(mx - (b.x - std::sin(yaw) * b.length / 2)) <= scale);
    CHECK(std::fabs(my - (b.y + std::cos(yaw) * b.length / 2)) <= scale);
    // The centroid is the centre.
    long double sx = 0, sy = 0;
    for (const auto& p : c) sx += p.x(), sy += p.y();
    CHECK(std::fabs(sx / 4 - b.x) <= scale);
    CHECK(std::fabs(sy / 4 - b.y) <= scale);
  }
}

TEMPLATE_TEST_CASE("Box area", "[box]", float, double) {
  using T = TestType;
  CHECK(planview::Box<T>{T(3), T(4), T(1.2), T(4.5), T(2)}.area() == T(9));
  CHECK(planview::Box<T>{T(0), T(0), T(0), T(0.5), T(0.25)}.area() == T(0.125));
  CHECK(planview::Box<T>{}.area() == T(0));
}

TEMPLATE_TEST_CASE("Box contains: inside, outside, on the edge", "[box]", float, double) {
  using T = TestType;
  const planview::Box<T> b{T(1), T(2), T(0), T(4), T(2)};  // X in [0, 2], Y in [0, 4]
  CHECK(b.contains(T(1), T(2)));
  CHECK(b.contains(T(0.5), T(3.5)));
  CHECK(b.contains(T(1.99), T(0.01)));
  CHECK_FALSE(b.contains(T(-0.01), T(2)));
  CHECK_FALSE(b.contains(T(1), T(4.01)));
  CHECK_FALSE(b.contains(T(2.5), T(4.5)));
  CHECK_FALSE(b.contains(T(1), T(-3)));
  // The test is closed: edges and corners are inside.
  CHECK(b.contains(T(0), T(2)));
  CHECK(b.contains(T(2), T(2)));
  CHECK(b.contains(T(1), T(0)));
  CHECK(b.contains(T(1), T(4)));
  CHECK(b.contains(T(2), T(4)));
  CHECK(b.contains(T(0), T(0)));
  // Just outside an edge.
  CHECK_FALSE(b.contains(std::nextafter(T(2), T(3)), T(2)));
  CHECK_FALSE(b.contains(T(1), std::nextafter(T(4), T(5))));

  // Rotated by 45 degrees: the square of half-diagonal sqrt(2) about (10, -5).
  const planview::Box<T> r{T(10), T(-5), T(kPi / 4), T(2), T(2)};
  CHECK(r.contains(T(10), T(-5)));
  CHECK(r.contains(T(10 + 1.4), T(-5)));  // just inside the right corner at sqrt(2)
  CHECK_FALSE(r.contains(T(10 + 1.42), T(-5)));
  CHECK(r.contains(T(10), T(-5 - 1.4)));
  CHECK_FALSE(r.contains(T(10), T(-5 - 1.42)));
  CHECK_FALSE(r.contains(T(10 + 0.9), T(-5 + 0.9)));  // (0.9, 0.9) is 1.27 from the centre along a normal
  CHECK(r.contains(T(10 + 0.7), T(-5 + 0.7)));        // 0.99 along the normal
}

TEMPLATE_TEST_CASE("Box contains agrees with a long double half-plane test", "[box][property]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<long double> pos(-20, 20), yawd(-7, 7), size(0.2L, 10), off(-8, 8);
  int inside = 0, checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const planview::Box<T> b{T(pos(rng)), T(pos(rng)), T(yawd(rng)), T(size(rng)), T(size(rng))};
    const T px = T(b.x + off(rng)), py = T(b.y + off(rng));
    const long double c = std::cos(static_cast<long double>(b.yaw)), s = std::sin(static_cast<long double>(b.yaw));
    const long double dx = static_cast<long double>(px) - b.x, dy = static_cast<long double>(py) - b.y;
    const long double across = std::fabs(c * dx + s * dy) - b.width / 2.0L;
    const long double along = std::fabs(-s * dx + c * dy) - b.length / 2.0L;
    const long double margin = 1e3L * pvtest::eps<T>() * 40;
    if (std::fabs(across) < margin || std::fabs(along) < margin) continue;  // too close to call
    ++checked;
    const bool expected = across < 0 && along < 0;
    inside += expected;
    INFO("box " << b.x << " " << b.y << " " << b.yaw << " " << b.length << " " << b.width << " point " << px << " "
                << py);
    CHECK(b.contains(px, py) == expected);
  }
  CHECK(checked > 19000);
  CHECK(inside > 1000);
}

TEMPLATE_TEST_CASE("box_from_detection", "[box][camera]", float, double) {
  using T = TestType;
  const planview::Camera<T> cam(T(500), T(320), T(240));
  // 100 px right at depth 10: centre (2, 10); the ray is atan(100 / 500) to the right.
  const planview::Box<T> b = planview::box_from_detection(cam, T(420), T(10), T(kPi / 2), T(4.5), T(1.8));
  CHECK(b.x == T(2));
  CHECK(b.y == T(10));
  CHECK(std::fabs(b.yaw - (kPi / 2 - std::atan(0.2L))) <= pvtest::angle_tol<T>());
  CHECK(b.length == T(4.5));
  CHECK(b.width == T(1.8));
  // On the axis the yaw is the (wrapped) local yaw.
  const planview::Box<T> c = planview::box_from_detection(cam, T(320), T(25), T(-1), T(0.8), T(0.6));
  CHECK(c.x == T(0));
  CHECK(c.y == T(25));
  CHECK(std::fabs(c.yaw - (pvtest::kTwoPi - 1)) <= pvtest::angle_tol<T>());
  // 250 px left at depth 4, heading straight at the camera along the ray (local yaw pi).
  const planview::Box<T> d = planview::box_from_detection(cam, T(70), T(4), T(kPi), T(2), T(1));
  CHECK(d.x == T(-2));
  CHECK(d.y == T(4));
  CHECK(std::fabs(d.yaw - (kPi + std::atan(0.5L))) <= pvtest::angle_tol<T>());
}
