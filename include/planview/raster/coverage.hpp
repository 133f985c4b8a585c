// The anti-aliased rasterizer: N boxes with class ids into a C x H x W buffer of
// exact area coverages in [0, 1].
//
// coverage_box.hpp computes, per box and row, the exact fraction of each pixel
// that the box covers; this file validates the inputs (exactly as render_boxes),
// zeroes the output and combines the boxes of each class: saturating sum (the
// default) or max. Float and double outputs are written box by box; uint8 outputs
// (round(255 * coverage)) are accumulated exactly in a small stack tile first, except,
// with the AVX-512 kernels, the rows of a box that no other box of its class can
// reach, which are written straight into the output.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "planview/box.hpp"
#include "planview/detail/uninitialized.hpp"
#include "planview/grid.hpp"
#include "planview/raster/coverage_box.hpp"
#include "planview/raster/dispatch.hpp"
#include "planview/raster/kernels/coverage_avx2.hpp"
#include "planview/raster/render.hpp"
#include "planview/views.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {

template <typename T>
Box<T> coverage_box_at(const T* boxes_n5, std::size_t i) {
  const T* b = boxes_n5 + 5 * i;
  return Box<T>{b[0], b[1], b[2], b[3], b[4]};
}

/// The k-th box of a frame: order[k], or k when order is null (the whole input).
inline std::size_t frame_box(const std::size_t* order, std::size_t k) { return order ? order[k] : k; }

/// Boxes set up once per call and kept on the stack (16 KB); the uint8 path sets
/// up further boxes again for every tile.
constexpr std::size_t coverage_chunk = 128;
// The sort keys pack class << 40 | row << 8 | slot: slots < 2^8, rows < H < 2^31, classes < 2^20 < 2^24.
static_assert(coverage_chunk <= 256 && max_pixels_per_channel < (std::int64_t(1) << 31), "sort key fields overlap");

/// The first coverage_chunk boxes, set up and sorted by (class, first row), so that
/// a sweep over row tiles visits only the boxes that reach each tile.
struct CoverageHead {
  UninitializedArray<CoverageQuad, coverage_chunk> quads;  // [0, size) set up
  std::uint64_t keys[coverage_chunk];                      // class << 40 | row_begin << 8 | slot
  std::size_t size = 0;                                    // non-empty boxes in keys
  std::size_t head = 0;                                    // boxes looked at, min(n, coverage_chunk)

  /// Sets up the boxes with Kernels::setup_quads4, four at a time, and
  /// Kernels::setup_quad (the same quads for every kernel set).
  template <typename Kernels, typename T, typename Class>
  CoverageHead(Kernels, const T* boxes_n5, const Class* classes, const std::size_t* order, std::size_t n,
               const CoverageGrid& g) {
    head = n < coverage_chunk ? n : coverage_chunk;
    std::size_t k = 0;
    // Four quads are set up in place at quads[size, size + 4) (size <= k: they fit),
    // then the non-empty ones move down over the empty ones.
    for (; k + 4 <= head; k += 4) {
      const T* rows[4];
      for (std::size_t j = 0; j < 4; ++j) rows[j] = boxes_n5 + 5 * frame_box(order, k + j);
      const std::size_t first = size;
      Kernels::setup_quads4(rows, g, quads + first);
      for (std::size_t j = 0; j < 4; ++j) keep(first + j, classes[frame_box(order, k + j)]);
    }
    for (; k < head; ++k) {
      const std::size_t i = frame_box(order, k);
      quads[size] = Kernels::setup_quad(coverage_box_at(boxes_n5, i), g);
      keep(size, classes[i]);
    }
    Kernels::sort_keys(keys, size);
  }
  const CoverageQuad& quad(std::size_t k) const { return quads[keys[k] & 255]; }

 private:
  /// Appends quads[slot] (slot >= size) of class c unless it is empty.
  template <typename Class>
  void keep(std::size_t slot, Class c) {
    if (quads[slot].empty()) return;
    if (slot != size) quads[size] = quads[slot];
    keys[size] = (std::uint64_t(c) << 40) | (std::uint64_t(quads[size].row_begin) << 8) | size;
    ++size;
  }
};

