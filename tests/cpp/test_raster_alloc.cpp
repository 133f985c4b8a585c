// render_boxes and render_coverage (the pointer overloads) make no heap allocation: this executable
// links allocation_counter.cpp, whose global operator new counts allocations around the call.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "planview/raster/coverage.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/render.hpp"

using pvtest::allocation_count;

TEMPLATE_TEST_CASE("render_boxes makes no heap allocation", "[raster][alloc]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> grid;
  std::vector<T> boxes;
  std::vector<std::int32_t> classes;
  for (int i = 0; i < 200; ++i) {
    // Inside, crossing the edges, far outside, larger than the grid, rotated.
    boxes.insert(boxes.end(), {T(-40 + 0.4 * i), T(-5 + 0.37 * i), T(0.05 * i), T(1 + (i % 7)), T(0.5 + (i % 3))});
    classes.push_back(i % 3);
  }
  boxes.insert(boxes.end(), {T(0), T(32), T(0.3), T(500), T(500)});
  classes.push_back(1);
  std::vector<std::uint8_t> out8(static_cast<std::size_t>(3 * grid.num_pixels()));
  std::vector<float> outf(out8.size());
  const std::vector<planview::SimdBackend> backends = planview::supported_simd_backends();
  (void)planview::simd_backend();  // the dispatch state's one-time initialisation
  const long before = allocation_count();
  planview::render_boxes(boxes.data(), classes.data(), classes.size(), grid, 3, out8.data());
  planview::render_boxes(boxes.data(), classes.data(), classes.size(), grid, 3, outf.data());
  for (planview::SimdBackend b : backends)
    planview::render_boxes(b, boxes.data(), classes.data(), classes.size(), grid, 3, out8.data());
  const long after = allocation_count();
  CHECK(after - before == 0);
  // The counter works: a vector allocates.
  const long v0 = allocation_count();
  std::vector<int> probe(10);
  CHECK(allocation_count() - v0 >= 1);
  CHECK(out8[static_cast<std::size_t>(grid.num_pixels())] <= 1);  // keep the renders observable
  CHECK(std::count(out8.begin(), out8.end(), std::uint8_t(1)) > 1000);
}

TEMPLATE_TEST_CASE("render_coverage makes no heap allocation", "[coverage][alloc]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> grid;
  std::vector<T> boxes;
  std::vector<std::int32_t> classes;
  for (int i = 0; i < 200; ++i) {  // more than the 128 boxes set up once
    boxes.insert(boxes.end(), {T(-40 + 0.4 * i), T(-5 + 0.37 * i), T(0.05 * i), T(1 + (i % 7)), T(0.5 + (i % 3))});
    classes.push_back(i % 3);
  }
  boxes.insert(boxes.end(), {T(0), T(32), T(0.3), T(500), T(500)});
  classes.push_back(1);
  std::vector<std::uint8_t> out8(static_cast<std::size_t>(3 * grid.num_pixels()));
  std::vector<float> outf(out8.size());
  std::vector<double> outd(out8.size());
  const long before = allocation_count();
  for (planview::CoverageCombine combine : {planview::CoverageCombine::sum, planview::CoverageCombine::max}) {
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, out8.data(), combine);
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, outf.data(), combine);
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, outd.data(), combine);
  }
  const long after = allocation_count();
  CHECK(after - before == 0);
  CHECK(std::count(out8.begin(), out8.end(), std::uint8_t(255)) > 1000);  // keep the renders observable
  CHECK(std::count(outf.begin(), outf.end(), 1.0f) > 1000);
}

TEMPLATE_TEST_CASE("render_boxes and render_coverage with ego_heading allocate once per call", "[raster][alloc][views]",
                   float, double) {
  using T = TestType;
  const planview::PlanGrid<T> grid(256, 256, T(-32), T(32), T(-32), T(32), T(0.8));
  std::vector<T> boxes;
  std::vector<std::int32_t> classes;
  for (int i = 0; i < 300; ++i) {
    boxes.insert(boxes.end(), {T(-30 + 0.2 * i), T(-20 + 0.13 * i), T(0.05 * i), T(1 + (i % 7)), T(0.5 + (i % 3))});
    classes.push_back(i % 2);
  }
  const std::size_t n = classes.size();
  std::vector<std::uint8_t> out8(static_cast<std::size_t>(2 * grid.num_pixels()));
  std::vector<float> outf(out8.size());
  long before = allocation_count();
  planview::render_boxes(boxes.data(), classes.data(), n, grid, 2, out8.data());
  CHECK(allocation_count() - before == 1);  // the turned boxes
  before = allocation_count();
  planview::render_coverage(boxes.data(), classes.data(), n, grid, 2, outf.data());
  CHECK(allocation_count() - before == 1);
  CHECK(std::count(out8.begin(), out8.end(), std::uint8_t(1)) > 1000);
}
