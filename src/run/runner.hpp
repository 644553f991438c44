// The one runner of polydem: an Experiment (run/experiment.hpp) driven to its end, to a
// stop signal, a hold or a numerical blow-up, with the same checkpoints, messages and
// exit statuses for every kind of experiment.
//
//   finished          exit 0; summary.json, the experiment's final outputs, "finished" in run.log
//   stop signal       checkpoint, summary.json (finished: false), "polydem resume DIR"; exit 128 + signal
//   held              checkpoint, summary.json, the experiment's advice; exit 1
//   numerical blow-up summary.json, the diagnosis with the setting at fault and how to go
//                     on; the newest checkpoint (the last good one) is kept; exit 1
//   a file or figure  that cannot be written (disk full, permissions): the message, the
//                     newest intact checkpoint and "polydem resume DIR" once there is room; exit 1
//
// Checkpoints are written whole (RunDirectory::writeCheckpoint is atomic) at the
// experiment's checkpoint times, at a stop and at the end.
#pragma once

#include "io/run_directory.hpp"
#include "run/experiment.hpp"
#include "run/job_profile.hpp"

#include <functional>
#include <string>

namespace polydem {

/// The longest chunk of steps between checks for signals and progress (under mpirun also
/// at most about a quarter of a second: runner.cpp says why).
inline constexpr long kRunnerChunkSteps = 2000;

/// How the runner talks to its user: the command line shows progress and messages.
struct RunnerDisplay {
  std::function<void(const std::string&)> say;       ///< one line on stderr (no "polydem: " prefix added)
  std::function<void(const RunProgress&)> progress;  ///< after every chunk
  std::function<void()> endProgressLine = [] {};     ///< before any line is said
  std::function<void(const RunProgress&)> begin = [](const RunProgress&) {};  ///< the work at the start
  /// The diagnosis of a numerical blow-up, before its report is said (a caller that
  /// raises it as an error with its fields: the Python module's BlowUpError).
  std::function<void(const BlowUp&)> blowUp = [](const BlowUp&) {};
};

/// Drives `experiment` in `dir`; returns the exit status above. With a `profile`, the
/// time of each phase is added to it (run/job_profile.hpp); the bits do not change.
int runExperiment(Experiment& experiment, RunDirectory& dir, const RunnerDisplay& display,
                  JobProfile* profile = nullptr);

/// The newest checkpoint's path, for messages ("(none)" without one).
std::string newestCheckpointName(const RunDirectory& dir);

}  // namespace polydem
