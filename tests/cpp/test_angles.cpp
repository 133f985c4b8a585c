// angles.hpp: wrap_angle, angle_difference, compose_yaw / local_yaw, KITTI conversions.
// Expected values are derived by hand or computed independently in long double.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/angles.hpp"
#include "test_support.hpp"

using pvtest::angle_tol;
using pvtest::circular_distance;
using pvtest::kPi;
using pvtest::kTwoPi;
using pvtest::ref_wrap;

namespace {

/// Angles near the places where wrapping is delicate: 0, pi, 2 pi, their negatives and
/// multiples, just inside and outside by a few ulps, plus huge ones.
template <typename T>
std::vector<T> delicate_angles() {
  std::vector<T> out;
  const T e = std::numeric_limits<T>::epsilon();
  const T tiny = std::numeric_limits<T>::denorm_min();
  const long double bases[] = {0, kPi / 2, kPi, 3 * kPi / 2, kTwoPi, -kPi, -kTwoPi, 3 * kTwoPi, -7 * kPi, 1000 * kPi};
  for (long double b : bases) {
    const T t = static_cast<T>(b);
    out.push_back(t);
    out.push_back(std::nextafter(t, std::numeric_limits<T>::infinity()));
    out.push_back(std::nextafter(t, -std::numeric_limits<T>::infinity()));
    out.push_back(t + T(4) * e * (T(1) + std::abs(t)));
    out.push_back(t - T(4) * e * (T(1) + std::abs(t)));
  }
  for (T v : {tiny, -tiny, std::numeric_limits<T>::min(), -std::numeric_limits<T>::min(), T(1e-30), T(-1e-30), T(-0.0),
              T(1e4), T(-1e4), T(123456.789), T(-98765.4321), T(1e6), T(-1e6)})
    out.push_back(v);
  return out;
}

template <typename T>
std::vector<T> random_angles(std::uint64_t seed, int n, long double spread) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<long double> u(-spread, spread);
  std::vector<T> out;
  for (int i = 0; i < n; ++i) out.push_back(static_cast<T>(u(rng)));
  return out;
}

}  // namespace

TEMPLATE_TEST_CASE("pi_v and two_pi_v are pi and 2 pi correctly rounded to T", "[angles]", float, double) {
  using T = TestType;
  const long double p = planview::pi_v<T>;
  const long double tp = planview::two_pi_v<T>;
  // Correct rounding: within half an ulp of the true value.
  CHECK(std::fabs(p - kPi) <= pvtest::eps<T>() * kPi / 2);
  CHECK(std::fabs(tp - kTwoPi) <= pvtest::eps<T>() * kTwoPi / 2);
  CHECK(planview::two_pi_v<T> == T(2) * planview::pi_v<T>);
}

TEMPLATE_TEST_CASE("wrap_angle hand values", "[angles]", float, double) {
  using T = TestType;
  const long double tol = angle_tol<T>(10);
  CHECK(planview::wrap_angle(T(0)) == T(0));
  CHECK(planview::wrap_angle(T(1)) == T(1));
  CHECK(planview::wrap_angle(planview::pi_v<T>) == planview::pi_v<T>);
  // A full turn (the T value of 2 pi) wraps to exactly 0, and so do its multiples.
  CHECK(planview::wrap_angle(planview::two_pi_v<T>) == T(0));
  CHECK(planview::wrap_angle(T(2) * planview::two_pi_v<T>) == T(0));
  CHECK(planview::wrap_angle(-planview::two_pi_v<T>) == T(0));
  // -pi/2 is 3 pi/2; -pi is pi; 7 is 7 - 2 pi; -7 is 4 pi - 7; 10 is 10 - 2 pi.
  CHECK(std::fabs(planview::wrap_angle(T(-kPi / 2)) - 3 * kPi / 2) <= tol);
  CHECK(std::fabs(planview::wrap_angle(T(-kPi)) - kPi) <= tol);
  CHECK(std::fabs(planview::wrap_angle(T(7)) - (7 - kTwoPi)) <= tol);
  CHECK(std::fabs(planview::wrap_angle(T(-7)) - (2 * kTwoPi - 7)) <= tol);
  CHECK(std::fabs(planview::wrap_angle(T(10)) - (10 - kTwoPi)) <= tol);
  CHECK(std::fabs(planview::wrap_angle(T(-0.5)) - (kTwoPi - 0.5L)) <= tol);
  // 100.5 turns: 201 pi is pi.
  CHECK(std::fabs(planview::wrap_angle(T(201 * kPi)) - kPi) <= angle_tol<T>(201 * kPi));
  // Tiny negatives: 2 pi - tiny rounds to 2 pi, which must come back as 0, never 2 pi.
  CHECK(planview::wrap_angle(T(-1e-30)) == T(0));
  CHECK(planview::wrap_angle(-std::numeric_limits<T>::denorm_min()) == T(0));
  CHECK(planview::wrap_angle(std::numeric_limits<T>::denorm_min()) == std::numeric_limits<T>::denorm_min());
}

