// Map layers and the ego history (raster/polygon.hpp, raster/polyline.hpp): polygons
// against an exact brute-force crossing-number reference in long double (float and
// double), hand-drawn tie cases of the top-left rule, polylines against rotated
// rectangles in long double, max compositing, degenerate input and the preconditions.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"
#include "test_support.hpp"

using pvtest::require_invalid_argument;

namespace {

using LD = long double;

template <typename T>
struct Grid {
  std::int64_t h, w;
  T x0, x1, y0, y1;
  planview::PlanGrid<T> pg() const { return planview::PlanGrid<T>(h, w, x0, x1, y0, y1); }
  /// Pixel coordinates (col, row) of plan point (X, Y) in long double, centres on integers.
  void to_pixel(T x, T y, LD& u, LD& v) const {
    u = (LD(x) - LD(x0)) * LD(w) / (LD(x1) - LD(x0)) - 0.5L;
    v = (LD(y1) - LD(y)) * LD(h) / (LD(y1) - LD(y0)) - 0.5L;
  }
};

/// Brute-force reference: pixel (r, c) is inside when the number of edges (a, b) with
/// min(v) <= r < max(v) crossing row r at or left of column c is odd, decided by the sign
/// of a cross product in long double (no division, no sorting). Also returns, per pixel,
/// the smallest distance in pixels from the centre to an edge (for ambiguity bands).
template <typename T>
void polygon_reference(const std::vector<T>& xy, const Grid<T>& g, std::vector<int>& inside, std::vector<LD>& dist) {
  const std::size_t m = xy.size() / 2;
  std::vector<LD> u(m), v(m);
  for (std::size_t i = 0; i < m; ++i) g.to_pixel(xy[2 * i], xy[2 * i + 1], u[i], v[i]);
  inside.assign(static_cast<std::size_t>(g.h * g.w), 0);
  dist.assign(inside.size(), std::numeric_limits<LD>::infinity());
  for (std::int64_t r = 0; r < g.h; ++r)
    for (std::int64_t c = 0; c < g.w; ++c) {
      int count = 0;
      LD best = std::numeric_limits<LD>::infinity();
      for (std::size_t i = 0; i < m && m >= 3; ++i) {
        const std::size_t j = (i + 1) % m;
        LD ua = u[i], va = v[i], ub = u[j], vb = v[j];
        // distance from (c, r) to the segment
        const LD ex = ub - ua, ey = vb - va, len2 = ex * ex + ey * ey;
        LD t = len2 > 0 ? ((LD(c) - ua) * ex + (LD(r) - va) * ey) / len2 : 0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        best = std::min(best, std::hypot(LD(c) - (ua + t * ex), LD(r) - (va + t * ey)));
        if (va > vb) {
          std::swap(ua, ub);
          std::swap(va, vb);
        }
        if (!(va <= LD(r) && LD(r) < vb)) continue;
        // crossing x <= c  <=>  (ua - c) * (vb - va) + (r - va) * (ub - ua) <= 0
        if ((ua - LD(c)) * (vb - va) + (LD(r) - va) * (ub - ua) <= 0) ++count;
      }
      inside[static_cast<std::size_t>(r * g.w + c)] = count % 2;
      dist[static_cast<std::size_t>(r * g.w + c)] = best;
    }
}

/// Pixels of a rendered H x W channel that are nonzero.
template <typename Out>
std::vector<int> nonzero(const std::vector<Out>& img) {
  std::vector<int> s(img.size());
  for (std::size_t i = 0; i < img.size(); ++i) s[i] = img[i] != Out(0);
  return s;
}

/// Rows of '#' and '.' for a channel.
template <typename Out>
std::vector<std::string> picture(const std::vector<Out>& img, std::int64_t w) {
  std::vector<std::string> rows;
  for (std::size_t i = 0; i < img.size(); i += static_cast<std::size_t>(w)) {
    std::string s;
    for (std::int64_t c = 0; c < w; ++c) s += img[i + static_cast<std::size_t>(c)] != Out(0) ? '#' : '.';
    rows.push_back(s);
  }
  return rows;
}

/// A random star-shaped polygon (concave in general) of m vertices about (cx, cy).
template <typename T>
std::vector<T> random_star(std::mt19937_64& rng, std::size_t m, double cx, double cy, double rmax, bool clockwise) {
  std::uniform_real_distribution<double> radius(0.2 * rmax, rmax), jitter(-0.3, 0.3);
  std::vector<T> xy;
  for (std::size_t i = 0; i < m; ++i) {
    double a = (double(i) + 0.5 + jitter(rng)) * 2 * 3.141592653589793 / double(m);
    if (clockwise) a = -a;
    const double r = radius(rng);
    xy.push_back(T(cx + r * std::cos(a)));
    xy.push_back(T(cy + r * std::sin(a)));
  }
  return xy;
}

template <typename T>
void check_random_polygons() {
  std::mt19937_64 rng(1234);
  const Grid<T> g{48, 64, T(-8), T(8), T(0), T(12)};  // 0.25 m pixels
  std::uniform_real_distribution<double> pos(-9, 9), posy(-1, 13);
  std::size_t compared = 0, ambiguous = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t m = 3 + static_cast<std::size_t>(trial % 17);
    const std::vector<T> xy = random_star<T>(rng, m, pos(rng), posy(rng), 1 + trial % 7, trial % 2 == 0);
    std::vector<float> img(static_cast<std::size_t>(g.h * g.w), 0.0f);
    planview::fill_polygon(xy.data(), m, g.pg(), 1.0f, img.data());
    std::vector<int> ref;
    std::vector<LD> dist;
    polygon_reference(xy, g, ref, dist);
    for (std::size_t p = 0; p < img.size(); ++p) {
      if (dist[p] < 1e-9L) {
        ++ambiguous;
        continue;
      }
      ++compared;
      if ((img[p] != 0.0f) != (ref[p] != 0)) {
        INFO("trial " << trial << " pixel " << p << " dist " << double(dist[p]));
        CHECK(img[p] == float(ref[p]));
      }
      if (img[p] != 0.0f) REQUIRE(img[p] == 1.0f);
    }
  }
  CHECK(compared > 100000);
  CHECK(ambiguous < compared / 10000);
}

