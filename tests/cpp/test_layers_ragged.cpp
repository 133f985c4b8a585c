// Whole map layers in one call (raster/layers.hpp): the flat vertices + offsets layout
// against per-shape calls, world-frame vertices with an ego pose against an independent
// long-double transform and exact clipped areas, hand-derived poses, the saturating sum
// of coverage (tilings, shared edges, saturation, uint8 rounding), polylines that add
// across polylines but not within one, and the preconditions (nothing written on error).
// Also RigidTransform and world_boxes_to_grid (views.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/layers.hpp"
#include "planview/views.hpp"
#include "test_support.hpp"

using pvtest::require_invalid_argument;

namespace {

using LD = long double;

/// A grid and the exact geometry of its pixels in long double.
struct RefGrid {
  std::int64_t h, w;
  double x0, x1, y0, y1, heading = 0.0;
  planview::PlanGrid<double> pg() const { return planview::PlanGrid<double>(h, w, x0, x1, y0, y1, heading); }
  /// Pixel units of a grid-frame point: pixel (r, c) is [c, c + 1] x [r, r + 1].
  std::pair<LD, LD> units(LD x, LD y) const {
    return {(x - LD(x0)) * LD(w) / (LD(x1) - LD(x0)), (LD(y1) - y) * LD(h) / (LD(y1) - LD(y0))};
  }
  std::size_t size() const { return static_cast<std::size_t>(h * w); }
};

/// Area of polygon (u, v) clipped to the unit square [c, c + 1] x [r, r + 1], in long double:
/// Sutherland-Hodgman against the square's four sides, then the shoelace formula.
LD clipped_area(const std::vector<std::pair<LD, LD>>& polygon, LD c, LD r) {
  std::vector<std::pair<LD, LD>> poly = polygon;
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

/// World point to the grid frame, written out here: R(heading - psi) (p - t) in long double.
std::pair<LD, LD> world_to_grid_ref(LD x, LD y, const planview::EgoPose<double>& pose, double heading) {
  const LD a = LD(heading) - LD(pose.heading), c = std::cos(a), s = std::sin(a);
  const LD dx = x - LD(pose.x), dy = y - LD(pose.y);
  return {c * dx - s * dy, s * dx + c * dy};
}

/// A convex polygon: m points on an ellipse about (cx, cy), counter-clockwise or not.
std::vector<double> random_convex(std::mt19937_64& rng, std::size_t m, double cx, double cy, double r, bool reverse) {
  std::uniform_real_distribution<double> jitter(0.0, 0.8);
  std::vector<double> xy;
  for (std::size_t i = 0; i < m; ++i) {
    double a = (double(i) + jitter(rng)) * 2 * 3.141592653589793 / double(m);
    if (reverse) a = -a;
    xy.push_back(cx + r * std::cos(a));
    xy.push_back(cy + 0.7 * r * std::sin(a));
  }
  return xy;
}

/// Flattens shapes into vertices and offsets.
void flatten(const std::vector<std::vector<double>>& shapes, std::vector<double>& xy,
             std::vector<std::int64_t>& offsets) {
  xy.clear();
  offsets.assign(1, 0);
  for (const auto& s : shapes) {
    xy.insert(xy.end(), s.begin(), s.end());
    offsets.push_back(offsets.back() + std::int64_t(s.size() / 2));
  }
}

/// Square-capped rectangle of segment (a, b) of thickness t in long double, as a polygon.
std::vector<std::pair<LD, LD>> segment_rectangle(LD ax, LD ay, LD bx, LD by, LD t) {
  const LD len = std::hypot(bx - ax, by - ay), ux = (bx - ax) / len, uy = (by - ay) / len, h = t / 2;
  return {{ax - h * ux + h * uy, ay - h * uy - h * ux},
          {bx + h * ux + h * uy, by + h * uy - h * ux},
          {bx + h * ux - h * uy, by + h * uy + h * ux},
          {ax - h * ux - h * uy, ay - h * uy + h * ux}};
}

}  // namespace

TEST_CASE("layers ragged: fill_polygons equals fill_polygon shape by shape", "[layers][ragged]") {
  std::mt19937_64 rng(5);
  const RefGrid g{40, 56, -7.0, 7.0, 0.0, 10.0};
  std::uniform_real_distribution<double> px(-8, 8), py(-1, 11);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::vector<double>> shapes;
    std::vector<int> channels;
    for (int i = 0; i < 7; ++i) {
      if (i == 3) {
        shapes.push_back({});  // an empty polygon in the middle
      } else {
        shapes.push_back(random_convex(rng, 3 + std::size_t(i), px(rng), py(rng), 1.0 + i % 3, i % 2 == 0));
      }
      channels.push_back(i % 3);
    }
    std::vector<double> xy;
    std::vector<std::int64_t> offsets;
    flatten(shapes, xy, offsets);
    std::vector<std::uint8_t> got(3 * g.size(), 0), want(3 * g.size(), 0);
    got[5] = want[5] = 200;  // drawn into, never zeroed
    planview::LayerScratch<double> scratch;
    planview::fill_polygons(xy.data(), offsets.data(), shapes.size(), channels.data(), g.pg(), 3, std::uint8_t(9),
                            got.data(), static_cast<const planview::EgoPose<double>*>(nullptr), scratch);
    for (std::size_t i = 0; i < shapes.size(); ++i)
      planview::fill_polygon(shapes[i].data(), shapes[i].size() / 2, g.pg(), std::uint8_t(9),
                             want.data() + g.size() * std::size_t(channels[i]));
    CHECK(got == want);
    std::vector<double> cov(3 * g.size(), 0.0), cov_want(3 * g.size(), 0.0);
    planview::fill_polygons_coverage(xy.data(), offsets.data(), shapes.size(), channels.data(), g.pg(), 3, 0.5,
                                     cov.data(), planview::CoverageCombine::max,
                                     static_cast<const planview::EgoPose<double>*>(nullptr), scratch);
    for (std::size_t i = 0; i < shapes.size(); ++i)
      planview::fill_polygon_coverage(shapes[i].data(), shapes[i].size() / 2, g.pg(), 0.5,
                                      cov_want.data() + g.size() * std::size_t(channels[i]));
    CHECK(cov == cov_want);
  }
}

