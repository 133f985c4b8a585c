// The reference box rasterizer: N boxes with class ids into a C x H x W buffer.
//
// Stage 1 (box_spans.hpp) turns each box into row spans; this stage validates the
// inputs, zeroes the output and writes each span into its class's channel. Boxes
// of one class are OR-ed (each is filled on its own), never one even-odd fill.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "planview/box.hpp"
#include "planview/grid.hpp"
#include "planview/raster/box_spans.hpp"

namespace planview {

/// Throws std::invalid_argument, naming the argument, unless: grid is valid,
/// num_classes >= 1, every box (rows of 5 scalars x, y, yaw, length, width) is finite
/// with length > 0 and width > 0, and every class id lies in [0, num_classes).
/// This is the whole precondition of render_boxes; it reads the inputs only.
template <typename T>
void check_render_args(const T* boxes_n5, const std::int32_t* classes, std::size_t n,
                       const PlanGrid<T>& grid, int num_classes) {
  grid.validate();
  if (num_classes < 1) throw std::invalid_argument("num_classes: must be >= 1");
  if (std::int64_t(num_classes) > std::int64_t(1) << 20)
    throw std::invalid_argument("num_classes: more than 2^20 channels");
  if (n > 0 && (boxes_n5 == nullptr || classes == nullptr))
    throw std::invalid_argument("boxes: null pointer with n > 0");
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    for (int j = 0; j < 5; ++j)
      if (!std::isfinite(b[j]))
        throw std::invalid_argument("boxes: row " + std::to_string(i) + " is not finite");
    if (!(b[3] > T(0)) || !(b[4] > T(0)))
      throw std::invalid_argument("boxes: row " + std::to_string(i) +
                                  " has a length or width that is not > 0");
    if (classes[i] < 0 || classes[i] >= num_classes)
      throw std::invalid_argument("classes: id " + std::to_string(classes[i]) + " at " +
                                  std::to_string(i) + " is outside [0, num_classes)");
  }
}

namespace detail {

/// Writes value into the spans of box on one H x W channel. The channel must hold
/// grid.height * grid.width elements.
template <typename T, typename Out>
void fill_box_reference(const Box<T>& box, const PlanGrid<T>& grid, Out* channel, Out value) {
  const BoxSpans<T> spans = setup_box_spans(box, grid);
  for (std::int64_t r = spans.row_begin; r < spans.row_end; ++r) {
    std::int64_t begin, end;
    spans.row_span(r, begin, end);
    if (begin < end) std::fill(channel + r * grid.width + begin, channel + r * grid.width + end, value);
  }
}

}  // namespace detail

/// Renders n boxes into out, a C x H x W row-major buffer (C = num_classes, H x W
/// = grid size): out is zeroed, then every pixel whose centre lies inside box i
/// (top-left rule on edges) is set to 1 in channel classes[i]. Out may be uint8_t,
/// bool, float or double. boxes_n5 holds n rows of (x, y, yaw, length, width).
///
/// Preconditions are those of check_render_args, checked first: on
/// std::invalid_argument nothing has been written. out must hold C * H * W elements.
/// No heap allocation; a box wholly outside the grid costs O(1).
template <typename T, typename Out>
void render_boxes(const T* boxes_n5, const std::int32_t* classes, std::size_t n, const PlanGrid<T>& grid,
                  int num_classes, Out* out) {
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  const std::int64_t plane = grid.num_pixels();
  std::fill(out, out + plane * num_classes, Out(0));
  for (std::size_t i = 0; i < n; ++i) {
    const T* b = boxes_n5 + 5 * i;
    const Box<T> box{b[0], b[1], b[2], b[3], b[4]};
    detail::fill_box_reference(box, grid, out + plane * classes[i], Out(1));
  }
}

/// render_boxes for a vector of Box values and class ids (classes.size() == boxes.size()).
template <typename T, typename Out>
void render_boxes(const std::vector<Box<T>>& boxes, const std::vector<std::int32_t>& classes,
                  const PlanGrid<T>& grid, int num_classes, Out* out) {
  if (classes.size() != boxes.size()) throw std::invalid_argument("classes: size differs from boxes");
  static_assert(sizeof(Box<T>) == 5 * sizeof(T), "Box<T> must be five packed scalars");
  std::vector<T> flat;
  flat.reserve(5 * boxes.size());
  for (const Box<T>& b : boxes) flat.insert(flat.end(), {b.x, b.y, b.yaw, b.length, b.width});
  render_boxes(flat.data(), classes.data(), boxes.size(), grid, num_classes, out);
}

}  // namespace planview