/// Sweeps the head boxes of one class over row tiles: keys [p, q) hold the class;
/// fn(quad) runs for each box that reaches rows [t0, t1), tiles in increasing order.
struct CoverageSweep {
  const CoverageHead& h;
  std::size_t first, next, end;
  CoverageSweep(const CoverageHead& head, std::size_t p, std::size_t q) : h(head), first(p), next(p), end(q) {}
  template <typename F>
  void tile(std::int64_t t0, std::int64_t t1, F&& fn) {
    while (next < end && h.quad(next).row_begin < t1) ++next;
    while (first < next && h.quad(first).row_end <= t0) ++first;
    for (std::size_t k = first; k < next; ++k)
      if (h.quad(k).row_end > t0) fn(h.quad(k));
  }
};

/// The keys [p, q) of class c, given p at its start: returns q.
inline std::size_t class_end(const CoverageHead& h, std::size_t p, int c) {
  while (p < h.size && (h.keys[p] >> 40) == std::uint64_t(c)) ++p;
  return p;
}

#ifndef PLANVIEW_COVERAGE_TILE_BYTES
/// Bytes of output per tile of the float and double path: zeroed, then drawn, in L1.
#define PLANVIEW_COVERAGE_TILE_BYTES 16384
#endif

/// Float or double output: per channel and tile of rows, zero the tile and draw the
/// boxes that reach it while it is in cache; boxes beyond the head after the frame.
template <typename Kernels, typename T, typename Class, typename Out, typename Op>
void render_coverage_direct(const T* boxes_n5, const Class* classes, const std::size_t* order, std::size_t n,
                            const PlanGrid<T>& grid, int num_classes, Out* out, Op op) {
  const CoverageGrid g(grid);
  const std::int64_t plane = grid.num_pixels(), width = grid.width, height = grid.height;
  const CoverageHead head(Kernels{}, boxes_n5, classes, order, n, g);
  const std::int64_t rows = std::int64_t(PLANVIEW_COVERAGE_TILE_BYTES) / (width * std::int64_t(sizeof(Out)));
  const std::int64_t step = rows > 0 ? rows : 1;
  std::size_t p = 0;
  for (int c = 0; c < num_classes; ++c) {
    Out* channel = out + plane * c;
    const std::size_t q = class_end(head, p, c);
    if (p == q) {
      zero_output(channel, plane);
      continue;
    }
    CoverageSweep sweep(head, p, q);
    for (std::int64_t t0 = 0; t0 < height; t0 += step) {
      const std::int64_t t1 = t0 + step < height ? t0 + step : height;
      zero_output(channel + t0 * width, (t1 - t0) * width);
      sweep.tile(t0, t1, [&](const CoverageQuad& quad) {
        Kernels::draw_rows(quad, t0, t1, 0, width, channel, width, 0, 0, op);
      });
    }
    p = q;
  }
  for (std::size_t k = head.head; k < n; ++k) {
    const std::size_t i = frame_box(order, k);
    const CoverageQuad q = setup_coverage_quad(coverage_box_at(boxes_n5, i), g);
    if (!q.empty())
      Kernels::draw_rows(q, q.row_begin, q.row_end, 0, width, out + plane * static_cast<std::int64_t>(classes[i]),
                         width, 0, 0, op);
  }
}

/// Pixels per accumulation tile of the uint8 path (doubles on the stack: 32 KB).
constexpr std::int64_t coverage_tile_pixels = 4096;
/// Rows per accumulation tile at most (the per-row extents live on the stack too).
constexpr std::int64_t coverage_tile_rows = 64;

/// Rows [begin, end) of a box that may share pixels with another box of its class:
/// they accumulate; its other rows are drawn straight into a uint8 output.
struct CoverageSharedRows {
  std::int64_t begin = 0, end = 0;  // empty when end <= begin
  bool empty() const { return end <= begin; }
  /// Whether rows [b, e) (b < e) lie within.
  bool covers(std::int64_t b, std::int64_t e) const { return begin <= b && e <= end && !empty(); }
  void add(std::int64_t b, std::int64_t e) {
    if (empty()) {
      begin = b;
      end = e;
    } else {
      begin = std::min(begin, b);
      end = std::max(end, e);
    }
  }
};