/// Reference for a square-capped polyline in long double: centre (X, Y) inside segment
/// i's rectangle when |along - L/2| <= (L + t)/2 and |across| <= t/2; the distance to
/// the nearest rectangle boundary (in pixels) is returned for ambiguity bands.
template <typename T>
void polyline_reference(const std::vector<T>& xy, LD t, const Grid<T>& g, std::vector<int>& inside,
                        std::vector<LD>& band) {
  const std::size_t m = xy.size() / 2;
  inside.assign(static_cast<std::size_t>(g.h * g.w), 0);
  band.assign(inside.size(), std::numeric_limits<LD>::infinity());
  const LD sx = (LD(g.x1) - LD(g.x0)) / LD(g.w), sy = (LD(g.y1) - LD(g.y0)) / LD(g.h);
  for (std::int64_t r = 0; r < g.h; ++r)
    for (std::int64_t c = 0; c < g.w; ++c) {
      const LD X = LD(g.x0) + (LD(c) + 0.5L) * sx, Y = LD(g.y1) - (LD(r) + 0.5L) * sy;
      const std::size_t p = static_cast<std::size_t>(r * g.w + c);
      for (std::size_t i = 0; i + 1 < m; ++i) {
        const LD ax = xy[2 * i], ay = xy[2 * i + 1], dx = LD(xy[2 * i + 2]) - ax, dy = LD(xy[2 * i + 3]) - ay;
        const LD len = std::hypot(dx, dy);
        if (len == 0) continue;
        const LD along = ((X - ax) * dx + (Y - ay) * dy) / len - len / 2;
        const LD across = (-(X - ax) * dy + (Y - ay) * dx) / len;
        const LD ma = (len + t) / 2 - std::fabs(along), mc = t / 2 - std::fabs(across);
        if (ma >= 0 && mc >= 0) inside[p] = 1;
        // |min(ma, mc)| is at most the distance to the rectangle's boundary: a conservative band.
        const LD d = std::fabs(std::min(ma, mc)) / sx;
        if (d < band[p]) band[p] = d;
      }
    }
}

