// libFuzzer target: the box rasterizers on arbitrary grids, boxes, class ids and values.
// Oracles: no crash, no sanitizer report, nothing written outside the buffer (guard
// bytes around it), the output untouched when the input is refused, every SIMD
// backend bit-identical to render_boxes_reference, and uint8 coverage bit-identical
// across backends.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "fuzz_buffer.hpp"
#include "fuzz_input.hpp"
#include "planview/planview.hpp"
#include "planview/raster/coverage.hpp"
#include "seeds.hpp"

using planview_fuzz::Buffer;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planview_fuzz::Input in(data, size);
  const std::int64_t h = in.in_range(1, 96), w = in.in_range(1, 96);
  const double x0 = in.any_double(64), x1 = in.any_double(64), y0 = in.any_double(64), y1 = in.any_double(64);
  const int num_classes = static_cast<int>(in.in_range(0, 3));  // 0 is invalid on purpose
  const std::size_t n = static_cast<std::size_t>(in.in_range(0, 40));
  std::vector<double> boxes(5 * n), values(n);
  std::vector<std::int32_t> classes(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < 5; ++j) boxes[5 * i + j] = in.any_double(j == 2 ? 8 : 40);
    classes[i] = (in.byte() & 7) == 0 ? in.raw_int32() : static_cast<std::int32_t>(in.in_range(0, 3));
    values[i] = (in.byte() & 3) == 0 ? in.raw_double() : static_cast<double>(in.in_range(0, 255));
  }

  planview::PlanGrid<double> grid;
  try {
    grid = planview::PlanGrid<double>(h, w, x0, x1, y0, y1);
  } catch (const std::invalid_argument&) {
    return 0;  // refused grids: nothing to draw
  }
  const std::size_t count =
      static_cast<std::size_t>(grid.num_pixels()) * static_cast<std::size_t>(num_classes > 0 ? num_classes : 1);

  Buffer<std::uint8_t> reference(count);
  bool valid = true;
  try {
    planview::render_boxes_reference(boxes.data(), classes.data(), n, grid, num_classes, reference.data());
  } catch (const std::invalid_argument&) {
    valid = false;
    if (!reference.untouched()) __builtin_trap();
  }
  reference.check_guards();

  for (planview::SimdBackend backend : planview::supported_simd_backends()) {
    Buffer<std::uint8_t> out(count);
    try {
      planview::render_boxes(backend, boxes.data(), classes.data(), n, grid, num_classes, out.data());
      if (!valid) __builtin_trap();  // accepted what the reference refused
      for (std::size_t i = 0; i < count; ++i)
        if (out.data()[i] != reference.data()[i]) __builtin_trap();  // backends must agree bit for bit
    } catch (const std::invalid_argument&) {
      if (valid || !out.untouched()) __builtin_trap();
    }
    out.check_guards();
  }

  {  // exact coverage, float
    Buffer<float> out(count);
    // A covered centre has coverage > 0 where the true coverage is above the rounding of
    // pixel coordinates in double: a sliver (the fuzzer makes them down to 1e-300 m thick;
    // regression sliver-on-pixel-centre-coverage is 2e-91 px) can cover a centre and yet
    // round to 0, within the documented 1e-9 error. So the check holds for the classes whose
    // boxes are all at least 1e-3 of a pixel's longer side thick, on pixels at most 100 times
    // longer than wide: such a box covers at least 1e-6 of a pixel whose centre it covers.
    const double pixel_w = (grid.x1 - grid.x0) / double(grid.width),
                 pixel_h = (grid.y1 - grid.y0) / double(grid.height);
    const double longer = std::max(pixel_w, pixel_h), shorter = std::min(pixel_w, pixel_h);
    bool thick[4] = {true, true, true, true};  // per class id 0..3 (others are refused)
    for (std::size_t i = 0; i < n; ++i)
      if (classes[i] >= 0 && classes[i] < 4 && !(std::min(boxes[5 * i + 3], boxes[5 * i + 4]) >= 1e-3 * longer))
        thick[classes[i]] = false;
    const bool square_enough = longer <= 100.0 * shorter;
    try {
      planview::render_coverage(boxes.data(), classes.data(), n, grid, num_classes, out.data(),
                                (n & 1) ? planview::CoverageCombine::max : planview::CoverageCombine::sum);
      for (std::size_t i = 0; i < count; ++i) {
        const float v = out.data()[i];
        if (!(v >= 0.0f && v <= 1.0f)) __builtin_trap();  // coverage is a fraction
        const std::size_t c = i / static_cast<std::size_t>(grid.num_pixels());
        if (reference.data()[i] && square_enough && thick[c] && !(v > 0.0f)) __builtin_trap();
      }
    } catch (const std::invalid_argument&) {
      if (!out.untouched()) __builtin_trap();
    }
    out.check_guards();
  }

  {  // exact coverage, uint8: every backend writes the scalar kernels' bytes (the AVX-512
     // one draws most rows straight into the output and accumulates only shared rows)
    const planview::SimdBackend saved = planview::simd_backend();
    const auto combine = (n & 1) ? planview::CoverageCombine::max : planview::CoverageCombine::sum;
    Buffer<std::uint8_t> expected(count);
    bool accepted = true;
    planview::set_simd_backend(planview::SimdBackend::scalar);
    try {
      planview::render_coverage(boxes.data(), classes.data(), n, grid, num_classes, expected.data(), combine);
    } catch (const std::invalid_argument&) {
      accepted = false;
      if (!expected.untouched()) __builtin_trap();
    }
    expected.check_guards();
    for (planview::SimdBackend backend : planview::supported_simd_backends()) {
      planview::set_simd_backend(backend);
      Buffer<std::uint8_t> out(count);
      try {
        planview::render_coverage(boxes.data(), classes.data(), n, grid, num_classes, out.data(), combine);
        if (!accepted) __builtin_trap();
        for (std::size_t i = 0; i < count; ++i)
          if (out.data()[i] != expected.data()[i]) __builtin_trap();  // bit for bit
      } catch (const std::invalid_argument&) {
        if (accepted || !out.untouched()) __builtin_trap();
      }
      out.check_guards();
    }
    planview::set_simd_backend(saved);
  }

  {  // per-box values, uint8
    Buffer<std::uint8_t> out(count);
    try {
      planview::render_box_values(boxes.data(), classes.data(), values.data(), n, grid, num_classes, out.data(),
                                  (n & 2) ? planview::ValueCombine::overwrite : planview::ValueCombine::max);
      for (std::size_t i = 0; i < count; ++i)
        if ((out.data()[i] != 0) && !reference.data()[i]) __builtin_trap();  // only the box pixels
    } catch (const std::invalid_argument&) {
      if (!out.untouched()) __builtin_trap();
    }
    out.check_guards();
  }
  return 0;
}

