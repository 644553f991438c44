// The run directory (docs/outputs.md) and everything written into it.
//
//   run.toml        fully resolved configuration
//   pullout.csv     one row per record of the driven body: time, dh, forces, contacts, the
//                   cone angle's readings, the side walls' forces, the free surfaces; the
//                   columns are columnsOf<DrivenBodyRecord>() (formats/record_columns.cpp)
//   boxes.csv       per record and sampling box: its grain count, Z, porosity,
//                   normal-force ellipse (formats/measurement_columns.hpp has the columns)
//   summary.json    peak force and its dh, grains, steps, wall seconds, particle-steps/s;
//                   the force-curve phases and the phase-3 fit with HAC errors; the
//                   stable cone angle alpha_stable_deg, alpha_stable_std_deg and
//                   alpha_edge_stable_deg (mean and sample std over dh >= 0.05 m scaled
//                   by plate width / 0.4 m; null without a finite angle there); the
//                   width of the co-moving zone at the surface at each step I-V
//                   comoving_surface_width_m (analysis/surface_shape.hpp)
//   run.log         what happened, stage by stage
//   checkpoints/    checkpoint-<step>.pdc, the newest two kept, each written atomically
//                   (if the newest is ever damaged, the one before is still there)
//   snapshots/      state-<step>.pdw, the full world state at snapshot times, and the
//                   ParaView files grains-<step>.vtp, contacts-<step>.vtp with their
//                   grains.pvd and contacts.pvd indexes, whose timesteps are the time
//                   since the pull started (the clock of pullout.csv; negative during
//                   deposition and relaxation, the run's time until the pull starts);
//                   times.csv (step,time_s,pull_time_s,dh_m) says for every snapshot
//                   its run time, pull time and dh (the last two empty before the pull)
//
// pullout.csv is appended as records arrive and rewritten whole (atomically) from the
// checkpoint's records on resume, so a run killed at any moment and resumed ends with
// the same bytes as one never stopped.
//
// One process at a time: create() and open() hold an advisory lock (flock) on the
// folder itself until the RunDirectory is destroyed, so a second `polydem resume` or
// an `analyze` of a running run is refused instead of writing into the same files.
// The lock goes with the process, however it ends; no lock file is left behind.
#pragma once

#include "analysis/force_curve.hpp"
#include "formats/snapshot_files.hpp"
#include "scenario/pullout.hpp"
#include "scenario/vtk_format.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

struct RunSummary {
  std::string preset;
  std::size_t grains = 0;
  long steps = 0;
  double simulatedSeconds = 0.0;
  double wallSeconds = 0.0;
  double particleStepsPerSecond = 0.0;
  int threads = 1;
  bool finished = false;
  BedReport bed;            ///< the deposited bed (measured() false before deposition ends)
  double plateWidth = 0.4;  ///< m: scales the dh from which alpha is stable (the paper's 0.05 m)
  /// The field steps (I..V) and the co-moving width at the surface of each (m, NaN for a
  /// step not reached: null in summary.json); none: no such key.
  std::vector<std::string> fieldSteps;
  std::vector<double> comovingSurfaceWidths;
};

class RunDirectory {
 public:
  /// A new run directory. An existing non-empty `root` is refused (FileError) unless
  /// `force`, in which case the files polydem writes there are removed first.
  static RunDirectory create(const std::filesystem::path& root, bool force);
  /// An existing run directory, for resume and analyze: it must hold run.toml.
  /// Changes nothing on disk.
  static RunDirectory open(const std::filesystem::path& root);

  RunDirectory(RunDirectory&& other) noexcept;
  RunDirectory& operator=(RunDirectory&&) = delete;
  RunDirectory(const RunDirectory&) = delete;
  ~RunDirectory();

  /// Creates checkpoints/ and snapshots/ if they are missing and removes the temporary
  /// files left by writes that a killed process never finished. For a run that is
  /// about to continue; returns how many temporaries were removed.
  std::size_t prepareForWriting() const;

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path configPath() const { return root_ / "run.toml"; }

  void writeConfig(const std::string& toml) const;
  /// Rewrites pullout.csv with exactly `records`, then keeps it open for appending.
  void rewritePullout(const std::vector<DrivenBodyRecord>& records);
  /// Appends records[from...] and flushes.
  void appendPullout(const std::vector<DrivenBodyRecord>& records, std::size_t from);
  /// summary.json; with `report`, also the phase transitions and the linear fit.
  /// Rewrites boxes.csv with `header` and its first `keepRows` rows (those measured up
  /// to the checkpoint a run resumes from), then keeps it open for appending.
  void rewriteBoxes(std::string_view header, std::size_t keepRows);
  void appendBoxes(const std::vector<std::string>& rows);

  void writeSummary(const RunSummary& summary, const std::vector<DrivenBodyRecord>& records,
                    const ForceCurveReport* report = nullptr) const;
  void log(const std::string& line);

  void writeCheckpoint(long step, const std::vector<char>& bytes) const;
  /// Every checkpoint-*.pdc in checkpoints/, oldest first (whatever kind of file).
  std::vector<std::filesystem::path> checkpoints() const;
  /// The snapshots' world states snapshots/state-*.pdw, oldest first (formats/snapshot_files).
  std::vector<std::filesystem::path> snapshotStates() const { return snapshotStatesIn(root_); }
  /// Snapshot at `step` (writeSnapshotFiles, formats/snapshot_files.hpp): the state,
  /// grains-<step>.vtp (rotation measured from `reference`) and contacts-<step>.vtp in
  /// `format`, times.csv and the .pvd indexes. A second snapshot of the same step (the
  /// pull's start or end on a periodic snapshot) replaces the first.
  void writeSnapshot(long step, const SnapshotTime& time, const World& world, VtkFormat format,
                     const RotationReference* reference = nullptr) const;

 private:
  RunDirectory(std::filesystem::path root, int lockFd) : root_(std::move(root)), lockFd_(lockFd) {}
  std::filesystem::path root_;
  int lockFd_ = -1;  ///< open descriptor of root_ holding the flock; -1 when none
  std::ofstream pullout_;
  std::ofstream boxes_;
  std::ofstream log_;
};

/// Phases and fit of a run's records: fit over the paper's [0.08, 0.2] m scaled by
/// the plate width.
ForceCurveReport analyseRecords(const std::vector<DrivenBodyRecord>& records, double plateWidth,
                                double smoothingWindowFraction);

}  // namespace polydem