template <typename T>
void check_random_polylines() {
  std::mt19937_64 rng(99);
  const Grid<T> g{64, 48, T(-6), T(6), T(0), T(16)};  // 0.25 m pixels
  std::uniform_real_distribution<double> px(-7, 7), py(-1, 17), th(0.05, 1.5);
  const LD tol = std::is_same<T, float>::value ? 1e-3L : 1e-9L;
  std::size_t compared = 0, ambiguous = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const std::size_t m = 1 + static_cast<std::size_t>(trial % 6);
    std::vector<T> xy;
    for (std::size_t i = 0; i < m; ++i) {
      xy.push_back(T(px(rng)));
      xy.push_back(T(py(rng)));
    }
    if (m == 1) {  // a two-vertex line instead (single points are tested by hand)
      xy.push_back(T(px(rng)));
      xy.push_back(T(py(rng)));
    }
    const T t = T(th(rng));
    std::vector<std::uint8_t> img(static_cast<std::size_t>(g.h * g.w), 0);
    planview::draw_polyline(xy.data(), xy.size() / 2, t, g.pg(), std::uint8_t(1), img.data());
    std::vector<int> ref;
    std::vector<LD> band;
    polyline_reference(xy, LD(t), g, ref, band);
    for (std::size_t p = 0; p < img.size(); ++p) {
      if (band[p] < tol) {
        ++ambiguous;
        continue;
      }
      ++compared;
      if (int(img[p]) != ref[p]) {
        INFO("trial " << trial << " pixel " << p << " band " << double(band[p]));
        CHECK(int(img[p]) == ref[p]);
      }
    }
  }
  CHECK(compared > 100000);
  CHECK(ambiguous < compared / 1000);
}

}  // namespace

TEST_CASE("layers: fill_polygon: random concave polygons against the crossing-number reference", "[layers]") {
  SECTION("double") { check_random_polygons<double>(); }
  SECTION("float") { check_random_polygons<float>(); }
}

TEST_CASE("layers: fill_polygon: ties follow the top-left rule", "[layers]") {
  // 1 m pixels over [0, 6) x [0, 6): centres at half metres; row r has Y = 5.5 - r.
  const Grid<double> g{6, 6, 0.0, 6.0, 0.0, 6.0};
  // The square with corners on centres (0.5, 0.5)..(3.5, 3.5): left edge X = 0.5 (column 0) in,
  // right edge X = 3.5 (column 3) out, top Y = 3.5 (row 2) in, bottom Y = 0.5 (row 5) out.
  for (bool reverse : {false, true}) {
    std::vector<double> sq = {0.5, 0.5, 3.5, 0.5, 3.5, 3.5, 0.5, 3.5};
    if (reverse) sq = {0.5, 0.5, 0.5, 3.5, 3.5, 3.5, 3.5, 0.5};
    std::vector<std::uint8_t> img(36, 0);
    planview::fill_polygon(sq.data(), 4, g.pg(), std::uint8_t(1), img.data());
    const std::vector<std::string> expected = {"......", "......", "###...", "###...", "###...", "......"};
    CHECK(picture(img, 6) == expected);
  }
  // Two squares sharing the edge X = 2.5 cover each centre on it once, and tile the union.
  {
    const std::vector<double> a = {0.5, 1.5, 2.5, 1.5, 2.5, 4.5, 0.5, 4.5};
    const std::vector<double> b = {2.5, 1.5, 4.5, 1.5, 4.5, 4.5, 2.5, 4.5};
    const std::vector<double> u = {0.5, 1.5, 4.5, 1.5, 4.5, 4.5, 0.5, 4.5};
    std::vector<float> ia(36, 0), ib(36, 0), iu(36, 0);
    planview::fill_polygon(a.data(), 4, g.pg(), 1.0f, ia.data());
    planview::fill_polygon(b.data(), 4, g.pg(), 1.0f, ib.data());
    planview::fill_polygon(u.data(), 4, g.pg(), 1.0f, iu.data());
    for (std::size_t p = 0; p < 36; ++p) CHECK(ia[p] + ib[p] == iu[p]);
    CHECK(picture(iu, 6) == std::vector<std::string>{"......", "####..", "####..", "####..", "......", "......"});
  }
  // A diamond with vertices on centres: top vertex (row 0) out (empty span), left vertex in,
  // right vertex out, bottom vertex out; the 45-degree edges through centres follow the rule.
  {
    const std::vector<double> d = {2.5, 5.5, 0.5, 3.5, 2.5, 1.5, 4.5, 3.5};  // top, left, bottom, right
    std::vector<std::uint8_t> img(36, 0);
    planview::fill_polygon(d.data(), 4, g.pg(), std::uint8_t(1), img.data());
    CHECK(picture(img, 6) == std::vector<std::string>{"......", ".##...", "####..", ".##...", "......", "......"});
  }
  // An L shape (concave): the notch's horizontal edge Y = 3.5 is a top edge of the lower part
  // (in, columns 1..3 of row 2) and its vertical edge X = 1.5 a right edge of the upper arm (out).
  {
    const std::vector<double> l = {0.5, 0.5, 4.5, 0.5, 4.5, 3.5, 1.5, 3.5, 1.5, 5.5, 0.5, 5.5};
    std::vector<std::uint8_t> img(36, 0);
    planview::fill_polygon(l.data(), 6, g.pg(), std::uint8_t(1), img.data());
    CHECK(picture(img, 6) == std::vector<std::string>{"#.....", "#.....", "####..", "####..", "####..", "......"});
  }
}

