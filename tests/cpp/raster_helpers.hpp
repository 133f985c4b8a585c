// Helpers for the rasterizer tests: random grids and boxes, output buffers with
// sentinels, every way to render (each SIMD backend, the default dispatch and the
// plain reference), and comparison against the brute-force reference.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/batch.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/render.hpp"
#include "reference_raster.hpp"
#include "test_support.hpp"

namespace pvtest {

/// The band below which an edge distance (in pixels) counts as ambiguous, per type.
template <typename T>
constexpr long double band_floor() {
  return std::is_same<T, float>::value ? 1e-4L : 1e-9L;
}

template <typename T>
std::string describe(const planview::Box<T>& b) {
  std::ostringstream s;
  s.precision(std::numeric_limits<T>::max_digits10);
  s << "box(x=" << b.x << ", y=" << b.y << ", yaw=" << b.yaw << ", length=" << b.length << ", width=" << b.width << ")";
  return s.str();
}

template <typename T>
std::string describe(const planview::PlanGrid<T>& g) {
  std::ostringstream s;
  s.precision(std::numeric_limits<T>::max_digits10);
  s << "grid(" << g.height << "x" << g.width << ", x [" << g.x0 << ", " << g.x1 << "), y [" << g.y0 << ", " << g.y1
    << "))";
  return s.str();
}

/// A heap buffer of Out (std::vector<bool> has no data()).
template <typename Out>
struct Buffer {
  Buffer(std::size_t n, Out fill) : size(n), data(new Out[n]) { std::fill(data.get(), data.get() + n, fill); }
  Out* begin() { return data.get(); }
  Out* end() { return data.get() + size; }
  const Out* begin() const { return data.get(); }
  const Out* end() const { return data.get() + size; }
  Out& operator[](std::size_t i) { return data[i]; }
  const Out& operator[](std::size_t i) const { return data[i]; }
  std::size_t size;
  std::unique_ptr<Out[]> data;
};

/// A value render_boxes never writes, per output type (NaN for double).
template <typename Out>
Out sentinel() {
  if constexpr (std::is_same<Out, bool>::value)
    return true;
  else if constexpr (std::is_same<Out, float>::value)
    return -3.5f;
  else if constexpr (std::is_same<Out, double>::value)
    return std::numeric_limits<double>::quiet_NaN();
  else
    return Out(7);
}
template <typename Out>
bool is_sentinel(Out v) {
  if constexpr (std::is_same<Out, double>::value)
    return std::isnan(v);
  else
    return v == sentinel<Out>();
}
template <typename Out>
bool all_sentinel(const Buffer<Out>& b) {
  return std::all_of(b.begin(), b.end(), [](Out v) { return is_sentinel(v); });
}

/// Every way to render: the supported SIMD backends (explicitly), the default
/// dispatch, and render_boxes_reference.
inline int num_render_ways() { return int(planview::supported_simd_backends().size()) + 2; }

inline std::string render_way_name(int way) {
  const auto backends = planview::supported_simd_backends();
  if (way < int(backends.size()))
    return std::string("render_boxes(") + planview::simd_backend_name(backends[way]) + ")";
  return way == int(backends.size()) ? "render_boxes" : "render_boxes_reference";
}

template <typename T, typename Class, typename Out>
void render_way(int way, const T* boxes, const Class* classes, std::size_t n, const planview::PlanGrid<T>& g,
                int num_classes, Out* out) {
  const auto backends = planview::supported_simd_backends();
  if (way < int(backends.size()))
    planview::render_boxes(backends[way], boxes, classes, n, g, num_classes, out);
  else if (way == int(backends.size()))
    planview::render_boxes(boxes, classes, n, g, num_classes, out);
  else
    planview::render_boxes_reference(boxes, classes, n, g, num_classes, out);
}

struct Stats {
  std::int64_t compared = 0, inside = 0, ambiguous = 0, mismatches = 0, bad_values = 0;
  std::string first;
};

/// Compares one rendered H x W channel with reference states; every value must be 0 or 1.
template <typename Out>
void compare_channel(const Out* out, const std::vector<Hit>& ref, const std::int64_t width, Stats& st,
                     const std::string& what) {
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const bool one = out[i] == Out(1), zero = out[i] == Out(0);
    if (!one && !zero) {
      if (st.bad_values++ == 0 && st.first.empty()) st.first = what + ": a value that is neither 0 nor 1";
      continue;
    }
    if (ref[i] == Hit::ambiguous) {
      ++st.ambiguous;
      continue;
    }
    ++st.compared;
    const bool want = ref[i] == Hit::inside;
    st.inside += want;
    if (one != want && st.mismatches++ == 0) {
      std::ostringstream s;
      s << what << ": pixel (row " << std::int64_t(i) / width << ", col " << std::int64_t(i) % width << ") is "
        << (one ? "set" : "clear") << ", the reference says " << (want ? "inside" : "outside");
      st.first = s.str();
    }
  }
}

