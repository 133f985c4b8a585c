// Sorting the rasterizers' per-frame keys (class, first row, slot: distinct 64-bit
// integers) without a branch on their values. std::sort mispredicts about every other
// comparison on keys that change from frame to frame: 50 keys took ~750 ns, as long
// as drawing a third of the paper scene's boxes. A key's place in the sorted order is
// the number of keys below it; the SIMD kernels count that for 4 or 8 keys at once
// (one compare and one masked add per key and vector of keys), O(n^2) but branch
// free, then write each key to its place. The keys being distinct, every method gives
// the same order.
#pragma once

#include "planview/detail/config.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>

#if PLANVIEW_X86_SIMD
#include <immintrin.h>
#endif

namespace planview {
namespace detail {

#if PLANVIEW_X86_SIMD

/// Keys up to this many are sorted by rank (beyond, by std::sort: O(n^2) grows too fast).
constexpr std::size_t rank_sort_max = 128;

namespace avx512 {

PLANVIEW_AVX512_WARNINGS_BEGIN

/// Sorts the distinct keys[0, n) ascending, n <= rank_sort_max: lane i of a vector of
/// 8 keys counts the keys below it, 4 vectors per pass over the keys.
PLANVIEW_TARGET("avx2,avx512f")
inline void rank_sort(std::uint64_t* keys, std::size_t n) {
  alignas(64) std::uint64_t padded[rank_sort_max], rank[rank_sort_max];
  // The lanes past n only fill the last vectors: only the real keys are counted, and the
  // padding's own counts are not used.
  const std::size_t groups = (n + 31) / 32;
  std::memcpy(padded, keys, n * sizeof(std::uint64_t));
  for (std::size_t i = n; i < groups * 32; ++i) padded[i] = 0;
  const __m512i one = _mm512_set1_epi64(1);
  for (std::size_t g = 0; g < groups; ++g) {
    const std::uint64_t* k = padded + 32 * g;
    const __m512i k0 = _mm512_load_si512(k), k1 = _mm512_load_si512(k + 8);
    const __m512i k2 = _mm512_load_si512(k + 16), k3 = _mm512_load_si512(k + 24);
    __m512i r0 = _mm512_setzero_si512(), r1 = r0, r2 = r0, r3 = r0;
    for (std::size_t j = 0; j < n; ++j) {
      const __m512i b = _mm512_set1_epi64(static_cast<long long>(keys[j]));
      r0 = _mm512_mask_add_epi64(r0, _mm512_cmpgt_epu64_mask(k0, b), r0, one);
      r1 = _mm512_mask_add_epi64(r1, _mm512_cmpgt_epu64_mask(k1, b), r1, one);
      r2 = _mm512_mask_add_epi64(r2, _mm512_cmpgt_epu64_mask(k2, b), r2, one);
      r3 = _mm512_mask_add_epi64(r3, _mm512_cmpgt_epu64_mask(k3, b), r3, one);
    }
    _mm512_store_si512(rank + 32 * g, r0);
    _mm512_store_si512(rank + 32 * g + 8, r1);
    _mm512_store_si512(rank + 32 * g + 16, r2);
    _mm512_store_si512(rank + 32 * g + 24, r3);
  }
  for (std::size_t i = 0; i < n; ++i) keys[rank[i]] = padded[i];  // ranks are 0..n-1, each once
}

PLANVIEW_AVX512_WARNINGS_END

}  // namespace avx512

namespace avx2 {

/// avx512::rank_sort with 4 keys per vector (signed compares: the keys are below 2^63).
PLANVIEW_TARGET("avx2")
inline void rank_sort(std::uint64_t* keys, std::size_t n) {
  alignas(32) std::uint64_t padded[rank_sort_max], rank[rank_sort_max];
  const std::size_t groups = (n + 15) / 16;
  std::memcpy(padded, keys, n * sizeof(std::uint64_t));
  for (std::size_t i = n; i < groups * 16; ++i) padded[i] = 0;  // as in avx512::rank_sort
  for (std::size_t g = 0; g < groups; ++g) {
    const __m256i* k = reinterpret_cast<const __m256i*>(padded + 16 * g);
    const __m256i k0 = _mm256_load_si256(k), k1 = _mm256_load_si256(k + 1);
    const __m256i k2 = _mm256_load_si256(k + 2), k3 = _mm256_load_si256(k + 3);
    __m256i r0 = _mm256_setzero_si256(), r1 = r0, r2 = r0, r3 = r0;
    for (std::size_t j = 0; j < n; ++j) {
      const __m256i b = _mm256_set1_epi64x(static_cast<long long>(keys[j]));
      // A true compare is -1: subtracting it counts one.
      r0 = _mm256_sub_epi64(r0, _mm256_cmpgt_epi64(k0, b));
      r1 = _mm256_sub_epi64(r1, _mm256_cmpgt_epi64(k1, b));
      r2 = _mm256_sub_epi64(r2, _mm256_cmpgt_epi64(k2, b));
      r3 = _mm256_sub_epi64(r3, _mm256_cmpgt_epi64(k3, b));
    }
    __m256i* r = reinterpret_cast<__m256i*>(rank + 16 * g);
    _mm256_store_si256(r, r0);
    _mm256_store_si256(r + 1, r1);
    _mm256_store_si256(r + 2, r2);
    _mm256_store_si256(r + 3, r3);
  }
  for (std::size_t i = 0; i < n; ++i) keys[rank[i]] = padded[i];
}

}  // namespace avx2

#endif  // PLANVIEW_X86_SIMD

}  // namespace detail
}  // namespace planview
