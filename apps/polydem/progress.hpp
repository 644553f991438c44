// Progress on stderr: one updating line on a terminal, a plain line every few seconds
// otherwise (logs of batch jobs stay readable).
//
// Honest estimates. Work is counted in particle-steps (run/run_progress.hpp says why
// and how a job's stages add up); the percentage is work done / total work, and the
// time left is the work left over the measured rate. (Counting steps made the paper
// preset's time left swing from 5 h to 29 h and back during deposition.)
//
// The rate (RateEstimator) is an exponentially weighted ratio of work to wall time,
// time constant five minutes: sum_i w_i dW_i / sum_i w_i dt_i with w_i = exp(-age_i / tau).
// Rejected: elapsed * (1 - f) / f, the mean rate of the whole session, which never forgets
// a fast start; and the rate of the last chunk alone, which jumps at every checkpoint
// write. RateEstimator has no clock inside: it is fed (wall time, work done) samples, so
// tests replay a recorded or synthetic history (tests/app/test_progress.cpp).
#pragma once

#include "run/run_progress.hpp"
#include "run/runner.hpp"

#include <chrono>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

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

/// What one progress line shows (run/run_progress: the runner's experiments fill it).
using ProgressState = RunProgress;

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

/// The runner's display on stderr (run/runner.hpp): messages, and the progress line of
/// a ProgressReporter that starts from the work done when the session begins.
class ConsoleDisplay {
 public:
  ConsoleDisplay();
  ConsoleDisplay(const ConsoleDisplay&) = delete;
  ConsoleDisplay& operator=(const ConsoleDisplay&) = delete;
  const RunnerDisplay& display() const { return display_; }

 private:
  std::unique_ptr<ProgressReporter> progress_;
  RunnerDisplay display_;
};

/// "3h05m", "4m10s", "12s"; "?" when unknown.
std::string formatDuration(double seconds);

}  // namespace polydem::app
