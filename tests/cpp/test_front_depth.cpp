// render_front_depth (the paper's FVD baseline): hand values, a brute-force reference on
// random scenes (float and double inputs), the edge rule, clipping, and the preconditions
// (std::invalid_argument naming the argument, output untouched).
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/front_depth.hpp"
#include "test_support.hpp"

using pvtest::require_invalid_argument;

namespace {

/// Brute force from the documented rule: pixel (r, c) has centre (c + 0.5, r + 0.5), in
/// long double; box i covers it when u0 <= c + 0.5 < u1 and v0 <= r + 0.5 < v1; the
/// smallest float depth wins; uncovered pixels get the background.
template <typename T>
std::vector<float> brute_force(const std::vector<T>& boxes, const std::vector<T>& depths, std::int64_t h,
                               std::int64_t w, T background) {
  std::vector<float> img(static_cast<std::size_t>(h * w), static_cast<float>(background));
  for (std::int64_t r = 0; r < h; ++r)
    for (std::int64_t c = 0; c < w; ++c) {
      const long double cu = c + 0.5L, cv = r + 0.5L;
      bool any = false;
      float best = 0;
      for (std::size_t i = 0; i < depths.size(); ++i) {
        const long double u0 = boxes[4 * i], v0 = boxes[4 * i + 1], u1 = boxes[4 * i + 2], v1 = boxes[4 * i + 3];
        if (u0 <= cu && cu < u1 && v0 <= cv && cv < v1) {
          const float d = static_cast<float>(depths[i]);
          if (!any || d < best) best = d;
          any = true;
        }
      }
      if (any) img[static_cast<std::size_t>(r * w + c)] = best;
    }
  return img;
}

}  // namespace

TEST_CASE("render_front_depth: hand values", "[front_depth]") {
  // 4 x 5: box A (0.5, 1)-(2.5, 3) at 5 covers columns 0, 1 (centres 0.5, 1.5; 2.5 is out) and rows
  // 1, 2; box B (1.2, 0)-(10, 1.6) at 2 covers columns 1..4 and rows 0, 1; B wins at (1, 1).
  const std::vector<double> boxes = {0.5, 1, 2.5, 3, 1.2, 0, 10, 1.6};
  const std::vector<double> depths = {5.0, 2.0};
  std::vector<float> out(20, 99.0f);
  planview::render_front_depth(boxes.data(), depths.data(), 2, 4, 5, -1.0, out.data());
  const std::vector<float> expected = {-1, 2,  2,  2,  2,   //
                                       5,  2,  2,  2,  2,   //
                                       5,  5,  -1, -1, -1,  //
                                       -1, -1, -1, -1, -1};
  CHECK(out == expected);
}

TEST_CASE("render_front_depth: empty, inverted and infinite boxes", "[front_depth]") {
  const double inf = std::numeric_limits<double>::infinity();
  SECTION("inverted and zero-area boxes cover nothing") {
    const std::vector<double> boxes = {2, 0, 1, 3, 0, 2, 3, 1, 1.5, 0, 1.5, 3, 0, 0.5, 3, 0.5};
    const std::vector<double> depths = {1, 1, 1, 1};
    std::vector<float> out(9, 0.0f);
    planview::render_front_depth(boxes.data(), depths.data(), 4, 3, 3, 7.0, out.data());
    CHECK(out == std::vector<float>(9, 7.0f));
  }
  SECTION("no boxes") {
    std::vector<float> out(6, 0.0f);
    planview::render_front_depth<double>(nullptr, nullptr, 0, 2, 3, 4.5, out.data());
    CHECK(out == std::vector<float>(6, 4.5f));
  }
  SECTION("infinite and huge coordinates are clipped") {
    const std::vector<double> boxes = {-inf, -5, 1.5, inf, 2.5, -1e300, 1e300, 0.6};
    const std::vector<double> depths = {1, 2};
    std::vector<float> out(12, -3.0f);
    planview::render_front_depth(boxes.data(), depths.data(), 2, 3, 4, 0.0, out.data());
    CHECK(out == std::vector<float>{1, 0, 2, 2, 1, 0, 0, 0, 1, 0, 0, 0});
  }
}

TEMPLATE_TEST_CASE("render_front_depth: random scenes against brute force", "[front_depth]", float, double) {
  std::mt19937_64 rng(20261213);
  for (int scene = 0; scene < 200; ++scene) {
    const std::int64_t h = std::uniform_int_distribution<std::int64_t>(1, 24)(rng);
    const std::int64_t w = std::uniform_int_distribution<std::int64_t>(1, 32)(rng);
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 20)(rng);
    std::uniform_real_distribution<double> pos(-8.0, 40.0), ext(-3.0, 18.0), dep(0.2, 90.0), unit(0, 1);
    std::vector<TestType> boxes, depths;
    for (std::size_t i = 0; i < n; ++i) {
      double b[4] = {pos(rng), pos(rng), 0, 0};
      b[2] = b[0] + ext(rng);
      b[3] = b[1] + ext(rng);
      for (double& v : b)
        if (unit(rng) < 0.3) v = std::round(v) + 0.5;  // exactly on pixel centres: the edge rule
      for (double v : b) boxes.push_back(static_cast<TestType>(v));
      const double d = dep(rng);
      depths.push_back(static_cast<TestType>(unit(rng) < 0.3 ? std::round(d) + 1 : d));  // ties
    }
    const TestType bg = scene % 3 == 0 ? std::numeric_limits<TestType>::infinity() : TestType(scene % 3);
    std::vector<float> out(static_cast<std::size_t>(h * w), -42.0f);
    planview::render_front_depth(boxes.data(), depths.data(), n, h, w, bg, out.data());
    INFO("scene " << scene << ": " << h << " x " << w << ", " << n << " boxes");
    REQUIRE(out == brute_force(boxes, depths, h, w, bg));
  }
}

TEST_CASE("render_front_depth: preconditions name the argument and leave out untouched", "[front_depth]") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<double> boxes = {0, 0, 1, 1, 1, 1, 2, 2};
  std::vector<double> depths = {1, 2};
  auto expect = [&](std::int64_t h, std::int64_t w, double bg, const char* needle) {
    std::vector<float> out(16, 7.0f);
    require_invalid_argument(
        [&] { planview::render_front_depth(boxes.data(), depths.data(), 2, h, w, bg, out.data()); }, needle);
    CHECK(out == std::vector<float>(16, 7.0f));
  };
  SECTION("sizes") {
    expect(0, 4, 0.0, "size");
    expect(4, -1, 0.0, "size");
    expect(std::int64_t(1) << 16, std::int64_t(1) << 16, 0.0, "size: more than");
  }
  SECTION("background") { expect(4, 4, nan, "background"); }
  SECTION("boxes") {
    boxes[6] = nan;
    expect(4, 4, 0.0, "boxes2d: row 1 contains NaN");
  }
  SECTION("depths") {
    for (double bad : {0.0, -1.0, nan, inf}) {
      depths[1] = bad;
      expect(4, 4, 0.0, "depths: value at 1");
    }
    depths[1] = 1e300;
    expect(4, 4, 0.0, "depths: value at 1 overflows float");
  }
  SECTION("null pointers") {
    std::vector<float> out(16, 7.0f);
    require_invalid_argument(
        [&] { planview::render_front_depth<double>(nullptr, depths.data(), 2, 4, 4, 0.0, out.data()); },
        "boxes2d: null pointer");
    CHECK(out == std::vector<float>(16, 7.0f));
  }
}
