// The box rasterizer: N boxes with class ids into a C x H x W buffer.
//
// Stage 1 (box_spans.hpp) turns each box into row spans, stage 2 (span_fill.hpp)
// writes them; the kernels (kernels/) run stage 1 scalar or SIMD, chosen by
// dispatch.hpp. This file validates the inputs, zeroes the output and walks the
// boxes. Boxes of one class are OR-ed (each is filled on its own), never one
// even-odd fill over all of them.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planview/box.hpp"
#include "planview/detail/config.hpp"
#include "planview/detail/ids.hpp"
#include "planview/detail/uninitialized.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/span_fill.hpp"
#include "planview/views.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

namespace detail {

/// check_render_args' per-box conditions in one pass without early exit, for the common
/// case that they hold (a branch per value costs about as much as the check itself):
/// x * 0 is 0 for finite x and NaN for an infinity or NaN, so a sum of such products is 0
/// exactly when every value is finite.
template <typename T, typename Class>
bool boxes_and_ids_valid(const T* boxes_n5, const Class* classes, std::size_t n, int num_classes) {
  constexpr std::size_t lanes = 8;  // independent sums, so that the additions overlap
  T zero[lanes] = {};
  const std::size_t values = 5 * n;
  std::size_t i = 0;
  for (; i + lanes <= values; i += lanes)
    for (std::size_t j = 0; j < lanes; ++j) zero[j] += boxes_n5[i + j] * T(0);
  for (; i < values; ++i) zero[0] += boxes_n5[i] * T(0);
  T sum = T(0);
  for (std::size_t j = 0; j < lanes; ++j) sum += zero[j];
  bool ok = sum == T(0);
  for (std::size_t k = 0; k < n; ++k) {
    const T* b = boxes_n5 + 5 * k;
    ok &= (b[3] > T(0)) & (b[4] > T(0)) & id_in_range(classes[k], std::uint64_t(num_classes));
  }
  return ok;
}

}  // namespace detail

/// Throws std::invalid_argument, naming the argument, unless: grid is valid,
/// 1 <= num_classes <= 2^20, every box (rows of 5 scalars x, y, yaw, length, width)
/// is finite with length > 0 and width > 0, and every class id lies in
/// [0, num_classes). This is the whole precondition of render_boxes; it reads the
/// inputs only.
template <typename T, typename Class>
void check_render_args(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid,
                       int num_classes) {
  static_assert(std::is_integral<Class>::value, "class ids must be integers");
  grid.validate();
  if (num_classes < 1) throw std::invalid_argument("num_classes: must be >= 1");
  if (num_classes > (1 << 20)) throw std::invalid_argument("num_classes: more than 2^20 channels");
  if (n > 0 && (boxes_n5 == nullptr || classes == nullptr))
    throw std::invalid_argument("boxes: null pointer with n > 0");
  if (detail::boxes_and_ids_valid(boxes_n5, classes, n, num_classes)) return;
  // Something is wrong: find the first bad row or id, for the message.
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    if (!(std::isfinite(b[0]) && std::isfinite(b[1]) && std::isfinite(b[2]) && std::isfinite(b[3]) &&
          std::isfinite(b[4])))
      throw std::invalid_argument("boxes: row " + std::to_string(i) + " is not finite");
    if (!(b[3] > T(0)) || !(b[4] > T(0)))
      throw std::invalid_argument("boxes: row " + std::to_string(i) + " has a length or width that is not > 0");
    if (!detail::id_in_range(classes[i], std::uint64_t(num_classes)))
      throw std::invalid_argument("classes: id " + std::to_string(classes[i]) + " at " + std::to_string(i) +
                                  " is outside [0, num_classes)");
  }
}

