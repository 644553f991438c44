// Progress on stderr: one updating line on a terminal, a plain line every few seconds
// otherwise (logs of batch jobs stay readable).
#pragma once

#include <chrono>
#include <string>

namespace polydem::app {

class ProgressReporter {
 public:
  ProgressReporter();
  /// Called often; prints only when due. `fraction` of the whole job in [0, 1].
  void update(const std::string& stage, double fraction, double simulatedSeconds, double dh,
              double particleStepsPerSecond);
  /// Ends an updating line so that later messages start on a fresh one.
  void finish();

 private:
  bool terminal_;
  bool lineOpen_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point lastPrint_;
  double startFraction_ = -1.0;
};

}  // namespace polydem::app