TEMPLATE_TEST_CASE("wrap_angle of NaN and infinities is NaN", "[angles]", float, double) {
  using T = TestType;
  CHECK(std::isnan(planview::wrap_angle(std::numeric_limits<T>::quiet_NaN())));
  CHECK(std::isnan(planview::wrap_angle(std::numeric_limits<T>::infinity())));
  CHECK(std::isnan(planview::wrap_angle(-std::numeric_limits<T>::infinity())));
}

TEMPLATE_TEST_CASE("wrap_angle properties: range, congruence, idempotence", "[angles][property]", float, double) {
  using T = TestType;
  std::vector<T> angles = delicate_angles<T>();
  for (T a : random_angles<T>(1, 2000, 20)) angles.push_back(a);
  for (T a : random_angles<T>(2, 500, 1e5)) angles.push_back(a);
  for (T a : angles) {
    INFO("angle " << a);
    const T w = planview::wrap_angle(a);
    CHECK(w >= T(0));
    CHECK(w < planview::two_pi_v<T>);
    // Same direction as the input (against the true pi, with the input's own ulps allowed).
    CHECK(circular_distance(w, a) <= angle_tol<T>(a));
    // Already-wrapped values come back unchanged.
    CHECK(planview::wrap_angle(w) == w);
    // Values inside [0, 2 pi) are returned exactly.
    if (a >= T(0) && a < planview::two_pi_v<T>) CHECK(w == a);
  }
}

TEMPLATE_TEST_CASE("angle_difference hand values", "[angles]", float, double) {
  using T = TestType;
  const long double tol = angle_tol<T>(10);
  CHECK(planview::angle_difference(T(0), T(0)) == T(0));
  CHECK(std::fabs(planview::angle_difference(T(0.1), T(0)) - 0.1L) <= tol);
  CHECK(std::fabs(planview::angle_difference(T(0), T(0.1)) - -0.1L) <= tol);
  // Across the 0 / 2 pi seam: from 2 pi - 0.1 to 0.1 is +0.2, and back is -0.2.
  CHECK(std::fabs(planview::angle_difference(T(0.1), T(kTwoPi - 0.1L)) - 0.2L) <= tol);
  CHECK(std::fabs(planview::angle_difference(T(kTwoPi - 0.1L), T(0.1)) - -0.2L) <= tol);
  // 3 pi/2 from 0 is -pi/2 the short way.
  CHECK(std::fabs(planview::angle_difference(T(3 * kPi / 2), T(0)) - -kPi / 2) <= tol);
  // Exactly half a turn apart is +pi in both orders: the range is (-pi, pi].
  CHECK(planview::angle_difference(planview::pi_v<T>, T(0)) == planview::pi_v<T>);
  CHECK(planview::angle_difference(T(0), planview::pi_v<T>) == planview::pi_v<T>);
  // Whole turns apart is 0.
  CHECK(std::fabs(planview::angle_difference(T(1 + 3 * kTwoPi), T(1))) <= angle_tol<T>(20));
  CHECK(std::fabs(planview::angle_difference(T(-5), T(-5 + kTwoPi))) <= tol);
}

