// A fast sine and cosine of one angle for the rasterizer's per-box setup.
//
// libm's sin and cos were most of the setup's time. This is fdlibm's reduction by
// pi/2 (Cody-Waite, two parts, exact for |x| < 2^19 * pi/2) and its kernel
// polynomials on [-pi/4, pi/4], accurate to about one ulp; larger angles fall back
// to libm. Deterministic: no FMA contraction (detail/config.hpp).
#pragma once

#include <cmath>

#include "planview/detail/config.hpp"

PLANVIEW_FP_EXACT_BEGIN

namespace planview {
namespace detail {

/// sin(x) and cos(x) for finite x; NaN or infinity give NaN.
inline void fast_sincos(double x, double& sin_x, double& cos_x) {
  if (!(std::abs(x) < 823549.6)) {  // 2^19 * pi/2; also NaN and infinities
    sin_x = std::sin(x);
    cos_x = std::cos(x);
    return;
  }
  constexpr double two_over_pi = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
  constexpr double pio2_1t = 6.07710050650619224932e-11;  // pi/2 - pio2_1
  // Nearest integer without a libm call (round half away from zero is as good here).
  const double k = double(static_cast<long long>(x * two_over_pi + (x < 0.0 ? -0.5 : 0.5)));
  const double r = (x - k * pio2_1) - k * pio2_1t;
  const double z = r * r;
  // fdlibm __kernel_sin and __kernel_cos (tail terms dropped: |r| <= pi/4 + tiny).
  const double s = r + r * z *
                           (-1.66666666666666324348e-01 +
                            z * (8.33333333332248946124e-03 +
                                 z * (-1.98412698298579493134e-04 +
                                      z * (2.75573137070700676789e-06 +
                                           z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double c = w + (((1.0 - w) - hz) +
                        z * z *
                            (4.16666666666666019037e-02 +
                             z * (-1.38888888888741095749e-03 +
                                  z * (2.48015872894767294178e-05 +
                                       z * (-2.75573143513906633035e-07 +
                                            z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11))))));
  switch (static_cast<long long>(k) & 3) {
    case 0:
      sin_x = s;
      cos_x = c;
      break;
    case 1:
      sin_x = c;
      cos_x = -s;
      break;
    case 2:
      sin_x = -s;
      cos_x = -c;
      break;
    default:
      sin_x = -c;
      cos_x = s;
      break;
  }
}

/// Other scalar types use libm.
template <typename T>
void fast_sincos(T x, T& sin_x, T& cos_x) {
  sin_x = std::sin(x);
  cos_x = std::cos(x);
}

}  // namespace detail
}  // namespace planview

PLANVIEW_FP_EXACT_END
