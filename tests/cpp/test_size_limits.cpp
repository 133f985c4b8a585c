// Sizes and offsets at their edges: the largest accepted grids, channel counts and batches
// against the first refused ones (checked without allocating the outputs), the bit fields
// of the sort keys at their limits, grids one pixel wide or high, and boxes whose pixel
// coordinates lie far beyond the int64 range. Expected values are derived by hand.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/metrics.hpp"
#include "planview/raster/batch.hpp"
#include "planview/raster/coverage.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/front_depth.hpp"
#include "planview/raster/render.hpp"
#include "planview/raster/values.hpp"
#include "test_support.hpp"

namespace {

using pvtest::require_invalid_argument;

constexpr std::int64_t kMaxPixels = (std::int64_t(1) << 31) - 1;  // written out, not planview's constant
constexpr std::int64_t kMaxClasses = std::int64_t(1) << 20;

}  // namespace

TEST_CASE("the size limits are the documented numbers", "[limits]") {
  CHECK(planview::max_pixels_per_channel == kMaxPixels);
  if (sizeof(std::ptrdiff_t) == 8) CHECK(planview::max_batch_elements == (std::int64_t(1) << 60) - 1);
}

TEMPLATE_TEST_CASE("the largest channels and channel counts pass the checks without overflow", "[limits]", float,
                   double) {
  using T = TestType;
  const T* no_boxes = nullptr;
  const std::int32_t* no_classes = nullptr;
  // C x H x W = 2^20 x (2^31 - 1), about 2^51 elements: valid arguments (nothing is rendered).
  for (const auto& hw : {std::pair<std::int64_t, std::int64_t>{1, kMaxPixels}, {kMaxPixels, 1}, {46340, 46340}}) {
    INFO(hw.first << " x " << hw.second);
    const planview::PlanGrid<T> g(hw.first, hw.second, T(0), T(hw.second), T(0), T(hw.first));  // 1 m pixels
    CHECK(g.num_pixels() == hw.first * hw.second);
    CHECK_NOTHROW(planview::check_render_args(no_boxes, no_classes, 0, g, int(kMaxClasses)));
  }
  // One pixel more per channel, and products that would overflow int64, are refused.
  for (const auto& hw : {std::pair<std::int64_t, std::int64_t>{1, kMaxPixels + 1},
                         {kMaxPixels + 1, 1},
                         {46341, 46341},
                         {std::int64_t(1) << 32, std::int64_t(1) << 32},
                         {std::numeric_limits<std::int64_t>::max(), 2}}) {
    INFO(hw.first << " x " << hw.second);
    planview::PlanGrid<T> g;
    g.height = hw.first;
    g.width = hw.second;
    require_invalid_argument([&] { planview::check_render_args(no_boxes, no_classes, 0, g, 1); }, "size");
  }
}

TEST_CASE("render_batch refuses B x C x H x W beyond max_batch_elements before it allocates or writes",
          "[limits][batch]") {
  if (sizeof(std::ptrdiff_t) != 8) return;  // the numbers below are those of 64-bit platforms
  const double* no_boxes = nullptr;
  const std::int32_t* no_classes = nullptr;
  const std::int64_t* no_frames = nullptr;
  const planview::PlanGridd widest(1, kMaxPixels, 0, double(kMaxPixels), 0, 1);  // 1 m pixels
  // (2^31 - 1) frames of 2^20 x (2^31 - 1): about 2^82 elements. Regression: this passed the
  // checks, and frame f's offset f * C * H * W overflowed int64.
  require_invalid_argument(
      [&] {
        planview::check_render_batch_args(no_boxes, no_classes, no_frames, 0, kMaxPixels, widest, int(kMaxClasses));
      },
      "batch_size");
  std::uint8_t* no_out = nullptr;  // refused before the buffer is touched (or index vectors allocated)
  require_invalid_argument(
      [&] { planview::render_batch(no_boxes, no_classes, no_frames, 0, kMaxPixels, widest, int(kMaxClasses), no_out); },
      "batch_size");
  // 2^29 frames of 1 x (2^31 - 1) = 2^60 - 2^29 elements is the largest such batch accepted;
  // one frame more (2^60 + 2^31 - 2^29 - 1 elements) is over 2^60 - 1.
  const std::int64_t frames = std::int64_t(1) << 29;
  CHECK_NOTHROW(planview::check_render_batch_args(no_boxes, no_classes, no_frames, 0, frames, widest, 1));
  require_invalid_argument(
      [&] { planview::check_render_batch_args(no_boxes, no_classes, no_frames, 0, frames + 1, widest, 1); },
      "max_batch_elements");
  // 2^20 channels on a 1 x 2^10 grid: 2^30 elements per frame; 2^30 - 1 frames fit, 2^30
  // frames (exactly 2^60 elements) do not.
  const planview::PlanGridd small(1, 1024, 0, 1024, 0, 1);
  CHECK_NOTHROW(planview::check_render_batch_args(no_boxes, no_classes, no_frames, 0, (std::int64_t(1) << 30) - 1,
                                                  small, int(kMaxClasses)));
  require_invalid_argument(
      [&] {
        planview::check_render_batch_args(no_boxes, no_classes, no_frames, 0, std::int64_t(1) << 30, small,
                                          int(kMaxClasses));
      },
      "batch_size");
}

