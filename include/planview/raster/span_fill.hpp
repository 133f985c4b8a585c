// Stage 2 of the box rasterizer: write one constant value over a span of a row.
//
// Spans are short (a car is ~15 px wide on the paper's grid), so a call to memset
// per span costs more than the stores. Setting a constant is idempotent, so a span
// of n bytes is written with two possibly overlapping stores of the largest power
// of two <= n (up to 32 bytes), and longer spans with a loop of 32-byte stores plus
// one overlapping tail store. Every store stays inside [begin, end).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "planview/detail/config.hpp"

namespace planview {
namespace detail {

/// 32 bytes holding value repeated: the source of the constant stores.
template <typename Out>
struct ConstantBlock {
  alignas(32) unsigned char bytes[32];
  explicit ConstantBlock(Out value) {
    for (std::size_t i = 0; i < 32; i += sizeof(Out)) std::memcpy(bytes + i, &value, sizeof(Out));
  }
};

/// Copies n bytes (n a power of two, <= 32) of the constant block to p.
template <std::size_t N>
PLANVIEW_ALWAYS_INLINE void store_constant(unsigned char* p, const unsigned char* block) {
  std::memcpy(p, block, N);
}

/// Writes the constant block's value over bytes [p, p + n); n is a multiple of the value size.
PLANVIEW_ALWAYS_INLINE void fill_constant_bytes(unsigned char* p, std::size_t n, const unsigned char* block) {
  if (n >= 32) {
    unsigned char* const end = p + n;
    for (; p + 32 <= end; p += 32) store_constant<32>(p, block);
    if (p != end) store_constant<32>(end - 32, block);
  } else if (n >= 16) {
    store_constant<16>(p, block);
    store_constant<16>(p + n - 16, block);
  } else if (n >= 8) {
    store_constant<8>(p, block);
    store_constant<8>(p + n - 8, block);
  } else if (n >= 4) {
    store_constant<4>(p, block);
    store_constant<4>(p + n - 4, block);
  } else if (n >= 2) {
    store_constant<2>(p, block);
    store_constant<2>(p + n - 2, block);
  } else if (n == 1) {
    *p = block[0];
  }
}

/// Sets row[begin, end) to the block's value (nothing when begin >= end).
template <typename Out>
PLANVIEW_ALWAYS_INLINE void fill_span(Out* row, std::int64_t begin, std::int64_t end, const ConstantBlock<Out>& block) {
  if (begin < end)
    fill_constant_bytes(reinterpret_cast<unsigned char*>(row + begin),
                        static_cast<std::size_t>(end - begin) * sizeof(Out), block.bytes);
}

}  // namespace detail
}  // namespace planview