/// The lowest and the highest set bit of m != 0.
inline int lowest_set_bit(unsigned m) {
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctz(m);
#else
  int i = 0;
  while (!(m >> i & 1u)) ++i;
  return i;
#endif
}
inline int highest_set_bit(unsigned m) {
#if defined(__GNUC__) || defined(__clang__)
  return 31 - __builtin_clz(m);
#else
  int i = 31;
  while (!(m >> i & 1u)) --i;
  return i;
#endif
}

/// The root of box i's tree in cluster (mark_shared_rows), halving the path on the way.
inline std::size_t cluster_root(std::uint8_t* cluster, std::size_t i) {
  while (cluster[i] != i) i = cluster[i] = cluster[cluster[i]];
  return i;
}

/// Whether quads a and b are more than `gap` pixels apart: separated along a normal of
/// one of their edges (the separating axis test for convex quads; degenerate edges give
/// no axis, and a NaN projection separates nothing).
inline bool quads_apart(const CoverageQuad& a, const CoverageQuad& b, double gap) {
  const CoverageQuad* q[2] = {&a, &b};
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 2; ++k) {  // edges 0 and 1: a parallelogram's two directions
      const CoverageQuad& e = *q[s];
      const double du = e.u[k + 1] - e.u[k], dv = e.v[k + 1] - e.v[k], len = std::sqrt(du * du + dv * dv);
      if (!(len > 1e-6 && len < 1e150)) continue;  // a degenerate (or huge) edge gives no reliable axis
      const double nu = -dv / len, nv = du / len;
      double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
      for (int t = 0; t < 2; ++t)
        for (int c = 0; c < 4; ++c) {
          const double d = q[t]->u[c] * nu + q[t]->v[c] * nv;
          lo[t] = std::min(lo[t], d);
          hi[t] = std::max(hi[t], d);
        }
      if (lo[1] - hi[0] > gap || lo[0] - hi[1] > gap) return true;
    }
  return false;
}

/// For the head boxes of keys [p, q), shared[slot] (slot = keys[k] & 255): the hull
/// of the rows in which the box may write a pixel that another box of the class
/// writes too (rows_meet, eight rows at a time with Kernels::rows_meet8, for the boxes whose pixel rectangles, rows
/// [row_begin, row_end) and columns [floor(umin), ceil(umax)) widened by one, meet). Outside them no other box of the
/// class reaches the box's pixels. cluster[slot] links the boxes that share rows into trees (cluster_root: one root per
/// group).
template <typename Kernels>
void mark_shared_rows(const CoverageHead& head, std::size_t p, std::size_t q, CoverageSharedRows* shared,
                      std::uint8_t* cluster) {
  // The class's boxes in key order (first rows ascending), compact: slot, rows and
  // columns widened by one.
  const std::size_t m = q - p;
  std::size_t slot[coverage_chunk];
  std::int64_t row0[coverage_chunk], row1[coverage_chunk];
  double col0[coverage_chunk], col1[coverage_chunk];
  for (std::size_t a = 0; a < m; ++a) {
    const std::size_t i = head.keys[p + a] & 255;
    const CoverageQuad& quad = head.quads[i];
    slot[a] = i;
    row0[a] = quad.row_begin;
    row1[a] = quad.row_end;
    col0[a] = std::floor(quad.umin) - 1;
    col1[a] = std::ceil(quad.umax) + 1;
    shared[i] = CoverageSharedRows{};
    cluster[i] = std::uint8_t(i);
  }
  std::size_t candidates[coverage_chunk];
  for (std::size_t a = 0; a < m; ++a) {
    // The boxes after a whose rows begin before a's end and whose columns meet a's,
    // gathered without a branch on the columns.
    std::size_t count = 0;
    for (std::size_t b = a + 1; b < m && row0[b] < row1[a]; ++b) {
      candidates[count] = b;
      count += (col0[b] < col1[a]) & (col0[a] < col1[b]);
    }
    const std::size_t i = slot[a];
    const CoverageQuad& qa = head.quads[i];
    for (std::size_t c = 0; c < count; ++c) {
      const std::size_t b = candidates[c], j = slot[b];
      const CoverageQuad& qb = head.quads[j];
      const std::int64_t begin = qb.row_begin, end = std::min(qa.row_end, qb.row_end);
      // A pair whose rows in common are already shared by both, in one group, would change
      // nothing: skipping it keeps boxes that crowd the same rows (coarse grids) from
      // costing a search per pair.
      if (shared[i].covers(begin, end) && shared[j].covers(begin, end) &&
          cluster_root(cluster, i) == cluster_root(cluster, j))
        continue;
      // Points of the two within a row strip and 3 columns of each other are at most
      // sqrt(10) < 4 pixels apart: quads farther apart share no row.
      if (quads_apart(qa, qb, 4.0)) continue;
      // The first and the last row where they meet, eight rows at a time.
      std::int64_t r0 = end, r1 = end;
      for (std::int64_t r = begin; r < end; r += 8) {
        const unsigned meet = Kernels::rows_meet8(qa, qb, r) & ((1u << std::min<std::int64_t>(end - r, 8)) - 1);
        if (meet) {
          r0 = r + lowest_set_bit(meet);
          break;
        }
      }
      if (r0 >= end) continue;
      for (std::int64_t top = end; top > r0; top -= 8) {  // row r0 meets: this finds a row
        const std::int64_t r = std::max(top - 8, r0);
        const unsigned meet = Kernels::rows_meet8(qa, qb, r) & ((1u << (top - r)) - 1);
        if (meet) {
          r1 = r + highest_set_bit(meet) + 1;
          break;
        }
      }
      shared[i].add(r0, r1);
      shared[j].add(r0, r1);
      cluster[cluster_root(cluster, i)] = std::uint8_t(cluster_root(cluster, j));
    }
  }
}

