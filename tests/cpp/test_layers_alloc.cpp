// Map layers without heap allocation: draw_polyline and draw_polyline's checks allocate
// nothing; fill_polygon and fill_polygon_coverage allocate nothing once their scratch has
// grown to the polygon (reused across calls). This executable links
// allocation_counter.cpp, whose global operator new counts allocations around the calls.
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"

using pvtest::allocation_count;

TEMPLATE_TEST_CASE("layers: polygons and polylines make no heap allocation", "[layers][alloc]", float, double) {
  using T = TestType;
  const planview::PlanGrid<T> grid;  // 512 x 512
  // A concave star of 40 vertices crossing the grid's edge, and a zigzag polyline.
  std::vector<T> star, line;
  for (int i = 0; i < 40; ++i) {
    const double a = i * 2 * 3.141592653589793 / 40, r = i % 2 ? 12.0 : 30.0;
    star.push_back(T(20 + r * std::cos(a)));
    star.push_back(T(40 + r * std::sin(a)));
  }
  for (int i = 0; i < 30; ++i) {
    line.push_back(T(-35 + 2.5 * i));
    line.push_back(T(i % 2 ? 10 : 50));
  }
  std::vector<float> values(30);
  for (int i = 0; i < 30; ++i) values[static_cast<std::size_t>(i)] = float(i + 1) / 30.0f;
  std::vector<float> out(static_cast<std::size_t>(grid.num_pixels()), 0.0f);
  planview::PolygonScratch scratch;
  // Grow the scratch once (coverage needs the most), then every call is allocation-free.
  planview::fill_polygon_coverage(star.data(), 40, grid, 1.0, out.data(), scratch);
  planview::draw_polyline_coverage(line.data(), static_cast<const double*>(nullptr), 30, T(0.5), grid, 1.0, out.data(),
                                   scratch);
  const long before = allocation_count();
  for (int k = 0; k < 3; ++k) {
    planview::fill_polygon(star.data(), 40, grid, 1.0f, out.data(), scratch);
    planview::fill_polygon_coverage(star.data(), 40, grid, 0.5, out.data(), scratch);
    planview::fill_polygon(star.data(), 20, grid, 1.0f, out.data(), scratch);  // a smaller one
    planview::draw_polyline(line.data(), 30, T(0.4), grid, 1.0f, out.data());
    planview::draw_polyline(line.data(), values.data(), 30, T(0.4), grid, out.data());
    planview::draw_polyline_coverage(line.data(), static_cast<const double*>(nullptr), 30, T(0.4), grid, 1.0,
                                     out.data(), scratch);
  }
  CHECK(allocation_count() == before);
  // The counter sees allocations: a fresh scratch must grow.
  planview::PolygonScratch fresh;
  planview::fill_polygon(star.data(), 40, grid, 1.0f, out.data(), fresh);
  CHECK(allocation_count() > before);
  double total = 0;
  for (float x : out) total += x;
  CHECK(total > 1000);  // something was drawn
}
