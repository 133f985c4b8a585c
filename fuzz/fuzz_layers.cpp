// libFuzzer target: map layers, polygons and polylines with repeated, collinear,
// self-intersecting or far-away vertices, any thickness. Oracles: no crash or
// sanitizer report, nothing outside the buffer, the channel untouched when refused,
// only values 0 and the layer's value written (binary), coverage in [0, 1].
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "planview/grid.hpp"
#include "planview/raster/polygon.hpp"
#include "planview/raster/polyline.hpp"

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
