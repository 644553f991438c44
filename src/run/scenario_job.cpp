#include "run/scenario_job.hpp"

#include "io/bed_cache.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "measure/field_steps.hpp"
#include "measure/sampling_boxes.hpp"
#include "run/checkpoint_choice.hpp"
#include "scenario/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>

namespace polydem {
namespace {

constexpr const char* kBedKind = "pullout-bed";

/// Steps from `step` to the next multiple of `interval`.
long toNext(long step, long interval) { return interval - step % interval; }

/// The run from the cached deposited bed under `key`, if there is one. A damaged entry
/// (or one from an older polydem) is removed, so that this run's bed replaces it.
std::optional<Pullout> loadDepositedBed(const PulloutConfig& config, std::uint64_t key, int threads,
                                        RunDirectory& dir, const RunnerDisplay& display) {
  const BedCache cache;
  try {
    const std::optional<std::vector<char>> bytes = cache.load(kBedKind, key);
    if (!bytes) return std::nullopt;
    Pullout run = Pullout::fromDepositedBed(config, bytes->data(), bytes->size(), threads);
    const std::string path = cache.pathOf(kBedKind, key).string();
    dir.log("deposited bed loaded from the cache: " + path);
    const BedReport& bed = run.bed();
    char line[320];
    std::snprintf(
        line, sizeof(line),
        "deposit (cached bed): %lld grains, %.4g m high (mean surface), packing fraction %.4g; plate "
        "%.4g m below the surface at %.4g %% of the bed height; %s",
        static_cast<long long>(bed.grains), bed.bedHeight, bed.packingFraction, bed.plateDepth,
        100.0 * bed.plateHeightFraction, bed.settled() ? "settled" : "NOT settled");
    dir.log(line);
    display.say("polydem: deposited bed loaded from the cache " + path);
    return run;
  } catch (const UserError& e) {
    cache.remove(kBedKind, key);
    dir.log(std::string("cached bed ignored and removed (") + e.what() + "); depositing");
    return std::nullopt;
  }
}

// What each vocabulary says in its own terms.

/// The snapshot's times: a pullout's on the pull's clock and dh, as pullout.csv has them;
/// a scene's on its clock.
void writeSnapshotOf(RunDirectory& dir, const Pullout& run, VtkFormat format) {
  SnapshotTime t;
  t.time = run.world().time();
  t.pullTime = run.pullTime();
  if (std::isfinite(t.pullTime)) t.dh = run.pullDisplacement();
  dir.writeSnapshot(run.world().stepCount(), t, run.world(), format, &run.rotationReference());
}
void writeSnapshotOf(RunDirectory& dir, const Scene& scene, VtkFormat format) {
  dir.writeSnapshot(scene.world().stepCount(), SnapshotTime{scene.sceneTime()}, scene.world(), format);
}

std::string heldReasonOf(const Pullout& run) { return run.heldReason(); }
std::string heldReasonOf(const Scene& scene) { return scene.heldReason(); }

/// summary.json; `session` null: as the checkpoint holds the run (its wall time, for a
/// pullout also its whole-run speed).
void writeSummaryOf(RunDirectory& dir, const Pullout& run, const OutputPlan& /*plan*/, int threads,
                    const SessionClock* session, bool finished, const ForceCurveReport* report) {
  RunSummary s = pulloutSummary(run, threads, dir.root());
  if (session != nullptr) {
    s.wallSeconds = run.wallSeconds() + session->elapsed();
    s.particleStepsPerSecond = session->particleStepsPerSecond(run.world().stepCount(), run.grainCount());
  }
  s.finished = finished;
  dir.writeSummary(s, run.records(), report);
}
void writeSummaryOf(RunDirectory& dir, const Scene& scene, const OutputPlan& /*plan*/, int threads,
                    const SessionClock* session, bool finished, const ForceCurveReport* report) {
  const double wall = session != nullptr ? scene.wallSeconds() + session->elapsed() : scene.wallSeconds();
  writeSceneSummary(dir.root(), scene, threads, wall, finished, report);
}

/// The last line of run.log: a scene's with its energy balance.
std::string finishLineOf(const Pullout& /*run*/) { return "finished"; }
std::string finishLineOf(const Scene& scene) {
  const EnergyBalance e = scene.world().energyBalance();
  char line[200];
  std::snprintf(line, sizeof(line),
                "finished; energy balance %.3g J (initial %.6g J, work of gravity %.6g J, "
                "of driven bodies %.6g J)",
                e.balance(), e.initial, e.workGravity, e.workDriven);
  return line;
}

RunProgress progressOf(const Pullout& run, const OutputPlan& /*plan*/, const SessionClock& /*session*/) {
  const WorkEstimate work = pulloutWork(run, run.config());
  RunProgress state;
  state.stage = stageName(run.stage());
  state.workDone = work.done;
  state.workTotal = work.total;
  state.totalIsBound = work.totalIsBound;
  state.simulatedSeconds = run.world().time();
  if (run.stage() == PulloutStage::Pull || run.done()) {
    state.dh = run.pullDisplacement();
    if (!run.records().empty()) state.forceN = run.records().back().forceY;
  }
  return state;
}
RunProgress progressOf(const Scene& scene, const OutputPlan& /*plan*/, const SessionClock& session) {
  RunProgress state;
  state.stage = scene.running() ? "scene" : scene.done() ? "done" : "deposit";
  state.workDone = scene.progress();  // a fraction: the time left follows its smoothed rate
  state.workTotal = 1.0;
  // Scene::progress counts steps, its deposits at a quarter of their cap: no bound, and
  // not yet particle-steps (the pullout's estimate is; see run/run_progress.hpp).
  state.simulatedSeconds = scene.sceneTime();
  state.particleStepsPerSecond =
      session.particleStepsPerSecond(scene.world().stepCount(), scene.grainCount());
  return state;
}

OutputPlan planOf(const JobConfig& config) {
  return std::visit(Overloaded{[](const PulloutConfig& c) { return pulloutPlan(c); },
                               [](const SceneConfig& c) { return scenePlan(c); }},
                    config);
}

}  // namespace

OutputPlan pulloutPlan(const PulloutConfig& config) {
  OutputPlan plan;
  plan.recordTables = recordSettingsOf(config);
  plan.reportAtEnd = config.output.report;
  plan.clock = OutputPlan::Clock::World;
  plan.snapshotEvery = stepsFor(config.output.snapshotInterval, config.time.dt);
  plan.checkpointEvery = stepsFor(config.output.checkpointInterval, config.time.dt);
  plan.vtkFormat = config.output.vtkFormat;
  plan.bedCacheKey = pulloutBedKey(config);
  plan.held = {
      "stopped before the pull",
      {"  a bed that is still moving would load the plate with the grains' motion, not their weight"},
      "deposition",
      "to pull it anyway:  "};
  return plan;
}

OutputPlan scenePlan(const SceneConfig& config) {
  const SceneOutputSteps every = config.outputSteps();
  OutputPlan plan;
  if (config.protocol.bodyRecords) plan.recordTables = bodyRecordSettings(config);
  plan.sceneTables = true;
  plan.tableEvery = {every.trajectory, every.contact, every.energy, every.driven};
  plan.clock = OutputPlan::Clock::Scene;
  plan.snapshotEvery = every.snapshot;
  plan.checkpointEvery = every.checkpoint;
  plan.vtkFormat = config.output.vtkFormat;
  plan.held = {"stopped", {}, "", "to go on anyway:    "};
  return plan;
}

RunSummary pulloutSummary(const Pullout& run, int threads, const std::filesystem::path& root) {
  const PulloutConfig& config = run.config();
  RunSummary s;
  s.preset = config.run.preset;
  s.grains = run.grainCount();
  s.steps = run.world().stepCount();
  s.simulatedSeconds = run.world().time();
  s.wallSeconds = run.wallSeconds();
  s.threads = threads;
  s.particleStepsPerSecond =
      s.wallSeconds > 0 ? static_cast<double>(s.steps) * static_cast<double>(s.grains) / s.wallSeconds : 0.0;
  s.finished = run.done();
  s.bed = run.bed();
  s.plateWidth = config.plate.width;
  for (const auto& [name, dh] : fieldSteps(recordSettingsOf(config))) {
    s.fieldSteps.push_back(name);
    s.comovingSurfaceWidths.push_back(comovingSurfaceWidthAtStep(
        root / "fields" / ("step-" + name + "-grains.csv"), config.box.width, config.grains.meanRadius));
  }
  return s;
}

ScenarioJob::ScenarioJob(JobRun run, OutputPlan plan, std::optional<SceneOutputs> outputs, int threads,
                         PulloutFigures figures, bool fresh)
    : run_(std::move(run)),
      plan_(std::move(plan)),
      outputs_(std::move(outputs)),
      threads_(threads),
      figures_(std::move(figures)),
      fresh_(fresh) {}

std::unique_ptr<ScenarioJob> ScenarioJob::start(const JobConfig& config, RunDirectory& dir, int threads,
                                                PulloutFigures figures, const RunnerDisplay& display) {
  OutputPlan plan = planOf(config);
  std::optional<SceneOutputs> outputs;
  if (plan.sceneTables) outputs = SceneOutputs::create(dir.root());
  if (plan.recordTables) RecordTables::create(dir);
  JobRun run = std::visit(Overloaded{[&](const PulloutConfig& c) -> JobRun {
                                       std::optional<Pullout> cached;
                                       if (plan.bedCacheKey)
                                         cached =
                                             loadDepositedBed(c, *plan.bedCacheKey, threads, dir, display);
                                       return cached ? std::move(*cached) : Pullout(c, threads);
                                     },
                                     [&](const SceneConfig& c) -> JobRun { return Scene(c, threads); }},
                          config);
  return std::unique_ptr<ScenarioJob>(new ScenarioJob(std::move(run), std::move(plan), std::move(outputs),
                                                      threads, std::move(figures), true));
}

std::unique_ptr<ScenarioJob> ScenarioJob::resume(const JobConfig& config, RunDirectory& dir, int threads,
                                                 PulloutFigures figures,
                                                 std::filesystem::path* checkpointFile) {
  OutputPlan plan = planOf(config);
  std::filesystem::path file;
  JobRun run = std::visit(
      [&](const auto& c) -> JobRun {
        using Run =
            std::conditional_t<std::is_same_v<std::decay_t<decltype(c)>, PulloutConfig>, Pullout, Scene>;
        LoadedRun<Run> loaded = loadNewestRun<Run>(dir, c, threads);
        file = std::move(loaded.file);
        return std::move(loaded.run);
      },
      config);
  std::optional<SceneOutputs> outputs;
  if (plan.sceneTables) {
    const Scene& scene = std::get<Scene>(run);
    outputs = SceneOutputs::resume(dir.root(), scene.outputMarks(),
                                   scene.stage() == SceneStage::Deposit ? -1 : scene.clockStepsDone());
  }
  if (checkpointFile != nullptr) *checkpointFile = std::move(file);
  return std::unique_ptr<ScenarioJob>(new ScenarioJob(std::move(run), std::move(plan), std::move(outputs),
                                                      threads, std::move(figures), false));
}

const ScenarioRun& ScenarioJob::scenarioRun() const {
  return std::visit([](const auto& run) -> const ScenarioRun& { return run.scenarioRun(); }, run_);
}

void ScenarioJob::resumeRecordTables(RunDirectory& dir) const {
  if (plan_.recordTables) RecordTables::resume(dir, scenarioRun().records());
}

void ScenarioJob::completeFinishedOutputs(RunDirectory& dir) const {
  const bool pullout = std::holds_alternative<Pullout>(run_);
  if (pullout) {
    // Killed after its last checkpoint but before summary.json said so: complete the outputs.
    std::string summaryText;
    try {
      const std::vector<char> summaryBytes = readFile(dir.root() / "summary.json");
      summaryText.assign(summaryBytes.begin(), summaryBytes.end());
    } catch (const FileError&) {
    }
    if (summaryText.find("\"finished\": true") != std::string::npos) return;
    dir.rewritePullout(scenarioRun().records());
  }
  const std::optional<ForceCurveReport> report = forceCurve();
  summary(dir, nullptr, true, report ? &*report : nullptr);
  if (pullout) {
    dir.log("polydem resume: the run was finished; summary.json completed");
    dir.log("finished");
  }
}

std::string ScenarioJob::logPrefix() const {
  const ScenarioRun& run = scenarioRun();
  char prefix[48];
  if (plan_.clock == OutputPlan::Clock::World)
    std::snprintf(prefix, sizeof(prefix), "[t = %.5f s] ", run.world().time());
  else
    std::snprintf(prefix, sizeof(prefix), "[t = %.6g s] ",
                  static_cast<double>(run.clockStepsDone()) * run.scene().dt);
  return prefix;
}

bool ScenarioJob::begin(RunDirectory& dir) {
  dir_ = &dir;
  if (plan_.recordTables) {
    const ScenarioRun& run = scenarioRun();
    tables_.emplace(*plan_.recordTables, dir, run.records());
    // The run fills its reference when the records begin; the reference stays where it is.
    tables_->measurements().setRotationReference(&run.rotationReference());
    RecordObserver observer = tables_->observer(run);
    if (recordWatcher_)
      observer = [this, own = std::move(observer)](const World& world, std::uint32_t tag,
                                                   DrivenBodyRecord& record) {
        own(world, tag, record);
        recordWatcher_(world, tag, record, scenarioRun().records().size());  // stored after this call
      };
    std::visit([&](auto& r) { r.setRecordObserver(observer); }, run_);
  }
  // The scene's clock at 0: bodies.csv, the first rows, a snapshot and a checkpoint.
  if (plan_.clock == OutputPlan::Clock::Scene && running() && scenarioRun().clockStepsDone() == 0) {
    if (outputs_) {
      outputs_->writeBodies(std::get<Scene>(run_));
      outputs_->writeDue(std::get<Scene>(run_));
    }
    writeSnapshot(dir);
    return true;
  }
  // A first checkpoint before any step: a run killed at any moment can be resumed.
  return fresh_;
}

long ScenarioJob::stepsToNextWatchedRecord() const {
  const ScenarioRun& run = scenarioRun();
  const std::optional<BodyRecordSchedule>& records = run.protocol().bodyRecords;
  if (!recordWatcher_ || !records || run.done() || run.stageIndex() != records->stage)
    return std::numeric_limits<long>::max();
  // ScenarioRun::advance records at every multiple of this many steps of the stage.
  return toNext(run.stageStepsDone(), stepsFor(records->interval, run.scene().dt));
}

long ScenarioJob::stepsToNextEvent() const {
  const ScenarioRun& run = scenarioRun();
  const long worldStep = run.world().stepCount();
  long chunk = stepsToNextWatchedRecord();
  if (plan_.clock == OutputPlan::Clock::World)
    return std::min(
        {chunk, toNext(worldStep, plan_.checkpointEvery), toNext(worldStep, plan_.snapshotEvery)});
  if (!running()) return std::min(chunk, toNext(worldStep, plan_.checkpointEvery));
  const long step = run.clockStepsDone();
  chunk = std::min(chunk, run.clockStepsTotal() - step);
  for (long interval : plan_.tableEvery) chunk = std::min(chunk, toNext(step, interval));
  for (long interval : {plan_.snapshotEvery, plan_.checkpointEvery})
    chunk = std::min(chunk, toNext(step, interval));
  return chunk;
}

void ScenarioJob::cacheDepositedBed() {
  // A cache that cannot be written costs time later, never the run: logged and skipped.
  const Pullout& run = std::get<Pullout>(run_);
  if (run.settingsChangedOnResume()) {
    dir_->log("deposited bed not cached: the time step or contact law changed during its deposition");
    return;
  }
  const BedCache cache;
  const std::uint64_t key = *plan_.bedCacheKey;
  std::error_code error;
  if (std::filesystem::exists(cache.pathOf(kBedKind, key), error)) return;
  try {
    cache.store(kBedKind, key, run.serialize());
    dir_->log("deposited bed cached as " + cache.pathOf(kBedKind, key).string());
  } catch (const std::exception& e) {
    dir_->log(std::string("could not cache the deposited bed: ") + e.what());
  }
}

void ScenarioJob::advance(long maxSteps) {
  if (plan_.bedCacheKey && std::get<Pullout>(run_).atDepositedBed()) cacheDepositedBed();
  const bool wasDepositing = !scenarioRun().clockStarted() && !done();
  std::visit([&](auto& run) { run.advance(maxSteps); }, run_);
  clockJustStarted_ = wasDepositing && running();
}

std::vector<std::string> ScenarioJob::takeLog() {
  return std::visit([](auto& run) { return run.takeLog(); }, run_);
}

std::string ScenarioJob::heldReason() const {
  const std::string reason = std::visit([](const auto& run) { return heldReasonOf(run); }, run_);
  return reason.empty() ? reason : plan_.held.stop + ": " + reason;
}

std::vector<std::string> ScenarioJob::heldAdvice(const RunDirectory& dir) const {
  const std::string resume = "polydem resume " + dir.root().string() + " --set ";
  const std::string table = plan_.held.settleTable.empty()
                                ? "stage[" + std::to_string(scenarioRun().stageIndex()) + "]"
                                : plan_.held.settleTable;
  std::vector<std::string> advice{"polydem: " + heldReason()};
  advice.insert(advice.end(), plan_.held.why.begin(), plan_.held.why.end());
  advice.push_back("  checkpoint written: " + newestCheckpointName(dir));
  advice.push_back("  to settle longer:   " + resume + table + ".max_settle_time=SECONDS");
  advice.push_back("  " + plan_.held.goOnAnyway + resume + table + ".allow_unsettled=true");
  return advice;
}

void ScenarioJob::writeTables(RunDirectory& dir) {
  if (tables_) tables_->write(dir, scenarioRun(), figures_);
  if (!outputs_) return;
  if (clockJustStarted_) outputs_->writeBodies(std::get<Scene>(run_));
  if (running() || done()) outputs_->writeDue(std::get<Scene>(run_));
}

BlowUp ScenarioJob::findBlowUp() const {
  return std::visit([](const auto& run) { return run.findBlowUp(); }, run_);
}

void ScenarioJob::writeSnapshot(RunDirectory& dir) const {
  std::visit([&](const auto& run) { writeSnapshotOf(dir, run, plan_.vtkFormat); }, run_);
}

void ScenarioJob::writeSnapshots(RunDirectory& dir) {
  const ScenarioRun& run = scenarioRun();
  bool due = false;
  if (plan_.clock == OutputPlan::Clock::World) {
    // Besides the periodic ones: the body records' first state (dh = 0) and the last.
    const std::optional<BodyRecordSchedule>& records = run.protocol().bodyRecords;
    const bool recordsStart = records && run.stageIndex() == records->stage && run.stageStepsDone() == 0;
    due = run.world().stepCount() % plan_.snapshotEvery == 0 || recordsStart || done();
  } else if (clockJustStarted_) {
    due = true;
  } else if (running() || done()) {
    due = run.clockStepsDone() % plan_.snapshotEvery == 0 || done();
  }
  if (due) writeSnapshot(dir);
}

bool ScenarioJob::checkpointDue() const {
  const ScenarioRun& run = scenarioRun();
  const long every = plan_.checkpointEvery;
  if (plan_.clock == OutputPlan::Clock::World) return run.world().stepCount() % every == 0;
  if (clockJustStarted_) return true;
  if (done()) return false;  // the runner writes the last one
  if (running()) return run.clockStepsDone() % every == 0;
  return run.world().stepCount() % every == 0;
}

std::vector<char> ScenarioJob::checkpoint(double sessionSeconds) const {
  JobRun copy = run_;  // this session's wall time goes into the copy, not the running total
  std::visit([&](auto& run) { run.addWallSeconds(sessionSeconds); }, copy);
  if (outputs_) std::get<Scene>(copy).setOutputMarks(outputs_->marks());
  return std::visit([](const auto& run) { return run.serialize(); }, copy);
}

void ScenarioJob::summary(RunDirectory& dir, const SessionClock* session, bool finished,
                          const ForceCurveReport* report) const {
  std::visit([&](const auto& run) { writeSummaryOf(dir, run, plan_, threads_, session, finished, report); },
             run_);
}

void ScenarioJob::writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const {
  summary(dir, &session, finished, nullptr);
}

std::optional<ForceCurveReport> ScenarioJob::forceCurve() const {
  if (!plan_.recordTables) return std::nullopt;
  return analyseRecords(scenarioRun().records(), plan_.recordTables->plateWidth,
                        plan_.recordTables->analysis.smoothingWindowFraction);
}

FinishReport ScenarioJob::finish(RunDirectory& dir, const SessionClock& session) {
  const std::optional<ForceCurveReport> report = forceCurve();
  summary(dir, &session, true, report ? &*report : nullptr);
  FinishReport finished;
  // The body records' figures and the warning of sparse boxes.
  if (report) {
    if (figures_.end)
      figures_.end(scenarioRun().records(), *report, *plan_.recordTables, dir.root() / "boxes.csv",
                   dir.root() / "fields", dir.root() / "figures", plan_.reportAtEnd);
    finished.warnings = fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv"));
  }
  finished.logLine = std::visit([](const auto& run) { return finishLineOf(run); }, run_);
  return finished;
}

RunProgress ScenarioJob::progress(const SessionClock& session) const {
  return std::visit([&](const auto& run) { return progressOf(run, plan_, session); }, run_);
}

}  // namespace polydem