TEST_CASE("layers: fill_polygon: clipping, max compositing and degenerate input", "[layers]") {
  const Grid<double> g{4, 4, 0.0, 4.0, 0.0, 4.0};
  // Far larger than the grid: every pixel; huge coordinates do not overflow.
  {
    const std::vector<double> big = {-1e300, -1e300, 1e300, -1e300, 1e300, 1e300, -1e300, 1e300};
    std::vector<double> img(16, 0.0);
    planview::fill_polygon(big.data(), 4, g.pg(), 2.5, img.data());
    for (double v : img) CHECK(v == 2.5);
  }
  // Max: a lower value leaves higher pixels alone and raises lower ones; bool is an OR.
  {
    const std::vector<double> sq = {0.0, 0.0, 2.0, 0.0, 2.0, 2.0, 0.0, 2.0};  // rows 2..3, cols 0..1
    std::vector<float> img(16, 0.0f);
    img[10] = 0.9f;  // (2, 2): outside
    img[8] = 0.7f;   // (2, 0): inside, higher
    img[9] = 0.1f;   // (2, 1): inside, lower
    planview::fill_polygon(sq.data(), 4, g.pg(), 0.5f, img.data());
    CHECK(img[8] == 0.7f);
    CHECK(img[9] == 0.5f);
    CHECK(img[10] == 0.9f);
    CHECK(img[12] == 0.5f);
    CHECK(img[0] == 0.0f);
    bool bimg[16] = {};
    bimg[0] = true;
    planview::fill_polygon(sq.data(), 4, g.pg(), true, bimg);
    CHECK(bimg[0]);
    CHECK(bimg[13]);
    CHECK(!bimg[1]);
  }
  // Degenerate: no vertices, one, two, collinear, repeated points, zero area: nothing.
  {
    const std::vector<std::vector<double>> cases = {{},
                                                    {1.0, 1.0},
                                                    {0.0, 0.0, 4.0, 4.0},
                                                    {0.0, 0.0, 2.0, 2.0, 4.0, 4.0},
                                                    {1.5, 1.5, 1.5, 1.5, 1.5, 1.5},
                                                    {0.5, 0.5, 3.5, 0.5, 0.5, 0.5, 3.5, 0.5}};
    for (const auto& c : cases) {
      std::vector<std::uint8_t> img(16, 0);
      planview::fill_polygon(c.data(), c.size() / 2, g.pg(), std::uint8_t(1), img.data());
      for (auto v : img) CHECK(v == 0);
    }
  }
  // A closing vertex equal to the first (as shapely writes rings) changes nothing.
  {
    const std::vector<double> open = {0.3, 0.2, 3.7, 1.1, 2.2, 3.9};
    std::vector<double> closed = open;
    closed.push_back(0.3);
    closed.push_back(0.2);
    std::vector<std::uint8_t> a(16, 0), b(16, 0);
    planview::fill_polygon(open.data(), 3, g.pg(), std::uint8_t(1), a.data());
    planview::fill_polygon(closed.data(), 4, g.pg(), std::uint8_t(1), b.data());
    CHECK(a == b);
  }
}

TEST_CASE("layers: fill_polygon: preconditions name the argument and nothing is written", "[layers]") {
  const Grid<double> g{4, 4, 0.0, 4.0, 0.0, 4.0};
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf}) {
    const std::vector<double> p = {0.0, 0.0, 4.0, 0.0, 4.0, bad, 0.0, 4.0};
    std::vector<std::uint8_t> img(16, 7);
    require_invalid_argument([&] { planview::fill_polygon(p.data(), 4, g.pg(), std::uint8_t(1), img.data()); },
                             "polygon: vertex 2 is not finite");
    for (auto v : img) CHECK(v == 7);
  }
  const std::vector<double> far = {0.0, 0.0, 1e308, 0.0, 0.0, 1.0};
  const planview::PlanGrid<double> tiny(4, 4, 0.0, 1e-300, 0.0, 1e-300);  // pixels 2.5e-301 m square
  std::vector<std::uint8_t> img(16, 7);
  require_invalid_argument([&] { planview::fill_polygon(far.data(), 3, tiny, std::uint8_t(1), img.data()); },
                           "polygon: vertex 1 is too far");
  for (auto v : img) CHECK(v == 7);
  planview::PlanGrid<double> broken;
  broken.width = 0;
  require_invalid_argument([&] { planview::fill_polygon(far.data(), 3, broken, std::uint8_t(1), img.data()); }, "size");
}

