// Map layers without heap allocation: draw_polyline and draw_polyline's checks allocate
// nothing; fill_polygon and fill_polygon_coverage allocate nothing once their scratch has
// grown to the polygon (reused across calls), nor do the whole-layer calls of layers.hpp
// (world vertices with a pose included) once their LayerScratch has grown. This executable
// links allocation_counter.cpp, whose global operator new counts allocations around the calls.
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "planview/raster/layers.hpp"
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

TEST_CASE("layers: whole layers with a pose make no heap allocation once the scratch has grown", "[layers][alloc]") {
  const planview::PlanGrid<double> grid(128, 128, -16.0, 16.0, -16.0, 16.0, 0.4);
  const planview::EgoPose<double> pose{512.0, -64.0, 1.1};
  // 40 polylines of 5 vertices around the pose, flat with offsets, in two channels.
  std::vector<double> xy;
  std::vector<std::int64_t> offsets = {0};
  std::vector<int> channels;
  std::vector<double> thickness;
  for (int i = 0; i < 40; ++i) {
    for (int k = 0; k < 5; ++k) {
      xy.push_back(pose.x - 15 + 0.75 * i + 0.3 * k);
      xy.push_back(pose.y - 12 + 5.0 * k + (i % 3));
    }
    offsets.push_back(offsets.back() + 5);
    channels.push_back(i % 2);
    thickness.push_back(0.2 + 0.01 * i);
  }
  std::vector<double> values(xy.size() / 2, 0.5);
  std::vector<float> values_f(values.size(), 0.5f);
  std::vector<float> out(static_cast<std::size_t>(2 * grid.num_pixels()), 0.0f);
  std::vector<std::uint8_t> out8(out.size(), 0);
  planview::LayerScratch<double> scratch;
  auto all = [&] {
    planview::fill_polygons(xy.data(), offsets.data(), 40, channels.data(), grid, 2, 1.0f, out.data(), &pose, scratch);
    planview::fill_polygons_coverage(xy.data(), offsets.data(), 40, channels.data(), grid, 2, 0.5, out8.data(),
                                     planview::CoverageCombine::sum, &pose, scratch);
    planview::draw_polylines(xy.data(), offsets.data(), 40, channels.data(), thickness.data(), values_f.data(), grid, 2,
                             0.0f, out.data(), &pose, scratch);
    planview::draw_polylines_coverage(xy.data(), offsets.data(), 40, channels.data(), thickness.data(), values.data(),
                                      grid, 2, 1.0, out.data(), planview::CoverageCombine::sum, &pose, scratch);
  };
  all();  // grows the scratch
  const long before = allocation_count();
  for (int k = 0; k < 3; ++k) all();
  CHECK(allocation_count() == before);
  double total = 0;
  for (float x : out) total += x;
  CHECK(total > 100);  // something was drawn
}