TEST_CASE("layers ragged: world vertices with an ego pose match an independent transform", "[layers][ragged]") {
  std::mt19937_64 rng(11);
  const planview::EgoPose<double> pose{-431.25, 1207.5, 2.2};
  for (double heading : {0.0, 0.7}) {
    RefGrid g{24, 32, -4.0, 4.0, -3.0, 3.0};  // 0.25 m pixels
    g.heading = heading;
    std::uniform_real_distribution<double> pos(-4.5, 4.5);
    std::vector<std::vector<double>> shapes;
    for (int i = 0; i < 6; ++i) {
      std::vector<double> ego = random_convex(rng, 4 + std::size_t(i % 3), pos(rng), pos(rng), 1.5, i % 2 == 1);
      // to the world: p = t + R(psi) p_ego, so that the renderer's R(-psi) (p - t) brings it back
      std::vector<double> world;
      const double c = std::cos(pose.heading), s = std::sin(pose.heading);
      for (std::size_t k = 0; k < ego.size(); k += 2) {
        world.push_back(pose.x + c * ego[k] - s * ego[k + 1]);
        world.push_back(pose.y + s * ego[k] + c * ego[k + 1]);
      }
      shapes.push_back(world);
    }
    std::vector<double> xy;
    std::vector<std::int64_t> offsets;
    flatten(shapes, xy, offsets);
    const std::vector<int> channels(shapes.size(), 0);
    std::vector<double> img(g.size(), 0.0);
    planview::LayerScratch<double> scratch;
    planview::fill_polygons_coverage(xy.data(), offsets.data(), shapes.size(), channels.data(), g.pg(), 1, 1.0,
                                     img.data(), planview::CoverageCombine::sum, &pose, scratch);
    std::vector<LD> want(g.size(), 0);
    for (const auto& s : shapes) {
      std::vector<std::pair<LD, LD>> poly;
      for (std::size_t k = 0; k < s.size(); k += 2) {
        const auto p = world_to_grid_ref(s[k], s[k + 1], pose, heading);
        poly.push_back(g.units(p.first, p.second));
      }
      for (std::int64_t r = 0; r < g.h; ++r)
        for (std::int64_t c = 0; c < g.w; ++c) {
          LD& wp = want[std::size_t(r * g.w + c)];
          wp = std::min<LD>(1, wp + clipped_area(poly, LD(c), LD(r)));
        }
    }
    double total = 0;
    for (std::size_t p = 0; p < img.size(); ++p) {
      INFO("heading " << heading << " pixel " << p);
      CHECK(std::fabs(LD(img[p]) - want[p]) <= 1e-9L);  // world coordinates ~1e3 m lose ~1e-13 m
      total += img[p];
    }
    CHECK(total > 20);
  }
}

