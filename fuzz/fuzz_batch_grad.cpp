// libFuzzer target: the batch renderers, the heading of the grid (PlanGrid::ego_heading,
// views.hpp) and the differentiable entry points, on arbitrary grids, boxes, frame
// indices, gradients and softness values.
// Oracles: no crash, no sanitizer report, nothing written outside the buffers (guard
// bytes), buffers untouched when the input is refused, every frame of render_batch and
// render_coverage_batch bit-identical to rendering its boxes alone, soft values in
// [0, 1], and every accepted gradient finite.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "fuzz_buffer.hpp"
#include "fuzz_input.hpp"
#include "planview/planview.hpp"
#include "planview/raster/coverage_batch.hpp"
#include "planview/raster/coverage_grad.hpp"
#include "seeds.hpp"

using planview_fuzz::Buffer;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planview_fuzz::Input in(data, size);
  const std::int64_t h = in.in_range(1, 48), w = in.in_range(1, 48);
  const double x0 = in.any_double(64), x1 = in.any_double(64), y0 = in.any_double(64), y1 = in.any_double(64);
  const double heading = (in.byte() & 1) ? in.any_double(8) : 0.0;
  const int num_classes = static_cast<int>(in.in_range(0, 3));  // 0 is invalid on purpose
  const std::int64_t batch_size = in.in_range(0, 4);            // 0 is invalid on purpose
  const std::size_t n = static_cast<std::size_t>(in.in_range(0, 24));
  std::vector<double> boxes(5 * n);
  std::vector<std::int32_t> classes(n);
  std::vector<std::int64_t> frame_index(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < 5; ++j) boxes[5 * i + j] = in.any_double(j == 2 ? 8 : 40);
    classes[i] = (in.byte() & 7) == 0 ? in.raw_int32() : static_cast<std::int32_t>(in.in_range(0, 3));
    frame_index[i] = (in.byte() & 7) == 0 ? std::int64_t(in.raw_int32()) : in.in_range(0, 3);
  }
  const double softness = (in.byte() & 1) ? 0.0 : in.any_double(2);

  planview::PlanGrid<double> grid;
  try {
    grid = planview::PlanGrid<double>(h, w, x0, x1, y0, y1, heading);
  } catch (const std::invalid_argument&) {
    return 0;  // refused grids: nothing to draw
  }
  const std::size_t frame =
      static_cast<std::size_t>(grid.num_pixels()) * static_cast<std::size_t>(num_classes > 0 ? num_classes : 1);
  const std::size_t count = frame * static_cast<std::size_t>(batch_size > 0 ? batch_size : 1);

  // Each frame alone, through render_boxes / render_coverage: the references.
  auto frame_boxes = [&](std::int64_t f, std::vector<double>& b, std::vector<std::int32_t>& c) {
    b.clear();
    c.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (frame_index[i] == f) {
        b.insert(b.end(), boxes.begin() + std::ptrdiff_t(5 * i), boxes.begin() + std::ptrdiff_t(5 * i + 5));
        c.push_back(classes[i]);
      }
  };

  {  // binary batch
    Buffer<std::uint8_t> out(count);
    try {
      planview::render_batch(boxes.data(), classes.data(), frame_index.data(), n, batch_size, grid, num_classes,
                             out.data(), 2);
      std::vector<double> b;
      std::vector<std::int32_t> c;
      std::vector<std::uint8_t> one(frame);
      for (std::int64_t f = 0; f < batch_size; ++f) {
        frame_boxes(f, b, c);
        planview::render_boxes(b.data(), c.data(), c.size(), grid, num_classes, one.data());
        for (std::size_t k = 0; k < frame; ++k)
          if (out.data()[std::size_t(f) * frame + k] != one[k]) __builtin_trap();  // frame == render alone
      }
    } catch (const std::invalid_argument&) {
      if (!out.untouched()) __builtin_trap();
    }
    out.check_guards();
  }

  {  // coverage batch, float
    Buffer<float> out(count);
    try {
      planview::render_coverage_batch(boxes.data(), classes.data(), frame_index.data(), n, batch_size, grid,
                                      num_classes, out.data(), planview::CoverageCombine::sum, 2);
      std::vector<double> b;
      std::vector<std::int32_t> c;
      std::vector<float> one(frame);
      for (std::int64_t f = 0; f < batch_size; ++f) {
        frame_boxes(f, b, c);
        planview::render_coverage(b.data(), c.data(), c.size(), grid, num_classes, one.data());
        for (std::size_t k = 0; k < frame; ++k) {
          const float v = out.data()[std::size_t(f) * frame + k];
          if (!(v >= 0.0f && v <= 1.0f)) __builtin_trap();  // a coverage is a fraction
          if (v != one[k]) __builtin_trap();                // frame == render alone
        }
      }
    } catch (const std::invalid_argument&) {
      if (!out.untouched()) __builtin_trap();
    }
    out.check_guards();
  }

  {  // soft forward and the gradient (one frame: the first batch's boxes, all of them)
    if (softness > 0) {
      Buffer<double> out(frame);
      try {
        planview::render_soft(boxes.data(), classes.data(), n, grid, num_classes, softness, out.data());
        for (std::size_t k = 0; k < frame; ++k)
          if (!(out.data()[k] >= 0.0 && out.data()[k] <= 1.0)) __builtin_trap();
      } catch (const std::invalid_argument&) {
        if (!out.untouched()) __builtin_trap();
      }
      out.check_guards();
    }
    std::vector<double> upstream(frame);
    for (std::size_t k = 0; k < frame; ++k) upstream[k] = double(in.in_range(-4, 4));
    Buffer<double> grad(5 * n);
    try {
      planview::render_grad(boxes.data(), classes.data(), n, grid, num_classes, upstream.data(), softness, grad.data());
      for (std::size_t k = 0; k < 5 * n; ++k)
        if (!std::isfinite(grad.data()[k])) __builtin_trap();  // an accepted gradient is finite
    } catch (const std::invalid_argument&) {
      if (!grad.untouched()) __builtin_trap();
    }
    grad.check_guards();
  }
  return 0;
}

