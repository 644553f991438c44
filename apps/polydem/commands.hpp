// The subcommands of the polydem command line, each a function of parsed arguments
// that returns the process exit status. User errors are thrown as ConfigError or
// FileError and turned into exit status 2 by main.
#pragma once

#include "io/run_directory.hpp"
#include "scenario/pullout.hpp"
#include "scenario/pullout_config.hpp"

#include <string>
#include <vector>

namespace polydem::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    ///< the run failed (numerical blow-up, I/O during a run)
inline constexpr int kExitUserError = 2;  ///< bad input: nothing was run or overwritten

struct RunArguments {
  std::string preset;                 ///< --preset
  std::string configFile;             ///< positional FILE.toml
  std::vector<std::string> overrides; ///< --set key=value
  std::string out;                    ///< --out
  int threads = 0;                    ///< 0: all cores
  bool force = false;
};

/// Resolves the configuration (preset, file, overrides) and validates it.
RunConfig resolveConfig(const RunArguments& args);

struct ResumeArguments {
  std::string directory;
  int threads = 0;                     ///< 0: all cores
  std::vector<std::string> overrides;  ///< --set key=value: time.*, contact.*, health.*, output.*, analysis.*
};

int runCommand(const RunArguments& args);
/// Continues a run from its newest checkpoint, after applying `overrides` to run.toml.
int resumeCommand(const ResumeArguments& args);
int presetsCommand();

struct BenchArguments {
  int grains = 12000;
  int threads = 0;
  long steps = 200;
};
int benchCommand(const BenchArguments& args);

/// Recomputes the force-curve analysis of a run directory into its summary.json and
/// figures; `overrides` (key=value) change its run.toml's settings for this analysis.
int analyzeCommand(const std::string& directory, const std::vector<std::string>& overrides);
/// Phases and linear fit of a measured force-displacement file, as JSON on stdout.
int analyzeForceCsvCommand(const std::string& file, double plateWidth);

/// Force curves and cone angles of several runs overlaid, into `out`.
int compareCommand(const std::vector<std::string>& directories, const std::string& out);

int defaultThreads();

/// summary.json's fields for a run as its checkpoint holds it (whole-run speed).
RunSummary finishedSummary(const Pullout& run, const RunConfig& config, int threads);

}  // namespace polydem::app
