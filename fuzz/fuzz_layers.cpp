// libFuzzer target: map layers, polygons and polylines with repeated, collinear,
// self-intersecting or far-away vertices, any thickness. Oracles: no crash or
// sanitizer report, nothing outside the buffer, the channel untouched when refused,
// only values 0 and the layer's value written (binary), coverage in [0, 1].
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fuzz_input.hpp"
#include "planview/grid.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"
#include "seeds.hpp"

namespace {

constexpr std::size_t guard = 32;

template <typename Out>
struct Channel {
  std::vector<Out> data;
  std::size_t count;
  Channel(std::size_t n, Out fill) : data(n + 2 * guard, fill), count(n) {}
  Out* ptr() { return data.data() + guard; }
  bool guards_intact(Out fill) const {
    for (std::size_t i = 0; i < guard; ++i)
      if (data[i] != fill || data[data.size() - 1 - i] != fill) return false;
    return true;
  }
  bool all(Out fill) const {
    for (Out v : data)
      if (v != fill) return false;
    return true;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planview_fuzz::Input in(data, size);
  const std::int64_t h = in.in_range(1, 64), w = in.in_range(1, 64);
  const double x0 = in.any_double(32), x1 = in.any_double(32), y0 = in.any_double(32), y1 = in.any_double(32);
  planview::PlanGrid<double> grid;
  try {
    grid = planview::PlanGrid<double>(h, w, x0, x1, y0, y1);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::size_t m = static_cast<std::size_t>(in.in_range(0, 24));
  std::vector<double> xy(2 * m), values(m);
  for (std::size_t i = 0; i < m; ++i) {
    // Repeats and collinear points are likely: small integers half of the time.
    const bool lattice = in.byte() & 1;
    xy[2 * i] = lattice ? double(in.in_range(-4, 4)) * 4 : in.any_double(48);
    xy[2 * i + 1] = lattice ? double(in.in_range(-4, 4)) * 4 : in.any_double(48);
    values[i] = double(in.in_range(0, 255));
  }
  const double thickness = in.any_double(8);
  const std::size_t count = static_cast<std::size_t>(grid.num_pixels());

  {  // polygon, binary
    Channel<std::uint8_t> ch(count, 0);
    try {
      planview::fill_polygon(xy.data(), m, grid, std::uint8_t(200), ch.ptr());
      for (std::size_t i = 0; i < count; ++i)
        if (ch.ptr()[i] != 0 && ch.ptr()[i] != 200) __builtin_trap();
    } catch (const std::invalid_argument&) {
      if (!ch.all(0)) __builtin_trap();
    }
    if (!ch.guards_intact(0)) __builtin_trap();
  }
  {  // polygon, coverage
    Channel<float> ch(count, 0.0f);
    try {
      planview::fill_polygon_coverage(xy.data(), m, grid, 1.0, ch.ptr());
      for (std::size_t i = 0; i < count; ++i)
        if (!(ch.ptr()[i] >= 0.0f && ch.ptr()[i] <= 1.0f)) __builtin_trap();
    } catch (const std::invalid_argument&) {
      if (!ch.all(0.0f)) __builtin_trap();
    }
    if (!ch.guards_intact(0.0f)) __builtin_trap();
  }
  {  // polyline, binary, constant value
    Channel<std::uint8_t> ch(count, 0);
    try {
      planview::draw_polyline(xy.data(), m, thickness, grid, std::uint8_t(77), ch.ptr());
      for (std::size_t i = 0; i < count; ++i)
        if (ch.ptr()[i] != 0 && ch.ptr()[i] != 77) __builtin_trap();
    } catch (const std::invalid_argument&) {
      if (!ch.all(0)) __builtin_trap();
    }
    if (!ch.guards_intact(0)) __builtin_trap();
  }
  return 0;
}

// Seeds: shapes (a triangle, a lattice square, a concave L, a bow tie, collinear and
// repeated points, a road across the grid, a 24-point circle, one or two points, far
// and NaN vertices) on grids of 1 m and 0.25 m pixels, one pixel, oblong pixels and a
// refused one, with thicknesses from 0 to 6 m and refused ones.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds) {
  using planview_fuzz::inf;
  using planview_fuzz::nan;
  struct Vertex {
    bool lattice;  // on the 4 m lattice: x and y are lattice steps in [-4, 4]
    double x, y;
  };
  auto lattice = [](std::initializer_list<std::pair<int, int>> steps) {
    std::vector<Vertex> v;
    for (const auto& s : steps) v.push_back({true, double(s.first), double(s.second)});
    return v;
  };
  std::vector<Vertex> circle;
  for (int i = 0; i < 24; ++i)
    circle.push_back({false, 10 * std::cos(i * 0.2617993877991494), 10 * std::sin(i * 0.2617993877991494)});
  const std::vector<Vertex> shapes[] = {
      {},
      {{false, -5.3, -4.1}, {false, 6.2, -2.7}, {false, 0.4, 7.9}},                 // triangle
      lattice({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}),                                // square with edges on the lattice
      lattice({{-3, -3}, {3, -3}, {3, -1}, {-1, -1}, {-1, 3}, {-3, 3}}),            // concave L
      lattice({{-2, -2}, {2, 2}, {2, -2}, {-2, 2}}),                                // bow tie
      lattice({{-3, 0}, {-1, 0}, {1, 0}, {3, 0}, {3, 0}, {3, 0}}),                  // collinear, repeated
      {{false, -40, -3.5}, {false, -10, -1.5}, {false, 5, 2.5}, {false, 40, 9.5}},  // a road
      circle,
      {{false, 1.5, 2.5}},
      {{false, -7.25, 3.0}, {false, 7.25, 3.0}},
      {{false, 0, 0}, {false, 1e300, 0}, {false, 0, -1e300}},  // far
      {{false, 0, 0}, {false, nan, 2}, {false, 3, inf}},       // refused
  };
  const planview_fuzz::SeedGrid grids[] = {
      {64, 64, -32, 32, -32, 32}, {64, 64, -8, 8, -8, 8}, {1, 1, -4, 4, -4, 4},
      {16, 48, -24, 24, -4, 12},  {8, 8, 4, 4, -4, 4},  // x0 == x1: refused
  };
  const double thicknesses[] = {0.0, 0.5, 3.0, 6.0, -1.0, nan};
  std::size_t k = 0;
  for (const auto& grid : grids)
    for (const auto& shape : shapes) {
      planview_fuzz::Seed seed;
      seed.in_range(grid.height, 1, 64).in_range(grid.width, 1, 64);
      for (double v : {grid.x0, grid.x1, grid.y0, grid.y1}) seed.any_double(v, 32);
      seed.in_range(std::int64_t(shape.size()), 0, 24);
      for (std::size_t i = 0; i < shape.size(); ++i) {
        const Vertex& v = shape[i];
        if (v.lattice)
          seed.byte(1).in_range(std::int64_t(v.x), -4, 4).in_range(std::int64_t(v.y), -4, 4);
        else
          seed.byte(0).any_double(v.x, 48).any_double(v.y, 48);
        seed.in_range(std::int64_t((40 * (i + k)) % 256), 0, 255);
      }
      seed.any_double(thicknesses[k++ % 6], 8);
      seeds.push_back(seed);
    }
}
