// Reads fuzzer bytes as typed values: raw doubles (NaN, infinities, denormals, -0.0
// and 1e300 included), small integers in a range, and raw int32s.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace planview_fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }

  /// The next 8 bytes as a double (zeros past the end).
  double raw_double() {
    double v = 0;
    take(&v, sizeof v);
    return v;
  }

  /// A double that is raw bits half of the time and a "reasonable" value otherwise,
  /// so both the edge cases and real geometry get explored.
  double any_double(double scale) {
    const std::uint8_t mode = byte();
    if (mode & 1) return raw_double();
    return (static_cast<double>(static_cast<std::int16_t>(u16())) / 64.0) * scale / 64.0;
  }

  std::uint8_t byte() {
    std::uint8_t v = 0;
    take(&v, 1);
    return v;
  }

  std::uint16_t u16() {
    std::uint16_t v = 0;
    take(&v, 2);
    return v;
  }

  std::int32_t raw_int32() {
    std::int32_t v = 0;
    take(&v, 4);
    return v;
  }

  /// An integer in [lo, hi].
  std::int64_t in_range(std::int64_t lo, std::int64_t hi) {
    return lo + static_cast<std::int64_t>(u16() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  void take(void* out, std::size_t n) {
    const std::size_t k = pos_ + n <= size_ ? n : (pos_ < size_ ? size_ - pos_ : 0);
    std::memcpy(out, data_ + pos_, k);
    pos_ += n;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace planview_fuzz
