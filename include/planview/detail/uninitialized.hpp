// Stack arrays left uninitialized, for the rasterizer's per-call scratch.
#pragma once

#include <cstddef>
#include <type_traits>

namespace planview {
namespace detail {

/// Room for N objects of a trivially copyable type, left uninitialized; it converts
/// to T*. The rasterizer's per-call arrays of box setups are written before they
/// are read, and their types' default member initializers made a plain array cost
/// a memset of its whole size (20 KB for 256 BoxSpans) on every call, evicting the
/// output's tiles from L1 as well. Elements are written by assignment of whole
/// objects (implicit-lifetime types, trivially destructible).
template <typename T, std::size_t N>
class UninitializedArray {
  static_assert(std::is_trivially_copyable<T>::value && std::is_trivially_destructible<T>::value,
                "UninitializedArray holds trivially copyable, trivially destructible types only");

 public:
  UninitializedArray() {}  // NOLINT: leaves the bytes indeterminate on purpose
  UninitializedArray(const UninitializedArray&) = delete;
  UninitializedArray& operator=(const UninitializedArray&) = delete;

  T* data() { return reinterpret_cast<T*>(bytes_); }
  const T* data() const { return reinterpret_cast<const T*>(bytes_); }
  operator T*() { return data(); }              // NOLINT: used as the array it replaces
  operator const T*() const { return data(); }  // NOLINT

 private:
  alignas(T) unsigned char bytes_[sizeof(T) * N];
};

}  // namespace detail
}  // namespace planview