/// Stores the accumulated rows [t0, t1) x [c0, c0 + w) of acc into channel where
/// boxes drew (extents), re-zeroing acc there; then 255 over the saturated spans.
template <typename Kernels>
void store_coverage_tile(std::uint8_t* channel, std::int64_t width, double* acc, std::int64_t w, std::int64_t t0,
                         std::int64_t t1, std::int64_t c0, const CoverageRowExtents* extents) {
  for (std::int64_t r = t0; r < t1; ++r) {
    std::uint8_t* dst = channel + r * width;
    const CoverageRowExtents& e = extents[r - t0];
    double* src = acc + (r - t0) * w - c0;
    // Each interval stores where acc > 0 and re-zeroes it, so overlaps store once.
    for (int k = 0; k < e.n; ++k) Kernels::store_u8(dst, src, e.lo[k], e.hi[k]);
    for (int k = 0; k < e.n_full; ++k) Kernels::fill_u8(dst + e.full_lo[k], e.full_hi[k] - e.full_lo[k]);
  }
}

/// uint8 output: per channel and tile, accumulate the exact combined coverage in
/// double, then zero the tile of the output and store round(255 * coverage) where boxes
/// drew, re-zeroing acc there. With Kernels::direct_u8 (and no boxes beyond the
/// head), only the rows of boxes that may share pixels with another of their class
/// accumulate, and every other row is drawn straight into the output (StoreU8: the
/// same round(255 * a), as min(1, 0 + a) = max(0, a) = a for a in (0, 1]); the boxes
/// go in order of their first rows, and the channel is zeroed just ahead of them.
template <typename Kernels, typename T, typename Class, typename Op>
void render_coverage_u8(const T* boxes_n5, const Class* classes, const std::size_t* order, std::size_t n,
                        const PlanGrid<T>& grid, int num_classes, std::uint8_t* out, Op op) {
  const CoverageGrid g(grid);
  const std::int64_t plane = grid.num_pixels(), width = grid.width, height = grid.height;
  const CoverageHead head(Kernels{}, boxes_n5, classes, order, n, g);
  // acc is all zero between tiles: each tile re-zeroes exactly what it drew.
  // acc is zeroed when first needed: whole for tiles, by region for the groups (their
  // stores re-zero what they drew, so a zeroed part stays zero).
  double acc[coverage_tile_pixels];
  bool acc_zero = false;  // is all of acc zero?
  auto zero_acc = [&](std::int64_t count) {
    if (acc_zero) return;
    std::memset(acc, 0, sizeof(double) * static_cast<std::size_t>(count));
    acc_zero = count == coverage_tile_pixels;
  };
  UninitializedArray<CoverageRowExtents, coverage_tile_rows> extents;  // cleared per tile and group
  UninitializedArray<CoverageSharedRows, coverage_chunk> shared;       // set per class by mark_shared_rows
  std::uint8_t cluster[coverage_chunk];
  bool tiled[coverage_chunk];
  // The direct path's groups of boxes that share rows: group[slot] is the root of the box's
  // group (none: it shares no row); region[root], the group's rows and columns of acc.
  constexpr std::size_t none = coverage_chunk;
  struct GroupRegion {
    std::int64_t r0, r1, c0, c1;
    bool drawn;
  };
  std::size_t group[coverage_chunk];
  GroupRegion region[coverage_chunk];
  std::size_t p = 0;
  for (int c = 0; c < num_classes; ++c) {
    std::uint8_t* channel = out + plane * c;
    const std::size_t q = class_end(head, p, c);
    bool tail = false;  // any box of class c beyond the head?
    for (std::size_t k = head.head; k < n && !tail; ++k)
      tail = static_cast<std::int64_t>(classes[frame_box(order, k)]) == c;
    if (p == q && !tail) {
      zero_output(channel, plane);
      continue;
    }
    // Boxes beyond the head are not compared: with any, every box of the class accumulates.
    const bool direct = Kernels::direct_u8 && !tail;
    bool any_tiled = !direct;  // do tiles accumulate anything?
    // The direct path zeroes the channel row by row just ahead of the draws (rows [0, zeroed)
    // are zero), so that each box draws into rows that are still in cache.
    std::int64_t zeroed = 0;
    auto zero_rows_to = [&](std::int64_t r) {
      if (r <= zeroed) return;
      zero_output(channel + zeroed * width, (r - zeroed) * width);
      zeroed = r;
    };
    auto for_each_member = [&](std::size_t root, auto&& fn) {
      for (std::size_t b = p; b < q; ++b)
        if (group[head.keys[b] & 255] == root) fn(head.keys[b] & 255);
    };
    // Only kernel sets that write uint8 directly need the shared-row search.
    if constexpr (Kernels::direct_u8)
      if (direct) {
        mark_shared_rows<Kernels>(head, p, q, shared, cluster);
        // Each group of boxes that share rows accumulates in one region of acc when its
        // shared rows and columns fit (one draw per box); else its boxes go by tiles.
        for (std::size_t a = p; a < q; ++a) {
          const std::size_t i = head.keys[a] & 255;
          group[i] = shared[i].empty() ? none : cluster_root(cluster, i);
          tiled[i] = false;
        }
        for (std::size_t a = p; a < q; ++a) {
          const std::size_t root = head.keys[a] & 255;
          if (group[root] != root) continue;  // not a group's root
          std::int64_t r0 = height, r1 = 0, c0 = width, c1 = 0;
          for_each_member(root, [&](std::size_t j) {
            r0 = std::min(r0, shared[j].begin);
            r1 = std::max(r1, shared[j].end);
            // The box's columns widened by one, as in mark_shared_rows, within the grid.
            c0 = std::min(c0, std::int64_t(std::floor(std::max(head.quads[j].umin - 1, 0.0))));
            c1 = std::max(c1, std::int64_t(std::ceil(std::min(head.quads[j].umax + 1, double(width)))));
          });
          const std::int64_t w = c1 - c0;
          if (r1 - r0 > coverage_tile_rows || w <= 0 || (r1 - r0) * w > coverage_tile_pixels) {
            for_each_member(root, [&](std::size_t j) { tiled[j] = any_tiled = true; });
            continue;
          }
          region[root] = GroupRegion{r0, r1, c0, c1, false};
        }
        // The tiles sweep the whole channel.
        if (any_tiled) zero_rows_to(height);
      }
    const std::int64_t tile_w = width < coverage_tile_pixels ? width : coverage_tile_pixels;
    const std::int64_t tile_h = std::min(coverage_tile_pixels / tile_w, coverage_tile_rows);
    if (any_tiled) zero_acc(coverage_tile_pixels);
    for (std::int64_t c0 = 0; c0 < width && any_tiled; c0 += tile_w) {
      const std::int64_t c1 = c0 + tile_w < width ? c0 + tile_w : width;
      const std::int64_t w = c1 - c0;
      CoverageSweep sweep(head, p, q);
      for (std::int64_t t0 = 0; t0 < height; t0 += tile_h) {
        const std::int64_t t1 = t0 + tile_h < height ? t0 + tile_h : height;
        for (std::int64_t r = 0; r < t1 - t0; ++r) extents[r].clear();
        bool drew = false;
        sweep.tile(t0, t1, [&](const CoverageQuad& quad) {
          std::int64_t r0 = t0, r1 = t1;
          if (direct) {
            const std::size_t i = static_cast<std::size_t>(&quad - head.quads);
            if (!tiled[i]) return;
            const CoverageSharedRows& s = shared[i];
            r0 = std::max(r0, s.begin);
            r1 = std::min(r1, s.end);
            if (r0 >= r1 || !(quad.umax > double(c0) && quad.umin < double(c1))) return;
          }
          Kernels::draw_rows(quad, r0, r1, c0, c1, acc, w, t0, c0, op, extents);
          drew = true;
        });
        if (direct) {
          if (drew) store_coverage_tile<Kernels>(channel, width, acc, w, t0, t1, c0, extents);
          continue;
        }
        for (std::size_t k = head.head; k < n && tail; ++k) {
          const std::size_t i = frame_box(order, k);
          if (static_cast<std::int64_t>(classes[i]) == c)
            Kernels::draw_rows(setup_coverage_quad(coverage_box_at(boxes_n5, i), g), t0, t1, c0, c1, acc, w, t0, c0, op,
                               extents);
        }
        // Zero the tile (one memset when it spans whole rows), then store what the boxes drew.
        if (w == width)
          zero_output(channel + t0 * width, (t1 - t0) * width);
        else
          for (std::int64_t r = t0; r < t1; ++r) zero_output(channel + r * width + c0, w);
        store_coverage_tile<Kernels>(channel, width, acc, w, t0, t1, c0, extents);
      }
    }
    // Boxes in order of their first row: the box's group (accumulated in its region of acc,
    // then stored) when the box is its first, then the rows no other box reaches, straight
    // into the channel; each after zeroing the channel up to the last row it writes.
    if constexpr (Kernels::direct_u8)
      if (direct) {
        for (std::size_t a = p; a < q; ++a) {
          const CoverageQuad& quad = head.quad(a);
          const std::size_t i = head.keys[a] & 255, root = group[i];
          if (root != none && !tiled[i] && !region[root].drawn) {
            const std::int64_t r0 = region[root].r0, r1 = region[root].r1, c0 = region[root].c0;
            const std::int64_t w = region[root].c1 - c0;
            zero_rows_to(r1);
            zero_acc((r1 - r0) * w);
            for (std::int64_t r = 0; r < r1 - r0; ++r) extents[r].clear();
            for_each_member(root, [&](std::size_t j) {
              Kernels::draw_rows(head.quads[j], shared[j].begin, shared[j].end, c0, c0 + w, acc, w, r0, c0, op,
                                 extents);
            });
            store_coverage_tile<Kernels>(channel, width, acc, w, r0, r1, c0, extents);
            region[root].drawn = true;
          }
          zero_rows_to(quad.row_end);
          const CoverageSharedRows& s = shared[i];
          if (s.empty()) {
            Kernels::draw_rows(quad, quad.row_begin, quad.row_end, 0, width, channel, width, 0, 0, StoreU8{});
          } else {
            Kernels::draw_rows(quad, quad.row_begin, s.begin, 0, width, channel, width, 0, 0, StoreU8{});
            Kernels::draw_rows(quad, s.end, quad.row_end, 0, width, channel, width, 0, 0, StoreU8{});
          }
        }
        zero_rows_to(height);
      }
    p = q;
  }
}

