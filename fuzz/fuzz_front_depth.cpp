// libFuzzer target: the front-view object depth map on arbitrary 2D boxes and depths.
// Oracles: no crash or sanitizer report, nothing outside the buffer, the output
// untouched when refused, and each pixel equal to a brute-force reference.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "planview/raster/front_depth.hpp"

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