TEMPLATE_TEST_CASE("angle_difference properties: range, a == b + d, antisymmetry", "[angles][property]", float,
                   double) {
  using T = TestType;
  std::vector<T> as = delicate_angles<T>(), bs = delicate_angles<T>();
  for (T a : random_angles<T>(3, 1500, 15)) as.push_back(a);
  for (T b : random_angles<T>(4, 1500, 15)) bs.push_back(b);
  std::mt19937_64 rng(5);
  for (std::size_t i = 0; i < as.size(); ++i) {
    const T a = as[i];
    const T b = bs[(i * 7 + rng() % 13) % bs.size()];
    INFO("a " << a << " b " << b);
    const T d = planview::angle_difference(a, b);
    CHECK(d > -planview::pi_v<T>);
    CHECK(d <= planview::pi_v<T>);
    // The reference: the true shortest signed difference, in long double with the true pi.
    const long double diff = static_cast<long double>(a) - static_cast<long double>(b);
    long double ref = ref_wrap(diff);
    if (ref > kPi) ref -= kTwoPi;
    const long double tol = angle_tol<T>(std::fabs(a) + std::fabs(b));
    CHECK(circular_distance(d, ref) <= tol);
    // Away from +-pi (where the sign is a matter of rounding), the value itself matches.
    if (std::fabs(std::fabs(ref) - kPi) > 2 * tol) CHECK(std::fabs(d - ref) <= tol);
    if (std::fabs(std::fabs(ref) - kPi) > 2 * tol) CHECK(std::fabs(planview::angle_difference(b, a) + d) <= tol);
  }
}

TEMPLATE_TEST_CASE("compose_yaw and local_yaw hand values", "[angles]", float, double) {
  using T = TestType;
  const long double tol = angle_tol<T>(10);
  const T f = T(721.5377);
  // On the optical axis the ray angle is 0.
  CHECK(std::fabs(planview::compose_yaw(T(0.75), T(0), f) - 0.75L) <= tol);
  CHECK(std::fabs(planview::local_yaw(T(0.75), T(0), f) - 0.75L) <= tol);
  // x == f: the ray is 45 degrees to the right, so the global yaw is pi/4 smaller.
  CHECK(std::fabs(planview::compose_yaw(T(kPi / 2), f, f) - kPi / 4) <= tol);
  CHECK(std::fabs(planview::compose_yaw(T(0), f, f) - 7 * kPi / 4) <= tol);
  CHECK(std::fabs(planview::local_yaw(T(kPi / 4), f, f) - kPi / 2) <= tol);
  // x == -sqrt(3) f: the ray is 60 degrees to the left.
  CHECK(std::fabs(planview::compose_yaw(T(1), T(-std::sqrt(3.0L) * f), f) - (1 + kPi / 3)) <= tol);
  CHECK(std::fabs(planview::local_yaw(T(1 + kPi / 3), T(-std::sqrt(3.0L) * f), f) - 1) <= tol);
  // Far off-axis the ray angle tends to +-pi/2.
  CHECK(circular_distance(planview::compose_yaw(T(0), T(1e30), T(1)), -kPi / 2) <= tol);
  CHECK(circular_distance(planview::compose_yaw(T(0), T(-1e30), T(1)), kPi / 2) <= tol);
  // Results are wrapped.
  CHECK(std::fabs(planview::compose_yaw(T(-kPi / 2), T(0), f) - 3 * kPi / 2) <= tol);
  CHECK(planview::compose_yaw(T(0), T(0), f) == T(0));
}

