#include "progress.hpp"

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

ConsoleDisplay::ConsoleDisplay() {
  display_.say = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  display_.begin = [this](const RunProgress& state) {
    progress_ = std::make_unique<ProgressReporter>(state.workDone);
  };
  display_.progress = [this](const RunProgress& state) {
    if (!progress_) progress_ = std::make_unique<ProgressReporter>();
    progress_->update(state);
  };
  display_.endProgressLine = [this] {
    if (progress_) progress_->finish();
  };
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
