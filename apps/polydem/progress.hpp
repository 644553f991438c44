// Progress on stderr: one updating line on a terminal, a plain line every few seconds
// otherwise (logs of batch jobs stay readable).
//
// Honest estimates. Work is counted in particle-steps (steps times
// the grains they move), because the cost of a step grows with the grains in it: the
// paper preset deposits 3250 grains first and then steps 12150 for the rest of the run,
// so counting steps made the first stage look four times as expensive as it was, and
// the time left swung from 5 h to 29 h and back. The job's work is the sum over its
// stages (PulloutWork): each deposition stage at its cap (deposition.max_settle_time,
// with its own grain count) until it has ended, the relaxation, the pull; the
// percentage is work done / total work, and the time left is the work left over the
// measured rate.
//
// The rate (RateEstimator) is an exponentially weighted ratio of work to wall time,
// time constant five minutes: sum_i w_i dW_i / sum_i w_i dt_i with w_i = exp(-age_i / tau).
// Rejected: elapsed * (1 - f) / f, the mean rate of the whole session, which never forgets
// a fast start; and the rate of the last chunk alone, which jumps at every checkpoint
// write. RateEstimator has no clock inside: it is fed (wall time, work done) samples, so
// tests replay a recorded or synthetic history (tests/app/test_progress.cpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace polydem {
class Pullout;
struct RunConfig;
}  // namespace polydem

namespace polydem::app {

/// The smoothed rate of work from (wall time, work done) samples, and the time left.
class RateEstimator {
 public:
  /// `timeConstant` (s of wall time): samples older than a few of it no longer count.
  explicit RateEstimator(double timeConstant = 300.0) : timeConstant_(timeConstant) {}
  /// A sample: `wallSeconds` on any clock that only goes forward, `workDone` the
  /// cumulative work (any unit, e.g. particle-steps). The first sample only sets the origin.
  void addSample(double wallSeconds, double workDone);
  /// Whether at least one interval of positive length has been seen.
  bool ready() const { return weightedTime_ > 0.0; }
  /// Work per second of wall time, exponentially weighted; 0 before ready().
  double rate() const { return ready() ? weightedWork_ / weightedTime_ : 0.0; }
  /// Seconds needed for `workLeft` at the current rate; NaN while not ready or at rate 0.
  double secondsLeft(double workLeft) const;

 private:
  double timeConstant_;
  bool started_ = false;
  double lastTime_ = 0.0;
  double lastWork_ = 0.0;
  double weightedWork_ = 0.0;  ///< sum of w_i dW_i
  double weightedTime_ = 0.0;  ///< sum of w_i dt_i
};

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
WorkEstimate pulloutWork(const Pullout& run, const RunConfig& config);

/// What one progress line shows.
struct ProgressState {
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

class ProgressReporter {
 public:
  /// `workAtStart`: the work done when this session began (the rate counts this
  /// session's work only); NaN: the first update() sets it.
  explicit ProgressReporter(double workAtStart = std::numeric_limits<double>::quiet_NaN());
  /// Called often (every call feeds the rate); prints only when due.
  void update(const ProgressState& state);
  /// Ends an updating line so that later messages start on a fresh one.
  void finish();

 private:
  bool terminal_;
  bool lineOpen_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point lastPrint_;
  RateEstimator rate_;
};

/// "3h05m", "4m10s", "12s"; "?" when unknown.
std::string formatDuration(double seconds);

}  // namespace polydem::app