TEST_CASE("layers ragged: a hand-derived pose", "[layers][ragged]") {
  // The ego at world (10, 5) heading psi = pi/2 (towards the world's -X): R(-psi) takes
  // (dx, dy) to (dy, -dx), so the world point (10, 6), 1 m along +Y, is at ego (1, 0).
  const planview::EgoPose<double> pose{10.0, 5.0, 1.5707963267948966};
  const auto p = planview::RigidTransform<double>::world_to_grid(pose, 0.0);
  double e[2];
  const double w[2] = {10.0, 6.0};
  p.apply_points(w, 1, e);
  CHECK(e[0] == Approx(1.0).margin(1e-15));
  CHECK(e[1] == Approx(0.0).margin(1e-15));
  // The world rectangle X in [9, 11], Y in [6, 7.2] is then ego X in [1, 2.2], Y in [-1, 1]. On
  // 1 m pixels over [-4, 4)^2 the centres inside are X = 1.5 (column 5), Y = 0.5, -0.5 (rows 3, 4).
  const RefGrid g{8, 8, -4.0, 4.0, -4.0, 4.0};
  const std::vector<double> rect = {9.0, 6.0, 11.0, 6.0, 11.0, 7.2, 9.0, 7.2};
  const std::int64_t offsets[2] = {0, 4};
  const int channel = 0;
  std::vector<std::uint8_t> img(g.size(), 0);
  planview::LayerScratch<double> scratch;
  planview::fill_polygons(rect.data(), offsets, 1, &channel, g.pg(), 1, std::uint8_t(1), img.data(), &pose, scratch);
  std::vector<std::uint8_t> want(g.size(), 0);
  want[3 * 8 + 5] = want[4 * 8 + 5] = 1;
  CHECK(img == want);
  // The same as a polyline along the rectangle's middle, world (10, 6) -> (10, 7.2), 2 m thick:
  // ego (1, 0) -> (2.2, 0), square caps to X in [0, 3.2], Y in [-1, 1]: columns 4..6, rows 3, 4.
  const std::vector<double> line = {10.0, 6.0, 10.0, 7.2};
  const std::int64_t line_offsets[2] = {0, 2};
  const double thickness = 2.0;
  std::vector<std::uint8_t> drawn(g.size(), 0);
  planview::draw_polylines(line.data(), line_offsets, 1, &channel, &thickness,
                           static_cast<const std::uint8_t*>(nullptr), g.pg(), 1, std::uint8_t(1), drawn.data(), &pose,
                           scratch);
  std::vector<std::uint8_t> want_line(g.size(), 0);
  for (int r : {3, 4})
    for (int c : {4, 5, 6}) want_line[std::size_t(r * 8 + c)] = 1;
  CHECK(drawn == want_line);
}

