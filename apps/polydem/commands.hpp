// The subcommands of the polydem command line, each a function of parsed arguments
// that returns the process exit status. User errors are thrown as ConfigError or
// FileError and turned into exit status 2 by main.
#pragma once

#include <polydem/error.hpp>

#include "analysis/force_curve.hpp"
#include "io/run_directory.hpp"
#include "run/launch.hpp"
#include "run/record_tables.hpp"
#include "run/sweep_launch.hpp"
#include "scenario/pullout.hpp"
#include "scenario/pullout_config.hpp"

#include <exception>
#include <optional>
#include <string>
#include <vector>

namespace polydem::app {

/// `text` read whole as a number (std::stod, nothing left over), or nothing: the one
/// reading of a numeric option's value for the checks of the command line.
inline std::optional<double> wholeNumber(const std::string& text) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

// Exit statuses: kExitOk, kExitFailure, kExitUserError (polydem/error.hpp).

/// `polydem run` and `polydem resume` take what run/launch.hpp runs.
using RunArguments = RunRequest;
using ResumeArguments = ResumeRequest;

/// The figures of a run's body records (run_figures.hpp), a pullout's or a scene's: the
/// step pictures as the fields are measured, the force curve and the boxes' series at the
/// end, and report.html when the settings ask for it.
PulloutFigures pulloutFigures();

int runCommand(const RunArguments& args);
/// Continues a run from its newest checkpoint, after applying `overrides` to run.toml.
int resumeCommand(const ResumeArguments& args);
/// `polydem presets`: the list; with `show`, that preset's table of overrides (TOML).
int presetsCommand(const std::string& show);
/// `polydem config [--preset NAME] [--set K=V]...`: the resolved configuration as run.toml
/// writes it (default preset when none is named); `--reference`: every key as Markdown.
int configCommand(const std::string& preset, const std::vector<std::string>& overrides, bool reference);
/// `polydem scene --preset NAME [--set K=V]...`: the pullout of a preset as a scene file
/// (its bodies, protocol and records) on stdout; `polydem run` of it writes the same
/// pullout.csv and boxes.csv.
int sceneCommand(const std::string& preset, const std::vector<std::string>& overrides);

struct BenchArguments {
  int grains = 12000;
  int threads = 0;
  long steps = 0;          ///< timed steps; 0: 200 (the bed), 20000 of the pull (--preset)
  double seconds = 0.0;    ///< > 0: timed steps chosen from the warm-up's pace to last about this long
  long warmup = 100;       ///< untimed steps first
  bool profile = false;    ///< wall time per stage of the step
  bool plate = true;       ///< false: the bed alone (the LAMMPS comparison)
  int baseGrains = 2000;   ///< grains of the deposited bed that is replicated
  std::string lammpsFile;  ///< non-empty: the bed as a LAMMPS data file, before the warm-up
  std::string stateFile;   ///< non-empty: the world state after the timed steps (polydem.load_world reads it)
  std::string preset;      ///< non-empty: that preset's job, its pull cut to `steps` (bench_preset.cpp)
  std::string out;         ///< with `preset`: keep the run directory here
};
int benchCommand(const BenchArguments& args);
/// `polydem bench --preset NAME`: the preset's job timed phase by phase.
int benchPresetCommand(const BenchArguments& args);

/// Recomputes the force-curve analysis of a run directory into its summary.json and
/// figures; `overrides` (key=value) change its run.toml's settings for this analysis.
int analyzeCommand(const std::string& directory, const std::vector<std::string>& overrides);
/// What analyzeCommand writes, without its JSON on stdout: returns the force curve's report.
ForceCurveReport analyzeRun(const std::string& directory, const std::vector<std::string>& overrides);
struct ForceCsvArguments {
  std::string file;                      ///< --force-csv FILE
  std::vector<std::string> overrides;    ///< --set: analysis.smoothing_window_fraction only
  double plateWidth = kPaperPlateWidth;  ///< --plate-width (m): scales the paper's fit range
  bool plateWidthGiven = false;
  std::string fitRange;  ///< --fit-range LO:HI (m); empty: the scaled paper range
  std::string out;       ///< --out DIR for force_displacement.png; empty: FILE's folder
  std::string columns;   ///< --columns DH,FORCE: header names of the two columns to read
};
/// Phases and linear fit of a measured force-displacement file, as JSON on stdout, and
/// its force_displacement.png.
int analyzeForceCsvCommand(const ForceCsvArguments& args);
/// "LO:HI" in metres as a range; ConfigError naming --fit-range for anything else.
DhRange parseFitRange(const std::string& text);
/// "DH,FORCE" as the two header names; ConfigError naming --columns for anything else.
ForceCsvColumns parseColumns(const std::string& text);
/// Fewer samples than this in the linear fit's range draw a warning.
inline constexpr std::size_t kFewFitPoints = 20;

/// Force curves with their fits, cone angles, d_force and Z of boxes 1 and c of several
/// runs overlaid, into `out`; the legend gives the values of `labelKeys` (none: the
/// settings that differ between the runs).
int compareCommand(const std::vector<std::string>& directories, const std::string& out,
                   const std::vector<std::string>& labelKeys);

using SweepArguments = SweepRequest;
/// `polydem sweep`: one run directory per point of the grid (io/sweep.hpp), each run
/// or resumed as `polydem run` and `polydem resume` do, then sweep.csv, sweep.md and
/// the overlay figures.
int sweepCommand(const SweepArguments& args);

struct ReportArguments {
  std::vector<std::string> directories;  ///< run or sweep directories
  std::string out;                       ///< --out FILE.html; empty: DIR/report.html (one directory)
  int frames = 40;                       ///< --frames: at most this many frames of the animation
  bool noVideo = false;                  ///< --no-video
};
/// `polydem report`: report.html of runs and sweeps (report_command.cpp).
int reportCommand(const ReportArguments& args);
/// Writes the report of `directories` to `out` (empty: the first directory's report.html)
/// and returns its path; `args` gives the frames and whether there is a video.
std::string writeReport(const std::vector<std::string>& directories, const std::string& out,
                        const ReportArguments& args);

/// DIR/report.html with the default frames; a failure is a warning on stderr, not an error.
void writeReportOrWarn(const std::filesystem::path& root);

struct ExportArguments {
  std::string directory;  ///< the run directory
  bool hdf5 = false;      ///< --hdf5: the format (the only one)
  std::string out;        ///< --out FILE; empty: DIR/run.h5
};
/// `polydem export DIR --hdf5`: the run directory as one HDF5 file (formats/hdf5_export.hpp).
int exportCommand(const ExportArguments& args);

int defaultThreads();

}  // namespace polydem::app
