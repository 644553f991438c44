#include "run/scene_job.hpp"

#include <polydem/counted.hpp>

#include "io/scene_toml.hpp"
#include "run/checkpoint_choice.hpp"
#include "run/runner.hpp"

#include <algorithm>
#include <cstdio>

namespace polydem {
namespace {

/// Steps from `step` to the next multiple of `interval`.
long toNext(long step, long interval) { return interval - step % interval; }

}  // namespace

SceneJob::SceneJob(Scene scene, SceneOutputs outputs, int threads, bool fresh, PulloutFigures figures)
    : scene_(std::move(scene)),
      outputs_(std::move(outputs)),
      threads_(threads),
      fresh_(fresh),
      figures_(std::move(figures)),
      recordSettings_(bodyRecordSettings(scene_.config())) {}

std::unique_ptr<SceneJob> SceneJob::start(const SceneConfig& config, RunDirectory& dir, int threads,
                                          const std::string& origin, PulloutFigures figures) {
  dir.writeConfig(writeScene(config));
  dir.log("polydem run: scene " + origin + ", " + counted(threads, "thread"));
  SceneOutputs outputs = SceneOutputs::create(dir.root());
  if (config.protocol.bodyRecords) RecordTables::create(dir);
  return std::unique_ptr<SceneJob>(
      new SceneJob(Scene(config, threads), std::move(outputs), threads, true, std::move(figures)));
}

LoadedScene loadNewestScene(const RunDirectory& dir, const SceneConfig& config, int threads) {
  std::optional<Scene> loaded;
  std::filesystem::path file = chooseNewestCheckpoint(dir, [&](const std::vector<char>& bytes, bool keep) {
    Scene scene = Scene::deserialize(config, bytes.data(), bytes.size(), keep ? threads : 1);
    const long step = scene.world().stepCount();
    if (keep) loaded.emplace(std::move(scene));
    return step;
  });
  return {std::move(*loaded), std::move(file)};
}

std::unique_ptr<SceneJob> SceneJob::resume(const SceneConfig& config, RunDirectory& dir, int threads,
                                           std::filesystem::path* checkpointFile, PulloutFigures figures) {
  LoadedScene loaded = loadNewestScene(dir, config, threads);
  if (checkpointFile != nullptr) *checkpointFile = loaded.file;
  const Scene& scene = loaded.scene;
  SceneOutputs outputs = SceneOutputs::resume(
      dir.root(), scene.outputMarks(), scene.stage() == SceneStage::Deposit ? -1 : scene.clockStepsDone());
  if (config.protocol.bodyRecords) RecordTables::resume(dir, scene.records());
  return std::unique_ptr<SceneJob>(
      new SceneJob(std::move(loaded.scene), std::move(outputs), threads, false, std::move(figures)));
}

std::string SceneJob::logPrefix() const {
  char prefix[48];
  std::snprintf(prefix, sizeof(prefix), "[t = %.6g s] ", scene_.sceneTime());
  return prefix;
}

void SceneJob::writeSnapshot(RunDirectory& dir) const {
  dir.writeSnapshot(scene_.world().stepCount(), SnapshotTime{scene_.sceneTime()}, scene_.world(),
                    scene_.config().output.vtkFormat);
}

std::string SceneJob::heldReason() const {
  const std::string reason = scene_.heldReason();
  return reason.empty() ? reason : "stopped: " + reason;
}

std::vector<std::string> SceneJob::heldAdvice(const RunDirectory& dir) const {
  const std::string root = dir.root().string();
  const std::string stage = "stage[" + std::to_string(scene_.scenarioRun().stageIndex()) + "]";
  return {"polydem: stopped: " + scene_.heldReason(), "  checkpoint written: " + newestCheckpointName(dir),
          "  to settle longer:   polydem resume " + root + " --set " + stage + ".max_settle_time=SECONDS",
          "  to go on anyway:    polydem resume " + root + " --set " + stage + ".allow_unsettled=true"};
}

bool SceneJob::begin(RunDirectory& dir) {
  if (scene_.config().protocol.bodyRecords) {
    records_.emplace(recordSettings_, dir, scene_.records());
    // The run fills its reference when the records begin; the pointer stays valid.
    records_->measurements().setRotationReference(&scene_.rotationReference());
    records_->drawFiguresOfSteps(figures_, scene_.rotationReference(), dir.root() / "figures");
    scene_.setRecordObserver(records_->observer());
  }
  // The scene's clock at 0: bodies.csv, the first rows, a snapshot and a checkpoint.
  if (scene_.running() && scene_.clockStepsDone() == 0) {
    outputs_.writeBodies(scene_);
    outputs_.writeDue(scene_);
    writeSnapshot(dir);
    return true;
  }
  // A first checkpoint before any step: a run killed at any moment can be resumed.
  return fresh_;
}

long SceneJob::stepsToNextEvent() const {
  const SceneOutputSteps every = scene_.config().outputSteps();
  if (!scene_.running()) return toNext(scene_.world().stepCount(), every.checkpoint);
  const long step = scene_.clockStepsDone();
  long chunk = scene_.clockStepsTotal() - step;
  for (long interval :
       {every.trajectory, every.contact, every.energy, every.driven, every.snapshot, every.checkpoint})
    chunk = std::min(chunk, toNext(step, interval));
  return chunk;
}

void SceneJob::advance(long maxSteps) {
  const bool wasDepositing = !scene_.running() && !scene_.done();
  scene_.advance(maxSteps);
  clockJustStarted_ = wasDepositing && scene_.running();
}

void SceneJob::writeTables(RunDirectory& dir) {
  if (records_) records_->write(dir, scene_.records());
  if (clockJustStarted_) outputs_.writeBodies(scene_);
  if (scene_.running() || scene_.done()) outputs_.writeDue(scene_);
}

void SceneJob::writeSnapshots(RunDirectory& dir) {
  if (clockJustStarted_) {
    writeSnapshot(dir);
  } else if (scene_.running() || scene_.done()) {
    if (scene_.clockStepsDone() % scene_.config().outputSteps().snapshot == 0 || scene_.done())
      writeSnapshot(dir);
  }
}

bool SceneJob::checkpointDue() const {
  const long every = scene_.config().outputSteps().checkpoint;
  if (clockJustStarted_) return true;
  if (scene_.done()) return false;  // the runner writes the last one
  if (scene_.running()) return scene_.clockStepsDone() % every == 0;
  return scene_.world().stepCount() % every == 0;
}

std::vector<char> SceneJob::checkpoint(double sessionSeconds) const {
  Scene copy = scene_;  // this session's wall time goes into the copy, not the running total
  copy.addWallSeconds(sessionSeconds);
  copy.setOutputMarks(outputs_.marks());
  return copy.serialize();
}

void SceneJob::writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const {
  writeSceneSummary(dir.root(), scene_, threads_, scene_.wallSeconds() + session.elapsed(), finished);
}

void SceneJob::writeFinishedSummary(const RunDirectory& dir) const {
  const std::optional<ForceCurveReport> report = forceCurve();
  writeSceneSummary(dir.root(), scene_, threads_, scene_.wallSeconds(), true, report ? &*report : nullptr);
}

std::optional<ForceCurveReport> SceneJob::forceCurve() const {
  if (!scene_.config().protocol.bodyRecords) return std::nullopt;
  return analyseRecords(scene_.records(), recordSettings_.plate.width,
                        recordSettings_.analysis.smoothingWindowFraction);
}

FinishReport SceneJob::finish(RunDirectory& dir, const SessionClock& session) {
  const std::optional<ForceCurveReport> report = forceCurve();
  writeSceneSummary(dir.root(), scene_, threads_, scene_.wallSeconds() + session.elapsed(), true,
                    report ? &*report : nullptr);
  FinishReport finished;
  // The body records' figures, as the pullout's, and its warning of sparse boxes.
  if (report) {
    if (figures_.end)
      figures_.end(scene_.records(), *report, recordSettings_, dir.root() / "boxes.csv",
                   dir.root() / "fields", dir.root() / "figures");
    finished.warnings = fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv"));
  }
  const EnergyBalance e = scene_.world().energyBalance();
  char line[200];
  std::snprintf(line, sizeof(line),
                "finished; energy balance %.3g J (initial %.6g J, work of gravity %.6g J, "
                "of driven bodies %.6g J)",
                e.balance(), e.initial, e.workGravity, e.workDriven);
  finished.logLine = line;
  return finished;
}

RunProgress SceneJob::progress(const SessionClock& session) const {
  RunProgress state;
  state.stage = scene_.running() ? "scene" : scene_.done() ? "done" : "deposit";
  state.workDone = scene_.progress();  // a fraction: the time left follows its smoothed rate
  state.workTotal = 1.0;
  // Scene::progress counts steps, its deposits at a quarter of their cap: no bound, and
  // not yet particle-steps (the pullout's estimate is; see run/run_progress.hpp).
  state.simulatedSeconds = scene_.sceneTime();
  state.particleStepsPerSecond =
      session.particleStepsPerSecond(scene_.world().stepCount(), scene_.grainCount());
  return state;
}

}  // namespace polydem
