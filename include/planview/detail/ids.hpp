// Range checks of integer ids (class ids, frame indices, target actions) of any type.
#pragma once

#include <cstdint>
#include <type_traits>

namespace planview {
namespace detail {

/// Whether the integer id lies in [0, count) for any integer type: compared as unsigned
/// after the sign test, so that a uint64 id above INT64_MAX cannot pass as negative (a
/// cast to int64 would wrap it).
template <typename I>
constexpr bool id_in_range(I id, std::uint64_t count) {
  static_assert(std::is_integral<I>::value, "ids must be integers");
  if constexpr (std::is_signed<I>::value) {
    if (id < 0) return false;
  }
  return static_cast<std::uint64_t>(id) < count;
}

}  // namespace detail
}  // namespace planview