namespace detail {

/// Zeroes the C x H x W output (all-zero bytes are 0, false and +0.0 alike).
template <typename Out>
void zero_output(Out* out, std::int64_t count) {
  static_assert(std::is_trivially_copyable<Out>::value, "output elements must be trivially copyable");
  std::memset(static_cast<void*>(out), 0, static_cast<std::size_t>(count) * sizeof(Out));
}

/// Boxes set up per chunk of the fused path (on the stack: 256 x 80 bytes).
constexpr std::size_t fused_chunk = 256;
// The sort keys pack class << 40 | row << 9 | slot: slots < 2^9, rows < H < 2^31, classes < 2^20 < 2^24.
static_assert(fused_chunk <= 512 && max_pixels_per_channel < (std::int64_t(1) << 31), "sort key fields overlap");

#ifndef PLANVIEW_TILE_BYTES
/// Bytes per tile of the fused path (of one channel): small enough to stay in L1.
#define PLANVIEW_TILE_BYTES 16384
#endif

/// Rows per tile of the fused path: about PLANVIEW_TILE_BYTES of one channel, so
/// that a tile stays in L1 while it is zeroed and its boxes are drawn.
template <typename Out>
std::int64_t tile_rows(std::int64_t width) {
  const std::int64_t rows = std::int64_t(PLANVIEW_TILE_BYTES) / (width * std::int64_t(sizeof(Out)));
  return rows > 0 ? rows : 1;
}

/// Renders one frame: zeroes out (C x H x W) and draws boxes order[0..n) (or 0..n
/// when order is null). The first fused_chunk boxes are set up, sorted by channel
/// and first row, and drawn tile by tile right after each tile is zeroed, so every
/// output byte is written while in cache; further boxes are drawn afterwards.
template <typename T, typename Class, typename Out>
void render_frame(SimdBackend backend, const T* boxes_n5, const Class* classes, const std::size_t* order, std::size_t n,
                  const PlanGrid<T>& grid, int num_classes, Out* out) {
  const auto kernel = fill_box_kernel<Out>(backend, boxes_n5);
  const ConstantBlock<Out> block(Out(1));
  const GridSetup<T> g(grid);
  const std::int64_t plane = grid.num_pixels(), width = grid.width, height = grid.height;
  auto box_at = [&](std::size_t i) {
    const T* b = boxes_n5 + 5 * i;
    return Box<T>{b[0], b[1], b[2], b[3], b[4]};
  };

  // Stage 1 for the first chunk; keys sort by (channel, first row, slot) and skip empty boxes.
  UninitializedArray<BoxSpans<T>, fused_chunk> spans;  // setup writes [0, head)
  std::uint64_t keys[fused_chunk];
  const std::size_t head = n < fused_chunk ? n : fused_chunk;
  setup_kernel(backend, boxes_n5)(boxes_n5, order, head, g, spans);
  std::size_t m = 0;
  for (std::size_t k = 0; k < head; ++k) {
    if (spans[k].empty()) continue;
    const std::size_t i = order ? order[k] : k;
    keys[m++] = (std::uint64_t(classes[i]) << 40) | (std::uint64_t(spans[k].row_begin) << 9) | k;  // row < 2^31
  }
  sort_keys(backend, keys, m);

  const std::int64_t step = tile_rows<Out>(width);
  std::size_t p = 0;
  for (int c = 0; c < num_classes; ++c) {
    Out* channel = out + plane * c;
    std::size_t q = p;
    while (q < m && (keys[q] >> 40) == std::uint64_t(c)) ++q;
    if (p == q) {
      zero_output(channel, plane);
      continue;
    }
    // Sweep the tiles; boxes [first, next) have begun by the tile's end.
    std::size_t first = p, next = p;
    for (std::int64_t t0 = 0; t0 < height; t0 += step) {
      const std::int64_t t1 = t0 + step < height ? t0 + step : height;
      zero_output(channel + t0 * width, (t1 - t0) * width);
      while (next < q && spans[keys[next] & 511].row_begin < t1) ++next;
      while (first < next && spans[keys[first] & 511].row_end <= t0) ++first;
      for (std::size_t k = first; k < next; ++k) {
        const BoxSpans<T>& s = spans[keys[k] & 511];
        const std::int64_t rb = s.row_begin > t0 ? s.row_begin : t0;
        const std::int64_t re = s.row_end < t1 ? s.row_end : t1;
        if (rb < re) kernel(s, rb, re, channel, width, block);
      }
    }
    p = q;
  }

  // Boxes beyond the first chunk, drawn over the finished frame.
  for (std::size_t k = head; k < n; ++k) {
    const std::size_t i = order ? order[k] : k;
    const BoxSpans<T> s = setup_box_spans(box_at(i), g);
    if (!s.empty())
      kernel(s, s.row_begin, s.row_end, out + plane * static_cast<std::int64_t>(classes[i]), width, block);
  }
}

}  // namespace detail

