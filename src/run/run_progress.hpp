// How much of a job is done, in particle-steps (steps times the grains they move),
// and what one progress line shows. The runner (run/runner) asks its experiment for a
// RunProgress after every chunk; the command line displays it (apps/polydem/progress).
//
// Work is counted in particle-steps because the cost of a step grows with the grains in
// it: the paper preset deposits 3250 grains first and then steps 12150 for the rest of
// the run, so counting steps made the first stage look four times as expensive as it
// was. The job's work is the sum over its stages: each deposition stage at its cap
// (deposition.max_settle_time, with its own grain count) until it has ended, the
// relaxation, the pull.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace polydem {

class Pullout;
struct PulloutConfig;

/// One stage of a job in particle-steps.
struct StageWork {
  double steps = 0.0;   ///< the stage's steps: its cap while it may end earlier, its length once ended
  double grains = 0.0;  ///< grains stepped in it
  bool capped = false;  ///< `steps` is an upper bound (a deposition stage still running or to come)
};

/// Work done and total of a job, in particle-steps.
struct WorkEstimate {
  double done = 0.0;
  double total = 0.0;
  bool totalIsBound = false;  ///< total counts a stage at its cap: an upper bound
  double fraction() const { return total > 0.0 ? done / total : 0.0; }
};

/// The stages `stages`, the first `current` of which have ended, with `stepsInCurrent`
/// steps of stage `current` done (current == stages.size(): all done).
WorkEstimate workOf(const std::vector<StageWork>& stages, std::size_t current, double stepsInCurrent);

/// The pullout's stages as work: the two depositions (at their cap until they end),
/// the relaxation and the pull, each with its grain count (before the second stage
/// starts, its count is grains_below + grains_above, an upper bound: flattening removes
/// some).
WorkEstimate pulloutWork(const Pullout& run, const PulloutConfig& config);

/// What one progress line shows.
struct RunProgress {
  std::string stage;
  double workDone = 0.0;  ///< particle-steps (or any unit of workTotal)
  double workTotal = 0.0;
  bool totalIsBound = false;  ///< the time left is then "at most"
  double simulatedSeconds = 0.0;
  double dh = std::numeric_limits<double>::quiet_NaN();      ///< m; shown when finite
  double forceN = std::numeric_limits<double>::quiet_NaN();  ///< the plate's force now (N); shown when finite
  /// Shown as the speed when finite; otherwise the smoothed work rate is (work in particle-steps).
  double particleStepsPerSecond = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace polydem
