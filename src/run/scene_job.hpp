// A scene as an Experiment of the runner: the Scene with its tables (io/scene_output),
// snapshots, summary.json and checkpoints that record the tables' lengths.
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
  /// where the scene came from.
  static std::unique_ptr<SceneJob> start(const SceneConfig& config, RunDirectory& dir, int threads,
                                         const std::string& origin);
  /// The scene of `dir` from its newest checkpoint, with `config` (run.toml after any
  /// `resume --set`), its tables cut back to the checkpoint; FileError naming the
  /// checkpoint when it cannot be used (run/checkpoint_choice). `checkpointFile` gets
  /// the file it came from.
  static std::unique_ptr<SceneJob> resume(const SceneConfig& config, RunDirectory& dir, int threads,
                                          std::filesystem::path* checkpointFile);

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
  SceneJob(Scene scene, SceneOutputs outputs, int threads, bool fresh);
  void writeSnapshot(RunDirectory& dir) const;

  Scene scene_;
  SceneOutputs outputs_;
  int threads_;
  bool fresh_;                           ///< a new run: a first checkpoint before any step
  bool clockJustStarted_ = false;        ///< the last chunk ended the deposits: the scene's clock is at 0
  std::optional<RecordTables> records_;  ///< pullout.csv and boxes.csv of a protocol with body records
};

}  // namespace polydem