/// Renders n boxes into out, a C x H x W row-major buffer (C = num_classes, H x W
/// = grid size): out is zeroed, then every pixel whose centre lies inside box i
/// (top-left rule on edges) is set to 1 in channel classes[i]. Out may be uint8_t,
/// bool, float or double; class ids any integer type. boxes_n5 holds n rows of
/// (x, y, yaw, length, width).
///
/// Preconditions are those of check_render_args, checked first: on
/// std::invalid_argument nothing has been written. out must hold C * H * W
/// elements. No heap allocation; a box wholly outside the grid costs O(1). Uses
/// the SIMD backend simd_backend(); every backend gives bit-identical output.
/// With grid.ego_heading != 0 the boxes are first turned by it (views.hpp) into
/// one temporary buffer (one allocation per call).
template <typename T, typename Class, typename Out>
void render_boxes(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid, int num_classes,
                  Out* out) {
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    detail::render_frame(simd_backend(), turned.data(), classes, static_cast<const std::size_t*>(nullptr), n,
                         turned.grid, num_classes, out);
    return;
  }
  detail::render_frame(simd_backend(), boxes_n5, classes, static_cast<const std::size_t*>(nullptr), n, grid,
                       num_classes, out);
}

/// render_boxes with an explicit backend (one of supported_simd_backends()).
template <typename T, typename Class, typename Out>
void render_boxes(SimdBackend backend, const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid,
                  int num_classes, Out* out) {
  if (!simd_backend_supported(backend))
    throw std::invalid_argument(std::string("backend: ") + simd_backend_name(backend) + " is not supported");
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    detail::render_frame(backend, turned.data(), classes, static_cast<const std::size_t*>(nullptr), n, turned.grid,
                         num_classes, out);
    return;
  }
  detail::render_frame(backend, boxes_n5, classes, static_cast<const std::size_t*>(nullptr), n, grid, num_classes, out);
}

/// render_boxes for vectors of Box values and class ids (classes.size() == boxes.size()).
template <typename T, typename Class, typename Out>
void render_boxes(const std::vector<Box<T>>& boxes, const std::vector<Class>& classes, const PlanGrid<T>& grid,
                  int num_classes, Out* out) {
  if (classes.size() != boxes.size()) throw std::invalid_argument("classes: size differs from boxes");
  std::vector<T> flat;
  flat.reserve(5 * boxes.size());
  for (const Box<T>& b : boxes) flat.insert(flat.end(), {b.x, b.y, b.yaw, b.length, b.width});
  render_boxes(flat.data(), classes.data(), boxes.size(), grid, num_classes, out);
}

/// The plain reference: the same rule as render_boxes, one row at a time with
/// std::fill, no SIMD and no dispatch. For tests and as a readable specification.
/// Honours grid.ego_heading as render_boxes does (one allocation when it is != 0).
template <typename T, typename Class, typename Out>
void render_boxes_reference(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid,
                            int num_classes, Out* out) {
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_boxes_reference(turned.data(), classes, n, turned.grid, num_classes, out);
    return;
  }
  const std::int64_t plane = grid.num_pixels();
  std::fill(out, out + plane * num_classes, Out(0));
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    const detail::BoxSpans<T> s = detail::setup_box_spans(Box<T>{b[0], b[1], b[2], b[3], b[4]}, grid);
    Out* channel = out + plane * static_cast<std::int64_t>(classes[i]);
    for (std::int64_t r = s.row_begin; r < s.row_end; ++r) {
      std::int64_t begin, end;
      s.row_span(r, begin, end);
      if (begin < end) std::fill(channel + r * grid.width + begin, channel + r * grid.width + end, Out(1));
    }
  }
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