TEST_CASE("front-view depth sizes at the pixel limit", "[limits][front_depth]") {
  const double* none = nullptr;
  CHECK_NOTHROW(planview::check_front_depth_args(none, none, 0, 1, kMaxPixels, 0.0));
  CHECK_NOTHROW(planview::check_front_depth_args(none, none, 0, kMaxPixels, 1, 0.0));
  for (const auto& hw : {std::pair<std::int64_t, std::int64_t>{1, kMaxPixels + 1},
                         {kMaxPixels + 1, 1},
                         {46341, 46341},
                         {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max()}}) {
    INFO(hw.first << " x " << hw.second);
    require_invalid_argument([&] { planview::check_front_depth_args(none, none, 0, hw.first, hw.second, 0.0); },
                             "size");
  }
}

TEST_CASE("sort keys at their limits: the last of 2^20 classes, the last slot of a chunk", "[limits][raster]") {
  // Classes: a 2 x 1 grid over X [0, 1), Y [0, 2) with 2^20 channels (2 MB). Pixel row 0 is
  // Y in (1, 2], row 1 is Y in (0, 1]; a unit box centred at (0.5, 0.5) covers row 1 exactly,
  // one at (0.5, 1.5) row 0, and a 1 x 2 box at (0.5, 1) both.
  const planview::PlanGridd grid(2, 1, 0, 1, 0, 2);
  const std::vector<double> boxes = {0.5, 0.5, 0, 1, 1, 0.5, 1.5, 0, 1, 1, 0.5, 1.0, 0, 2, 1};
  const std::vector<std::int32_t> classes = {std::int32_t(kMaxClasses - 1), 0, std::int32_t(kMaxClasses / 2)};
  const std::size_t total = std::size_t(2 * kMaxClasses);
  const std::vector<std::size_t> expected_set = {0, std::size_t(kMaxClasses), std::size_t(kMaxClasses + 1),
                                                 std::size_t(2 * (kMaxClasses - 1) + 1)};
  for (planview::SimdBackend backend : planview::supported_simd_backends()) {
    INFO("backend " << planview::simd_backend_name(backend));
    std::vector<std::uint8_t> out(total, 7);
    planview::render_boxes(backend, boxes.data(), classes.data(), 3, grid, int(kMaxClasses), out.data());
    std::size_t set = 0;
    for (std::uint8_t v : out) set += v;
    CHECK(set == expected_set.size());
    for (std::size_t k : expected_set) CHECK(out[k] == 1);
  }
  std::vector<double> coverage(total, -1.0);
  planview::render_coverage(boxes.data(), classes.data(), 3, grid, int(kMaxClasses), coverage.data());
  double sum = 0;
  for (double v : coverage) sum += v;
  CHECK(sum == Approx(4.0).epsilon(1e-12));
  for (std::size_t k : expected_set) CHECK(coverage[k] == Approx(1.0).epsilon(1e-12));

  // Slots: 300 unit boxes on a 1 x 300 grid, box k on column k in class k % 3: the head chunks
  // (256 boxes in binary mode, 128 in coverage mode) fill every slot, the rest are drawn after.
  const planview::PlanGridd row(1, 300, 0, 300, 0, 1);
  std::vector<double> unit;
  std::vector<std::int32_t> ids;
  for (int k = 299; k >= 0; --k) {  // in reverse, so that the sort has work to do
    unit.insert(unit.end(), {k + 0.5, 0.5, 0, 1, 1});
    ids.push_back(k % 3);
  }
  std::vector<std::uint8_t> binary(900, 7);
  planview::render_boxes(unit.data(), ids.data(), 300, row, 3, binary.data());
  std::vector<float> cov(900, -1.0f);
  planview::render_coverage(unit.data(), ids.data(), 300, row, 3, cov.data());
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 300; ++k) {
      INFO("channel " << c << " column " << k);
      CHECK(int(binary[std::size_t(300 * c + k)]) == int(k % 3 == c));
      CHECK(cov[std::size_t(300 * c + k)] == Approx(k % 3 == c ? 1.0 : 0.0).margin(1e-6));
    }
}

