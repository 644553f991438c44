// Every run of polydem as an Experiment of the runner: a ScenarioRun in the pullout's or a
// scene's vocabulary (JobRun), and an OutputPlan that says what the run writes and when.
//
// The plan is data, made from the configuration by pulloutPlan or scenePlan: the body
// records' tables (pullout.csv, boxes.csv, fields/; run/record_tables) or none, the
// scene's tables (io/scene_output) or none, the clock the snapshots and checkpoints count
// on, the bed cache's key or none, and the words of the held advice. What is read from
// the run in its own terms (the snapshots' times, the held reason, the blow-up, progress,
// summary.json, the last line of run.log) follows the vocabulary's type in the variant.
// The job owns the run, its tables and the figures the caller gives (PulloutFigures:
// the command line composes them, a caller without figures gives none).
//
// Rejected: one Experiment class per kind (the pullout's, the scene's): the same loop
// over the same ScenarioRun with other tables and schedules, in two copies of the
// checkpoints, the record tables, the hold, the summary and the finish to be changed
// together. Rejected too: a bare ScenarioRun behind the job, since the scene's tables and
// both summaries read the vocabulary (Scene, Pullout), not the run.
#pragma once

#include "io/run_directory.hpp"
#include "io/scene_output.hpp"
#include "run/experiment.hpp"
#include "run/record_tables.hpp"
#include "run/runner.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace polydem {

/// What a job runs, and the settings it is made from (the same alternative of each).
using JobRun = std::variant<Pullout, Scene>;
using JobConfig = std::variant<PulloutConfig, SceneConfig>;

/// What a run writes and when.
struct OutputPlan {
  /// pullout.csv, boxes.csv and fields/ of the body records, measured with these
  /// settings; none: the run makes no body records.
  std::optional<RecordSettings> recordTables;
  /// report.html after the records' figures at the end (a pullout's output.report).
  bool reportAtEnd = false;
  /// The scene's tables: bodies.csv when its clock starts, the others at `tableEvery`.
  bool sceneTables = false;
  std::vector<long> tableEvery;  ///< steps of the scene's clock

  /// What the snapshots and checkpoints count, and the time run.log's lines begin with.
  enum class Clock : std::uint8_t {
    /// Steps of the world from its start; snapshots also at the body records' start and
    /// at the end. run.log: the world's time (the pullout's).
    World,
    /// Before the scene's clock starts, checkpoints on world steps; its start gets
    /// bodies.csv, the tables' first rows, a snapshot and a checkpoint; then every
    /// interval counts on it, and the end gets a snapshot. run.log: the scene's time.
    Scene,
  };
  Clock clock = Clock::World;
  long snapshotEvery = 1;    ///< steps of `clock`
  long checkpointEvery = 1;  ///< steps of `clock` (of the world before a scene's clock starts)
  VtkFormat vtkFormat = VtkFormat::Binary;

  /// The deposited bed is cached under this key (io/bed_cache) when the deposits end.
  std::optional<std::uint64_t> bedCacheKey;

  /// The words of a hold: "polydem: <stop>: <reason>", `why`, then the two resumes that
  /// go on: a longer settle, or on without it (after the label `goOnAnyway`, padded to
  /// the column of the commands).
  struct Held {
    std::string stop;
    std::vector<std::string> why;
    /// The table of max_settle_time and allow_unsettled; empty: the held stage's stage[N].
    std::string settleTable;
    std::string goOnAnyway;
  };
  Held held;
};

/// A watcher of the body records (ScenarioJob::watchRecords): the world, the recorded
/// body, the record as the job's own measurements filled it, and its number (0 for the
/// run's first, the same on a resume).
using RecordWatcher = std::function<void(const World& world, std::uint32_t tag,
                                         const DrivenBodyRecord& record, std::size_t index)>;

/// The pullout's plan: its tables, its intervals of world steps, its bed cache.
OutputPlan pulloutPlan(const PulloutConfig& config);
/// A scene's plan: its tables on its clock, the body records' tables when it has them.
OutputPlan scenePlan(const SceneConfig& config);

