// sinCos: sine and cosine of a body's angle, once per body and step.
//
// glibc's sincos spends ~200 instructions a call on its checks and its range reduction
// for arguments of any size; a grain's cumulative angle stays within a few thousand
// radians, so a three-part Cody-Waite reduction by pi/2 and Taylor polynomials on
// [-pi/4, pi/4] (truncation below 1e-17, so within 2.5 ulp of the correctly
// rounded value; tests/geometry/test_fast_sincos.cpp measures it) do the same job in
// about a quarter of the time; sinCosFour does four angles in one AVX2 stream. The same operations in the
// same order on every machine and thread count, like the rest of the step (-ffp-contract=off keeps the
// compiler from fusing them differently). Arguments beyond kFastSinCosRange use std::sin and
// std::cos.
#pragma once

#include <cmath>

namespace polydem {

/// |angle| up to which the fast reduction is accurate (rad).
inline constexpr double kFastSinCosRange = 1e5;

namespace detail {

/// The reduction and the two polynomials on one angle (T = double) or on several (T a
/// vector of doubles, sinCosFour): one source, so the lanes do the scalar operations in
/// the scalar order. `quadrant` is nearbyint(angle * 2/pi); r in [-pi/4, pi/4] (a little
/// more) gives sin r and cos r.
template <class T>
inline void sinCosOfReduced(const T& angle, const T& quadrant, T& sine, T& cosine) {
  // pi/2 in three parts of 33 bits (the last rounded): their products with a quadrant
  // count below 2^20 (angles up to 1.6e6 rad) are exact.
  constexpr double kHalfPi1 = 1.5707963267341256;      // 33 bits
  constexpr double kHalfPi2 = 6.077100506303966e-11;   // next 33 bits
  constexpr double kHalfPi3 = 2.0222662487959506e-21;  // the rest, rounded
  const T r = ((angle - quadrant * kHalfPi1) - quadrant * kHalfPi2) - quadrant * kHalfPi3;
  const T r2 = r * r;
  // Taylor series: sin up to r^17, cos up to r^18 (|r| <= pi/4 + a little).
  sine = r + r * r2 *
                 (-1.0 / 6 +
                  r2 * (1.0 / 120 +
                        r2 * (-1.0 / 5040 +
                              r2 * (1.0 / 362880 +
                                    r2 * (-1.0 / 39916800 +
                                          r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000 +
                                                                         r2 * (1.0 / 355687428096000))))))));
  cosine =
      1.0 + r2 * (-0.5 + r2 * (1.0 / 24 +
                               r2 * (-1.0 / 720 +
                                     r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                                                               r2 * (1.0 / 479001600 +
                                                                     r2 * (-1.0 / 87178291200 +
                                                                           r2 * (1.0 / 20922789888000))))))));
}

inline constexpr double kTwoOverPi = 0.6366197723675814;

}  // namespace detail

inline void sinCos(double angle, double& sine, double& cosine) {
  if (!(std::fabs(angle) <= kFastSinCosRange)) {
    sine = std::sin(angle);
    cosine = std::cos(angle);
    return;
  }
  const double quadrant = std::nearbyint(angle * detail::kTwoOverPi);
  double s = 0.0;
  double c = 0.0;
  detail::sinCosOfReduced(angle, quadrant, s, c);
  switch (static_cast<long>(quadrant) & 3) {
    case 0:
      sine = s, cosine = c;
      break;
    case 1:
      sine = c, cosine = -s;
      break;
    case 2:
      sine = -s, cosine = -c;
      break;
    default:
      sine = -c, cosine = s;
      break;
  }
}

/// sinCos of angle[0..3] into sine[0..3] and cosine[0..3]: four lanes of one AVX2
/// instruction stream where the CPU has it and every angle is within kFastSinCosRange,
/// else four calls; the same bits either way (tests/geometry/test_fast_sincos.cpp).
void sinCosFour(const double* angle, double* sine, double* cosine);

/// sinCosFour on the vector path only, for the test that compares it with sinCos;
/// false (nothing written) where the CPU has no AVX2 or an angle is out of range.
bool sinCosFourVector(const double* angle, double* sine, double* cosine);

}  // namespace polydem