TEST_CASE("layers ragged: coverage sum fills a shared edge, max leaves the seam", "[layers][ragged]") {
  // 1 m pixels over [0, 4)^2; A = X [0, 1.5] x Y [1, 3], B = X [1.5, 3] x Y [1, 3] share X = 1.5,
  // the middle of column 1: each covers half of the pixels (1, 1) and (2, 1).
  const RefGrid g{4, 4, 0.0, 4.0, 0.0, 4.0};
  const std::vector<double> xy = {0.0, 1.0, 1.5, 1.0, 1.5, 3.0, 0.0, 3.0, 1.5, 1.0, 3.0, 1.0, 3.0, 3.0, 1.5, 3.0};
  const std::int64_t offsets[3] = {0, 4, 8};
  const int channels[2] = {0, 0};
  planview::LayerScratch<double> scratch;
  const planview::EgoPose<double>* no_pose = nullptr;
  std::vector<float> sum(16, 0.0f), max(16, 0.0f);
  planview::fill_polygons_coverage(xy.data(), offsets, 2, channels, g.pg(), 1, 1.0, sum.data(),
                                   planview::CoverageCombine::sum, no_pose, scratch);
  planview::fill_polygons_coverage(xy.data(), offsets, 2, channels, g.pg(), 1, 1.0, max.data(),
                                   planview::CoverageCombine::max, no_pose, scratch);
  for (int r : {1, 2}) {
    CHECK(sum[std::size_t(r * 4 + 1)] == 1.0f);
    CHECK(max[std::size_t(r * 4 + 1)] == 0.5f);
    for (int c : {0, 2}) CHECK(sum[std::size_t(r * 4 + c)] == 1.0f);
    CHECK(sum[std::size_t(r * 4 + 3)] == 0.0f);
  }
  // uint8: each half is round(127.5) = 128; their sum saturates at 255, their max is 128.
  std::vector<std::uint8_t> sum8(16, 0), max8(16, 0);
  planview::fill_polygons_coverage(xy.data(), offsets, 2, channels, g.pg(), 1, 1.0, sum8.data(),
                                   planview::CoverageCombine::sum, no_pose, scratch);
  planview::fill_polygons_coverage(xy.data(), offsets, 2, channels, g.pg(), 1, 1.0, max8.data(),
                                   planview::CoverageCombine::max, no_pose, scratch);
  CHECK(int(sum8[5]) == 255);
  CHECK(int(max8[5]) == 128);
  // Saturation: the same square twice is 1, not 2; a pixel above 1 keeps its value, one
  // below adds: 0.25 + the half 0.5 = 0.75 at value 1 (B alone).
  std::vector<double> twice(16, 0.0);
  const std::vector<double> aa = {0.0, 1.0, 1.5, 1.0, 1.5, 3.0, 0.0, 3.0, 0.0, 1.0, 1.5, 1.0, 1.5, 3.0, 0.0, 3.0};
  planview::fill_polygons_coverage(aa.data(), offsets, 2, channels, g.pg(), 1, 1.0, twice.data(),
                                   planview::CoverageCombine::sum, no_pose, scratch);
  CHECK(twice[4] == 1.0);
  CHECK(twice[5] == 1.0);  // the same half twice
  std::vector<double> preset(16, 0.25);
  preset[6] = 2.0;
  planview::fill_polygons_coverage(xy.data() + 8, offsets, 1, channels, g.pg(), 1, 1.0, preset.data(),
                                   planview::CoverageCombine::sum, no_pose, scratch);
  CHECK(preset[5] == 0.75);
  CHECK(preset[6] == 2.0);
  CHECK(preset[7] == 0.25);
}

