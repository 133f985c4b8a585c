// grid.hpp: defaults, the pixel-centre formula, plan <-> pixel transforms, the affine
// matrices and validate().
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "planview/grid.hpp"
#include "test_support.hpp"

using pvtest::require_invalid_argument;

namespace {
template <typename T>
long double tol() {
  return 64 * pvtest::eps<T>();
}
}  // namespace

TEMPLATE_TEST_CASE("PlanGrid defaults are the paper's grid", "[grid]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> g;
  CHECK(g.height == 512);
  CHECK(g.width == 512);
  CHECK(g.x0 == T(-32));
  CHECK(g.x1 == T(32));
  CHECK(g.y0 == T(0));
  CHECK(g.y1 == T(64));
  CHECK(g.pixel_width() == T(0.125));
  CHECK(g.pixel_height() == T(0.125));
  CHECK(g.num_pixels() == 512 * 512);
  CHECK_NOTHROW(g.validate());
}

TEMPLATE_TEST_CASE("PlanGrid pixel centres: hand values on the default grid", "[grid]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> g;
  // Pixel (0, 0) is the far-left corner pixel: X = -32 + 0.0625, Y = 64 - 0.0625.
  auto p = g.pixel_to_plan(T(0), T(0));
  CHECK(p.x() == T(-31.9375));
  CHECK(p.y() == T(63.9375));
  p = g.pixel_to_plan(T(511), T(511));
  CHECK(p.x() == T(31.9375));
  CHECK(p.y() == T(0.0625));
  // The ego (0, 0) sits on the bottom edge between columns 255 and 256.
  p = g.pixel_to_plan(T(511), T(256));
  CHECK(p.x() == T(0.0625));
  CHECK(p.y() == T(0.0625));
  auto rc = g.plan_to_pixel(T(0), T(0));
  CHECK(rc.x() == T(511.5));            // row
  CHECK(rc.y() == T(255.5));            // col
  rc = g.plan_to_pixel(T(-32), T(64));  // the far-left corner of the grid
  CHECK(rc.x() == T(-0.5));
  CHECK(rc.y() == T(-0.5));
  rc = g.plan_to_pixel(T(10.0625), T(20.0625));
  CHECK(rc.x() == T(351));  // (64 - 20.0625) / 0.125 - 0.5
  CHECK(rc.y() == T(336));  // (10.0625 + 32) / 0.125 - 0.5
}

TEMPLATE_TEST_CASE("PlanGrid constructor stores its arguments", "[grid]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> g(100, 200, T(-10), T(30), T(5), T(25));
  CHECK(g.height == 100);
  CHECK(g.width == 200);
  CHECK(g.x0 == T(-10));
  CHECK(g.x1 == T(30));
  CHECK(g.y0 == T(5));
  CHECK(g.y1 == T(25));
  CHECK(g.pixel_width() == T(0.2));
  CHECK(g.pixel_height() == T(0.2));
  CHECK(g.num_pixels() == 20000);
  // Non-square pixels: 2 m wide, 0.5 m tall.
  const planview::PlanGrid<T> n(8, 4, T(0), T(8), T(-2), T(2));
  CHECK(n.pixel_width() == T(2));
  CHECK(n.pixel_height() == T(0.5));
  const auto p = n.pixel_to_plan(T(0), T(3));
  CHECK(p.x() == T(7));
  CHECK(p.y() == T(1.75));
}

namespace {
/// A random grid: sizes 1..2000, spans log-uniform over 1 cm .. 800 m, the origin
/// within a few spans of 0 (so pixel coordinates stay representable in float).
template <typename T>
planview::PlanGrid<T> random_grid(std::mt19937_64& rng) {
  std::uniform_int_distribution<std::int64_t> size(1, 2000);
  std::uniform_real_distribution<long double> log_span(std::log(0.01L), std::log(800.0L)), where(-2, 1);
  const long double wx = std::exp(log_span(rng)), wy = std::exp(log_span(rng));
  const T x0 = T(wx * where(rng)), y0 = T(wy * where(rng));
  return planview::PlanGrid<T>(size(rng), size(rng), x0, T(x0 + wx), y0, T(y0 + wy));
}
}  // namespace