TEMPLATE_TEST_CASE("compose_yaw agrees with an independent heading-vector construction", "[angles][property]", float,
                   double) {
  // An object at plan (X, Z) with global yaw theta heads h = (-sin theta, cos theta). The
  // viewing ray is r = (X, Z). Its local yaw is the CCW angle from r to h, and its image
  // offset is x = f X / Z. compose_yaw(local, x, f) must give theta back.
  using T = TestType;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<long double> ang(-kPi, 3 * kPi), lat(-60, 60), dep(0.5L, 90), foc(100, 2000);
  for (int i = 0; i < 3000; ++i) {
    const long double theta = ang(rng), X = lat(rng), Z = dep(rng), f = foc(rng);
    const long double hx = -std::sin(theta), hy = std::cos(theta);
    const long double n = std::hypot(X, Z), rx = X / n, ry = Z / n;
    const long double local = std::atan2(rx * hy - ry * hx, rx * hx + ry * hy);
    const T got = planview::compose_yaw(static_cast<T>(local), static_cast<T>(f * X / Z), static_cast<T>(f));
    INFO("theta " << theta << " X " << X << " Z " << Z << " f " << f);
    CHECK(circular_distance(got, theta) <= angle_tol<T>(10));
    const T back = planview::local_yaw(static_cast<T>(theta), static_cast<T>(f * X / Z), static_cast<T>(f));
    CHECK(circular_distance(back, local) <= angle_tol<T>(10));
  }
}

TEMPLATE_TEST_CASE("compose_yaw and local_yaw are inverse, also near-degenerate", "[angles][property]", float, double) {
  using T = TestType;
  std::vector<T> yaws = delicate_angles<T>();
  for (T a : random_angles<T>(21, 800, 10)) yaws.push_back(a);
  const T xs[] = {T(0),    T(-0.0),  T(1e-30), T(-1e-30), std::numeric_limits<T>::denorm_min(),
                  T(1e-6), T(-1e-6), T(0.5),   T(-300),   T(640),
                  T(1e12), T(-1e12)};
  const T fs[] = {T(1e-3), T(1), T(721.5377), T(1e6)};
  std::mt19937_64 rng(22);
  for (T yaw : yaws) {
    const T x = xs[rng() % (sizeof(xs) / sizeof(xs[0]))];
    const T f = fs[rng() % (sizeof(fs) / sizeof(fs[0]))];
    INFO("yaw " << yaw << " x " << x << " f " << f);
    const T g = planview::compose_yaw(yaw, x, f);
    const T l = planview::local_yaw(yaw, x, f);
    CHECK(g >= T(0));
    CHECK(g < planview::two_pi_v<T>);
    CHECK(l >= T(0));
    CHECK(l < planview::two_pi_v<T>);
    const long double ray = std::atan2(static_cast<long double>(x), static_cast<long double>(f));
    const long double tol = angle_tol<T>(yaw);
    CHECK(circular_distance(g, yaw - ray) <= tol);
    CHECK(circular_distance(l, yaw + ray) <= tol);
    CHECK(circular_distance(planview::local_yaw(g, x, f), yaw) <= tol);
    CHECK(circular_distance(planview::compose_yaw(l, x, f), yaw) <= tol);
  }
}

