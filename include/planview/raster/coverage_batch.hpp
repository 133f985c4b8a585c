// Batch rendering in coverage mode: many anti-aliased frames into one B x C x H x W
// buffer, on several threads (the coverage counterpart of batch.hpp's render_batch).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "planview/raster/batch.hpp"
#include "planview/raster/coverage.hpp"

namespace planview {

/// Renders batch_size anti-aliased frames into out (B x C x H x W, row-major): box i
/// goes into frame frame_index[i], and each frame equals render_coverage of its own
/// boxes (same order, same combine). Out is float, double or uint8_t as for
/// render_coverage. Frames are spread over `threads` threads (0: all hardware
/// threads), each frame drawn by one thread; threads are started per call and joined
/// before return (no thread pool). Preconditions: check_render_batch_args and a valid
/// combine, checked first; on std::invalid_argument nothing has been written. One
/// O(n + B) index allocation per call. With grid.ego_heading != 0 the boxes are
/// first turned by it (views.hpp) into one temporary buffer, as render_coverage does.
template <typename T, typename Class, typename Index, typename Out>
void render_coverage_batch(const T* boxes_n5, const Class* classes, const Index* frame_index, std::size_t n,
                           std::int64_t batch_size, const PlanGrid<T>& grid, int num_classes, Out* out,
                           CoverageCombine combine = CoverageCombine::sum, int threads = 0) {
  check_render_batch_args(boxes_n5, classes, frame_index, n, batch_size, grid, num_classes);
  detail::check_coverage_combine(combine);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_coverage_batch(turned.data(), classes, frame_index, n, batch_size, turned.grid, num_classes, out, combine,
                          threads);
    return;
  }
  std::vector<std::size_t> start, order;
  detail::sort_boxes_by_frame(frame_index, n, batch_size, start, order);
  const SimdBackend backend = simd_backend();
  const std::int64_t frame_elems = grid.num_pixels() * num_classes;
  detail::for_each_frame(batch_size, threads, [&](std::int64_t f) {
    detail::render_coverage_frame(backend, boxes_n5, classes, order.data() + start[f], start[f + 1] - start[f], grid,
                                  num_classes, out + f * frame_elems, combine);
  });
}

}  // namespace planview
