// The rasterizer's rules on hand-derived cases: the top-left rule (also on exact
// dyadic tilings, every pixel covered exactly once), clipping, sub-pixel and huge
// boxes, boxes outside the grid, OR-ing within a class, the output values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "raster_helpers.hpp"

using namespace pvtest;

namespace {
template <typename It>
std::int64_t count_ones(It begin, It end) {
  return std::count_if(begin, end, [](const auto& v) { return v == 1; });
}
}  // namespace

TEMPLATE_TEST_CASE("render_boxes: overlapping boxes of one class are OR-ed, never even-odd", "[raster]", float,
                   double) {
  using T = TestType;
  const planview::PlanGrid<T> g;  // 0.125 m pixels
  // Two identical boxes and a third overlapping both: an even-odd fill would clear the overlaps.
  const std::vector<planview::Box<T>> boxes{
      {T(0), T(10), T(0), T(2), T(2)}, {T(0), T(10), T(0), T(2), T(2)}, {T(0.5), T(10.5), T(0), T(2), T(2)}};
  const std::vector<std::int32_t> classes{0, 0, 0};
  std::vector<std::uint8_t> out(static_cast<std::size_t>(g.num_pixels()));
  planview::render_boxes(boxes, classes, g, 1, out.data());
  // Union of [-1, 1] x [9, 11] and [-0.5, 1.5] x [9.5, 11.5]: 16 x 16 + 16 x 16 - 12 x 12 pixels.
  CHECK(count_ones(out.begin(), out.end()) == 16 * 16 * 2 - 12 * 12);
  // A pixel in the overlap (X 0.5625, Y 10.4375: row 428, column 260) is set.
  CHECK(out[428 * 512 + 260] == 1);
}

TEMPLATE_TEST_CASE("render_boxes hand cases: edges on pixel centres follow the top-left rule", "[raster]", float,
                   double) {
  using T = TestType;
  const planview::PlanGrid<T> g;  // centres at X, Y = 0.0625 + 0.125 k
  std::vector<std::uint8_t> out(static_cast<std::size_t>(g.num_pixels()));
  // X in [0.0625, 0.5625] spans the centres of columns 256..260, Y in [0.0625, 0.5625] those
  // of rows 511..507. Left (column 256) and top (row 507, the far side) edges are inclusive,
  // right (column 260) and bottom (row 511) edges exclusive.
  const std::vector<planview::Box<T>> boxes{{T(0.3125), T(0.3125), T(0), T(0.5), T(0.5)}};
  planview::render_boxes(boxes, std::vector<std::int32_t>{0}, g, 1, out.data());
  CHECK(count_ones(out.begin(), out.end()) == 16);
  for (std::int64_t r = 0; r < 512; ++r)
    for (std::int64_t c = 0; c < 512; ++c) {
      const bool want = r >= 507 && r <= 510 && c >= 256 && c <= 259;
      if ((out[r * 512 + c] == 1) != want) {
        INFO("pixel " << r << ", " << c);
        CHECK(out[r * 512 + c] == (want ? 1 : 0));
      }
    }
}