TEST_CASE("layers: fill_polygon: a reused scratch gives the same result", "[layers]") {
  std::mt19937_64 rng(5);
  const Grid<float> g{32, 32, -4.0f, 4.0f, 0.0f, 8.0f};
  planview::PolygonScratch scratch;
  for (int i = 0; i < 20; ++i) {
    const auto xy = random_star<float>(rng, 3 + i, 0.0, 4.0, 3.5, i % 2 == 1);
    std::vector<std::uint8_t> a(1024, 0), b(1024, 0);
    planview::fill_polygon(xy.data(), xy.size() / 2, g.pg(), std::uint8_t(1), a.data(), scratch);
    planview::fill_polygon(xy.data(), xy.size() / 2, g.pg(), std::uint8_t(1), b.data());
    std::vector<int> ref;
    std::vector<LD> dist;
    polygon_reference(xy, g, ref, dist);
    CHECK(a == b);
    for (std::size_t p = 0; p < a.size(); ++p)
      if (dist[p] > 1e-9L) CHECK(int(a[p]) == ref[p]);
  }
}

TEST_CASE("layers: draw_polyline: random polylines against long-double rectangles", "[layers]") {
  SECTION("double") { check_random_polylines<double>(); }
  SECTION("float") { check_random_polylines<float>(); }
}

TEST_CASE("layers: draw_polyline: hand cases, values and single points", "[layers]") {
  // 1 m pixels over [0, 8) x [0, 8); row r has Y = 7.5 - r, column c has X = c + 0.5.
  const Grid<double> g{8, 8, 0.0, 8.0, 0.0, 8.0};
  // A horizontal segment from (2, 4) to (5, 4), thickness 2: square caps give X in [1, 6],
  // Y in [3, 5] (no centre on an edge): columns 1..5 (X 1.5..5.5), rows 3..4 (Y 4.5, 3.5).
  {
    const std::vector<double> xy = {2.0, 4.0, 5.0, 4.0};
    std::vector<std::uint8_t> img(64, 0);
    planview::draw_polyline(xy.data(), 2, 2.0, g.pg(), std::uint8_t(1), img.data());
    CHECK(picture(img, 8) == std::vector<std::string>{"........", "........", "........", ".#####..", ".#####..",
                                                      "........", "........", "........"});
  }
  // A right-angled polyline (1.2, 2.2) -> (5.2, 2.2) -> (5.2, 6.2), thickness 1. Segment 0:
  // X in [0.7, 5.7], Y in [1.7, 2.7]: columns 1..5 of row 5 (Y 2.5). Segment 1: X in [4.7, 5.7],
  // Y in [1.7, 6.7]: column 5 of rows 1..5. The corner pixel (5, 5) is covered only thanks to the
  // square caps (without them segment 0 would end at X 5.2 and segment 1 at Y 2.2).
  {
    const std::vector<double> xy = {1.2, 2.2, 5.2, 2.2, 5.2, 6.2};
    std::vector<std::uint8_t> img(64, 0);
    planview::draw_polyline(xy.data(), 3, 1.0, g.pg(), std::uint8_t(1), img.data());
    CHECK(picture(img, 8) == std::vector<std::string>{"........", ".....#..", ".....#..", ".....#..", ".....#..",
                                                      ".#####..", "........", "........"});
  }
  // Axis-aligned segments are exact: (1, 2) -> (5, 2) -> (5, 6), thickness 1, every edge on pixel
  // centres. Segment 0 is X in [0.5, 5.5], Y in [1.5, 2.5]: columns 0..4 (X 0.5 left edge in, 5.5
  // right edge out) of row 5 (Y 2.5 top edge in; Y 1.5 bottom edge out). Segment 1 is X in
  // [4.5, 5.5], Y in [1.5, 6.5]: column 4 of rows 1..5.
  {
    const std::vector<double> xy = {1.0, 2.0, 5.0, 2.0, 5.0, 6.0};
    std::vector<std::uint8_t> img(64, 0);
    planview::draw_polyline(xy.data(), 3, 1.0, g.pg(), std::uint8_t(1), img.data());
    CHECK(picture(img, 8) == std::vector<std::string>{"........", "....#...", "....#...", "....#...", "....#...",
                                                      "#####...", "........", "........"});
  }
  // Per-vertex values: segment i gets max(v_i, v_i+1); overlaps take the max.
  // (0.2, 6.2) -> (4.2, 6.2) -> (4.2, 0.2), thickness 1: segment 0 is X in [-0.3, 4.7], Y in
  // [5.7, 6.7]: columns 0..4 of row 1, value max(0.25, 0.5) = 0.5; segment 1 is X in [3.7, 4.7],
  // Y in [-0.3, 6.7]: column 4 of rows 1..7, value max(0.5, 1) = 1 (it wins at (1, 4)).
  {
    const std::vector<double> xy = {0.2, 6.2, 4.2, 6.2, 4.2, 0.2};
    const std::vector<float> v = {0.25f, 0.5f, 1.0f};
    std::vector<float> img(64, 0.0f);
    planview::draw_polyline(xy.data(), v.data(), 3, 1.0, g.pg(), img.data());
    for (std::int64_t c = 0; c < 4; ++c) CHECK(img[8 + c] == 0.5f);
    for (std::int64_t r = 1; r < 8; ++r) CHECK(img[r * 8 + 4] == 1.0f);
    CHECK(img[8 + 5] == 0.0f);
    CHECK(img[0] == 0.0f);
    float sum = 0;
    for (float x : img) sum += x;
    CHECK(sum == 4 * 0.5f + 7 * 1.0f);
  }
  // A single vertex, or all vertices equal: an axis-aligned square of side thickness.
  for (std::size_t m : {1u, 3u}) {
    const std::vector<double> xy = {3.0, 4.0, 3.0, 4.0, 3.0, 4.0};
    std::vector<float> img(64, 0.0f);
    const std::vector<float> v = {0.2f, 0.7f, 0.4f};
    planview::draw_polyline(xy.data(), v.data(), m, 2.0, g.pg(), img.data());
    // X in [2, 4], Y in [3, 5]: columns 2, 3, rows 3, 4
    for (std::int64_t r = 0; r < 8; ++r)
      for (std::int64_t c = 0; c < 8; ++c) {
        const bool in = (c == 2 || c == 3) && (r == 3 || r == 4);
        CHECK(img[r * 8 + c] == (in ? (m == 1 ? 0.2f : 0.7f) : 0.0f));
      }
  }
  // Empty polyline: nothing.
  {
    std::vector<std::uint8_t> img(64, 0);
    planview::draw_polyline(static_cast<const double*>(nullptr), 0, 1.0, g.pg(), std::uint8_t(1), img.data());
    for (auto x : img) CHECK(x == 0);
  }
}

