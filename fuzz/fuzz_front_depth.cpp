// libFuzzer target: the front-view object depth map on arbitrary 2D boxes and depths.
// Oracles: no crash or sanitizer report, nothing outside the buffer, the output
// untouched when refused, and each pixel equal to a brute-force reference.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "planview/raster/front_depth.hpp"
#include "seeds.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planview_fuzz::Input in(data, size);
  const std::int64_t h = in.in_range(0, 64), w = in.in_range(0, 64);  // 0 is invalid on purpose
  const double background = in.any_double(100);
  const std::size_t n = static_cast<std::size_t>(in.in_range(0, 30));
  std::vector<double> boxes(4 * n), depths(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < 4; ++j) boxes[4 * i + j] = in.any_double(80);
    depths[i] = in.any_double(100);
  }
  constexpr std::size_t guard = 16;
  const std::size_t count = static_cast<std::size_t>((h > 0 ? h : 1) * (w > 0 ? w : 1));
  std::vector<float> buffer(count + 2 * guard, -7.0f);
  float* out = buffer.data() + guard;
  bool refused = false;
  try {
    planview::render_front_depth(boxes.data(), depths.data(), n, h, w, background, out);
  } catch (const std::invalid_argument&) {
    refused = true;
  }
  for (std::size_t i = 0; i < guard; ++i)
    if (buffer[i] != -7.0f || buffer[buffer.size() - 1 - i] != -7.0f) __builtin_trap();
  if (refused) {
    for (float v : buffer)
      if (v != -7.0f) __builtin_trap();
    return 0;
  }
  // Brute force: the nearest box whose half-open extent holds the pixel centre.
  for (std::int64_t r = 0; r < h; ++r)
    for (std::int64_t c = 0; c < w; ++c) {
      double best = 0;
      bool any = false;
      for (std::size_t i = 0; i < n; ++i) {
        const double u = c + 0.5, v = r + 0.5;
        if (u >= boxes[4 * i] && u < boxes[4 * i + 2] && v >= boxes[4 * i + 1] && v < boxes[4 * i + 3] &&
            (!any || depths[i] < best)) {
          best = depths[i];
          any = true;
        }
      }
      const float want = any ? static_cast<float>(best) : static_cast<float>(background);
      if (out[r * w + c] != want) __builtin_trap();
    }
  return 0;
}

// Seeds: scenes of 2D boxes (nested at different depths, overlapping at equal depths,
// edges on pixel centres, inverted, beyond the image, a crowd, NaN and infinite values)
// on images of 64 x 64, one pixel, 37 x 53, one row and the refused zero size, with
// backgrounds 0, far, infinite and NaN.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds) {
  using planview_fuzz::inf;
  using planview_fuzz::nan;
  struct Box {
    double u0, v0, u1, v1, depth;  // fractions of the image's width and height
  };
  std::vector<Box> crowd;
  for (int i = 0; i < 30; ++i)
    crowd.push_back({(i % 6) / 6.0, (i / 6) / 5.0, (i % 6 + 1.5) / 6.0, (i / 6 + 1.3) / 5.0, 5.0 + i});
  const std::vector<Box> scenes[] = {
      {},
      {{0.1, 0.1, 0.9, 0.9, 40}, {0.3, 0.3, 0.7, 0.7, 20}, {0.45, 0.45, 0.55, 0.55, 8}},  // nested
      {{0.2, 0.2, 0.6, 0.6, 15}, {0.4, 0.4, 0.8, 0.8, 15}},                               // equal depths
      {{0.0, 0.0, 0.5, 0.5, 10}, {0.5, 0.5, 1.0, 1.0, 12}, {0.25, 0.0, 0.25, 1.0, 3}},    // shared and empty edges
      {{0.8, 0.8, 0.2, 0.2, 5}, {-0.5, -0.5, 1.5, 1.5, 60}, {1.2, 0.1, 1.6, 0.4, 2}},     // inverted, beyond
      crowd,
      {{nan, 0.1, 0.5, 0.5, 10}, {0.1, 0.1, inf, 0.5, 10}, {0.1, 0.1, 0.5, 0.5, nan}, {0.2, 0.2, 0.4, 0.4, -inf}},
  };
  const std::int64_t sizes[][2] = {{64, 64}, {1, 1}, {37, 53}, {1, 64}, {0, 8}};
  const double backgrounds[] = {0.0, 80.0, inf, nan};
  std::size_t k = 0;
  for (const auto& size : sizes)
    for (const auto& scene : scenes) {
      const double h = double(size[0]), w = double(size[1]);
      planview_fuzz::Seed seed;
      seed.in_range(size[0], 0, 64).in_range(size[1], 0, 64).any_double(backgrounds[k++ % 4], 100);
      seed.in_range(std::int64_t(scene.size()), 0, 30);
      for (const Box& b : scene) {
        for (double v : {b.u0 * w, b.v0 * h, b.u1 * w, b.v1 * h}) seed.any_double(v, 80);
        seed.any_double(b.depth, 100);
      }
      seeds.push_back(seed);
    }
}