TEMPLATE_TEST_CASE("render_boxes hand cases: clipping, sub-pixel boxes, boxes larger than the grid", "[raster]", float,
                   double) {
  using T = TestType;
  const planview::PlanGrid<T> g;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(g.num_pixels()));
  auto render = [&](const planview::Box<T>& b) {
    planview::render_boxes(std::vector<planview::Box<T>>{b}, std::vector<std::int32_t>{0}, g, 1, out.data());
  };
  auto at = [&](std::int64_t r, std::int64_t c) { return out[static_cast<std::size_t>(r * 512 + c)]; };

  SECTION("crossing the left edge: X in [-33, -31], Y in [31.5, 32.5] keeps columns 0..7, rows 252..259") {
    render({T(-32), T(32), T(0), T(1), T(2)});
    CHECK(count_ones(out.begin(), out.end()) == 64);
    CHECK(at(252, 0) == 1);
    CHECK(at(259, 7) == 1);
    CHECK(at(251, 0) == 0);
    CHECK(at(252, 8) == 0);
  }
  SECTION("crossing the far-right corner: X in [31, 33], Y in [63, 65] keeps the last 8 x 8 pixels") {
    render({T(32), T(64), T(0), T(2), T(2)});
    CHECK(count_ones(out.begin(), out.end()) == 64);
    CHECK(at(0, 511) == 1);
    CHECK(at(7, 504) == 1);
    CHECK(at(8, 504) == 0);
  }
  SECTION("rotated by 90 degrees: length now along X, so X in [-2, 2], Y in [9.5, 10.5]") {
    render({T(0), T(10), T(kPi / 2), T(4), T(1)});
    CHECK(count_ones(out.begin(), out.end()) == 32 * 8);
  }
  SECTION("a sub-pixel box around a pixel centre covers exactly that pixel") {
    for (T yaw : {T(0), T(0.3), T(1), T(kPi / 2), T(2.5)}) {
      render({T(0.0625), T(0.0625), yaw, T(0.05), T(0.02)});
      CHECK(count_ones(out.begin(), out.end()) == 1);
      CHECK(at(511, 256) == 1);
    }
  }
  SECTION("a sub-pixel box between pixel centres covers nothing") {
    render({T(0.125), T(10.125), T(0.4), T(0.06), T(0.06)});
    CHECK(count_ones(out.begin(), out.end()) == 0);
  }
  SECTION("a box much larger than the grid covers all of it, at any yaw") {
    for (T yaw : {T(0), T(0.7), T(kPi / 4), T(-2)}) {
      render({T(0), T(32), yaw, T(1000), T(1e4)});
      CHECK(count_ones(out.begin(), out.end()) == 512 * 512);
    }
  }
  SECTION("a box wholly outside the grid writes nothing") {
    for (const planview::Box<T>& b :
         {planview::Box<T>{T(-40), T(30), T(0.3), T(4), T(2)}, planview::Box<T>{T(0), T(-5), T(0), T(4), T(2)},
          planview::Box<T>{T(0), T(70), T(2), T(4), T(2)}, planview::Box<T>{T(1e6), T(1e6), T(1), T(10), T(10)},
          planview::Box<T>{T(-1e30), T(5), T(0), T(10), T(10)}}) {
      INFO(describe(b));
      std::fill(out.begin(), out.end(), std::uint8_t(5));
      render(b);
      CHECK(std::count(out.begin(), out.end(), std::uint8_t(0)) == 512 * 512);
    }
  }
  SECTION("boxes touching the grid from outside write nothing") {
    // Near edges at Y = 64 (the far edge), X = -32 and X = 32, Y = 0; no pixel centre is inside.
    for (const planview::Box<T>& b :
         {planview::Box<T>{T(0), T(66), T(0), T(4), T(2)}, planview::Box<T>{T(-33), T(10), T(0), T(4), T(2)},
          planview::Box<T>{T(33), T(10), T(0), T(4), T(2)}, planview::Box<T>{T(0), T(-2), T(0), T(4), T(2)}}) {
      INFO(describe(b));
      std::fill(out.begin(), out.end(), std::uint8_t(5));
      render(b);
      CHECK(std::count(out.begin(), out.end(), std::uint8_t(0)) == 512 * 512);
    }
  }
}

namespace {
/// Pixel-exact top-left rule for an axis-aligned box [xa, xb] x [ya, yb] at yaw 0 on
/// grid g: centre X in [xa, xb), Y in (ya, yb] (left and top inclusive).
template <typename T>
bool axis_aligned_rule(const planview::PlanGrid<T>& g, std::int64_t r, std::int64_t c, long double xa, long double xb,
                       long double ya, long double yb) {
  const long double sx = (static_cast<long double>(g.x1) - g.x0) / g.width;
  const long double sy = (static_cast<long double>(g.y1) - g.y0) / g.height;
  const long double X = g.x0 + (c + 0.5L) * sx, Y = g.y1 - (r + 0.5L) * sy;
  return xa <= X && X < xb && ya < Y && Y <= yb;
}
}  // namespace