TEST_CASE("layers ragged: a tiling's coverage sum is its union's exact area", "[layers][ragged]") {
  // A rectangle cut along random lines into convex pieces: summed, every pixel holds the
  // rectangle's exact coverage; uint8 is within one step per piece of round(255 * area).
  std::mt19937_64 rng(21);
  const RefGrid g{20, 28, 0.0, 7.0, 0.0, 5.0};  // 0.25 m pixels
  std::uniform_real_distribution<double> ux(0.7, 6.3), uy(0.6, 4.4), angle(0.0, 3.14159);
  using Piece = std::vector<std::pair<double, double>>;
  auto cut = [](const Piece& p, double ox, double oy, double nx, double ny, double side) {
    Piece out;  // the part of convex p with side * ((q - o) . n) >= 0
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto a = p[i], b = p[(i + 1) % p.size()];
      const double da = side * ((a.first - ox) * nx + (a.second - oy) * ny);
      const double db = side * ((b.first - ox) * nx + (b.second - oy) * ny);
      if (da >= 0) out.push_back(a);
      if ((da >= 0) != (db >= 0)) {
        const double t = da / (da - db);
        out.emplace_back(a.first + t * (b.first - a.first), a.second + t * (b.second - a.second));
      }
    }
    return out;
  };
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Piece> pieces = {{{0.3, 0.4}, {6.6, 0.4}, {6.6, 4.7}, {0.3, 4.7}}};
    for (int k = 0; k < 3; ++k) {  // three cuts through random points: up to 8 convex pieces
      const double ox = ux(rng), oy = uy(rng), a = angle(rng), nx = std::cos(a), ny = std::sin(a);
      std::vector<Piece> next;
      for (const Piece& p : pieces)
        for (double side : {1.0, -1.0}) {
          Piece q = cut(p, ox, oy, nx, ny, side);
          if (q.size() >= 3) next.push_back(q);
        }
      pieces = next;
    }
    std::vector<std::vector<double>> shapes;
    for (const Piece& p : pieces) {
      std::vector<double> s;
      for (const auto& v : p) {
        s.push_back(v.first);
        s.push_back(v.second);
      }
      shapes.push_back(s);
    }
    std::vector<double> xy;
    std::vector<std::int64_t> offsets;
    flatten(shapes, xy, offsets);
    const std::vector<int> channels(shapes.size(), 0);
    std::vector<double> img(g.size(), 0.0);
    std::vector<std::uint8_t> img8(g.size(), 0);
    planview::LayerScratch<double> scratch;
    const planview::EgoPose<double>* no_pose = nullptr;
    planview::fill_polygons_coverage(xy.data(), offsets.data(), shapes.size(), channels.data(), g.pg(), 1, 1.0,
                                     img.data(), planview::CoverageCombine::sum, no_pose, scratch);
    planview::fill_polygons_coverage(xy.data(), offsets.data(), shapes.size(), channels.data(), g.pg(), 1, 1.0,
                                     img8.data(), planview::CoverageCombine::sum, no_pose, scratch);
    std::vector<std::pair<LD, LD>> rect;
    for (const auto& v : std::vector<std::pair<double, double>>{{0.3, 0.4}, {6.6, 0.4}, {6.6, 4.7}, {0.3, 4.7}})
      rect.push_back(g.units(v.first, v.second));
    for (std::int64_t r = 0; r < g.h; ++r)
      for (std::int64_t c = 0; c < g.w; ++c) {
        const std::size_t p = std::size_t(r * g.w + c);
        const LD want = clipped_area(rect, LD(c), LD(r));
        INFO("trial " << trial << " pixel (" << r << ", " << c << ") pieces " << shapes.size());
        CHECK(std::fabs(LD(img[p]) - want) <= 1e-9L);
        // each piece rounds on its own: at most half a step each, and a pixel meets at most all
        CHECK(std::fabs(LD(img8[p]) - std::round(255 * want)) <= LD(shapes.size() / 2 + 1));
      }
  }
}

