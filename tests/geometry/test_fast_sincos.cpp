// sinCos against the correctly rounded sine and cosine (long double, 64-bit mantissa,
// stands in for them): at most 2.5 ulp (measured 2.24) over the angles grains reach, exact quadrant
// symmetry, and the fallback beyond its range.
#include "geometry/fast_sincos.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace polydem {
namespace {

double ulpError(double value, long double reference) {
  const double rounded = static_cast<double>(reference);
  const double ulp =
      std::nextafter(std::fabs(rounded), std::numeric_limits<double>::infinity()) - std::fabs(rounded);
  return static_cast<double>(std::fabs(static_cast<long double>(value) - reference) / ulp);
}

TEST(FastSinCos, WithinTwoAndAHalfUlpOverTheGrainsRange) {
  SplitMix64 rng = SplitMix64::forStream(5, 0);
  double worstSin = 0.0;
  double worstCos = 0.0;
  for (int i = 0; i < 200000; ++i) {
    // Small angles (most grains) and the whole range, both signs.
    const double angle =
        (i % 2 == 0 ? rng.uniform(-7.0, 7.0) : rng.uniform(-kFastSinCosRange, kFastSinCosRange));
    double s = 0.0, c = 0.0;
    sinCos(angle, s, c);
    worstSin = std::max(worstSin, ulpError(s, sinl(static_cast<long double>(angle))));
    worstCos = std::max(worstCos, ulpError(c, cosl(static_cast<long double>(angle))));
  }
  EXPECT_LE(worstSin, 2.5);
  EXPECT_LE(worstCos, 2.5);
}

TEST(FastSinCos, ExactAtZeroAndSymmetric) {
  double s = 1.0, c = 0.0;
  sinCos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  for (double angle : {0.1, 1.0, 2.5, 100.0, 12345.678}) {
    double sp = 0, cp = 0, sm = 0, cm = 0;
    sinCos(angle, sp, cp);
    sinCos(-angle, sm, cm);
    EXPECT_EQ(sp, -sm) << angle;
    EXPECT_EQ(cp, cm) << angle;
    EXPECT_NEAR(sp * sp + cp * cp, 1.0, 4e-16) << angle;
  }
}

TEST(FastSinCos, BeyondItsRangeFallsBackToTheLibrary) {
  for (double angle : {2e5, -3.7e8, 1e300}) {
    double s = 0, c = 0;
    sinCos(angle, s, c);
    EXPECT_EQ(s, std::sin(angle));
    EXPECT_EQ(c, std::cos(angle));
  }
  double s = 0, c = 0;
  sinCos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(FastSinCos, FourAtOnceGiveTheBitsOfFourCalls) {
  // Every quadrant and both signs, the quadrants' edges, signed zeros; then angles out
  // of range in one lane, which send the four to the scalar calls.
  SplitMix64 rng = SplitMix64::forStream(7, 0);
  const double halfPi = 1.5707963267948966;
  std::vector<double> angles = {0.0, -0.0, halfPi, -halfPi, 0.5 * halfPi, -0.5 * halfPi, 3 * halfPi, 1e-300};
  for (int i = 0; i < 40000; ++i)
    angles.push_back(i % 2 == 0 ? rng.uniform(-7.0, 7.0) : rng.uniform(-kFastSinCosRange, kFastSinCosRange));
  angles.insert(angles.end(), {0.3, 2e5, -1.0, 4.0});
  angles.insert(angles.end(), {std::numeric_limits<double>::quiet_NaN(), 1.0, 2.0, 3.0});
  bool vectorRan = false;
  for (std::size_t i = 0; i + 4 <= angles.size(); i += 4) {
    double sine[4], cosine[4];
    vectorRan = sinCosFourVector(angles.data() + i, sine, cosine) || vectorRan;
    sinCosFour(angles.data() + i, sine, cosine);
    for (int k = 0; k < 4; ++k) {
      double s = 0, c = 0;
      sinCos(angles[i + k], s, c);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(sine[k]), std::bit_cast<std::uint64_t>(s)) << angles[i + k];
      EXPECT_EQ(std::bit_cast<std::uint64_t>(cosine[k]), std::bit_cast<std::uint64_t>(c)) << angles[i + k];
    }
  }
  if (!vectorRan) GTEST_SKIP() << "this CPU has no AVX2: only the scalar path was compared";
}

}  // namespace
}  // namespace polydem