/// One coverage frame: zeroes out (C x H x W) and draws boxes order[0..n) (or 0..n
/// when order is null) combined by `combine`, with the backend's kernels (AVX-512 on
/// that backend, AVX2 for uint8 outputs on avx2, else scalar; all bit-identical);
/// the arguments are already checked.
template <typename T, typename Class, typename Out>
void render_coverage_frame(SimdBackend backend, const T* boxes_n5, const Class* classes, const std::size_t* order,
                           std::size_t n, const PlanGrid<T>& grid, int num_classes, Out* out, CoverageCombine combine) {
  static_assert(
      std::is_same<Out, float>::value || std::is_same<Out, double>::value || std::is_same<Out, std::uint8_t>::value,
      "render_coverage writes float, double or uint8_t");
  auto run = [&](auto kernels, auto op) {
    using Kernels = decltype(kernels);
    if constexpr (std::is_same<Out, std::uint8_t>::value)
      render_coverage_u8<Kernels>(boxes_n5, classes, order, n, grid, num_classes, out, op);
    else
      render_coverage_direct<Kernels>(boxes_n5, classes, order, n, grid, num_classes, out, op);
  };
  auto with_op = [&](auto kernels) {
    if (combine == CoverageCombine::max)
      run(kernels, CombineMax{});
    else
      run(kernels, CombineSum{});
  };
#if PLANVIEW_X86_SIMD
  // AVX2 for uint8 only: on float outputs it measured no faster than the scalar kernels
  // on the paper scene (the float path writes the channel directly, tile by tile);
  // the AVX-512 kernels measured about 10% faster there too.
  if (backend == SimdBackend::avx512) return with_op(Avx512CoverageKernels{});
  if (std::is_same<Out, std::uint8_t>::value && backend == SimdBackend::avx2) return with_op(Avx2CoverageKernels{});
#endif
  (void)backend;
  with_op(ScalarCoverageKernels{});
}