TEMPLATE_TEST_CASE("PlanGrid: pixel centres follow the formula; transforms invert each other", "[grid][property]",
                   float, double) {
  using T = TestType;
  std::mt19937_64 rng(17);
  for (int gi = 0; gi < 300; ++gi) {
    const planview::PlanGrid<T> g = random_grid<T>(rng);
    const long double x0 = g.x0, x1 = g.x1, y0 = g.y0, y1 = g.y1;
    const long double sx = (x1 - x0) / g.width, sy = (y1 - y0) / g.height;
    // Rounding errors scale with the magnitudes involved, per axis, in metres and in pixels.
    const long double mx = std::fabs(x0) + std::fabs(x1), my = std::fabs(y0) + std::fabs(y1);
    const long double mcol = mx / sx + g.width, mrow = my / sy + g.height;
    const long double t = tol<T>();
    const auto fwd = g.raster_from_plan();
    const auto inv = g.plan_from_raster();
    std::uniform_real_distribution<long double> ur(-3, g.height + 3), uc(-3, g.width + 3);
    for (int i = 0; i < 40; ++i) {
      // Integer pixels: the centre formula X = x0 + (c + 1/2) sx, Y = y1 - (r + 1/2) sy.
      const std::int64_t r = std::int64_t(rng() % std::uint64_t(g.height));
      const std::int64_t c = std::int64_t(rng() % std::uint64_t(g.width));
      const long double X = x0 + (c + 0.5L) * sx, Y = y1 - (r + 0.5L) * sy;
      INFO("grid " << g.height << "x" << g.width << " [" << x0 << ", " << x1 << ") x [" << y0 << ", " << y1
                   << ") pixel " << r << ", " << c);
      const auto p = g.pixel_to_plan(T(r), T(c));
      CHECK(std::fabs(p.x() - X) <= t * mx);
      CHECK(std::fabs(p.y() - Y) <= t * my);
      const auto rc = g.plan_to_pixel(T(X), T(Y));
      CHECK(std::fabs(rc.x() - r) <= t * mrow);
      CHECK(std::fabs(rc.y() - c) <= t * mcol);
      // raster_from_plan maps (X, Y, 1) to (col, row, 1); plan_from_raster maps back.
      const Eigen::Matrix<T, 3, 1> img = fwd * Eigen::Matrix<T, 3, 1>(T(X), T(Y), T(1));
      CHECK(std::fabs(img.x() - c) <= t * mcol);
      CHECK(std::fabs(img.y() - r) <= t * mrow);
      CHECK(img.z() == T(1));
      const Eigen::Matrix<T, 3, 1> pl = inv * Eigen::Matrix<T, 3, 1>(T(c), T(r), T(1));
      CHECK(std::fabs(pl.x() - X) <= t * mx);
      CHECK(std::fabs(pl.y() - Y) <= t * my);
      CHECK(pl.z() == T(1));
      // Continuous coordinates round-trip.
      const T rr = T(ur(rng)), cc = T(uc(rng));
      const auto q = g.pixel_to_plan(rr, cc);
      const auto back = g.plan_to_pixel(q.x(), q.y());
      CHECK(std::fabs(back.x() - rr) <= t * mrow);
      CHECK(std::fabs(back.y() - cc) <= t * mcol);
    }
    // The two matrices are inverse; the bottom rows are exactly (0, 0, 1).
    const Eigen::Matrix<long double, 3, 3> prod = fwd.template cast<long double>() * inv.template cast<long double>();
    const long double scale[3] = {mcol, mrow, 1};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        INFO("product (" << i << ", " << j << ") = " << prod(i, j));
        CHECK(std::fabs(prod(i, j) - (i == j ? 1 : 0)) <= t * (j == 2 ? scale[i] : 1));
      }
    CHECK(fwd(2, 0) == T(0));
    CHECK(fwd(2, 1) == T(0));
    CHECK(fwd(2, 2) == T(1));
    CHECK(inv(2, 0) == T(0));
    CHECK(inv(2, 1) == T(0));
    CHECK(inv(2, 2) == T(1));
  }
}

TEMPLATE_TEST_CASE("raster_from_plan hand values on the default grid", "[grid]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> g;
  const auto m = g.raster_from_plan();
  // col = (X + 32) / 0.125 - 0.5 = 8 X + 255.5; row = (64 - Y) / 0.125 - 0.5 = -8 Y + 511.5.
  CHECK(m(0, 0) == T(8));
  CHECK(m(0, 1) == T(0));
  CHECK(m(0, 2) == T(255.5));
  CHECK(m(1, 0) == T(0));
  CHECK(m(1, 1) == T(-8));
  CHECK(m(1, 2) == T(511.5));
  const auto n = g.plan_from_raster();
  // X = 0.125 col - 31.9375, Y = -0.125 row + 63.9375.
  CHECK(n(0, 0) == T(0.125));
  CHECK(n(0, 2) == T(-31.9375));
  CHECK(n(1, 1) == T(-0.125));
  CHECK(n(1, 2) == T(63.9375));
  CHECK(n(0, 1) == T(0));
  CHECK(n(1, 0) == T(0));
}