// Seeds: every box scene on grids of square and oblong pixels, one pixel, the largest
// size, an off-centre grid and a refused one (x0 > x1), with per-box values of every kind.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds) {
  using planview_fuzz::SeedGrid;
  const SeedGrid grids[] = {
      {64, 64, -16, 16, 0, 32},      // the paper's field of view, 0.5 m pixels
      {96, 96, -6, 6, 0, 12},        // the largest grid, 0.125 m pixels
      {1, 1, -2, 2, 0, 4},           // one pixel
      {24, 90, -22.5, 22.5, 0, 24},  // oblong pixels, 0.5 x 1 m
      {7, 5, -1.5, 3.5, -2, 5},      // 1 m pixels, off centre
      {16, 16, 8, -8, 0, 16},        // x0 > x1: refused
  };
  const double special_values[] = {planview_fuzz::nan, -1.0, 256.0, 0.5};
  const auto scenes = planview_fuzz::box_scenes();
  std::size_t k = 0;
  for (const SeedGrid& grid : grids)
    for (const auto& scene : scenes) {
      ++k;
      int num_classes = 1;
      for (const auto& b : scene) num_classes = std::max(num_classes, std::min(3, int(b.cls) + 1));
      if (k % 13 == 0) num_classes = 0;  // refused
      planview_fuzz::Seed seed;
      seed.in_range(grid.height, 1, 96).in_range(grid.width, 1, 96);
      for (double v : {grid.x0, grid.x1, grid.y0, grid.y1}) seed.any_double(v, 64);
      seed.in_range(num_classes, 0, 3).in_range(std::int64_t(scene.size()), 0, 40);
      for (std::size_t i = 0; i < scene.size(); ++i) {
        const std::vector<double> box = planview_fuzz::box_in_metres(grid, scene[i]);
        for (int j = 0; j < 5; ++j) seed.any_double(box[std::size_t(j)], j == 2 ? 8 : 40);
        seed.gated_int32(scene[i].cls, 0, 3);
        if ((k + i) % 7 == 0)  // now and then a value that is not a byte: refused
          seed.byte(0).raw_double(special_values[(k + i) % 4]);
        else
          seed.byte(1).in_range(std::int64_t((37 * (k + i)) % 256), 0, 255);
      }
      seeds.push_back(seed);
    }
}
