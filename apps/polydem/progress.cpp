#include "progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace polydem::app {
namespace {

std::string duration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e7) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof(text), "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  else if (s >= 60) std::snprintf(text, sizeof(text), "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(text, sizeof(text), "%lds", s);
  return text;
}

}  // namespace

ProgressReporter::ProgressReporter()
    : terminal_(::isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), lastPrint_(start_) {}

void ProgressReporter::update(const std::string& stage, double fraction, double simulatedSeconds, double dh,
                              double particleStepsPerSecond) {
  const auto now = std::chrono::steady_clock::now();
  if (startFraction_ < 0.0) startFraction_ = fraction;
  const double sinceLast = std::chrono::duration<double>(now - lastPrint_).count();
  if (sinceLast < (terminal_ ? 0.5 : 5.0)) return;
  lastPrint_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double done = fraction - startFraction_;
  const double left = done > 1e-6 ? elapsed * (1.0 - fraction) / done : -1.0;
  char line[256];
  std::snprintf(line, sizeof(line), "[%-7s] %5.1f%%  t = %.4f s  dh = %.5f m  %.3g particle-steps/s  %s left",
                stage.c_str(), 100.0 * fraction, simulatedSeconds, dh, particleStepsPerSecond, duration(left).c_str());
  if (terminal_) {
    std::fprintf(stderr, "\r%s\033[K", line);
    lineOpen_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

void ProgressReporter::finish() {
  if (lineOpen_) std::fputc('\n', stderr);
  lineOpen_ = false;
}

}  // namespace polydem::app
