// The tables of a run's body records: pullout.csv (one row per record) and boxes.csv
// (the sampling boxes at each record), with the fields at steps I-V, for the pullout
// and for any scene whose protocol records a driven body. One mechanism for both: the
// records live in the checkpoint, so pullout.csv is rewritten from them on a resume and
// boxes.csv is cut to the rows of those records (kBoxCount per record).
#pragma once

#include "analysis/force_curve.hpp"
#include "io/pullout_measurements.hpp"
#include "io/run_directory.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/scenario_run.hpp"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace polydem {

/// The figures of a run's body records (a pullout's, or a scene's that records a driven
/// body), each optional: drawn by functions the caller gives.
struct PulloutFigures {
  /// At each field step I..V: pictures of the bed into `figures`.
  std::function<void(const World& world, std::uint32_t plate, const PulloutConfig& config,
                     const PulloutMeasurements::FieldStep& step, const RotationReference& reference,
                     const std::filesystem::path& figures)>
      step;
  /// At the pull's start (the records' first).
  std::function<void(const World& world, std::uint32_t plate, const PulloutConfig& config,
                     const PulloutMeasurements::FieldStep& step, const std::filesystem::path& figures)>
      pullStart;
  /// At the end, from the records, the analysis, boxes.csv and the fields folder.
  std::function<void(const std::vector<DrivenBodyRecord>& records, const ForceCurveReport& report,
                     const PulloutConfig& config, const std::filesystem::path& boxesCsv,
                     const std::filesystem::path& fields, const std::filesystem::path& figures)>
      end;
};

class RecordTables {
 public:
  /// The tables of a new run: pullout.csv and boxes.csv with their headers only.
  static void create(RunDirectory& dir);
  /// The tables of a run resumed with `records` (its checkpoint's): pullout.csv rewritten
  /// from them, boxes.csv cut to their rows.
  static void resume(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records);

  /// Measures with `settings` (plate, box, mu, analysis) into `dir`'s fields folder; the
  /// records already written are `records` (a resumed run).
  RecordTables(const PulloutConfig& settings, const RunDirectory& dir,
               const std::vector<DrivenBodyRecord>& records);

  PulloutMeasurements& measurements() { return *measurements_; }
  /// From now on, `figures.step` and `figures.pullStart` drawn into `folder` when the
  /// measurements reach a field step and the records' start, with these settings and the
  /// run's rotation reference (which must outlive this).
  void drawFiguresOfSteps(const PulloutFigures& figures, const RotationReference& reference,
                          const std::filesystem::path& folder);
  /// The record observer: what PulloutMeasurements::measure fills.
  RecordObserver observer();
  /// Appends the records made since the last call, with their boxes' rows.
  void write(RunDirectory& dir, const std::vector<DrivenBodyRecord>& records);

 private:
  PulloutConfig settings_;
  std::optional<PulloutMeasurements> measurements_;
  std::size_t written_ = 0;
};

}  // namespace polydem
