// The tables of a run's body records: pullout.csv (one row per record) and boxes.csv
// (the sampling boxes at each record), with the fields at steps I-V, for the pullout
// and for any scene whose protocol records a driven body. One mechanism for both: the
// records live in the checkpoint, so pullout.csv is rewritten from them on a resume and
// boxes.csv is cut to the rows of those records (kBoxCount per record).
#pragma once

#include "io/pullout_measurements.hpp"
#include "io/run_directory.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/scenario_run.hpp"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

namespace polydem {

class RecordTables {
 public:
  /// The tables of a new run: pullout.csv and boxes.csv with their headers only.
  static void create(RunDirectory& dir);
  /// The tables of a run resumed with `records` (its checkpoint's): pullout.csv rewritten
  /// from them, boxes.csv cut to their rows.
  static void resume(RunDirectory& dir, const std::vector<PulloutRecord>& records);

  /// Measures with `settings` (plate, box, mu, analysis) into `dir`'s fields folder; the
  /// records already written are `records` (a resumed run).
  RecordTables(const RunConfig& settings, const RunDirectory& dir, const std::vector<PulloutRecord>& records);

  PulloutMeasurements& measurements() { return *measurements_; }
  /// The record observer: what PulloutMeasurements::measure fills.
  RecordObserver observer();
  /// Appends the records made since the last call, with their boxes' rows.
  void write(RunDirectory& dir, const std::vector<PulloutRecord>& records);

 private:
  std::optional<PulloutMeasurements> measurements_;
  std::size_t written_ = 0;
};

}  // namespace polydem
