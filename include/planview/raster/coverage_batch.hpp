// Batch rendering in coverage mode: many anti-aliased frames into one B x C x H x W
// buffer, on several threads (the coverage counterpart of batch.hpp's render_batch).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <system_error>
#include <thread>
#include <vector>

#include "planview/raster/batch.hpp"
#include "planview/raster/coverage.hpp"

namespace planview {
namespace detail {

/// The boxes of each frame in input order: order[start[f], start[f + 1]) are frame
/// f's box indices (a stable counting sort by frame index).
template <typename Index>
void sort_boxes_by_frame(const Index* frame_index, std::size_t n, std::int64_t batch_size,
                         std::vector<std::size_t>& start, std::vector<std::size_t>& order) {
  start.assign(static_cast<std::size_t>(batch_size) + 1, 0);
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(frame_index[i]) + 1];
  for (std::int64_t f = 0; f < batch_size; ++f) start[f + 1] += start[f];
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[next[static_cast<std::size_t>(frame_index[i])]++] = i;
}

/// Runs frame(f) for f in [0, batch_size) on min(threads, batch_size) threads (this
/// one included; 0: all hardware threads), each taking the next frame left.
template <typename Frame>
void for_each_frame(std::int64_t batch_size, int threads, Frame&& frame) {
  std::atomic<std::int64_t> next_frame{0};
  auto worker = [&] {
    for (std::int64_t f; (f = next_frame.fetch_add(1, std::memory_order_relaxed)) < batch_size;) frame(f);
  };
  const int count = static_cast<int>(std::min<std::int64_t>(resolve_threads(threads), batch_size));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(count > 0 ? count - 1 : 0));
  for (int t = 1; t < count; ++t) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the ones started (and this one) do the rest
    }
  }
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace detail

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
