#include "run/run_progress.hpp"

#include "scenario/pullout.hpp"

#include <algorithm>
#include <cmath>

namespace polydem {

WorkEstimate workOf(const std::vector<StageWork>& stages, std::size_t current, double stepsInCurrent) {
  WorkEstimate w;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const StageWork& s = stages[k];
    // A stage that ran past its cap (held, then resumed with a larger one) counts what it ran.
    const double steps = k == current ? std::max(s.steps, stepsInCurrent) : s.steps;
    w.total += steps * s.grains;
    if (k < current) w.done += steps * s.grains;
    if (k == current) w.done += stepsInCurrent * s.grains;
    if (k >= current && s.capped) w.totalIsBound = true;
  }
  return w;
}

WorkEstimate pulloutWork(const Pullout& run, const PulloutConfig& config) {
  const double dt = config.time.dt;
  const double cap = static_cast<double>(stepsFor(config.deposition.maxSettleTime, dt));
  const double below = config.deposition.grainsBelow;
  const PulloutStage stage = run.stage();
  const bool aboveStarted = stage != PulloutStage::DepositBelow;
  const double grains = static_cast<double>(run.grainCount());
  const double bedGrains = aboveStarted ? grains : below + config.deposition.grainsAbove;
  const BedReport& bed = run.bed();
  std::vector<StageWork> stages(4);
  stages[0] = aboveStarted ? StageWork{std::round(bed.settleSecondsBelow / dt), below, false}
                           : StageWork{cap, below, true};
  const bool aboveEnded = aboveStarted && stage != PulloutStage::DepositAbove;
  stages[1] = aboveEnded ? StageWork{std::round(bed.settleSecondsAbove / dt), bedGrains, false}
                         : StageWork{cap, bedGrains, true};
  stages[2] = {static_cast<double>(stepsFor(config.deposition.relaxTime, dt)), bedGrains, false};
  stages[3] = {static_cast<double>(stepsFor(config.pull.duration, dt)), bedGrains, false};
  const std::size_t current = static_cast<std::size_t>(stage);  // DepositBelow .. Done = 0 .. 4
  return workOf(stages, current, static_cast<double>(run.stageStepsDone()));
}

}  // namespace polydem
