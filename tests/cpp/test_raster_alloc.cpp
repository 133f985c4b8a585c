// render_boxes and render_coverage (the pointer overloads) make no heap allocation: this executable
// replaces the global operator new to count allocations around the call.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/coverage.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/render.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t align) {
  ++g_allocations;
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
  planview::render_boxes(boxes.data(), classes.data(), classes.size(), grid, 3, out8.data());
  planview::render_boxes(boxes.data(), classes.data(), classes.size(), grid, 3, outf.data());
  for (planview::SimdBackend b : backends)
    planview::render_boxes(b, boxes.data(), classes.data(), classes.size(), grid, 3, out8.data());
  const long after = g_allocations.load();
  CHECK(after - before == 0);
  // The counter works: a vector allocates.
  const long v0 = g_allocations.load();
  std::vector<int> probe(10);
  CHECK(g_allocations.load() - v0 >= 1);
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
  const long before = g_allocations.load();
  for (planview::CoverageCombine combine : {planview::CoverageCombine::sum, planview::CoverageCombine::max}) {
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, out8.data(), combine);
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, outf.data(), combine);
    planview::render_coverage(boxes.data(), classes.data(), classes.size(), grid, 3, outd.data(), combine);
  }
  const long after = g_allocations.load();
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
  long before = g_allocations.load();
  planview::render_boxes(boxes.data(), classes.data(), n, grid, 2, out8.data());
  CHECK(g_allocations.load() - before == 1);  // the turned boxes
  before = g_allocations.load();
  planview::render_coverage(boxes.data(), classes.data(), n, grid, 2, outf.data());
  CHECK(g_allocations.load() - before == 1);
  CHECK(std::count(out8.begin(), out8.end(), std::uint8_t(1)) > 1000);
}