TEST_CASE("layers ragged: draw_polylines equals draw_polyline shape by shape", "[layers][ragged]") {
  std::mt19937_64 rng(8);
  const RefGrid g{36, 44, -5.5, 5.5, 0.0, 9.0};
  std::uniform_real_distribution<double> px(-6, 6), py(-1, 10), th(0.1, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::vector<double>> shapes;
    std::vector<int> channels;
    std::vector<double> thickness;
    for (int i = 0; i < 6; ++i) {
      std::vector<double> s;
      for (int k = 0; k < 1 + (i + trial) % 5; ++k) {
        s.push_back(px(rng));
        s.push_back(py(rng));
      }
      shapes.push_back(s);
      channels.push_back(i % 2);
      thickness.push_back(th(rng));
    }
    std::vector<double> xy;
    std::vector<std::int64_t> offsets;
    flatten(shapes, xy, offsets);
    std::vector<float> values(xy.size() / 2);
    for (std::size_t k = 0; k < values.size(); ++k) values[k] = float(k % 7) / 7.0f;
    std::vector<float> got(2 * g.size(), 0.0f), want(2 * g.size(), 0.0f);
    planview::LayerScratch<double> scratch;
    planview::draw_polylines(xy.data(), offsets.data(), shapes.size(), channels.data(), thickness.data(), values.data(),
                             g.pg(), 2, 0.0f, got.data(), static_cast<const planview::EgoPose<double>*>(nullptr),
                             scratch);
    for (std::size_t i = 0; i < shapes.size(); ++i)
      planview::draw_polyline(shapes[i].data(), values.data() + offsets[i], shapes[i].size() / 2, thickness[i], g.pg(),
                              want.data() + g.size() * std::size_t(channels[i]));
    CHECK(got == want);
  }
}

TEST_CASE("layers ragged: coverage polylines add across polylines, never within one", "[layers][ragged]") {
  // Reference in long double: per polyline, the largest exact segment-rectangle coverage
  // (a joint counts once), then the polylines' saturating sum (combine sum) or max.
  std::mt19937_64 rng(17);
  const RefGrid g{24, 32, -4.0, 4.0, 0.0, 6.0};  // 0.25 m pixels
  std::uniform_real_distribution<double> px(-4.5, 4.5), py(-0.5, 6.5), th(0.2, 0.9);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<std::vector<double>> shapes;
    std::vector<double> thickness;
    for (int i = 0; i < 4; ++i) {
      std::vector<double> s;
      for (int k = 0; k < 3 + i % 2; ++k) {
        s.push_back(px(rng));
        s.push_back(py(rng));
      }
      shapes.push_back(s);
      thickness.push_back(th(rng));
    }
    std::vector<double> xy;
    std::vector<std::int64_t> offsets;
    flatten(shapes, xy, offsets);
    const std::vector<int> channels(shapes.size(), 0);
    for (auto combine : {planview::CoverageCombine::sum, planview::CoverageCombine::max}) {
      std::vector<double> img(g.size(), 0.0);
      planview::LayerScratch<double> scratch;
      planview::draw_polylines_coverage(xy.data(), offsets.data(), shapes.size(), channels.data(), thickness.data(),
                                        static_cast<const double*>(nullptr), g.pg(), 1, 1.0, img.data(), combine,
                                        static_cast<const planview::EgoPose<double>*>(nullptr), scratch);
      std::vector<LD> want(g.size(), 0);
      for (std::size_t i = 0; i < shapes.size(); ++i) {
        std::vector<LD> line(g.size(), 0);
        const auto& s = shapes[i];
        for (std::size_t k = 0; k + 3 < s.size(); k += 2) {
          std::vector<std::pair<LD, LD>> rect;
          for (const auto& q : segment_rectangle(s[k], s[k + 1], s[k + 2], s[k + 3], thickness[i]))
            rect.push_back(g.units(q.first, q.second));
          for (std::int64_t r = 0; r < g.h; ++r)
            for (std::int64_t c = 0; c < g.w; ++c) {
              LD& l = line[std::size_t(r * g.w + c)];
              l = std::max(l, clipped_area(rect, LD(c), LD(r)));
            }
        }
        for (std::size_t p = 0; p < want.size(); ++p)
          want[p] = combine == planview::CoverageCombine::sum ? std::min<LD>(1, want[p] + line[p])
                                                              : std::max(want[p], line[p]);
      }
      for (std::size_t p = 0; p < img.size(); ++p) {
        INFO("trial " << trial << " combine " << int(combine) << " pixel " << p);
        CHECK(std::fabs(LD(img[p]) - want[p]) <= 1e-9L);
      }
    }
  }
  // Two separate polylines crossing: 1 m pixels, a vertical and a horizontal 0.5 m line through
  // the centre of pixel (1, 1): each covers half of it, and they add (to 1, though their union
  // covers 0.75: different polylines add as different polygons do). A polyline going up and back
  // down covers a pixel with both segments once (0.5), not twice.
  const RefGrid g4{4, 4, 0.0, 4.0, 0.0, 4.0};
  const std::vector<double> cross = {1.5, 0.0, 1.5, 4.0, 0.0, 2.5, 4.0, 2.5};
  const std::int64_t two[3] = {0, 2, 4};
  const int channels[2] = {0, 0};
  const double half[2] = {0.5, 0.5};
  std::vector<float> img(16, 0.0f);
  planview::LayerScratch<double> scratch;
  const planview::EgoPose<double>* no_pose = nullptr;
  planview::draw_polylines_coverage(cross.data(), two, 2, channels, half, static_cast<const double*>(nullptr), g4.pg(),
                                    1, 1.0, img.data(), planview::CoverageCombine::sum, no_pose, scratch);
  CHECK(img[1 * 4 + 1] == 1.0f);  // the vertical line's half plus the horizontal one's: they add
  CHECK(img[1 * 4 + 0] == 0.5f);
  CHECK(img[0 * 4 + 1] == 0.5f);
  const std::vector<double> joint = {1.5, 0.0, 1.5, 2.5, 1.5, 0.0};  // up and back down: the joint overlaps itself
  const std::int64_t one[2] = {0, 3};
  std::vector<float> back(16, 0.0f);
  planview::draw_polylines_coverage(joint.data(), one, 1, channels, half, static_cast<const double*>(nullptr), g4.pg(),
                                    1, 1.0, back.data(), planview::CoverageCombine::sum, no_pose, scratch);
  CHECK(back[2 * 4 + 1] == 0.5f);  // covered by both segments, counted once
}