TEST_CASE("layers: draw_polyline: preconditions name the argument and nothing is written", "[layers]") {
  const Grid<double> g{8, 8, 0.0, 8.0, 0.0, 8.0};
  const std::vector<double> xy = {1.0, 1.0, 5.0, 5.0};
  std::vector<std::uint8_t> img(64, 7);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double t : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()})
    require_invalid_argument([&] { planview::draw_polyline(xy.data(), 2, t, g.pg(), std::uint8_t(1), img.data()); },
                             "thickness");
  const std::vector<double> bad = {1.0, 1.0, nan, 5.0};
  require_invalid_argument([&] { planview::draw_polyline(bad.data(), 2, 1.0, g.pg(), std::uint8_t(1), img.data()); },
                           "polyline: vertex 1 is not finite");
  const std::vector<float> huge = {-3e38f, 0.0f, 3e38f, 0.0f};
  const planview::PlanGrid<float> gf(8, 8, -1.0f, 1.0f, 0.0f, 8.0f);
  std::vector<std::uint8_t> imgf(64, 7);
  require_invalid_argument([&] { planview::draw_polyline(huge.data(), 2, 1.0f, gf, std::uint8_t(1), imgf.data()); },
                           "polyline: segment 0 is too long");
  for (auto x : img) CHECK(x == 7);
  for (auto x : imgf) CHECK(x == 7);
}

TEST_CASE("layers: history_fade_values: (i + 1) / n", "[layers]") {
  std::vector<double> v(4);
  planview::history_fade_values(4, v.data());
  CHECK(v == std::vector<double>{0.25, 0.5, 0.75, 1.0});
}

