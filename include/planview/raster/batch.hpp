// Batch rendering: many frames into one B x C x H x W buffer, on several threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <type_traits>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/raster/render.hpp"
#include "planview/views.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {

/// Largest output render_batch accepts, in elements (B * C * H * W): 2^60 - 1 on 64-bit
/// platforms, so that the byte offset of every element of every output type (up to 8
/// bytes) fits in std::ptrdiff_t.
inline constexpr std::int64_t max_batch_elements = std::numeric_limits<std::ptrdiff_t>::max() / 8;

/// Throws std::invalid_argument unless batch_size >= 1, every frame_index[i] lies in
/// [0, batch_size), batch_size * num_classes * H * W <= max_batch_elements, and
/// check_render_args holds for the boxes and classes.
template <typename T, typename Class, typename Index>
void check_render_batch_args(const T* boxes_n5, const Class* classes, const Index* frame_index, std::size_t n,
                             std::int64_t batch_size, const PlanGrid<T>& grid, int num_classes) {
  static_assert(std::is_integral<Index>::value, "frame indices must be integers");
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  if (batch_size < 1) throw std::invalid_argument("batch_size: must be >= 1");
  if (batch_size > max_pixels_per_channel) throw std::invalid_argument("batch_size: too large");
  // C * H * W < 2^51 (check_render_args), so this product cannot overflow; B * C * H * W is never formed.
  if (batch_size > max_batch_elements / (grid.num_pixels() * num_classes))
    throw std::invalid_argument("batch_size: batch_size * num_classes * H * W is more than max_batch_elements");
  if (n > 0 && frame_index == nullptr) throw std::invalid_argument("frame_index: null pointer with n > 0");
  for (std::size_t i = 0; i < n; ++i)
    if (!detail::id_in_range(frame_index[i], std::uint64_t(batch_size)))
      throw std::invalid_argument("frame_index: " + std::to_string(frame_index[i]) + " at " + std::to_string(i) +
                                  " is outside [0, batch_size)");
}

/// The number of threads `threads` asks for: itself when > 0, else all hardware threads.
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? int(hw) : 1;
}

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

/// Renders batch_size frames into out (B x C x H x W, row-major): box i goes into
/// frame frame_index[i]. Each frame equals render_boxes of its own boxes (same
/// order). Frames are spread over `threads` threads (0: all hardware threads),
/// each frame zeroed and drawn by one thread while it is in cache. Threads are
/// started per call and joined before return, so the library keeps no thread
/// pool (fork-safe). Preconditions: check_render_batch_args, checked first; on
/// std::invalid_argument nothing has been written. One O(n + B) index allocation
/// per call, none per box. With grid.ego_heading != 0 the boxes are first turned
/// by it (views.hpp) into one temporary buffer.
template <typename T, typename Class, typename Index, typename Out>
void render_batch(const T* boxes_n5, const Class* classes, const Index* frame_index, std::size_t n,
                  std::int64_t batch_size, const PlanGrid<T>& grid, int num_classes, Out* out, int threads = 0) {
  check_render_batch_args(boxes_n5, classes, frame_index, n, batch_size, grid, num_classes);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_batch(turned.data(), classes, frame_index, n, batch_size, turned.grid, num_classes, out, threads);
    return;
  }
  std::vector<std::size_t> start, order;
  detail::sort_boxes_by_frame(frame_index, n, batch_size, start, order);
  const SimdBackend backend = simd_backend();
  const std::int64_t frame_elems = grid.num_pixels() * num_classes;
  detail::for_each_frame(batch_size, threads, [&](std::int64_t f) {
    detail::render_frame(backend, boxes_n5, classes, order.data() + start[f], start[f + 1] - start[f], grid,
                         num_classes, out + f * frame_elems);
  });
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