/// Asserts a comparison found no problem and was meaningful: many pixels on both
/// sides, and few skipped as ambiguous.
/// With PVTEST_STATS set in the environment, the counts are printed as warnings.
inline void report(const Stats& st, const std::string& what) {
  if (std::getenv("PVTEST_STATS"))
    WARN(what << ": " << st.compared << " pixels compared, " << st.inside << " inside, " << st.ambiguous
              << " skipped as ambiguous");
  INFO(what << ": " << st.compared << " pixels compared, " << st.inside << " inside, " << st.ambiguous
            << " within the ambiguity band and skipped; first problem: " << st.first);
  CHECK(st.mismatches == 0);
  CHECK(st.bad_values == 0);
  CHECK(st.inside > st.compared / 50);
  CHECK(st.compared - st.inside > st.compared / 50);
  CHECK(st.ambiguous * 1000 < st.compared);
}

/// Uniform on [lo, hi) from 53 random bits: unlike std::uniform_real_distribution<long
/// double>, it draws the same numbers where long double is 64 bits (x86) or 113 (AArch64),
/// so the random scenes are the same on both.
struct UniformReal {
  long double lo, hi;
  UniformReal(long double lo_, long double hi_) : lo(lo_), hi(hi_) {}
  long double operator()(std::mt19937_64& rng) const {
    return lo + (hi - lo) * (static_cast<long double>(rng() >> 11) * 0x1p-53L);
  }
};

