// The pullout as an Experiment of the runner: the Pullout state machine with its
// measurements (pullout.csv, boxes.csv, fields at steps I-V), its snapshots, the bed
// cache, summary.json and the final analysis and figures.
//
// The figures are drawn by functions the caller gives (PulloutFigures, run/record_tables):
// the command line composes them from the figures module, and a caller without figures (a
// test) gives none.
#pragma once

#include "analysis/force_curve.hpp"
#include "io/pullout_measurements.hpp"
#include "io/run_directory.hpp"
#include "run/experiment.hpp"
#include "run/record_tables.hpp"
#include "run/runner.hpp"
#include "scenario/pullout.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace polydem {

class PulloutJob : public Experiment {
 public:
  /// A new run in the new (empty) run directory `dir`: run.toml, the table headers, and
  /// the run from the cached deposited bed of this configuration when there is one.
  static std::unique_ptr<PulloutJob> start(const PulloutConfig& config, RunDirectory& dir, int threads,
                                           PulloutFigures figures, const RunnerDisplay& display);
  /// `run` (from loadNewestPullout) going on with `config`, run.toml after any `resume --set`.
  static std::unique_ptr<PulloutJob> resume(const PulloutConfig& config, Pullout run, int threads,
                                            PulloutFigures figures);

  const Pullout& run() const { return run_; }

  const World& world() const override { return run_.world(); }
  bool done() const override { return run_.done(); }
  std::string logPrefix() const override;
  bool begin(RunDirectory& dir) override;
  long stepsToNextEvent() const override;
  void advance(long maxSteps) override;
  std::vector<std::string> takeLog() override { return run_.takeLog(); }
  std::string heldReason() const override;
  std::vector<std::string> heldAdvice(const RunDirectory& dir) const override;
  void writeTables(RunDirectory& dir) override;
  BlowUp findBlowUp() const override { return run_.findBlowUp(); }
  void writeSnapshots(RunDirectory& dir) override;
  bool checkpointDue() const override;
  std::vector<char> checkpoint(double sessionSeconds) const override;
  void writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const override;
  FinishReport finish(RunDirectory& dir, const SessionClock& session) override;
  RunProgress progress(const SessionClock& session) const override;

  /// Completes the outputs of a run that was finished in its checkpoint but killed before
  /// summary.json said so. True when there was something to complete.
  bool completeFinishedOutputs(RunDirectory& dir);

 private:
  PulloutJob(const PulloutConfig& config, Pullout run, int threads, PulloutFigures figures, bool fresh);
  RunSummary summaryOf(const SessionClock* session, bool finished) const;
  void cacheDepositedBed();

  PulloutConfig config_;
  Pullout run_;
  int threads_;
  PulloutFigures figures_;
  bool fresh_;  ///< a new run: a first checkpoint before any step
  RunDirectory* dir_ = nullptr;
  std::optional<RecordTables> tables_;
};

/// The run in the newest checkpoint of `dir` and that checkpoint's file; FileError as
/// run/checkpoint_choice says.
struct LoadedPullout {
  Pullout run;
  std::filesystem::path file;
};
LoadedPullout loadNewestPullout(const RunDirectory& dir, const PulloutConfig& config, int threads);

/// summary.json's fields for a run as its checkpoint holds it (whole-run speed).
RunSummary pulloutSummary(const Pullout& run, const PulloutConfig& config, int threads);

}  // namespace polydem