TEMPLATE_TEST_CASE("render_boxes top-left rule: exact dyadic tilings cover every pixel exactly once",
                   "[raster][top-left]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 5005 : 6006);
  std::int64_t on_centre_edges = 0;
  for (int trial = 0; trial < 120; ++trial) {
    // A grid whose pixel sizes are powers of two and whose centres are dyadic.
    const std::int64_t h = 1 + std::int64_t(rng() % 32), w = 1 + std::int64_t(rng() % 32);
    const long double sx = std::ldexp(1.0L, int(rng() % 8) - 4), sy = std::ldexp(1.0L, int(rng() % 8) - 4);
    const long double x0 = sx / 2 * (long double)(std::int64_t(rng() % 129) - 64);
    const long double y0 = sy / 2 * (long double)(std::int64_t(rng() % 129) - 64);
    const planview::PlanGrid<T> g(h, w, T(x0), T(x0 + w * sx), T(y0), T(y0 + h * sy));
    // Cuts along X (Y) on a quarter-pixel lattice from the grid's low edge: on pixel
    // boundaries (m % 4 == 0), on pixel centres (m % 4 == 2, half of the cuts) or between,
    // with the outermost cuts beyond the grid.
    auto cuts = [&](long double lo, long double step, std::int64_t n) {
      std::int64_t m = -4 * (1 + std::int64_t(rng() % 3));
      std::vector<long double> v{lo + step * m / 4};
      while (m <= 4 * n) {
        m += 1 + std::int64_t(rng() % 12);
        if (rng() % 2)
          while (((m % 4) + 4) % 4 != 2) ++m;
        v.push_back(lo + step * m / 4);
      }
      return v;
    };
    const std::vector<long double> xs = cuts(x0, sx, w), ys = cuts(y0, sy, h);
    std::vector<planview::Box<T>> boxes;
    std::vector<std::int32_t> classes;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i)
      for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
        // yaw 0 (or -0): width along X, length along Y.
        const T yaw = rng() % 2 ? T(0) : T(-0.0);
        boxes.push_back(
            {T((xs[i] + xs[i + 1]) / 2), T((ys[j] + ys[j + 1]) / 2), yaw, T(ys[j + 1] - ys[j]), T(xs[i + 1] - xs[i])});
        classes.push_back(std::int32_t(boxes.size() - 1));
      }
    // Every cell is exactly representable: the test is exact.
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      REQUIRE(static_cast<long double>(boxes[i].x) - boxes[i].width / 2.0L == xs[i / (ys.size() - 1)]);
      REQUIRE(static_cast<long double>(boxes[i].y) + boxes[i].length / 2.0L == ys[i % (ys.size() - 1) + 1]);
    }
    const int num_classes = int(boxes.size());
    const std::size_t ny = ys.size() - 1;
    INFO(describe(g) << " tiled by " << xs.size() - 1 << " x " << ny << " cells");
    // Separate renders of each cell, summed: every pixel exactly once.
    std::vector<int> sum(static_cast<std::size_t>(g.num_pixels()), 0);
    std::vector<std::uint8_t> one(static_cast<std::size_t>(g.num_pixels()));
    for (const planview::Box<T>& b : boxes) {
      planview::render_boxes(std::vector<planview::Box<T>>{b}, std::vector<std::int32_t>{0}, g, 1, one.data());
      for (std::size_t p = 0; p < one.size(); ++p) sum[p] += one[p];
    }
    CHECK(std::count(sum.begin(), sum.end(), 1) == g.num_pixels());
    // One call with a channel per cell, every way to render: each cell holds exactly the
    // pixels whose centres satisfy the rule.
    const std::vector<T> flat = flatten(boxes);
    std::vector<std::uint8_t> out(static_cast<std::size_t>(g.num_pixels() * num_classes));
    for (int way = 0; way < num_render_ways(); ++way) {
      INFO(render_way_name(way));
      render_way(way, flat.data(), classes.data(), boxes.size(), g, num_classes, out.data());
      std::int64_t bad_sum = 0, bad_cell = 0;
      for (std::int64_t r = 0; r < h; ++r)
        for (std::int64_t c = 0; c < w; ++c) {
          int total = 0;
          for (int k = 0; k < num_classes; ++k) {
            const bool got = out[static_cast<std::size_t>((k * h + r) * w + c)] == 1;
            total += got;
            const std::size_t i = static_cast<std::size_t>(k) / ny, j = static_cast<std::size_t>(k) % ny;
            bad_cell += got != axis_aligned_rule(g, r, c, xs[i], xs[i + 1], ys[j], ys[j + 1]);
          }
          bad_sum += total != 1;
        }
      CHECK(bad_sum == 0);
      CHECK(bad_cell == 0);
    }
    // Count the pixel centres that lie exactly on some cut (the interesting ones).
    for (std::int64_t r = 0; r < h; ++r)
      for (std::int64_t c = 0; c < w; ++c) {
        const long double X = x0 + (c + 0.5L) * sx, Y = y0 + h * sy - (r + 0.5L) * sy;
        on_centre_edges += std::count(xs.begin(), xs.end(), X) + std::count(ys.begin(), ys.end(), Y) > 0;
      }
  }
  CHECK(on_centre_edges > 1000);
}

