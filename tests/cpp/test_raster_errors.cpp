// The rasterizer's preconditions: check_render_args throws std::invalid_argument
// naming the argument, and every entry point (each backend, the default dispatch,
// the reference, render_batch) throws it before writing anything.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "raster_helpers.hpp"

using namespace pvtest;

namespace {
/// Every entry point with the given (bad) arguments on sentinel-filled outputs: each must
/// throw std::invalid_argument naming `needle` and leave the output as it was.
template <typename T, typename Out>
void expect_rejected_one(const T* boxes, const std::int32_t* classes, std::size_t n, const planview::PlanGrid<T>& g,
                         int num_classes, std::size_t out_size, const std::string& needle) {
  for (int way = 0; way < num_render_ways(); ++way) {
    INFO(render_way_name(way));
    Buffer<Out> out(out_size + 2, sentinel<Out>());
    require_invalid_argument([&] { render_way(way, boxes, classes, n, g, num_classes, out.begin() + 1); }, needle);
    CHECK(all_sentinel(out));
  }
  // render_batch with every box in frame 0 of a batch of 2.
  const std::vector<std::int64_t> frames(n, 0);
  Buffer<Out> out(out_size + 2, sentinel<Out>());
  INFO("render_batch");
  require_invalid_argument(
      [&] { planview::render_batch(boxes, classes, frames.data(), n, 2, g, num_classes, out.begin() + 1, 2); }, needle);
  CHECK(all_sentinel(out));
}

template <typename T>
void expect_rejected(const std::vector<T>& boxes, const std::vector<std::int32_t>& classes,
                     const planview::PlanGrid<T>& g, int num_classes, const std::string& needle) {
  const std::size_t n = classes.size();
  require_invalid_argument([&] { planview::check_render_args(boxes.data(), classes.data(), n, g, num_classes); },
                           needle);
  // A small output whatever the arguments say (nothing may be written anyway).
  const std::size_t size = 256;
  expect_rejected_one<T, std::uint8_t>(boxes.data(), classes.data(), n, g, num_classes, size, needle);
  expect_rejected_one<T, bool>(boxes.data(), classes.data(), n, g, num_classes, size, needle);
  expect_rejected_one<T, float>(boxes.data(), classes.data(), n, g, num_classes, size, needle);
  expect_rejected_one<T, double>(boxes.data(), classes.data(), n, g, num_classes, size, needle);
}
}  // namespace

TEMPLATE_TEST_CASE("check_render_args and render_boxes reject bad input and write nothing", "[raster][errors]", float,
                   double) {
  using T = TestType;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const planview::PlanGrid<T> g(4, 4, T(0), T(4), T(0), T(4));
  const std::vector<T> good{T(1), T(1), T(0), T(1), T(1), T(2), T(2), T(0.5), T(1), T(2), T(3), T(3), T(1), T(2), T(2)};
  const std::vector<std::int32_t> cls{0, 1, 2};
  CHECK_NOTHROW(planview::check_render_args(good.data(), cls.data(), 3, g, 3));

  SECTION("non-finite box values, in every field, naming the row") {
    for (int field = 0; field < 5; ++field)
      for (T bad : {nan, inf, -inf}) {
        std::vector<T> b = good;
        b[5 + field] = bad;
        INFO("field " << field << " value " << bad);
        expect_rejected(b, cls, g, 3, "boxes: row 1");
      }
  }
  SECTION("non-positive lengths and widths") {
    for (int field : {3, 4})
      for (T bad : {T(0), T(-0.0), T(-1), -std::numeric_limits<T>::denorm_min(), -inf}) {
        std::vector<T> b = good;
        b[10 + field] = bad;
        INFO("field " << field << " value " << bad);
        expect_rejected(b, cls, g, 3, "boxes: row 2");
      }
  }
  SECTION("class ids outside [0, num_classes)") {
    for (std::int32_t bad : {std::int32_t(-1), std::int32_t(3), std::int32_t(4),
                             std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()}) {
      std::vector<std::int32_t> c = cls;
      c[2] = bad;
      INFO("class " << bad);
      expect_rejected(good, c, g, 3, "classes");
    }
    // Valid ids for one class count are invalid for a smaller one.
    expect_rejected(good, cls, g, 2, "classes");
  }
  SECTION("num_classes < 1 or absurdly large") {
    for (int bad : {0, -1, std::numeric_limits<int>::min(), (1 << 20) + 1, std::numeric_limits<int>::max()}) {
      INFO("num_classes " << bad);
      expect_rejected(good, std::vector<std::int32_t>{0, 0, 0}, g, bad, "num_classes");
    }
  }
  SECTION("null pointers with n > 0") {
    const T* no_boxes = nullptr;
    const std::int32_t* no_classes = nullptr;
    require_invalid_argument([&] { planview::check_render_args(no_boxes, cls.data(), 3, g, 3); }, "boxes");
    require_invalid_argument([&] { planview::check_render_args(good.data(), no_classes, 3, g, 3); }, "boxes");
    expect_rejected_one<T, std::uint8_t>(no_boxes, cls.data(), 3, g, 3, 64, "boxes");
    expect_rejected_one<T, float>(good.data(), no_classes, 3, g, 3, 64, "boxes");
  }
  SECTION("an invalid grid") {
    planview::PlanGrid<T> bad = g;
    bad.height = 0;
    expect_rejected(good, cls, bad, 3, "size");
    bad = g;
    bad.x1 = bad.x0;
    expect_rejected(good, cls, bad, 3, "x_range");
    bad = g;
    bad.y1 = nan;
    expect_rejected(good, cls, bad, 3, "y_range");
    bad = g;
    bad.width = std::int64_t(1) << 40;
    expect_rejected(good, cls, bad, 3, "size");
  }
  SECTION("the vector overload: classes of another size") {
    const std::vector<planview::Box<T>> boxes{{T(1), T(1), T(0), T(1), T(1)}};
    std::vector<std::uint8_t> out(16, 7);
    require_invalid_argument(
        [&] {
          planview::render_boxes(boxes, std::vector<std::int32_t>{0, 0}, g, 1, out.data());
        },
        "classes");
    require_invalid_argument([&] { planview::render_boxes(boxes, std::vector<std::int32_t>{}, g, 1, out.data()); },
                             "classes");
    CHECK(std::count(out.begin(), out.end(), 7) == 16);
  }
  SECTION("the largest num_classes is accepted") {
    const planview::PlanGrid<T> tiny(1, 1, T(0), T(1), T(0), T(1));
    CHECK_NOTHROW(planview::check_render_args(good.data(), cls.data(), 3, tiny, 1 << 20));
  }
}

TEST_CASE("render_boxes rejects an unsupported backend and writes nothing", "[raster][errors][simd]") {
  const planview::PlanGridd g(4, 4, 0, 4, 0, 4);
  const double box[5] = {1, 1, 0, 1, 1};
  const std::int32_t cls = 0;
  std::vector<std::uint8_t> out(16, 7);
  // Values outside the enum, and the other architecture's backends.
  std::vector<int> bad = {-1, 5, 99};
  for (planview::SimdBackend b : planview::all_simd_backends)
    if (!planview::simd_backend_supported(b)) bad.push_back(int(b));
  CHECK(bad.size() >= 4);  // x86-64 lacks neon, AArch64 the x86 backends
  for (int b : bad) {
    INFO("backend " << b);
    require_invalid_argument([&] { planview::render_boxes(planview::SimdBackend(b), box, &cls, 1, g, 1, out.data()); },
                             "backend");
  }
  CHECK(std::count(out.begin(), out.end(), 7) == 16);
}
