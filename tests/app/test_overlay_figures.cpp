// The statistics of the cross-run figures on curves whose answers are known: the median
// and min-max of three runs at common and at interpolated dh, runs of different length,
// NaN readings; the steady-state mean and standard deviation from a dh on.
#include "overlay_figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace polydem::app {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(AcrossRuns, MedianAndExtremesOfThreeRuns) {
  // Runs of one preset record at the same dh; the third stops early and has a gap.
  const std::vector<RunCurve> curves{{{0.0, 1.0, 2.0, 3.0}, {1.0, 2.0, 3.0, 4.0}},
                                     {{0.0, 1.0, 2.0, 3.0}, {5.0, 0.0, 1.0, 2.0}},
                                     {{0.0, 1.0, 2.0}, {3.0, kNan, 9.0}}};
  const AcrossRuns spread = acrossRuns(curves);
  ASSERT_EQ(spread.dh, (std::vector<double>{0.0, 1.0, 2.0, 3.0}));
  EXPECT_EQ(spread.median[0], 3.0);
  EXPECT_EQ(spread.low[0], 1.0);
  EXPECT_EQ(spread.high[0], 5.0);
  // The third run's NaN is left out: the median of two is their mean.
  EXPECT_EQ(spread.median[1], 1.0);
  EXPECT_EQ(spread.low[1], 0.0);
  EXPECT_EQ(spread.high[1], 2.0);
  EXPECT_EQ(spread.median[2], 3.0);
  EXPECT_EQ(spread.high[2], 9.0);
  // Past the third run's end only two runs remain.
  EXPECT_EQ(spread.median[3], 3.0);
  EXPECT_EQ(spread.low[3], 2.0);
  EXPECT_EQ(spread.high[3], 4.0);
}

TEST(AcrossRuns, ARunOnOtherDhIsInterpolated) {
  // The second run records halfway between the first's records: a line y = 10 dh read at
  // the first's dh.
  const std::vector<RunCurve> curves{{{0.0, 1.0, 2.0}, {0.0, 0.0, 0.0}}, {{0.5, 1.5}, {5.0, 15.0}}};
  const AcrossRuns spread = acrossRuns(curves);
  EXPECT_EQ(spread.high[0], 0.0);  // before the second run's first record: only the first
  EXPECT_NEAR(spread.high[1], 10.0, 1e-12);
  EXPECT_NEAR(spread.median[1], 5.0, 1e-12);
  EXPECT_EQ(spread.high[2], 0.0);
  EXPECT_TRUE(acrossRuns({}).dh.empty());
}

TEST(SteadyMean, FromTheRangeStartToTheEnd) {
  const std::vector<double> dh{0.0, 0.05, 0.08, 0.1, 0.12, 0.2};
  const std::vector<double> z{4.0, 4.0, 3.0, kNan, 3.5, 4.0};
  const auto [mean, std] = steadyMean(dh, z, 0.08);
  EXPECT_NEAR(mean, 3.5, 1e-12);
  EXPECT_NEAR(std, 0.5, 1e-12);
  const auto [none, noneStd] = steadyMean(dh, z, 0.3);
  EXPECT_TRUE(std::isnan(none) && std::isnan(noneStd));
  EXPECT_EQ(steadyMean({0.1}, {2.0}, 0.0).second, 0.0);
}

}  // namespace
}  // namespace polydem::app
