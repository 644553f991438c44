// A scene as an Experiment of the runner: the Scene with its tables (io/scene_output),
// snapshots, summary.json and checkpoints that record the tables' lengths. A scene with
// body records also gets the pullout's tables of them (run/record_tables), the force
// curve's analysis in summary.json and the figures the caller gives (PulloutFigures).
#pragma once

#include "io/run_directory.hpp"
#include "io/scene_output.hpp"
#include "run/experiment.hpp"
#include "run/record_tables.hpp"
#include "scenario/scene.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace polydem {

class SceneJob : public Experiment {
 public:
  /// A new scene run in the new (empty) run directory `dir`: run.toml (the scene as
  /// run, every body written out) and the tables' headers. `origin` says in run.log
  /// where the scene came from; `figures` are drawn from its body records.
  static std::unique_ptr<SceneJob> start(const SceneConfig& config, RunDirectory& dir, int threads,
                                         const std::string& origin, PulloutFigures figures = {});
  /// The scene of `dir` from its newest checkpoint, with `config` (run.toml after any
  /// `resume --set`), its tables cut back to the checkpoint; FileError naming the
  /// checkpoint when it cannot be used (run/checkpoint_choice). `checkpointFile` gets
  /// the file it came from.
  static std::unique_ptr<SceneJob> resume(const SceneConfig& config, RunDirectory& dir, int threads,
                                          std::filesystem::path* checkpointFile, PulloutFigures figures = {});

  const Scene& scene() const { return scene_; }

  const World& world() const override { return scene_.world(); }
  bool done() const override { return scene_.done(); }
  std::string logPrefix() const override;
  bool begin(RunDirectory& dir) override;
  long stepsToNextEvent() const override;
  void advance(long maxSteps) override;
  std::vector<std::string> takeLog() override { return scene_.takeLog(); }
  std::string heldReason() const override;
  std::vector<std::string> heldAdvice(const RunDirectory& dir) const override;
  void writeTables(RunDirectory& dir) override;
  BlowUp findBlowUp() const override { return scene_.findBlowUp(); }
  void writeSnapshots(RunDirectory& dir) override;
  bool checkpointDue() const override;
  std::vector<char> checkpoint(double sessionSeconds) const override;
  void writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const override;
  FinishReport finish(RunDirectory& dir, const SessionClock& session) override;
  RunProgress progress(const SessionClock& session) const override;

  /// summary.json of a scene that was finished in its checkpoint (a resume of it).
  void writeFinishedSummary(const RunDirectory& dir) const;

 private:
  SceneJob(Scene scene, SceneOutputs outputs, int threads, bool fresh, PulloutFigures figures);
  void writeSnapshot(RunDirectory& dir) const;
  /// The phases and fit of the body records' force curve; nullopt without body records.
  std::optional<ForceCurveReport> forceCurve() const;

  Scene scene_;
  SceneOutputs outputs_;
  int threads_;
  bool fresh_;  ///< a new run: a first checkpoint before any step
  PulloutFigures figures_;
  PulloutConfig recordSettings_;         ///< how the body records are measured (bodyRecordSettings)
  bool clockJustStarted_ = false;        ///< the last chunk ended the deposits: the scene's clock is at 0
  std::optional<RecordTables> records_;  ///< pullout.csv and boxes.csv of a protocol with body records
};

/// The scene in the newest checkpoint of `dir` and that checkpoint's file; FileError as
/// run/checkpoint_choice says.
struct LoadedScene {
  Scene scene;
  std::filesystem::path file;
};
LoadedScene loadNewestScene(const RunDirectory& dir, const SceneConfig& config, int threads);

}  // namespace polydem
