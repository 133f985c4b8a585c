// Shared helpers for planview's C++ tests: per-type tolerances, circular angle
// distance in long double, and checks of std::invalid_argument messages.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

namespace pvtest {

/// pi and 2 pi in long double, written out independently of planview's constants.
constexpr long double kPi = 3.141592653589793238462643383279502884L;
constexpr long double kTwoPi = 6.283185307179586476925286766559005768L;

/// Machine epsilon of T, as long double.
template <typename T>
constexpr long double eps() {
  return static_cast<long double>(std::numeric_limits<T>::epsilon());
}

/// Absolute tolerance for an angle result in [0, 2 pi) computed in T from inputs of
/// magnitude `magnitude`: a few ulps of 2 pi, plus what huge inputs inherently lose in
/// T (rounding a - b, and reducing modulo the T value of 2 pi, which is off from the
/// true 2 pi by up to eps / 2 relative: together at most eps * magnitude).
template <typename T>
long double angle_tol(long double magnitude = 0) {
  return 16 * eps<T>() * kTwoPi + 2 * eps<T>() * std::fabs(magnitude);
}

/// Reference wrap of an angle to [0, 2 pi) in long double with the true pi.
inline long double ref_wrap(long double a) {
  long double w = std::fmod(a, kTwoPi);
  if (w < 0) w += kTwoPi;
  if (w >= kTwoPi) w = 0;
  return w;
}

/// Distance between two angles on the circle, in [0, pi].
inline long double circular_distance(long double a, long double b) {
  const long double d = ref_wrap(a - b);
  return d > kPi ? kTwoPi - d : d;
}

/// Runs f and requires it to throw std::invalid_argument whose message contains `needle`.
template <typename F>
void require_invalid_argument(F&& f, const std::string& needle) {
  bool threw = false;
  try {
    f();
  } catch (const std::invalid_argument& e) {
    threw = true;
    INFO("message: " << e.what());
    CHECK(std::string(e.what()).find(needle) != std::string::npos);
  }
  INFO("expected std::invalid_argument mentioning '" << needle << "'");
  CHECK(threw);
}

}  // namespace pvtest