namespace {

/// Area of polygon (u, v) clipped to the unit square [c, c + 1] x [r, r + 1], in long double:
/// Sutherland-Hodgman against the square's four sides, then the shoelace formula.
LD clipped_area(const std::vector<LD>& u, const std::vector<LD>& v, LD c, LD r) {
  std::vector<std::pair<LD, LD>> poly;
  for (std::size_t i = 0; i < u.size(); ++i) poly.emplace_back(u[i], v[i]);
  auto clip = [&](int axis, LD bound, bool keep_below) {
    std::vector<std::pair<LD, LD>> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto a = poly[i], b = poly[(i + 1) % poly.size()];
      const LD pa = axis == 0 ? a.first : a.second, pb = axis == 0 ? b.first : b.second;
      const bool ina = keep_below ? pa <= bound : pa >= bound, inb = keep_below ? pb <= bound : pb >= bound;
      if (ina) out.push_back(a);
      if (ina != inb) {
        const LD t = (bound - pa) / (pb - pa);
        out.emplace_back(a.first + t * (b.first - a.first), a.second + t * (b.second - a.second));
      }
    }
    poly = out;
  };
  clip(0, c, false);
  clip(0, c + 1, true);
  clip(1, r, false);
  clip(1, r + 1, true);
  LD area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto a = poly[i], b = poly[(i + 1) % poly.size()];
    area += a.first * b.second - b.first * a.second;
  }
  return std::fabs(area) / 2;
}

template <typename T>
void check_random_polygon_coverage() {
  std::mt19937_64 rng(77);
  const Grid<T> g{24, 32, T(-4), T(4), T(0), T(6)};  // 0.25 m pixels
  std::uniform_real_distribution<double> pos(-5, 5), posy(-1, 7);
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t m = 3 + static_cast<std::size_t>(trial % 11);
    const std::vector<T> xy = random_star<T>(rng, m, pos(rng), posy(rng), 0.3 + trial % 5, trial % 2 == 0);
    std::vector<LD> u(m), v(m);
    for (std::size_t i = 0; i < m; ++i) {
      g.to_pixel(xy[2 * i], xy[2 * i + 1], u[i], v[i]);
      u[i] += 0.5L;  // pixel (r, c) is [c, c + 1] x [r, r + 1] in these units
      v[i] += 0.5L;
    }
    std::vector<double> img(static_cast<std::size_t>(g.h * g.w), 0.0);
    std::vector<std::uint8_t> img8(img.size(), 0);
    planview::fill_polygon_coverage(xy.data(), m, g.pg(), 1.0, img.data());
    planview::fill_polygon_coverage(xy.data(), m, g.pg(), 1.0, img8.data());
    for (std::int64_t r = 0; r < g.h; ++r)
      for (std::int64_t c = 0; c < g.w; ++c) {
        const std::size_t p = static_cast<std::size_t>(r * g.w + c);
        const LD want = clipped_area(u, v, LD(c), LD(r));
        INFO("trial " << trial << " pixel (" << r << ", " << c << ")");
        CHECK(std::fabs(LD(img[p]) - want) <= 1e-9L);
        const LD scaled = 255 * want;
        if (std::fabs(scaled - std::floor(scaled) - 0.5L) > 1e-6L) CHECK(LD(img8[p]) == std::round(scaled));
      }
  }
}

}  // namespace

TEST_CASE("layers: fill_polygon_coverage matches exact clipped areas", "[layers]") {
  SECTION("double") { check_random_polygon_coverage<double>(); }
  SECTION("float") { check_random_polygon_coverage<float>(); }
}

TEST_CASE("layers: fill_polygon_coverage hand values, max compositing and errors", "[layers]") {
  // 1 m pixels over [0, 4) x [0, 4). The rectangle X in [0.5, 2.5], Y in [0.5, 1.5] covers
  // half of columns 0 and 2 and all of column 1 (X 1..2), half of row 2 (Y 1..2) and of row 3
  // (Y 0..1): areas 1/4, 1/2, 1/4 in both rows, times the value 0.8.
  const Grid<double> g{4, 4, 0.0, 4.0, 0.0, 4.0};
  const std::vector<double> sq = {0.5, 0.5, 2.5, 0.5, 2.5, 1.5, 0.5, 1.5};
  std::vector<float> img(16, 0.0f);
  img[1 * 4 + 1] = 0.9f;  // outside: kept
  img[2 * 4 + 1] = 0.6f;  // 0.5 * 0.8 = 0.4 < 0.6: kept
  planview::fill_polygon_coverage(sq.data(), 4, g.pg(), 0.8, img.data());
  const std::vector<float> want = {0,    0,    0,    0,  //
                                   0,    0.9f, 0,    0,  //
                                   0.2f, 0.6f, 0.2f, 0,  //
                                   0.2f, 0.4f, 0.2f, 0};
  for (std::size_t p = 0; p < 16; ++p) CHECK(img[p] == Approx(want[p]).margin(1e-6));
  // A polygon far larger than the grid covers every pixel fully.
  const std::vector<double> big = {-1e4, -1e4, 1e4, -1e4, 1e4, 1e4, -1e4, 1e4};
  std::vector<double> full(16, 0.0);
  planview::fill_polygon_coverage(big.data(), 4, g.pg(), 1.0, full.data());
  for (double x : full) CHECK(x == Approx(1.0).margin(1e-12));
  // Degenerate input draws nothing; NaN throws before writing.
  const std::vector<double> line = {0.0, 0.0, 2.0, 2.0, 4.0, 4.0};
  std::vector<double> none(16, 0.0);
  planview::fill_polygon_coverage(line.data(), 3, g.pg(), 1.0, none.data());
  for (double x : none) CHECK(x == 0.0);
  const std::vector<double> bad = {0.0, 0.0, std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0, 1.0};
  std::vector<double> keep(16, 3.0);
  require_invalid_argument([&] { planview::fill_polygon_coverage(bad.data(), 3, g.pg(), 1.0, keep.data()); },
                           "polygon: vertex 1 is not finite");
  for (double x : keep) CHECK(x == 3.0);
}

