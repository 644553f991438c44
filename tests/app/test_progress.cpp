// Honest progress (apps/polydem/progress.cpp): the work model in particle-steps and the
// rate estimator, replayed on a synthetic history of the paper preset's shape, where the
// rate changes from stage to stage (the first deposition, with a quarter of the grains,
// runs four times as many steps per second, and a little more work per second too, as
// its falling grains touch less), with noise and checkpoint stalls.
#include "progress.hpp"

#include "io/presets.hpp"
#include "scenario/pullout.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace polydem::app {
namespace {

TEST(RateEstimator, ConstantRateIsMeasuredExactlyFromTheSecondSample) {
  RateEstimator rate(60.0);
  EXPECT_FALSE(rate.ready());
  EXPECT_TRUE(std::isnan(rate.secondsLeft(100.0)));
  rate.addSample(10.0, 500.0);  // origin: a session that starts with work done
  EXPECT_FALSE(rate.ready());
  for (int i = 1; i <= 100; ++i) rate.addSample(10.0 + i, 500.0 + 40.0 * i);
  EXPECT_NEAR(rate.rate(), 40.0, 1e-9);
  EXPECT_NEAR(rate.secondsLeft(400.0), 10.0, 1e-9);
  rate.addSample(110.0, 9999.0);  // same instant again: ignored
  EXPECT_NEAR(rate.rate(), 40.0, 1e-9);
}

TEST(RateEstimator, ForgetsAnOldRateWithItsTimeConstant) {
  RateEstimator rate(60.0);
  double work = 0.0;
  rate.addSample(0.0, work);
  for (int t = 1; t <= 600; ++t) rate.addSample(t, work += 100.0);   // 10 minutes at 100/s
  for (int t = 601; t <= 780; ++t) rate.addSample(t, work += 50.0);  // then 3 minutes at 50/s
  // After 3 time constants the old rate weighs exp(-3) of the time: within 5 %.
  EXPECT_NEAR(rate.rate(), 50.0 + 50.0 * std::exp(-3.0), 0.5);
  EXPECT_LT(rate.rate(), 1.05 * 50.0);
}

TEST(WorkOf, CappedStagesAreBoundsUntilTheyEnd) {
  const std::vector<StageWork> stages = {
      {100.0, 10.0, true}, {100.0, 40.0, true}, {5.0, 40.0, false}, {400.0, 40.0, false}};
  WorkEstimate w = workOf(stages, 0, 20.0);
  EXPECT_DOUBLE_EQ(w.done, 200.0);
  EXPECT_DOUBLE_EQ(w.total, 1000.0 + 4000.0 + 200.0 + 16000.0);
  EXPECT_TRUE(w.totalIsBound);
  // A stage held past its cap and resumed with a larger one counts what it ran.
  w = workOf(stages, 0, 150.0);
  EXPECT_DOUBLE_EQ(w.done, 1500.0);
  EXPECT_DOUBLE_EQ(w.total, 1500.0 + 4000.0 + 200.0 + 16000.0);
  // In the pull: no cap left, the total is exact.
  const std::vector<StageWork> ended = {
      {30.0, 10.0, false}, {60.0, 40.0, false}, {5.0, 40.0, false}, {400.0, 40.0, false}};
  w = workOf(ended, 3, 100.0);
  EXPECT_FALSE(w.totalIsBound);
  EXPECT_DOUBLE_EQ(w.done, 300.0 + 2400.0 + 200.0 + 4000.0);
  EXPECT_DOUBLE_EQ(w.total, 300.0 + 2400.0 + 200.0 + 16000.0);
  w = workOf(ended, 4, 0.0);
  EXPECT_DOUBLE_EQ(w.done, w.total);
}

TEST(PulloutWork, CountsEachStageWithItsOwnGrainsAndTheDepositionsAtTheirCap) {
  const PulloutConfig config = *presetConfig("tiny");
  Pullout run(config, 1);
  const double cap = static_cast<double>(stepsFor(config.deposition.maxSettleTime, config.time.dt));
  const double below = config.deposition.grainsBelow;
  const double all = below + config.deposition.grainsAbove;
  const double relax = static_cast<double>(stepsFor(config.deposition.relaxTime, config.time.dt));
  const double pull = static_cast<double>(stepsFor(config.pull.duration, config.time.dt));
  WorkEstimate w = pulloutWork(run, config);
  EXPECT_DOUBLE_EQ(w.done, 0.0);
  EXPECT_DOUBLE_EQ(w.total, cap * below + (cap + relax + pull) * all);
  EXPECT_TRUE(w.totalIsBound);
  run.advance(500);
  w = pulloutWork(run, config);
  EXPECT_DOUBLE_EQ(w.done, 500.0 * below);  // a step of the first stage moves its grains only
}

// --- a synthetic history of the paper preset ---------------------------------------------

/// One chunk of steps of the replayed run.
struct Chunk {
  std::size_t stage;
  double steps;
  double grains;
  double seconds;  ///< wall time of the chunk
};

struct History {
  std::vector<StageWork> plan;  ///< at the caps
  std::vector<double> actualSteps;
  std::vector<Chunk> chunks;
  double totalSeconds = 0.0;
};

/// The paper preset's shape (dt = 2.5e-6 s): 3250 grains for up to 3 s (settles after
/// 1.25 s), 12150 for up to 3 s (settles after 2 s), 0.05 s of relaxation and 20 s of pull.
/// Speed in particle-steps per second: 1.6e7 while the first grains fall, 1.2e7 in the
/// second deposition, 1.0e7 in the pull; +-20 % noise per chunk of 2000 steps and a 4 s
/// stall (a checkpoint) every 80 chunks.
History paperHistory() {
  History h;
  const double cap = 3.0 / 2.5e-6;
  h.plan = {{cap, 3250.0, true},
            {cap, 12150.0, true},
            {0.05 / 2.5e-6, 12150.0, false},
            {20.0 / 2.5e-6, 12150.0, false}};
  h.actualSteps = {1.25 / 2.5e-6, 2.0 / 2.5e-6, 0.05 / 2.5e-6, 20.0 / 2.5e-6};
  const double speed[] = {1.6e7, 1.2e7, 1.0e7, 1.0e7};
  std::uint64_t state = 12345;
  auto uniform = [&state] {  // a small LCG: the history is the same on every machine
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  long count = 0;
  for (std::size_t s = 0; s < h.plan.size(); ++s) {
    for (double done = 0.0; done < h.actualSteps[s];) {
      const double steps = std::min(2000.0, h.actualSteps[s] - done);
      double seconds = steps * h.plan[s].grains / (speed[s] * (0.8 + 0.4 * uniform()));
      if (++count % 80 == 0) seconds += 4.0;
      h.chunks.push_back({s, steps, h.plan[s].grains, seconds});
      h.totalSeconds += seconds;
      done += steps;
    }
  }
  return h;
}

TEST(ProgressEstimate, OnThePaperHistoryTheFinishTimeConvergesAndNeverSwingsByMoreThanAFactor1p5) {
  const History h = paperHistory();
  RateEstimator rate;  // the command line's: 5 minutes
  std::vector<StageWork> plan = h.plan;
  double wall = 0.0;
  double stepsInStage = 0.0;
  std::size_t stage = 0;
  rate.addSample(0.0, 0.0);
  double lowest = 1e300, highest = 0.0;        // the predicted finish over the run, after its first minute
  double worstLate = 0.0;                      // |error| once the pull has run 15 minutes
  double oldLowest = 1e300, oldHighest = 0.0;  // the former estimate, elapsed * (1 - f) / f by steps
  double pullStartWall = -1.0;
  const double oldSettle = 0.25 * h.plan[0].steps;
  const double oldTotal = 2.0 * oldSettle + h.plan[2].steps + h.plan[3].steps;
  for (const Chunk& c : h.chunks) {
    if (c.stage != stage) {
      if (stage < 2) plan[stage] = {h.actualSteps[stage], plan[stage].grains, false};  // the stage settled
      stage = c.stage;
      stepsInStage = 0.0;
      if (stage == 3) pullStartWall = wall;
    }
    wall += c.seconds;
    stepsInStage += c.steps;
    const WorkEstimate w = workOf(plan, stage, stepsInStage);
    rate.addSample(wall, w.done);
    if (wall < 60.0) continue;
    const double finish = wall + rate.secondsLeft(w.total - w.done);
    lowest = std::min(lowest, finish);
    highest = std::max(highest, finish);
    if (pullStartWall >= 0.0 && wall - pullStartWall > 900.0)
      worstLate = std::max(worstLate, std::abs(finish - h.totalSeconds) / h.totalSeconds);
    // The former percentage: each deposition at a quarter of its cap, steps uncounted by grains.
    const double inStage = std::min(stepsInStage, stage < 2 ? oldSettle : 1e300);
    const double before[] = {0.0, oldSettle, 2.0 * oldSettle, 2.0 * oldSettle + h.plan[2].steps};
    const double oldFraction = (before[stage] + inStage) / oldTotal;
    const double oldFinish = wall / oldFraction;
    oldLowest = std::min(oldLowest, oldFinish);
    oldHighest = std::max(oldHighest, oldFinish);
  }
  ASSERT_GT(pullStartWall, 0.0);
  // The run takes about 3.1 h. The estimate of its end never leaves [1/1.5, 1.5] of the
  // truth (measured: 0.71 to 1.01: early on, the fast first deposition's rate is taken
  // for the whole run's), it swings by less than a factor 1.5 in all (1.43), and once the
  // pull has run three time constants the end is known within 5 % (3.7 %: the noise and
  // the stalls within the five-minute window).
  EXPECT_GT(lowest, h.totalSeconds / 1.5);
  EXPECT_LT(highest, h.totalSeconds * 1.5);
  EXPECT_LT(highest / lowest, 1.5);
  EXPECT_LT(worstLate, 0.05);
  // The former estimate on the same history swung by a factor 7.3 (0.17 to 1.25 of the truth).
  EXPECT_GT(oldHighest / oldLowest, 5.0);
}

}  // namespace
}  // namespace polydem::app
