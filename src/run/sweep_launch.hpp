// `polydem sweep` as a function of its request, for the command line and the Python
// module: every point of the grid (io/sweep.hpp) an ordinary run directory DIR/<point>,
// run or resumed by the caller's functions (the command line's `polydem run` and
// `polydem resume`), then sweep.csv and sweep.md, and the overlay figures when the
// caller draws them. Under mpirun with --ranks-per-run, each group of ranks runs its
// share of the points (run/sweep_groups.hpp).
#pragma once

#include "run/launch.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace polydem {

struct SweepRequest {
  std::string preset;             ///< --preset
  std::string configFile;         ///< positional FILE.toml
  std::vector<std::string> sets;  ///< --set KEY=VALUE (every run) or KEY=V1,V2,... (an axis)
  std::string seeds;              ///< --seeds LIST: a run.seed axis
  bool seedsGiven = false;
  std::string out;   ///< --out DIR
  std::string part;  ///< --part K/N; empty: every point
  int threads = 0;   ///< 0: all cores
  /// --ranks-per-run K: the ranks of mpirun in groups of K, each running its share of the
  /// points (run/sweep_groups.hpp); 0: not given (every rank steps each point in turn).
  int ranksPerRun = 0;
};

/// A finished point of a sweep, for the overlay figures.
struct SweepRun {
  std::filesystem::path directory;
  std::string label;  ///< its legend entry: the axes' values
};

/// How the points are run and the sweep's figures drawn.
struct SweepHooks {
  std::function<int(const RunRequest&)> run;        ///< returns the exit status
  std::function<int(const ResumeRequest&)> resume;  ///< returns the exit status
  /// The overlay figures of the finished runs into the folder given; empty: none.
  std::function<void(const std::vector<SweepRun>&, const std::filesystem::path&)> overlay;
};

/// Runs the sweep; returns its exit status (0, 1 when a point failed, 128 + signal).
int sweepRequested(const SweepRequest& request, const SweepHooks& hooks);

}  // namespace polydem
