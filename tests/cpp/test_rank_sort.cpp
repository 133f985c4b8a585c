// The branch-free key sort (kernels/rank_sort.hpp) against std::sort: every SIMD
// backend's sort_keys gives std::sort's order for distinct keys of the rasterizers'
// shape (class << 40 | row << 8 | slot) and for arbitrary distinct keys below 2^63,
// at every size around its vector and group boundaries and past rank_sort_max.
#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/dispatch.hpp"

namespace {

std::vector<std::uint64_t> distinct_keys(std::mt19937_64& rng, std::size_t n, bool raster_shape) {
  std::set<std::uint64_t> seen;
  std::vector<std::uint64_t> keys;
  while (keys.size() < n) {
    const std::uint64_t k =
        raster_shape ? (std::uint64_t(rng() % 3) << 40) | (std::uint64_t(rng() % 600) << 8) | std::uint64_t(keys.size())
                     : rng() >> 1;  // below 2^63
    if (seen.insert(k).second) keys.push_back(k);
  }
  return keys;
}

}  // namespace

TEST_CASE("sort_keys: every backend gives std::sort's order", "[raster][sort]") {
  std::mt19937_64 rng(77);
  const std::size_t sizes[] = {0, 1, 2, 3, 7, 8, 9, 15, 16, 17, 31, 32, 33, 50, 63, 64, 65, 100, 127, 128, 129, 256};
  int checked = 0;
  for (planview::SimdBackend backend : planview::all_simd_backends) {
    if (!planview::simd_backend_supported(backend)) continue;
    for (std::size_t n : sizes)
      for (int t = 0; t < 20; ++t) {
        std::vector<std::uint64_t> keys = distinct_keys(rng, n, t % 2 == 0);
        // Extremes: the smallest key and the largest below 2^63.
        if (n >= 2 && t % 5 == 1) {
          keys[0] = 0;
          keys[n - 1] = (std::uint64_t(1) << 63) - 1;
        }
        std::vector<std::uint64_t> want = keys;
        std::sort(want.begin(), want.end());
        planview::detail::sort_keys(backend, keys.data(), keys.size());
        INFO("backend " << planview::simd_backend_name(backend) << " n " << n << " trial " << t);
        REQUIRE(keys == want);
        ++checked;
      }
  }
  CHECK(checked >= int(sizeof sizes / sizeof sizes[0]) * 20);
}