TEMPLATE_TEST_CASE("grids one pixel high, one pixel wide and 1 x 1", "[limits][raster]", float, double) {
  using T = TestType;
  // 1 x 16 over X [0, 16), Y [0, 1): the box X in [4, 6.5], Y in [0, 1] (yaw 0: length along Y)
  // contains the centres 4.5 and 5.5; 6.5 lies on its right edge (excluded). Coverage: 1, 1, 0.5.
  {
    const planview::PlanGrid<T> g(1, 16, T(0), T(16), T(0), T(1));
    const T box[5] = {T(5.25), T(0.5), T(0), T(1), T(2.5)};
    const std::int32_t cls = 0;
    std::vector<std::uint8_t> out(16, 7);
    planview::render_boxes(box, &cls, 1, g, 1, out.data());
    std::vector<double> cov(16, -1.0);
    planview::render_coverage(box, &cls, 1, g, 1, cov.data());
    for (int c = 0; c < 16; ++c) {
      INFO("column " << c);
      CHECK(int(out[std::size_t(c)]) == int(c == 4 || c == 5));
      CHECK(cov[std::size_t(c)] == Approx(c == 4 || c == 5 ? 1.0 : c == 6 ? 0.5 : 0.0).margin(1e-6));
    }
  }
  // 16 x 1 over X [0, 1), Y [0, 16): the box Y in [4, 6.5]. Row r's centre is Y = 15.5 - r:
  // rows 9 (6.5, on the top edge: included), 10 and 11. Coverage of rows 9, 10, 11: 0.5, 1, 1.
  {
    const planview::PlanGrid<T> g(16, 1, T(0), T(1), T(0), T(16));
    const T box[5] = {T(0.5), T(5.25), T(0), T(2.5), T(1)};
    const std::int32_t cls = 0;
    std::vector<std::uint8_t> out(16, 7);
    planview::render_boxes(box, &cls, 1, g, 1, out.data());
    std::vector<std::uint8_t> cov8(16, 7);
    planview::render_coverage(box, &cls, 1, g, 1, cov8.data());
    for (int r = 0; r < 16; ++r) {
      INFO("row " << r);
      CHECK(int(out[std::size_t(r)]) == int(r >= 9 && r <= 11));
      CHECK(int(cov8[std::size_t(r)]) == (r == 9 ? 128 : r == 10 || r == 11 ? 255 : 0));  // round(255 / 2) = 128
    }
  }
  // 1 x 1: a box around the centre, one beside it, one covering a quarter of the pixel.
  {
    const planview::PlanGrid<T> g(1, 1, T(0), T(1), T(0), T(1));
    const T boxes[15] = {T(0.5), T(0.5), T(0.3),  T(0.2),  T(0.2), T(1.5), T(0.5), T(0),
                         T(1),   T(1),   T(0.25), T(0.25), T(0),   T(0.5), T(0.5)};
    const std::int32_t cls[3] = {0, 1, 2};
    std::uint8_t out[3] = {7, 7, 7};
    planview::render_boxes(boxes, cls, 3, g, 3, out);
    CHECK((int(out[0]) == 1 && int(out[1]) == 0 && int(out[2]) == 0));
    double cov[3] = {-1, -1, -1};
    planview::render_coverage(boxes, cls, 3, g, 3, cov);
    CHECK(cov[0] == Approx(0.04).epsilon(1e-5));
    CHECK(cov[1] == Approx(0.0).margin(1e-12));
    CHECK(cov[2] == Approx(0.25).epsilon(1e-5));
  }
}