TEMPLATE_TEST_CASE("render_boxes zeroes the output and writes 1, true or 1.0", "[raster]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> g(4, 4, T(0), T(4), T(0), T(4));
  const std::vector<planview::Box<T>> boxes{{T(1), T(3), T(0), T(2), T(2)}};  // X [0, 2], Y [2, 4]
  const std::vector<std::int32_t> classes{1};
  // Channel 1, rows 0..1, columns 0..1.
  auto expect = [](int k, int r, int c) { return k == 1 && r < 2 && c < 2; };
  std::vector<std::uint8_t> u8(32, 7);
  planview::render_boxes(boxes, classes, g, 2, u8.data());
  std::vector<float> f32(32, -3.5f);
  planview::render_boxes(boxes, classes, g, 2, f32.data());
  std::vector<double> f64(32, 99.0);
  planview::render_boxes(boxes, classes, g, 2, f64.data());
  bool b8[32];
  std::fill(b8, b8 + 32, true);
  planview::render_boxes(boxes, classes, g, 2, b8);
  for (int k = 0; k < 2; ++k)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        const int i = (k * 4 + r) * 4 + c;
        INFO("channel " << k << " pixel " << r << ", " << c);
        CHECK(u8[i] == (expect(k, r, c) ? 1 : 0));
        CHECK(f32[i] == (expect(k, r, c) ? 1.0f : 0.0f));
        CHECK(f64[i] == (expect(k, r, c) ? 1.0 : 0.0));
        CHECK(b8[i] == expect(k, r, c));
      }
  // No boxes at all: everything zeroed, null pointers allowed with n == 0.
  std::fill(u8.begin(), u8.end(), 7);
  planview::render_boxes(static_cast<const T*>(nullptr), static_cast<const std::int32_t*>(nullptr), 0, g, 2, u8.data());
  CHECK(std::count(u8.begin(), u8.end(), 0) == 32);
}

TEMPLATE_TEST_CASE("render_boxes on grids with extremely small pixels", "[raster]", float, double) {
  // Regression: 1 / a overflowed for a subnormal slab coefficient and filled whole
  // rows. A square box two pixels wide centred on a 4 x 4 grid covers its central
  // 2 x 2 pixels (centres 1.5 and 2.5 px from the edge, the box's edges at
  // 1 and 3 px), whatever the pixel size. With pixels of 1e-20 m (float) or 1e-300 m
  // (double), a yaw near 0 or pi/2 makes setup_box_spans' a = ux * sx subnormal while
  // above the parallel threshold |b| * 1e-20; 1 / a overflows to infinity, and the
  // NaN limits that follow fill whole rows.
  using T = TestType;
  const T px = std::is_same<T, float>::value ? T(1e-20) : T(1e-300);
  for (const T scale : {T(1), px}) {
    for (const T yaw : {T(0), T(1e-19), T(-1e-19), T(kPi / 2), T(kPi), T(0.3)}) {
      const planview::PlanGrid<T> g(4, 4, T(0), T(4) * scale, T(0), T(4) * scale);
      INFO(describe(g) << " yaw " << yaw);
      const std::vector<planview::Box<T>> box{{T(2) * scale, T(2) * scale, yaw, T(2) * scale, T(2) * scale}};
      std::vector<std::uint8_t> out(16, 9);
      planview::render_boxes(box, std::vector<std::int32_t>{0}, g, 1, out.data());
      if (yaw == T(0.3)) {  // turned 17 degrees, the box still covers the four central centres only
        CHECK(count_ones(out.begin(), out.end()) == 4);
        continue;
      }
      const std::vector<std::uint8_t> want{0, 0, 0, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0};
      CHECK(out == want);
    }
  }
}