// Seeds: every box scene spread over the frames of a batch, on grids with and without a
// heading (a refused NaN one too), batches of one to four frames and the refused zero,
// frame indices out of range, softness 0, soft, below the 1e-9 m floor and NaN, and
// upstream gradients of mixed signs.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds) {
  using planview_fuzz::SeedGrid;
  struct Grid {
    SeedGrid grid;
    double heading;
  };
  const Grid grids[] = {
      {{32, 32, -16, 16, 0, 32}, 0.0},
      {{48, 48, -12, 12, -12, 12}, 0.7},  // centred, turned
      {{8, 12, -3, 3, 0, 4}, 3.141592653589793},
      {{1, 1, -2, 2, 0, 4}, 0.0},
      {{16, 16, -8, 8, 0, 16}, planview_fuzz::nan},  // refused heading
  };
  const double softness[] = {0.0, 0.05, 0.5, 1e-12, planview_fuzz::denormal, planview_fuzz::nan};
  const auto scenes = planview_fuzz::box_scenes();
  std::size_t k = 0;
  for (const Grid& g : grids)
    for (const auto& scene : scenes) {
      ++k;
      const std::int64_t batch_size = std::int64_t(k % 5);  // 0 is refused
      const std::size_t n = std::min<std::size_t>(scene.size(), 24);
      planview_fuzz::Seed seed;
      seed.in_range(g.grid.height, 1, 48).in_range(g.grid.width, 1, 48);
      for (double v : {g.grid.x0, g.grid.x1, g.grid.y0, g.grid.y1}) seed.any_double(v, 64);
      if (g.heading != 0.0)
        seed.byte(1).any_double(g.heading, 8);
      else
        seed.byte(0);
      seed.in_range(std::min(3, 1 + int(k % 3)), 0, 3).in_range(batch_size, 0, 4).in_range(std::int64_t(n), 0, 24);
      for (std::size_t i = 0; i < n; ++i) {
        const std::vector<double> box = planview_fuzz::box_in_metres(g.grid, scene[i]);
        for (int j = 0; j < 5; ++j) seed.any_double(box[std::size_t(j)], j == 2 ? 8 : 40);
        seed.gated_int32(scene[i].cls, 0, 3);
        // Frames cycle through the batch; now and then one beyond it or negative (refused).
        const std::int32_t frame = (k + i) % 11 == 0 ? std::int32_t(-1) : std::int32_t((k + i) % 4);
        seed.gated_int32(frame, 0, 3);
      }
      const double soft = softness[k % 6];
      if (soft == 0.0)
        seed.byte(1);
      else
        seed.byte(0).any_double(soft, 2);
      for (int u = 0; u < 64; ++u) seed.in_range((u * 7 + std::int64_t(k)) % 9 - 4, -4, 4);
      seeds.push_back(seed);
    }
}
