// Per-box values (raster/values.hpp): hand-worked composites and the preconditions.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "planview/raster/values.hpp"

namespace {

// Two 4 m squares on an 8 x 8 grid of 1 m pixels over [0, 8) x [0, 8): the first covers
// columns 1..4, the second 3..6, both rows 2..5 (Y in [2, 6]; centres 5.5 .. 2.5).
template <typename T, typename Out>
std::array<Out, 64> render_pair(const std::vector<double>& values, planview::ValueCombine combine) {
  const planview::PlanGrid<T> grid(8, 8, T(0), T(8), T(0), T(8));
  const T boxes[10] = {T(3), T(4), T(0), T(4), T(4), T(5), T(4), T(0), T(4), T(4)};
  const std::int32_t classes[2] = {0, 0};
  std::array<Out, 64> out;  // std::array, not std::vector: vector<bool> has no data()
  out.fill(Out(9));
  planview::render_box_values(boxes, classes, values.data(), 2, grid, 1, out.data(), combine);
  return out;
}

template <typename Out>
std::array<Out, 64> expected_pair(Out left, Out overlap, Out right) {
  std::array<Out, 64> want;
  want.fill(Out(0));
  for (int r = 2; r < 6; ++r) {
    for (int c = 1; c < 3; ++c) want[r * 8 + c] = left;
    for (int c = 3; c < 5; ++c) want[r * 8 + c] = overlap;
    for (int c = 5; c < 7; ++c) want[r * 8 + c] = right;
  }
  return want;
}

}  // namespace

TEMPLATE_TEST_CASE("per-box values composite by max and by overwrite in input order", "[values]", float, double) {
  using T = TestType;
  using planview::ValueCombine;
  CHECK(render_pair<T, float>({7, 5}, ValueCombine::max) == expected_pair<float>(7, 7, 5));
  CHECK(render_pair<T, float>({2, 5}, ValueCombine::max) == expected_pair<float>(2, 5, 5));
  CHECK(render_pair<T, float>({7, 5}, ValueCombine::overwrite) == expected_pair<float>(7, 5, 5));
  CHECK(render_pair<T, std::uint8_t>({5, 7}, ValueCombine::overwrite) == expected_pair<std::uint8_t>(5, 7, 7));
  CHECK(render_pair<T, double>({-1, 3.25}, ValueCombine::max) == expected_pair<double>(0, 3.25, 3.25));
  CHECK(render_pair<T, bool>({1, 0}, ValueCombine::overwrite) == expected_pair<bool>(true, false, false));
}

TEMPLATE_TEST_CASE("per-box values that do not fit the output are refused before any write", "[values]", float,
                   double) {
  using T = TestType;
  const planview::PlanGrid<T> grid(4, 4, T(0), T(4), T(0), T(4));
  const T boxes[5] = {T(2), T(2), T(0), T(2), T(2)};
  const std::int32_t classes[1] = {0};
  auto refused = [&](double v, auto sentinel) {
    std::array<decltype(sentinel), 16> out;
    out.fill(sentinel);
    const double values[1] = {v};
    bool threw = false;
    try {
      planview::render_box_values(boxes, classes, values, 1, grid, 1, out.data());
    } catch (const std::invalid_argument& e) {
      threw = std::string(e.what()).rfind("values:", 0) == 0;
    }
    std::array<decltype(sentinel), 16> untouched;
    untouched.fill(sentinel);
    return threw && out == untouched;
  };
  CHECK(refused(256.0, std::uint8_t(3)));
  CHECK(refused(-1.0, std::uint8_t(3)));
  CHECK(refused(1.5, std::uint8_t(3)));
  CHECK(refused(2.0, false));
  CHECK(refused(std::numeric_limits<double>::quiet_NaN(), 3.0f));
  CHECK(refused(std::numeric_limits<double>::infinity(), 3.0));
  CHECK(refused(1e39, 3.0f));
  CHECK_FALSE(refused(255.0, std::uint8_t(3)));
  CHECK_FALSE(refused(1e39, 3.0));
}