TEMPLATE_TEST_CASE("PlanGrid validate rejects bad sizes and ranges", "[grid][errors]", float, double) {
  using T = TestType;
  using G = planview::PlanGrid<T>;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  for (std::int64_t bad : {std::int64_t(0), std::int64_t(-1), std::numeric_limits<std::int64_t>::min()}) {
    INFO("size " << bad);
    require_invalid_argument([&] { G(bad, 10, T(0), T(1), T(0), T(1)); }, "size");
    require_invalid_argument([&] { G(10, bad, T(0), T(1), T(0), T(1)); }, "size");
  }
  // Too many pixels per channel: 2^31 and beyond, without overflowing the product.
  require_invalid_argument([&] { G(65536, 32768, T(0), T(1), T(0), T(1)); }, "size");
  require_invalid_argument([&] { G(46341, 46341, T(0), T(1), T(0), T(1)); }, "size");
  require_invalid_argument([&] { G(std::int64_t(1) << 40, std::int64_t(1) << 40, T(0), T(1), T(0), T(1)); }, "size");
  require_invalid_argument(
      [&] {
        G(std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max(), T(0), T(1), T(0), T(1));
      },
      "size");
  // Exactly 2^31 - 1 pixels is allowed (validation allocates nothing).
  CHECK_NOTHROW(G(1, (std::int64_t(1) << 31) - 1, T(0), T(1 << 20), T(0), T(1)));
  CHECK_NOTHROW(G(46340, 46340, T(0), T(1), T(0), T(1)));
  // Ranges: empty, inverted, NaN, infinite.
  for (auto r : {std::pair<T, T>(T(1), T(1)), std::pair<T, T>(T(2), T(1)), std::pair<T, T>(nan, T(1)),
                 std::pair<T, T>(T(0), nan), std::pair<T, T>(-inf, T(0)), std::pair<T, T>(T(0), inf)}) {
    INFO("range " << r.first << ", " << r.second);
    require_invalid_argument([&] { G(10, 10, r.first, r.second, T(0), T(1)); }, "x_range");
    require_invalid_argument([&] { G(10, 10, T(0), T(1), r.first, r.second); }, "y_range");
  }
  // Finite ends whose extent x1 - x0 overflows.
  const T big = std::numeric_limits<T>::max();
  require_invalid_argument([&] { G(10, 10, -big, big, T(0), T(1)); }, "x_range");
  require_invalid_argument([&] { G(10, 10, T(0), T(1), -big / T(2), big); }, "y_range");
  // A pixel size that underflows the scalar type (its reciprocal is infinite).
  require_invalid_argument([&] { G(1, 1 << 20, T(0), std::numeric_limits<T>::denorm_min() * T(4), T(0), T(1)); },
                           "size");
  require_invalid_argument([&] { G(1 << 20, 1, T(0), T(1), T(0), std::numeric_limits<T>::min()); }, "size");
  // Needle-thin pixels: more than 1e6 times longer than wide, either way (exactly 1e6 is fine).
  require_invalid_argument([&] { G(1, 1, T(0), T(1), T(0), T(2e6)); }, "size");
  require_invalid_argument([&] { G(1, 1, T(0), T(2e6), T(0), T(1)); }, "size");
  require_invalid_argument([&] { G(12, 83, T(0), T(1e-30), T(0), T(464)); }, "size");
  CHECK_NOTHROW(G(1, 1, T(0), T(1), T(0), T(1e6)));
  CHECK_NOTHROW(G(1, 1, T(0), T(1e6), T(0), T(1)));
  CHECK_NOTHROW(G(1000, 1, T(0), T(1), T(0), T(1e9)));  // aspect 1e6 from the pixel counts
  // validate() on a default grid whose fields are edited afterwards.
  G g;
  g.height = 0;
  require_invalid_argument([&] { g.validate(); }, "size");
  g = G();
  g.x1 = g.x0;
  require_invalid_argument([&] { g.validate(); }, "x_range");
  g = G();
  g.y0 = nan;
  require_invalid_argument([&] { g.validate(); }, "y_range");
}