inline long double log_uniform(std::mt19937_64& rng, long double lo, long double hi) {
  const UniformReal u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

/// A random grid: 1..max_side px a side (often tiny), pixels 1 cm .. 3 m with aspect
/// up to 4:1, near the origin.
template <typename T>
planview::PlanGrid<T> random_grid(std::mt19937_64& rng, std::int64_t max_side = 80) {
  std::uniform_int_distribution<std::int64_t> size(1, max_side);
  const UniformReal where(-1.5L, 0.5L);
  const std::int64_t h = rng() % 8 == 0 ? 1 + std::int64_t(rng() % 3) : size(rng);
  const std::int64_t w = rng() % 8 == 0 ? 1 + std::int64_t(rng() % 3) : size(rng);
  const long double sx = log_uniform(rng, 0.01L, 3), sy = sx * log_uniform(rng, 0.25L, 4);
  const long double spanx = sx * w, spany = sy * h;
  const T x0 = T(spanx * where(rng)), y0 = T(spany * where(rng));
  return planview::PlanGrid<T>(h, w, x0, T(x0 + spanx), y0, T(y0 + spany));
}

/// A random box on grid g: all yaws (axis-aligned and nearly axis-aligned ones often,
/// and large ones), sizes from sub-pixel to far larger than the grid, centres inside,
/// on pixel centres, on the grid's edges, or outside it.
template <typename T>
planview::Box<T> random_box(std::mt19937_64& rng, const planview::PlanGrid<T>& g) {
  const long double x0 = g.x0, x1 = g.x1, y0 = g.y0, y1 = g.y1;
  const long double spanx = x1 - x0, spany = y1 - y0;
  const long double sx = spanx / g.width, sy = spany / g.height, px = std::min(sx, sy);
  const UniformReal unit(0, 1);
  long double yaw;
  switch (rng() % 6) {
    case 0: {  // a multiple of pi/2, sometimes nudged by a tiny amount
      yaw = kPi / 2 * static_cast<long double>(int(rng() % 9) - 4);
      const long double nudges[] = {0, 1e-3L, 1e-7L, 1e-12L, 1e-19L, 1e-25L, 1e-40L};
      yaw += (rng() % 2 ? 1 : -1) * nudges[rng() % 7];
      break;
    }
    case 1:
      yaw = (unit(rng) - 0.5L) * 2e3L;  // large
      break;
    default:
      yaw = (unit(rng) - 0.5L) * 4 * kPi;
  }
  long double length, width;
  switch (rng() % 8) {
    case 0:  // sub-pixel
      length = px * log_uniform(rng, 0.02L, 1);
      width = px * log_uniform(rng, 0.02L, 1);
      break;
    case 1:  // larger than the grid
      length = std::hypot(spanx, spany) * log_uniform(rng, 0.8L, 4);
      width = std::hypot(spanx, spany) * log_uniform(rng, 0.8L, 4);
      break;
    case 2:  // a long thin sliver
      length = std::hypot(spanx, spany) * log_uniform(rng, 0.3L, 2);
      width = px * log_uniform(rng, 0.1L, 3);
      break;
    default:
      length = std::max(spanx, spany) * log_uniform(rng, 0.02L, 0.8L);
      width = std::max(spanx, spany) * log_uniform(rng, 0.02L, 0.8L);
  }
  long double x, y;
  switch (rng() % 5) {
    case 0:  // centred on a grid edge, so the box crosses it
      if (rng() % 2) {
        x = rng() % 2 ? x0 : x1;
        y = y0 + unit(rng) * spany;
      } else {
        x = x0 + unit(rng) * spanx;
        y = rng() % 2 ? y0 : y1;
      }
      break;
    case 1: {  // on a pixel centre
      const long double c = std::floor(unit(rng) * g.width), r = std::floor(unit(rng) * g.height);
      x = x0 + (c + 0.5L) * sx;
      y = y1 - (r + 0.5L) * sy;
      break;
    }
    default:
      x = x0 + (unit(rng) * 1.6L - 0.3L) * spanx;
      y = y0 + (unit(rng) * 1.6L - 0.3L) * spany;
  }
  return planview::Box<T>{T(x), T(y), T(yaw), T(length), T(width)};
}

template <typename T>
std::vector<T> flatten(const std::vector<planview::Box<T>>& boxes) {
  std::vector<T> flat;
  for (const auto& b : boxes) flat.insert(flat.end(), {b.x, b.y, b.yaw, b.length, b.width});
  return flat;
}

/// A random multi-class scene.
template <typename T>
struct Scene {
  planview::PlanGrid<T> grid;
  int num_classes = 1;
  std::vector<planview::Box<T>> boxes;
  std::vector<std::int32_t> classes;
  std::vector<T> flat;

  /// Reference states per channel (boxes of one class OR-ed).
  std::vector<std::vector<Hit>> reference() const {
    std::vector<std::vector<Hit>> ref;
    for (int k = 0; k < num_classes; ++k) {
      std::vector<planview::Box<T>> mine;
      for (std::size_t i = 0; i < boxes.size(); ++i)
        if (classes[i] == k) mine.push_back(boxes[i]);
      ref.push_back(reference_channel(mine, grid, band_floor<T>()));
    }
    return ref;
  }
  std::size_t size() const { return static_cast<std::size_t>(grid.num_pixels() * num_classes); }
};

template <typename T>
Scene<T> random_scene(std::mt19937_64& rng, int max_boxes, std::int64_t max_side = 80) {
  Scene<T> s;
  s.grid = random_grid<T>(rng, max_side);
  s.num_classes = 1 + int(rng() % 4);
  const int n = int(rng() % std::uint64_t(max_boxes + 1));
  for (int i = 0; i < n; ++i) {
    s.boxes.push_back(random_box<T>(rng, s.grid));
    s.classes.push_back(std::int32_t(rng() % std::uint64_t(s.num_classes)));
  }
  s.flat = flatten(s.boxes);
  return s;
}

}  // namespace pvtest
