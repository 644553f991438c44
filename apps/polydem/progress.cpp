#include "progress.hpp"

#include "scenario/pullout.hpp"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace polydem::app {

std::string formatDuration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e7) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof(text), "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  else if (s >= 60)
    std::snprintf(text, sizeof(text), "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof(text), "%lds", s);
  return text;
}

void RateEstimator::addSample(double wallSeconds, double workDone) {
  if (!started_) {
    started_ = true;
    lastTime_ = wallSeconds;
    lastWork_ = workDone;
    return;
  }
  const double dt = wallSeconds - lastTime_;
  if (!(dt > 0.0)) return;  // same instant (or a clock that went back): wait for the next
  // Every older interval ages by dt: w = exp(-age / tau), applied to both sums.
  const double decay = std::exp(-dt / timeConstant_);
  weightedWork_ = weightedWork_ * decay + (workDone - lastWork_);
  weightedTime_ = weightedTime_ * decay + dt;
  lastTime_ = wallSeconds;
  lastWork_ = workDone;
}

double RateEstimator::secondsLeft(double workLeft) const {
  const double r = rate();
  if (!(r > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::max(0.0, workLeft) / r;
}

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

WorkEstimate pulloutWork(const Pullout& run, const RunConfig& config) {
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
  return workOf(stages, current, static_cast<double>(run.stageStepCount()));
}

ProgressReporter::ProgressReporter(double workAtStart)
    : terminal_(::isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), lastPrint_(start_) {
  if (std::isfinite(workAtStart)) rate_.addSample(0.0, workAtStart);
}

void ProgressReporter::update(const ProgressState& s) {
  const auto now = std::chrono::steady_clock::now();
  rate_.addSample(std::chrono::duration<double>(now - start_).count(), s.workDone);
  const double sinceLast = std::chrono::duration<double>(now - lastPrint_).count();
  if (sinceLast < (terminal_ ? 0.5 : 5.0)) return;
  lastPrint_ = now;
  const double fraction = s.workTotal > 0.0 ? std::clamp(s.workDone / s.workTotal, 0.0, 1.0) : 0.0;
  std::string line;
  char part[160];
  std::snprintf(part, sizeof(part), "[%-7s] %5.1f%%  t = %.4f s", s.stage.c_str(), 100.0 * fraction,
                s.simulatedSeconds);
  line += part;
  if (std::isfinite(s.dh)) {
    std::snprintf(part, sizeof(part), "  dh = %.5f m", s.dh);
    line += part;
  }
  if (std::isfinite(s.forceN)) {
    std::snprintf(part, sizeof(part), "  F = %.4g N", s.forceN);
    line += part;
  }
  const double speed = std::isfinite(s.particleStepsPerSecond) ? s.particleStepsPerSecond : rate_.rate();
  std::snprintf(part, sizeof(part), "  %.3g particle-steps/s  %s%s left", speed,
                s.totalIsBound ? "at most " : "",
                formatDuration(rate_.secondsLeft(s.workTotal - s.workDone)).c_str());
  line += part;
  if (terminal_) {
    std::fprintf(stderr, "\r%s\033[K", line.c_str());
    lineOpen_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void ProgressReporter::finish() {
  if (lineOpen_) std::fputc('\n', stderr);
  lineOpen_ = false;
}

}  // namespace polydem::app
