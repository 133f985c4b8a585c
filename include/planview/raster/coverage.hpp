// The anti-aliased rasterizer: N boxes with class ids into a C x H x W buffer of
// exact area coverages in [0, 1].
//
// coverage_box.hpp computes, per box and row, the exact fraction of each pixel
// that the box covers; this file validates the inputs (exactly as render_boxes),
// zeroes the output and combines the boxes of each class: saturating sum (the
// default) or max. Float and double outputs are written box by box; uint8 outputs
// (round(255 * coverage)) are accumulated exactly in a small stack tile first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <type_traits>

#include "planview/box.hpp"
#include "planview/grid.hpp"
#include "planview/raster/coverage_box.hpp"
#include "planview/raster/render.hpp"

namespace planview {
namespace detail {

template <typename T>
Box<T> coverage_box_at(const T* boxes_n5, std::size_t i) {
  const T* b = boxes_n5 + 5 * i;
  return Box<T>{b[0], b[1], b[2], b[3], b[4]};
}

/// Float or double output: zero it, then draw every box straight into its channel.
template <typename T, typename Class, typename Out, typename Op>
void render_coverage_direct(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid,
                            int num_classes, Out* out, Op op) {
  const CoverageGrid g(grid);
  const std::int64_t plane = grid.num_pixels();
  zero_output(out, plane * num_classes);
  for (std::size_t i = 0; i < n; ++i) {
    const CoverageQuad q = setup_coverage_quad(coverage_box_at(boxes_n5, i), g);
    if (q.empty()) continue;
    Out* channel = out + plane * static_cast<std::int64_t>(classes[i]);
    draw_coverage_rows(q, q.row_begin, q.row_end, 0, g.width, channel, g.width, 0, 0, op);
  }
}

/// Boxes whose setup the uint8 path keeps on the stack (further ones are set up again per tile).
constexpr std::size_t coverage_chunk = 128;
/// Pixels per accumulation tile of the uint8 path (doubles on the stack: 16 KB).
constexpr std::int64_t coverage_tile_pixels = 2048;

/// uint8 output: per channel and tile, accumulate the exact combined coverage in
/// double, then store round(255 * coverage).
template <typename T, typename Class, typename Op>
void render_coverage_u8(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid,
                        int num_classes, std::uint8_t* out, Op op) {
  const CoverageGrid g(grid);
  const std::int64_t plane = grid.num_pixels(), width = grid.width, height = grid.height;
  CoverageQuad quads[coverage_chunk];
  const std::size_t head = n < coverage_chunk ? n : coverage_chunk;
  for (std::size_t i = 0; i < head; ++i) quads[i] = setup_coverage_quad(coverage_box_at(boxes_n5, i), g);
  const std::int64_t tile_w = width < coverage_tile_pixels ? width : coverage_tile_pixels;
  const std::int64_t tile_h = coverage_tile_pixels / tile_w;
  double acc[coverage_tile_pixels];
  for (int c = 0; c < num_classes; ++c) {
    std::uint8_t* channel = out + plane * c;
    bool any = false;
    for (std::size_t i = 0; i < n && !any; ++i) any = static_cast<std::int64_t>(classes[i]) == c;
    if (!any) {
      zero_output(channel, plane);
      continue;
    }
    for (std::int64_t t0 = 0; t0 < height; t0 += tile_h) {
      const std::int64_t t1 = t0 + tile_h < height ? t0 + tile_h : height;
      for (std::int64_t c0 = 0; c0 < width; c0 += tile_w) {
        const std::int64_t c1 = c0 + tile_w < width ? c0 + tile_w : width;
        const std::int64_t w = c1 - c0;
        for (std::int64_t k = 0; k < (t1 - t0) * w; ++k) acc[k] = 0;
        for (std::size_t i = 0; i < n; ++i) {
          if (static_cast<std::int64_t>(classes[i]) != c) continue;
          if (i < head) {
            const CoverageQuad& q = quads[i];
            if (q.row_end <= t0 || q.row_begin >= t1) continue;
            draw_coverage_rows(q, t0, t1, c0, c1, acc, w, t0, c0, op);
          } else {
            const CoverageQuad q = setup_coverage_quad(coverage_box_at(boxes_n5, i), g);
            draw_coverage_rows(q, t0, t1, c0, c1, acc, w, t0, c0, op);
          }
        }
        for (std::int64_t r = t0; r < t1; ++r) {
          std::uint8_t* dst = channel + r * width + c0;
          const double* src = acc + (r - t0) * w;
          for (std::int64_t k = 0; k < w; ++k) dst[k] = static_cast<std::uint8_t>(src[k] * 255.0 + 0.5);
        }
      }
    }
  }
}

}  // namespace detail

/// Renders n boxes into out, a C x H x W row-major buffer (C = num_classes, H x W
/// = grid size), anti-aliased: out is zeroed, then every pixel of channel
/// classes[i] receives the exact fraction of its area that box i covers, in
/// [0, 1]. The boxes of one class combine by `combine`: saturating sum
/// min(1, sum) (the default; exact for boxes that do not overlap) or max. Out is
/// float or double (the coverage itself) or uint8_t (round(255 * coverage), with
/// the combination done exactly before rounding); class ids any integer type.
/// boxes_n5 holds n rows of (x, y, yaw, length, width); boxes partly or wholly
/// outside the grid are clipped. The geometry runs in double for float boxes too;
/// the error is a few ulps of double per pixel (before rounding to Out).
///
/// Preconditions are those of check_render_args (as for render_boxes), checked
/// first: on std::invalid_argument nothing has been written. out must hold
/// C * H * W elements. No heap allocation. For uint8_t, the first 128 boxes are
/// set up once; further boxes are set up again for every tile of 2048 pixels.
template <typename T, typename Class, typename Out>
void render_coverage(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid, int num_classes,
                     Out* out, CoverageCombine combine = CoverageCombine::sum) {
  static_assert(
      std::is_same<Out, float>::value || std::is_same<Out, double>::value || std::is_same<Out, std::uint8_t>::value,
      "render_coverage writes float, double or uint8_t");
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (combine != CoverageCombine::sum && combine != CoverageCombine::max)
    throw std::invalid_argument("combine: must be CoverageCombine::sum or CoverageCombine::max");
  auto run = [&](auto op) {
    if constexpr (std::is_same<Out, std::uint8_t>::value)
      detail::render_coverage_u8(boxes_n5, classes, n, grid, num_classes, out, op);
    else
      detail::render_coverage_direct(boxes_n5, classes, n, grid, num_classes, out, op);
  };
  if (combine == CoverageCombine::max)
    run(detail::CombineMax{});
  else
    run(detail::CombineSum{});
}

}  // namespace planview