TEST_CASE("layers ragged: preconditions name the argument and nothing is written", "[layers][ragged]") {
  const RefGrid g{8, 8, -4.0, 4.0, -4.0, 4.0};
  const std::vector<double> xy = {0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 2.0, 3.0, 3.0};
  const std::int64_t good[3] = {0, 3, 6};
  const int channels[2] = {0, 1};
  const double thickness[2] = {0.5, 0.5};
  std::vector<float> out(2 * g.size(), 7.0f);
  planview::LayerScratch<double> scratch;
  const planview::EgoPose<double>* no_pose = nullptr;
  auto polygons = [&](const double* v, const std::int64_t* o, const int* ch, const planview::EgoPose<double>* pose) {
    planview::fill_polygons(v, o, 2, ch, g.pg(), 2, 1.0f, out.data(), pose, scratch);
  };
  const std::int64_t not_zero[3] = {1, 3, 6}, decreasing[3] = {0, 4, 3};
  require_invalid_argument([&] { polygons(xy.data(), not_zero, channels, no_pose); }, "offsets: must start at 0");
  require_invalid_argument([&] { polygons(xy.data(), decreasing, channels, no_pose); }, "offsets: decreases at 2");
  const int bad_channels[2] = {0, 2};
  require_invalid_argument([&] { polygons(xy.data(), good, bad_channels, no_pose); },
                           "channels: id 2 at 1 is outside [0, num_classes)");
  std::vector<double> nan_xy = xy;
  nan_xy[9] = std::numeric_limits<double>::quiet_NaN();  // vertex 4, polygon 1's vertex 1
  require_invalid_argument([&] { polygons(nan_xy.data(), good, channels, no_pose); },
                           "polygons[1]: vertex 1 is not finite");
  const planview::EgoPose<double> nan_pose{0.0, std::numeric_limits<double>::infinity(), 0.0};
  require_invalid_argument([&] { polygons(xy.data(), good, channels, &nan_pose); }, "ego_pose: is not finite");
  std::vector<double> far_xy = xy;
  far_xy[0] = 1e308;  // finite, but 1e308 - (-1e308) overflows once moved by the pose
  const planview::EgoPose<double> far_pose{-1e308, 0.0, 0.0};
  require_invalid_argument([&] { polygons(far_xy.data(), good, channels, &far_pose); },
                           "polygons[0]: vertex 0 is too far from the grid");
  const double bad_thickness[2] = {0.5, 0.0};
  require_invalid_argument(
      [&] {
        planview::draw_polylines(xy.data(), good, 2, channels, bad_thickness, static_cast<const float*>(nullptr),
                                 g.pg(), 2, 1.0f, out.data(), no_pose, scratch);
      },
      "thickness: at 1 is not finite and > 0");
  require_invalid_argument(
      [&] {
        planview::draw_polylines_coverage(nan_xy.data(), good, 2, channels, thickness,
                                          static_cast<const double*>(nullptr), g.pg(), 2, 1.0, out.data(),
                                          planview::CoverageCombine::sum, no_pose, scratch);
      },
      "polylines[1]: vertex 1 is not finite");
  require_invalid_argument(
      [&] {
        planview::fill_polygons_coverage(xy.data(), good, 2, channels, g.pg(), 2, 1.0, out.data(),
                                         static_cast<planview::CoverageCombine>(7), no_pose, scratch);
      },
      "combine:");
  require_invalid_argument(
      [&] { planview::fill_polygons(xy.data(), good, 2, channels, g.pg(), 0, 1.0f, out.data(), no_pose, scratch); },
      "num_classes");
  for (float x : out) CHECK(x == 7.0f);
  // No shapes: nothing to draw, null pointers allowed.
  planview::fill_polygons(static_cast<const double*>(nullptr), static_cast<const std::int64_t*>(nullptr), 0,
                          static_cast<const int*>(nullptr), g.pg(), 2, 1.0f, out.data(), no_pose, scratch);
  for (float x : out) CHECK(x == 7.0f);
}

