// `polydem run` and `polydem resume` as functions of their requests, for every caller that
// starts or continues a run the way the command line does (the command line itself, its
// sweeps, the Python module): the configuration resolved and checked, the run directory
// made or opened, the pullout or the scene driven by the runner (run/runner.hpp).
//
// The caller gives the figures (the command line draws them, a caller without the
// figures module gives none) and the display of progress and messages.
#pragma once

#include "io/run_directory.hpp"
#include "run/record_tables.hpp"
#include "run/runner.hpp"
#include "run/scenario_job.hpp"
#include "scenario/pullout_config.hpp"
#include "world/world.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace polydem {

/// What `polydem run` is asked.
struct RunRequest {
  std::string preset;                  ///< --preset
  std::string configFile;              ///< positional FILE.toml (a pullout configuration or a scene)
  std::vector<std::string> overrides;  ///< --set key=value
  std::string out;                     ///< --out
  int threads = 0;                     ///< 0: all cores
  bool force = false;
};

/// What `polydem resume` is asked.
struct ResumeRequest {
  std::string directory;
  int threads = 0;                     ///< 0: all cores
  std::vector<std::string> overrides;  ///< --set key=value: time.*, contact.*, health.*, output.*, analysis.*
};

/// What a caller watches of a run besides its display (the Python module's on_record):
/// `record` is called at every body record after the run's own measurements filled it
/// (ScenarioJob::watchRecords); `profile` gets the time of each phase (`polydem bench
/// --preset`, run/job_profile.hpp). Empty: nothing is watched.
struct RunWatchers {
  RecordWatcher record;
  JobProfile* profile = nullptr;
};

/// Runs what `request` names into its run directory; returns the runner's exit status.
/// ConfigError and FileError for bad input, before anything is written.
int runRequested(const RunRequest& request, const PulloutFigures& figures, const RunnerDisplay& display,
                 const RunWatchers& watchers = {});
/// Continues the run of `request.directory` from its newest checkpoint, after applying
/// its overrides to run.toml; returns the runner's exit status.
int resumeRequested(const ResumeRequest& request, const PulloutFigures& figures, const RunnerDisplay& display,
                    const RunWatchers& watchers = {});

/// Resolves the pullout configuration (preset, file, overrides) and validates it.
PulloutConfig resolveConfig(const RunRequest& request);
/// The text of a configuration file; ConfigError naming it when it cannot be read.
std::string readConfigText(const std::string& path);
/// The key of a --set assignment "KEY=VALUE", trimmed.
std::string keyOfAssignment(const std::string& assignment);
/// Before a resumed run writes: checkpoints/ and snapshots/ there, the temporaries of an
/// interrupted write removed (logged).
void prepareForResume(RunDirectory& dir);
/// Logs the resume in run.log and says on stderr, before the first progress line, which
/// checkpoint (file, step, simulated time) the run continues from.
void logResume(RunDirectory& dir, const std::filesystem::path& checkpoint, int threads, const World& world);

}  // namespace polydem