class ScenarioJob : public Experiment {
 public:
  /// A new run in the new run directory `dir`, whose run.toml is written: the plan's
  /// tables with their headers, then the run (a pullout from the cached deposited bed of
  /// its configuration when there is one, said on `display`).
  static std::unique_ptr<ScenarioJob> start(const JobConfig& config, RunDirectory& dir, int threads,
                                            PulloutFigures figures, const RunnerDisplay& display);
  /// The run of `dir` from its newest checkpoint, with `config` (run.toml after any
  /// `resume --set`), the scene's tables cut back to the checkpoint; FileError naming the
  /// checkpoint when it cannot be used (run/checkpoint_choice). `checkpointFile` gets
  /// the file it came from. The body records' tables follow with resumeRecordTables.
  static std::unique_ptr<ScenarioJob> resume(const JobConfig& config, RunDirectory& dir, int threads,
                                             PulloutFigures figures, std::filesystem::path* checkpointFile);

  /// pullout.csv rewritten from the checkpoint's records, boxes.csv cut to their rows.
  void resumeRecordTables(RunDirectory& dir) const;
  /// Before the runner starts: `watcher` is called at every body record after the job's
  /// own measurements filled it (the Python module's on_record), and while one is set a
  /// chunk of steps ends at each record, so that a stop the watcher asks for (it raises
  /// SIGINT, run/stop_signal) comes right after its record. Not part of the state; the
  /// bits do not depend on how the steps are cut.
  void watchRecords(RecordWatcher watcher) { recordWatcher_ = std::move(watcher); }
  /// Completes the outputs of a run that was finished in its checkpoint (a resume of it):
  /// a pullout's when it was killed before summary.json said so, a scene's summary.json.
  void completeFinishedOutputs(RunDirectory& dir) const;

  const World& world() const override { return scenarioRun().world(); }
  bool done() const override { return scenarioRun().done(); }
  std::string logPrefix() const override;
  bool begin(RunDirectory& dir) override;
  long stepsToNextEvent() const override;
  void advance(long maxSteps) override;
  std::vector<std::string> takeLog() override;
  std::string heldReason() const override;
  std::vector<std::string> heldAdvice(const RunDirectory& dir) const override;
  void writeTables(RunDirectory& dir) override;
  BlowUp findBlowUp() const override;
  void writeSnapshots(RunDirectory& dir) override;
  bool checkpointDue() const override;
  std::vector<char> checkpoint(double sessionSeconds) const override;
  void writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const override;
  FinishReport finish(RunDirectory& dir, const SessionClock& session) override;
  RunProgress progress(const SessionClock& session) const override;
  void setProfile(StepProfile* steps, PhaseTime* records) override {
    std::visit([&](auto& run) { run.setProfile(steps, records); }, run_);
  }

 private:
  ScenarioJob(JobRun run, OutputPlan plan, std::optional<SceneOutputs> outputs, int threads,
              PulloutFigures figures, bool fresh);
  const ScenarioRun& scenarioRun() const;
  /// Whether the scene's clock runs (started, not done).
  bool running() const { return scenarioRun().clockStarted() && !done(); }
  void writeSnapshot(RunDirectory& dir) const;
  void summary(RunDirectory& dir, const SessionClock* session, bool finished,
               const ForceCurveReport* report) const;
  /// The phases and fit of the body records' force curve; nullopt without body records.
  std::optional<ForceCurveReport> forceCurve() const;
  void cacheDepositedBed();
  /// Steps to the next body record while a watcher is set (else no limit).
  long stepsToNextWatchedRecord() const;

  JobRun run_;
  OutputPlan plan_;
  std::optional<SceneOutputs> outputs_;  ///< the scene's tables (plan_.sceneTables)
  int threads_;
  PulloutFigures figures_;
  bool fresh_;                     ///< a new run: a first checkpoint before any step
  bool clockJustStarted_ = false;  ///< the last chunk started the scene's clock
  RunDirectory* dir_ = nullptr;
  std::optional<RecordTables> tables_;  ///< the body records' tables (plan_.recordTables)
  RecordWatcher recordWatcher_;         ///< watchRecords
};

/// summary.json's fields for a pullout as its checkpoint holds it (whole-run speed), the
/// co-moving widths read from the step fields under `root` (the run directory).
RunSummary pulloutSummary(const Pullout& run, int threads, const std::filesystem::path& root);

}  // namespace polydem
