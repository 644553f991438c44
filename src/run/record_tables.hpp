// The tables of a run's body records: pullout.csv (one row per record) and boxes.csv
// (the sampling boxes at each record), with the fields at the steps, for the pullout
// and for any scene whose protocol records a driven body. One mechanism for both: the
// records live in the checkpoint, so pullout.csv is rewritten from them on a resume and
// boxes.csv is cut to the rows of those records (kBoxCount per record).
//
// The measurements are the computes of measure/record_measurements.hpp, run as the
// scenario's record observer; the figures of a step are drawn here afterwards, from the
// step's files, when the tables are written (never from inside the step loop).
#pragma once

#include "analysis/force_curve.hpp"
#include "io/run_directory.hpp"
#include "measure/record_measurements.hpp"
#include "scenario/scenario_run.hpp"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace polydem {

/// What a step's figures are drawn from: the step's files (in `fields`, just written),
/// and the World as it is now for the grains' shapes (each turned back to the step by
/// its rotation since then; the recorded body lowered by the displacement since).
struct StepFigureInput {
  const World& world;
  std::uint32_t body;  ///< tag of the recorded driven body
  const RecordSettings& settings;
  const FieldStep& step;
  double dhNow;  ///< the recorded body's displacement now (m)
  const RotationReference& reference;
  std::filesystem::path fields;
  std::filesystem::path figures;
};

/// The figures of a run's body records (a pullout's, or a scene's that records a driven
/// body), each optional: drawn by functions the caller gives.
struct PulloutFigures {
  /// At each field step I..V, from its files.
  std::function<void(const StepFigureInput&)> step;
  /// At the pull's start (step "0"), from its files.
  std::function<void(const StepFigureInput&)> pullStart;
  /// At the end, from the records, the analysis, boxes.csv and the fields folder;
  /// `writeReport`: the run asks for its report.html too (output.report).
  std::function<void(const std::vector<DrivenBodyRecord>& records, const ForceCurveReport& report,
                     const RecordSettings& settings, const std::filesystem::path& boxesCsv,
                     const std::filesystem::path& fields, const std::filesystem::path& figures,
                     bool writeReport)>
      end;
};

class RecordTables {
 public:
  /// The tables of a new run: pullout.csv and boxes.csv with their headers only.
  static void create(RunDirectory& dir);
  /// The tables of a run resumed with `records` (its checkpoint's): pullout.csv rewritten
  /// from them, boxes.csv cut to their rows.
  static void resume(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records);

  /// Measures with `settings` into `dir`'s fields folder; the records already written
  /// are `records` (a resumed run).
  RecordTables(const RecordSettings& settings, const RunDirectory& dir,
               const std::vector<DrivenBodyRecord>& records);

  RecordMeasurements& measurements() { return *measurements_; }
  const RecordSettings& settings() const { return settings_; }
  /// The record observer of `run`: the computes of measurements().
  RecordObserver observer(const ScenarioRun& run);
  /// Appends the records made since the last call, with their boxes' rows, then draws
  /// the figures of the field steps written since (`figures`, into dir's figures/).
  void write(RunDirectory& dir, const ScenarioRun& run, const PulloutFigures& figures);

 private:
  RecordSettings settings_;
  std::optional<RecordMeasurements> measurements_;
  std::size_t written_ = 0;
};

}  // namespace polydem