TEST_CASE("layers: draw_polyline_coverage is the max of the segments' exact rectangle coverages", "[layers]") {
  std::mt19937_64 rng(3);
  const Grid<double> g{24, 32, -4.0, 4.0, 0.0, 6.0};  // 0.25 m pixels
  std::uniform_real_distribution<double> px(-5, 5), py(-1, 7), th(0.1, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const std::size_t m = 2 + static_cast<std::size_t>(trial % 4);
    std::vector<double> xy, values;
    for (std::size_t i = 0; i < m; ++i) {
      xy.push_back(px(rng));
      xy.push_back(py(rng));
      values.push_back(0.1 * double(i + 1));
    }
    const double t = th(rng);
    std::vector<double> img(static_cast<std::size_t>(g.h * g.w), 0.0);
    planview::PolygonScratch scratch;
    planview::draw_polyline_coverage(xy.data(), values.data(), m, t, g.pg(), 2.0, img.data(), scratch);
    // Reference: each segment's rectangle from long-double corners, clipped per pixel.
    std::vector<LD> want(img.size(), 0);
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const LD ax = xy[2 * i], ay = xy[2 * i + 1], bx = xy[2 * i + 2], by = xy[2 * i + 3];
      const LD len = std::hypot(bx - ax, by - ay), ux = (bx - ax) / len, uy = (by - ay) / len, h = LD(t) / 2;
      const LD cx[4] = {ax - h * ux + h * uy, bx + h * ux + h * uy, bx + h * ux - h * uy, ax - h * ux - h * uy};
      const LD cy[4] = {ay - h * uy - h * ux, by + h * uy - h * ux, by + h * uy + h * ux, ay - h * uy + h * ux};
      std::vector<LD> u(4), v(4);
      for (int k = 0; k < 4; ++k) {
        u[static_cast<std::size_t>(k)] = (cx[k] - LD(g.x0)) * LD(g.w) / (LD(g.x1) - LD(g.x0));
        v[static_cast<std::size_t>(k)] = (LD(g.y1) - cy[k]) * LD(g.h) / (LD(g.y1) - LD(g.y0));
      }
      const LD value = 2 * std::max(LD(values[i]), LD(values[i + 1]));
      for (std::int64_t r = 0; r < g.h; ++r)
        for (std::int64_t c = 0; c < g.w; ++c) {
          const std::size_t p = static_cast<std::size_t>(r * g.w + c);
          want[p] = std::max(want[p], value * clipped_area(u, v, LD(c), LD(r)));
        }
    }
    for (std::size_t p = 0; p < img.size(); ++p) {
      INFO("trial " << trial << " pixel " << p);
      CHECK(std::fabs(LD(img[p]) - want[p]) <= 1e-9L);
    }
  }
  // A single point: an axis-aligned square of side thickness, X in [0.75, 1.25] around X = 1 and
  // Y in [2.75, 3.25] around Y = 3: four whole 0.25 m pixels.
  const std::vector<double> pt = {1.0, 3.0};
  std::vector<float> img(static_cast<std::size_t>(g.h * g.w), 0.0f);
  planview::PolygonScratch scratch;
  planview::draw_polyline_coverage(pt.data(), static_cast<const double*>(nullptr), 1, 0.5, g.pg(), 1.0, img.data(),
                                   scratch);
  // columns 19, 20 (X 0.75..1.0, 1.0..1.25) and rows 11, 12 (Y 3.25..3.0, 3.0..2.75)
  float total = 0;
  for (float x : img) total += x;
  CHECK(total == Approx(4.0f));
  for (std::int64_t r : {11, 12})
    for (std::int64_t c : {19, 20}) CHECK(img[static_cast<std::size_t>(r * g.w + c)] == Approx(1.0f));
}
