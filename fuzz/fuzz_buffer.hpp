// An output buffer with guard bytes on both sides, for the fuzz targets' oracles:
// nothing may be written outside it, and a refused input must leave it untouched.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace planview_fuzz {

constexpr std::size_t guard = 64;
constexpr std::uint8_t sentinel = 0xA5;

template <typename Out>
struct Buffer {
  std::vector<unsigned char> bytes;
  std::size_t count;
  explicit Buffer(std::size_t n) : bytes(2 * guard + n * sizeof(Out), sentinel), count(n) {}
  Out* data() { return reinterpret_cast<Out*>(bytes.data() + guard); }
  /// Traps unless both guards still hold the sentinel.
  void check_guards() const {
    for (std::size_t i = 0; i < guard; ++i)
      if (bytes[i] != sentinel || bytes[bytes.size() - 1 - i] != sentinel) __builtin_trap();
  }
  /// Whether no byte (inside or outside) has been written.
  bool untouched() const {
    for (unsigned char b : bytes)
      if (b != sentinel) return false;
    return true;
  }
};

}  // namespace planview_fuzz
