// The snapshots/ folder of a run directory (docs/outputs.md): for every snapshot step the
// world state state-<step>.pdw and the ParaView files grains-<step>.vtp and
// contacts-<step>.vtp (formats/vtk_snapshot), the series indexes grains.pvd and
// contacts.pvd, and times.csv (step,time_s,pull_time_s,dh_m), which says for every
// snapshot its run time, pull time and dh (the last two empty before the pull).
//
// The writer and the readers of the folder are one module, below the run directory
// (io/run_directory, which calls writeSnapshotFiles) and beside the HDF5 export, which
// reads the states and times back. The readers take no lock: report and export read a
// run that may be running.
#pragma once

#include "scenario/rotation_reference.hpp"
#include "scenario/vtk_format.hpp"
#include "world/world.hpp"

#include <filesystem>
#include <limits>
#include <map>
#include <vector>

namespace polydem {

/// When a snapshot was taken: on the run's clock and on the pull's.
struct SnapshotTime {
  double time = 0.0;                                           ///< s since the run started
  double pullTime = std::numeric_limits<double>::quiet_NaN();  ///< s since the pull started; NaN before
  double dh = std::numeric_limits<double>::quiet_NaN();  ///< plate displacement (m); NaN before the pull
};

inline constexpr const char* kSnapshotTimesHeader = "step,time_s,pull_time_s,dh_m";

/// snapshots/times.csv of the run directory `root`: step -> its times, the pull's two
/// NaN where the row leaves them empty. The newest row of a step wins; the header and a
/// row cut by a crash are left out; no file, no rows.
std::map<long, SnapshotTime> readSnapshotTimes(const std::filesystem::path& root);
/// A run directory's file name of step `step`: prefix, the step in 12 digits, suffix
/// ("state-000000001000.pdw"), so that names sort in step order.
std::string stepName(const char* prefix, long step, const char* suffix);
/// The snapshots' world states snapshots/state-*.pdw of the run directory `root`, oldest
/// first (temporaries left out).
std::vector<std::filesystem::path> snapshotStatesIn(const std::filesystem::path& root);
/// The step of a snapshot state snapshots/state-<step>.pdw; FileError for another name.
long snapshotStateStep(const std::filesystem::path& state);

/// The snapshot at `step` in the run directory `root`'s snapshots/ folder (which must
/// exist): the full state (state-<step>.pdw, for analysis) and the ParaView files
/// grains-<step>.vtp (rotation measured from `reference`) and contacts-<step>.vtp in
/// `format`, with times.csv and the grains.pvd and contacts.pvd indexes over every
/// snapshot so far rewritten. A second snapshot of the same step replaces the first.
/// Every file is written atomically.
void writeSnapshotFiles(const std::filesystem::path& root, long step, const SnapshotTime& time,
                        const World& world, VtkFormat format, const RotationReference* reference = nullptr);

}  // namespace polydem