/// Throws std::invalid_argument unless combine is one of CoverageCombine's values.
inline void check_coverage_combine(CoverageCombine combine) {
  if (combine != CoverageCombine::sum && combine != CoverageCombine::max)
    throw std::invalid_argument("combine: must be CoverageCombine::sum or CoverageCombine::max");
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
/// the error is a few ulps of double of the box's corner coordinates in pixels
/// (before rounding to Out): about 1e-13 for boxes within a few grids of it.
///
/// Preconditions are those of check_render_args (as for render_boxes), checked
/// first: on std::invalid_argument nothing has been written. out must hold
/// C * H * W elements. No heap allocation. The first 128 boxes are set up once and
/// drawn tile by tile while each tile of the output is in cache; for uint8_t,
/// further boxes are set up again for every tile of 4096 pixels (slower). With
/// grid.ego_heading != 0 the boxes are first turned by it (views.hpp) into one
/// temporary buffer (one allocation per call).
template <typename T, typename Class, typename Out>
void render_coverage(const T* boxes_n5, const Class* classes, std::size_t n, const PlanGrid<T>& grid, int num_classes,
                     Out* out, CoverageCombine combine = CoverageCombine::sum) {
  static_assert(
      std::is_same<Out, float>::value || std::is_same<Out, double>::value || std::is_same<Out, std::uint8_t>::value,
      "render_coverage writes float, double or uint8_t");
  check_render_args(boxes_n5, classes, n, grid, num_classes);
  detail::check_coverage_combine(combine);
  if (grid.ego_heading != T(0)) {
    const detail::TurnedBoxes<T> turned(boxes_n5, n, grid);
    render_coverage(turned.data(), classes, n, turned.grid, num_classes, out, combine);
    return;
  }
  detail::render_coverage_frame(simd_backend(), boxes_n5, classes, static_cast<const std::size_t*>(nullptr), n, grid,
                                num_classes, out, combine);
}

}  // namespace planview

PLANVIEW_FP_EXACT_END