TEMPLATE_TEST_CASE("boxes whose pixel coordinates are far beyond the int64 range", "[limits][raster]", float, double) {
  using T = TestType;
  // 1e30 m (float) and 1e300 m (double) are about 1e30 and 1e300 pixels away on a 1 m grid,
  // far beyond 2^63; the largest finite sizes too.
  const T huge = std::is_same<T, float>::value ? T(1e30) : T(1e300);
  const T top = std::numeric_limits<T>::max();
  const planview::PlanGrid<T> g(16, 16, T(0), T(16), T(0), T(16));
  // 0: far away, draws nothing. 1: a 1 m wide strip X in [7.5, 8.5] of length `huge` through
  // the grid (column 7 binary, columns 7 and 8 half covered). 2: the largest finite square
  // centred on the grid covers everything. 3: the largest length, 1 m wide, at X = 2: column 1
  // binary (centre 1.5 on the left edge), columns 1 and 2 half covered.
  const std::vector<T> boxes = {huge, huge, T(0.7), T(10), T(10), T(8), T(8), T(0), huge, T(1),
                                T(8), T(8), T(0),   top,   top,   T(2), T(8), T(0), top,  T(1)};
  const std::vector<std::int32_t> cls = {0, 1, 2, 3};
  std::vector<std::uint8_t> out(4 * 256, 7);
  planview::render_boxes(boxes.data(), cls.data(), 4, g, 4, out.data());
  std::vector<double> cov(4 * 256, -1.0);
  planview::render_coverage(boxes.data(), cls.data(), 4, g, 4, cov.data());
  std::vector<float> values(4 * 256, -1.0f);
  const float vals[4] = {5.0f, 6.0f, 7.0f, 8.0f};
  planview::render_box_values(boxes.data(), cls.data(), vals, 4, g, 4, values.data());
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c) {
      INFO("row " << r << " column " << c);
      const std::size_t p = std::size_t(16 * r + c);
      const int in[4] = {0, c == 7, 1, c == 1};
      const double area[4] = {0, c == 7 || c == 8 ? 0.5 : 0, 1, c == 1 || c == 2 ? 0.5 : 0};
      for (int k = 0; k < 4; ++k) {
        CHECK(int(out[256 * std::size_t(k) + p]) == in[k]);
        CHECK(cov[256 * std::size_t(k) + p] == Approx(area[k]).margin(1e-9));
        CHECK(values[256 * std::size_t(k) + p] == (in[k] ? vals[k] : 0.0f));
      }
    }
}

TEST_CASE("perplexity's vector overload: a class count whose product with N wraps around", "[limits][metrics]") {
  if (sizeof(std::size_t) != 8) return;
  // Regression: 4 * (2^62 + 1) = 2^64 + 4 wrapped to 4 == logits.size(), the size check passed and
  // the rows were read 2^62 + 1 values apart, far outside the 4 logits.
  const std::size_t k = (std::size_t(1) << 62) + 1;
  const std::vector<double> logits = {0, 0, 0, 0};
  const std::vector<int> targets = {0, 0, 0, 0};
  require_invalid_argument([&] { planview::perplexity(logits, k, targets); }, "logits");
  // Sizes that do match still work: 4 logits, 2 targets of 2 classes: ln 2 each.
  CHECK(planview::perplexity(logits, 2, std::vector<int>{0, 1}) == Approx(0.6931471805599453).epsilon(1e-12));
}

TEST_CASE("grids of needle-thin pixels are refused; at an aspect of 1e5, coverage stays exact",
          "[limits][grid][coverage]") {
  // Regression (fuzz/regressions/render/subnormal-pixel-width-coverage): 12 columns over
  // 7.2e-308 m make pixels 6e-309 m wide, so the 404 m tall grid is ~7e310 pixel widths tall:
  // the coverage rasterizer's pixel units overflowed to infinity and covered centres got 0.
  // Such grids are refused (pixels more than max_pixel_aspect = 1e6 times longer than wide).
  require_invalid_argument([] { planview::PlanGridd(51, 12, 0.0, 7.2467007546494243e-308, 59.984375, 464.21875); },
                           "size");
  require_invalid_argument([] { planview::PlanGridd(4, 4, 0.0, 1e-305, 0.0, 1000.0); }, "size");
  require_invalid_argument([] { planview::PlanGridd(4, 4, 0.0, 1000.0, 0.0, 1e-305); }, "size");
  // 4 x 4 over 0.01 m x 1000 m (pixels 2.5 mm x 250 m, aspect 1e5) works: a 1e144 m square over
  // it covers everything; a box X in [2.5, 7.5] mm (columns 1 and 2), Y in [450, 550] (a fifth of
  // rows 1 and 2) covers 4 x 0.2 and no pixel centre.
  const planview::PlanGridd g(4, 4, 0.0, 0.01, 0.0, 1000.0);
  const double boxes[10] = {0.0, 500.0, 0.3, 1e144, 1e144, 0.005, 500.0, 0.0, 100.0, 0.005};
  const std::int32_t cls[2] = {0, 1};
  std::vector<double> cov(32, -1.0);
  planview::render_coverage(boxes, cls, 2, g, 2, cov.data());
  std::vector<std::uint8_t> binary(32, 7);
  planview::render_boxes(boxes, cls, 2, g, 2, binary.data());
  for (int p = 0; p < 16; ++p) {
    INFO("pixel " << p);
    const int r = p / 4, c = p % 4;
    CHECK(cov[std::size_t(p)] == Approx(1.0).epsilon(1e-12));
    CHECK(int(binary[std::size_t(p)]) == 1);
    const bool part = (r == 1 || r == 2) && (c == 1 || c == 2);
    CHECK(cov[std::size_t(16 + p)] == Approx(part ? 0.2 : 0.0).margin(1e-9));
    CHECK(int(binary[std::size_t(16 + p)]) == 0);
  }
}
