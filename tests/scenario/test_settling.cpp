// The one settle rule (scenario/settling): checks at every interval and at the limit, the
// first checks never counting, settled before unsettled; and a falling bed that settles.
#include "scenario/settling.hpp"

#include "scenario/packing.hpp"

#include <gtest/gtest.h>

namespace polydem {
namespace {

TEST(SettleRule, ChecksFallOnTheIntervalAndOnALimitThatIsNotAWholeNumberOfThem) {
  const SettleRule rule{1e-4, 2500, 1000, 2000};
  EXPECT_FALSE(atSettleCheck(0, rule));
  EXPECT_FALSE(atSettleCheck(999, rule));
  EXPECT_TRUE(atSettleCheck(1000, rule));
  EXPECT_TRUE(atSettleCheck(2000, rule));
  EXPECT_TRUE(atSettleCheck(2500, rule));  // the limit itself
  EXPECT_FALSE(atSettleCheck(2600, rule));
  EXPECT_TRUE(atSettleCheck(3000, rule));  // past a limit lowered on resume: the next check
}

TEST(SettleRule, EarlyChecksNeverCountAndSettledWinsOverTheLimit) {
  const SettleRule rule{1e-4, 3000, 1000, 2000};
  EXPECT_EQ(judgeSettling(1000, 0.0, rule), SettleVerdict::Settling);  // barely started to fall
  EXPECT_EQ(judgeSettling(2000, 0.5e-4, rule), SettleVerdict::Settled);
  EXPECT_EQ(judgeSettling(2000, 2e-4, rule), SettleVerdict::Settling);
  EXPECT_EQ(judgeSettling(3000, 2e-4, rule), SettleVerdict::AtLimit);
  EXPECT_EQ(judgeSettling(3000, 0.5e-4, rule), SettleVerdict::Settled);
}

TEST(SettleRule, AdvanceStopsAtTheNextCheck) {
  World world{WorldSettings{}};
  const SettleRule rule{1e-4, 2500, 1000, 0};
  EXPECT_EQ(advanceSettling(world, 0, 10000, rule), 1000);
  EXPECT_EQ(advanceSettling(world, 1000, 300, rule), 300);    // the caller's chunk is shorter
  EXPECT_EQ(advanceSettling(world, 2000, 10000, rule), 500);  // up to the limit
  EXPECT_EQ(advanceSettling(world, 2500, 10000, rule), 500);  // past it: to the next multiple
  EXPECT_EQ(world.stepCount(), 2300);
}

TEST(SettleRule, AColumnOfGrainsSettlesBelowItsThreshold) {
  WorldSettings settings;
  settings.timeStep = 1e-5;
  settings.contact.normal.youngModulus = 1e7;
  World world(settings);
  addBox(world, 0.1, 0.3, 0.02);
  DepositSettings fill;
  fill.grains = 30;
  fill.shape.meanRadius = 0.005;
  fill.right = 0.1;
  addGrainsInRows(world, fill, 5000.0);
  const SettleResult result = settle(world, {1e-6, 400000, 1000});
  EXPECT_TRUE(result.settled);
  EXPECT_LT(result.kineticEnergyPerGrain, 1e-6);
  EXPECT_EQ(result.steps % 1000, 0);
  EXPECT_EQ(kineticEnergyPerGrain(world), result.kineticEnergyPerGrain);
}

}  // namespace
}  // namespace polydem
