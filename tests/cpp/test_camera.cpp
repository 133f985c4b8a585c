// camera.hpp: the pinhole intrinsics, from_fov, and the paper's plan-view projection.
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "planview/camera.hpp"
#include "test_support.hpp"

using pvtest::kPi;
using pvtest::require_invalid_argument;

namespace {
template <typename T>
long double rel_tol() {
  return 64 * pvtest::eps<T>();
}
}  // namespace

TEMPLATE_TEST_CASE("Camera stores its intrinsics", "[camera]", float, double) {
  using T = TestType;
  const planview::Camera<T> cam(T(721.5), T(609.5), T(172.75));
  CHECK(cam.f == T(721.5));
  CHECK(cam.cx == T(609.5));
  CHECK(cam.cy == T(172.75));
  CHECK(cam.horizontal_offset(T(700)) == T(90.5));
  CHECK(cam.horizontal_offset(T(609.5)) == T(0));
  CHECK(cam.horizontal_offset(T(0)) == T(-609.5));
}

TEMPLATE_TEST_CASE("Camera rejects f <= 0, NaN or infinite intrinsics", "[camera][errors]", float, double) {
  using T = TestType;
  using Cam = planview::Camera<T>;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  for (T f : {T(0), T(-0.0), T(-1), -inf, inf, nan}) {
    INFO("f " << f);
    require_invalid_argument([&] { Cam(f, T(0), T(0)); }, "f");
  }
  require_invalid_argument([&] { Cam(T(500), nan, T(0)); }, "cx");
  require_invalid_argument([&] { Cam(T(500), inf, T(0)); }, "cx");
  require_invalid_argument([&] { Cam(T(500), T(0), nan); }, "cy");
  require_invalid_argument([&] { Cam(T(500), T(0), -inf); }, "cy");
  // The smallest positive f is valid.
  CHECK_NOTHROW(Cam(std::numeric_limits<T>::denorm_min(), T(0), T(0)));
}

TEMPLATE_TEST_CASE("Camera::from_fov hand values", "[camera]", float, double) {
  using T = TestType;
  using Cam = planview::Camera<T>;
  const long double tol = rel_tol<T>();
  // 90 degrees over 640 px: f = 320 / tan(45 deg) = 320, principal point in the middle.
  const Cam a = Cam::from_fov(T(640), T(kPi / 2));
  CHECK(std::fabs(a.f - 320.0L) <= 320 * tol);
  CHECK(a.cx == T(320));
  CHECK(a.cy == T(0));
  // With a height the principal point is (W/2, H/2).
  const Cam b = Cam::from_fov(T(640), T(kPi / 2), T(480));
  CHECK(b.cy == T(240));
  // 60 degrees over 1242 px: f = 621 / tan(30 deg) = 621 sqrt(3).
  const Cam c = Cam::from_fov(T(1242), T(kPi / 3), T(375));
  CHECK(std::fabs(c.f - 621 * std::sqrt(3.0L)) <= 621 * 2 * tol);
  CHECK(c.cx == T(621));
  CHECK(c.cy == T(187.5));
  // 120 degrees over 100 px: f = 50 / tan(60 deg) = 50 / sqrt(3).
  const Cam d = Cam::from_fov(T(100), T(2 * kPi / 3));
  CHECK(std::fabs(d.f - 50 / std::sqrt(3.0L)) <= 30 * tol);
  // A non-positive height means no height: cy = 0.
  CHECK(Cam::from_fov(T(100), T(1), T(-5)).cy == T(0));
}

TEMPLATE_TEST_CASE("Camera::from_fov rejects bad arguments", "[camera][errors]", float, double) {
  using T = TestType;
  using Cam = planview::Camera<T>;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  for (T w : {T(0), T(-640), nan, inf}) {
    INFO("width " << w);
    require_invalid_argument([&] { Cam::from_fov(w, T(1)); }, "width");
  }
  for (T h : {T(0), T(-0.5), planview::pi_v<T>, T(4), nan, inf}) {
    INFO("hfov " << h);
    require_invalid_argument([&] { Cam::from_fov(T(640), h); }, "hfov");
  }
  require_invalid_argument([&] { Cam::from_fov(T(640), T(1), nan); }, "height");
  require_invalid_argument([&] { Cam::from_fov(T(640), T(1), inf); }, "height");
}

TEMPLATE_TEST_CASE("plan_position hand values", "[camera]", float, double) {
  using T = TestType;
  const planview::Camera<T> cam(T(500), T(320), T(240));
  // 100 px right of the principal point at depth 10 with f = 500: X = 10 * 100 / 500 = 2.
  auto p = cam.plan_position(T(420), T(10));
  CHECK(p.x() == T(2));
  CHECK(p.y() == T(10));
  p = cam.plan_position(T(70), T(4));  // 250 px left: X = 4 * -250 / 500 = -2
  CHECK(p.x() == T(-2));
  CHECK(p.y() == T(4));
  p = cam.plan_position(T(320), T(33));  // on the axis
  CHECK(p.x() == T(0));
  CHECK(p.y() == T(33));
  CHECK(cam.image_column(T(2), T(10)) == T(420));
  CHECK(cam.image_column(T(-2), T(4)) == T(70));
  CHECK(cam.image_column(T(0), T(7)) == T(320));
}

TEMPLATE_TEST_CASE("plan_position inverts the pinhole projection; image_column inverts plan_position",
                   "[camera][property]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<long double> foc(50, 3000), pp(0, 1500), lat(-50, 50), dep(0.1L, 120);
  for (int i = 0; i < 3000; ++i) {
    const long double f = foc(rng), cx = pp(rng), X = lat(rng), Z = dep(rng);
    const planview::Camera<T> cam(static_cast<T>(f), static_cast<T>(cx), T(0));
    // Project the 3D point (X, y, Z) with the pinhole model: u = f X / Z + cx.
    const long double u = f * X / Z + cx;
    const auto p = cam.plan_position(static_cast<T>(u), static_cast<T>(Z));
    INFO("f " << f << " cx " << cx << " X " << X << " Z " << Z);
    // X is recovered up to rounding of u (relative to |u| + cx) amplified by Z / f.
    const long double tol_x = rel_tol<T>() * (std::fabs(X) + (std::fabs(u) + cx) * Z / f);
    CHECK(std::fabs(p.x() - X) <= tol_x);
    CHECK(p.y() == static_cast<T>(Z));
    const T back = cam.image_column(p.x(), p.y());
    CHECK(std::fabs(back - u) <= rel_tol<T>() * (std::fabs(u) + cx + f * std::fabs(X) / Z) * 2);
  }
}