TEST_CASE("views: RigidTransform and world_boxes_to_grid by hand", "[views][ragged]") {
  // views.hpp's example: an ego at (10, 5) heading pi/2 sees a box at world (7, 5) with yaw
  // pi/2 at (0, 3) with yaw 0 (3 m ahead, heading its way).
  const planview::EgoPose<double> pose{10.0, 5.0, 1.5707963267948966};
  const planview::PlanGrid<double> grid;
  const double box[5] = {7.0, 5.0, 1.5707963267948966, 4.5, 1.9};
  double moved[5];
  planview::world_boxes_to_grid(box, 1, pose, grid, moved);
  CHECK(moved[0] == Approx(0.0).margin(1e-14));
  CHECK(moved[1] == Approx(3.0).margin(1e-14));
  CHECK(std::min(moved[2], 2 * 3.141592653589793 - moved[2]) == Approx(0.0).margin(1e-14));
  CHECK(moved[3] == 4.5);
  CHECK(moved[4] == 1.9);
  // With a grid turned by a quarter turn as well: (0, 3) turns to (-3, 0), yaw to pi/2.
  const planview::PlanGrid<double> turned(512, 512, -32.0, 32.0, 0.0, 64.0, 1.5707963267948966);
  planview::world_boxes_to_grid(box, 1, pose, turned, moved);
  CHECK(moved[0] == Approx(-3.0).margin(1e-14));
  CHECK(moved[1] == Approx(0.0).margin(1e-14));
  CHECK(moved[2] == Approx(1.5707963267948966).margin(1e-14));
  // A finite box whose centre overflows once moved is named; a non-finite one stays non-finite.
  const double far[5] = {1.7e308, 0.0, 0.0, 1.0, 1.0};
  const planview::EgoPose<double> behind{-1.7e308, 0.0, 0.0};
  require_invalid_argument([&] { planview::world_boxes_to_grid(far, 1, behind, grid, moved); },
                           "boxes: row 0 is not finite once taken to the ego frame");
  const double nan_box[5] = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 1.0, 1.0};
  planview::world_boxes_to_grid(nan_box, 1, pose, grid, moved);
  CHECK(std::isnan(moved[0]));
}
