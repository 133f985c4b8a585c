// Seed inputs written at fuzz time instead of committed corpora: each target builds a few
// dozen structured inputs (real grids, boxes, polygons, metrics arrays, and their edge
// cases) in planview_fuzz_seeds(), in the byte layout its LLVMFuzzerTestOneInput reads
// through Input, and `fuzz_<name> --seeds=DIR` writes them to DIR (seeds.cpp).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace planview_fuzz {

/// One input, written field by field in the encoding that Input reads back.
class Seed {
 public:
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

  Seed& byte(std::uint8_t v) { return put(&v, 1); }
  Seed& u16(std::uint16_t v) { return put(&v, 2); }
  Seed& raw_int32(std::int32_t v) { return put(&v, 4); }
  Seed& raw_double(double v) { return put(&v, 8); }

  /// A value that Input::in_range(lo, hi) reads as v.
  Seed& in_range(std::int64_t v, std::int64_t lo, std::int64_t hi) {
    (void)hi;
    return u16(static_cast<std::uint16_t>(v - lo));
  }

  /// A value that `(byte() & 7) == 0 ? raw_int32() : in_range(lo, hi)` reads as v: how the
  /// targets read ids, mostly in range and now and then any int32.
  Seed& gated_int32(std::int32_t v, std::int64_t lo, std::int64_t hi) {
    if (v >= lo && v <= hi) return byte(1).in_range(v, lo, hi);
    return byte(0).raw_int32(v);
  }

  /// A value that Input::any_double(scale) reads as about v: its "reasonable" encoding (the
  /// nearest multiple of scale / 4096, within 8 scale), which the fuzzer mutates within
  /// that range; raw bits for values it cannot hold (NaN, infinities, 1e300, denormals,
  /// -0.0), which come through exactly.
  Seed& any_double(double v, double scale) {
    const double units = std::nearbyint(v * 4096.0 / scale);
    const bool nonzero_kept = v == 0.0 ? !std::signbit(v) : units != 0.0;
    if (std::isfinite(v) && std::fabs(units) <= 32767.0 && nonzero_kept) {
      byte(0);
      return u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(units)));
    }
    byte(1);
    return raw_double(v);
  }

 private:
  Seed& put(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
    return *this;
  }

  std::vector<std::uint8_t> bytes_;
};

using Seeds = std::vector<Seed>;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double denormal = std::numeric_limits<double>::denorm_min();

/// A plan grid as the box targets read it: height, width, then x0, x1, y0, y1.
struct SeedGrid {
  std::int64_t height, width;
  double x0, x1, y0, y1;
};

/// A box placed in grid units, so that one scene fits every grid: the centre at fractions
/// (u, v) of the grid's extent, moved by (shift_x_px, shift_y_px) pixels; the sizes in pixels.
struct SeedBox {
  double u, v, yaw, length_px, width_px;
  std::int32_t cls;
  double shift_x_px = 0, shift_y_px = 0;
};

/// The box's (x, y, yaw, length, width) in metres on `grid`.
inline std::vector<double> box_in_metres(const SeedGrid& grid, const SeedBox& b) {
  const double pixel_w = (grid.x1 - grid.x0) / double(grid.width), pixel_h = (grid.y1 - grid.y0) / double(grid.height);
  const double pixel = std::fmin(std::fabs(pixel_w), std::fabs(pixel_h));
  return {grid.x0 + b.u * (grid.x1 - grid.x0) + b.shift_x_px * pixel_w,
          grid.y0 + b.v * (grid.y1 - grid.y0) + b.shift_y_px * pixel_h, b.yaw, b.length_px * pixel, b.width_px * pixel};
}

/// The box scenes shared by the box targets: traffic, boxes across the edges, one box
/// larger than the grid, slivers, edges through pixel centres, a crowd, and bad values.
inline std::vector<std::vector<SeedBox>> box_scenes() {
  std::vector<SeedBox> crowd;
  for (int i = 0; i < 40; ++i)
    crowd.push_back({(i % 8 + 0.5) / 8, (i / 8 + 0.5) / 5, 0.4 * i, 3.0 + i % 5, 1.5 + i % 3, i % 3});
  return {
      {},
      // traffic: cars (4.5 x 1.9 m at 0.5 m pixels) and pedestrians, some overlapping
      {{0.3, 0.6, 0.3, 9, 3.8, 0},
       {0.62, 0.35, 1.9, 9, 3.8, 0},
       {0.66, 0.37, 2.1, 9, 3.8, 0},
       {0.5, 0.2, 0.0, 1.2, 1.2, 1},
       {0.55, 0.8, 4.0, 1.2, 1.2, 1},
       {0.1, 0.9, 5.5, 24, 5.2, 2}},
      // across the edges and corners
      {{0.0, 0.5, 0.0, 6, 3, 0},
       {1.0, 0.5, 0.8, 6, 3, 0},
       {0.5, 0.0, 1.6, 6, 3, 1},
       {0.5, 1.0, 2.4, 6, 3, 1},
       {0.0, 0.0, 0.785, 5, 5, 0},
       {1.0, 1.0, 3.9, 5, 5, 2}},
      // one box much larger than the grid, one turned a quarter
      {{0.5, 0.5, 0.0, 4000, 3000, 0}, {0.4, 0.6, 1.5707963267948966, 2000, 9, 1}},
      // slivers and dots: a thousandth and a billionth of a pixel, zero width
      {{0.5, 0.5, 0.0, 10, 1e-3, 0},
       {0.3, 0.3, 0.6, 10, 1e-9, 0},
       {0.7, 0.7, 0.0, 1e-9, 1e-9, 1},
       {0.2, 0.8, 0.1, 8, 0, 0}},
      // axis-aligned boxes of odd pixel sizes about the centre, so that their edges lie on
      // pixel centres on grids of even size, and two pairs of boxes sharing an edge
      {{0.5, 0.5, 0.0, 5, 5, 0},
       {0.5, 0.5, 0.0, 5, 5, 0, 5, 0},
       {0.5, 0.5, 0.0, 3, 7, 1, 0, -4},
       {0.5, 0.5, 1.5707963267948966, 3, 7, 1, -4, -3}},
      crowd,
      // refused: NaN and infinite coordinates, negative and NaN sizes, class ids out of range
      {{nan, 0.5, 0.0, 4, 2, 0}, {0.5, inf, 0.0, 4, 2, 0}, {0.5, 0.5, nan, 4, 2, 0}, {0.5, 0.5, 0.0, -4, 2, 0}},
      {{0.5, 0.5, 0.0, 4, 2, -1},
       {0.5, 0.5, 0.0, 4, 2, 7},
       {0.5, 0.5, 0.0, 4, 2, std::numeric_limits<std::int32_t>::min()}},
      // far away and huge: yaws of 1e300, centres 1e300 grid extents out, denormal sizes
      {{0.5, 0.5, 1e300, 6, 3, 0}, {1e300, 0.5, 0.0, 6, 3, 0}, {0.5, 0.5, 0.3, denormal, denormal, 1}},
  };
}

}  // namespace planview_fuzz

/// Defined by each target: appends its seed inputs.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds);