TEMPLATE_TEST_CASE("yaw_from_kitti and yaw_to_kitti hand values", "[angles]", float, double) {
  using T = TestType;
  const long double tol = angle_tol<T>(10);
  // rotation_y = 0 heads along camera +x, which is plan +X: a quarter turn clockwise from +Y.
  CHECK(std::fabs(planview::yaw_from_kitti(T(0)) - 3 * kPi / 2) <= tol);
  // rotation_y = -pi/2 heads along camera +z (forward), plan +Y: yaw 0.
  CHECK(circular_distance(planview::yaw_from_kitti(T(-kPi / 2)), 0) <= tol);
  // rotation_y = pi/2 heads towards the camera (-z): yaw pi.
  CHECK(std::fabs(planview::yaw_from_kitti(T(kPi / 2)) - kPi) <= tol);
  // rotation_y = +-pi heads along camera -x, plan -X: yaw pi/2.
  CHECK(std::fabs(planview::yaw_from_kitti(T(kPi)) - kPi / 2) <= tol);
  CHECK(std::fabs(planview::yaw_from_kitti(T(-kPi)) - kPi / 2) <= tol);
  // And back, into KITTI's [-pi, pi).
  CHECK(std::fabs(planview::yaw_to_kitti(T(0)) - -kPi / 2) <= tol);
  CHECK(std::fabs(planview::yaw_to_kitti(T(3 * kPi / 2)) - 0) <= tol);
  CHECK(std::fabs(planview::yaw_to_kitti(T(kPi)) - kPi / 2) <= tol);
  CHECK(std::fabs(planview::yaw_to_kitti(T(kPi / 2)) - -kPi) <= tol);
  CHECK(std::fabs(planview::yaw_to_kitti(T(kPi / 4)) - -3 * kPi / 4) <= tol);
  CHECK(std::fabs(planview::yaw_to_kitti(T(-kPi / 2)) - 0) <= tol);
}

TEMPLATE_TEST_CASE("KITTI conversions match the heading vectors and invert each other", "[angles][property]", float,
                   double) {
  using T = TestType;
  std::vector<T> kitti = delicate_angles<T>();
  for (T a : random_angles<T>(31, 2000, 4)) kitti.push_back(a);
  for (T ry : kitti) {
    INFO("rotation_y " << ry);
    const T yaw = planview::yaw_from_kitti(ry);
    CHECK(yaw >= T(0));
    CHECK(yaw < planview::two_pi_v<T>);
    // KITTI: R_y(ry) turns the object's +x axis to (cos ry, 0, -sin ry) in the camera frame;
    // plan X is camera x and plan Y is camera z. planview heads (-sin yaw, cos yaw).
    const long double tol = angle_tol<T>(ry);
    const long double lry = ry;
    CHECK(std::fabs(-std::sin(static_cast<long double>(yaw)) - std::cos(lry)) <= tol);
    CHECK(std::fabs(std::cos(static_cast<long double>(yaw)) - -std::sin(lry)) <= tol);
    const T back = planview::yaw_to_kitti(yaw);
    CHECK(back >= -planview::pi_v<T>);
    CHECK(back < planview::pi_v<T>);
    CHECK(circular_distance(back, ry) <= tol);
    // Inside KITTI's range and away from its -pi / pi seam, the round trip is the value itself.
    if (lry > -kPi + 2 * tol && lry < kPi - 2 * tol) CHECK(std::fabs(back - lry) <= tol);
    CHECK(circular_distance(planview::yaw_from_kitti(planview::yaw_to_kitti(ry)), ry) <= tol);
  }
}

TEMPLATE_TEST_CASE("KITTI ry = alpha + atan2(x, z) is the paper's compose_yaw", "[angles][property]", float, double) {
  // With yaw = yaw_from_kitti(ry) and local yaw = yaw_from_kitti(alpha), KITTI's relation
  // ry = alpha + atan2(X, Z) is compose_yaw(local, f X / Z, f) == yaw.
  using T = TestType;
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<long double> ang(-kPi, kPi), lat(-40, 40), dep(1, 80), foc(200, 1500);
  for (int i = 0; i < 3000; ++i) {
    const long double alpha = ang(rng), X = lat(rng), Z = dep(rng), f = foc(rng);
    const long double ry = alpha + std::atan2(X, Z);
    const T yaw = planview::yaw_from_kitti(static_cast<T>(ry));
    const T local = planview::yaw_from_kitti(static_cast<T>(alpha));
    const T composed = planview::compose_yaw(local, static_cast<T>(f * X / Z), static_cast<T>(f));
    INFO("alpha " << alpha << " X " << X << " Z " << Z);
    CHECK(circular_distance(composed, yaw) <= angle_tol<T>(10));
  }
}
