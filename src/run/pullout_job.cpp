#include "run/pullout_job.hpp"

#include <polydem/counted.hpp>

#include "io/bed_cache.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/pullout_measurements.hpp"
#include "run/checkpoint_choice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace polydem {
namespace {

constexpr const char* kBedKind = "pullout-bed";

/// The snapshot's times: the pull's clock and dh are those of pullout.csv.
SnapshotTime snapshotTimeOf(const Pullout& run) {
  SnapshotTime t;
  t.time = run.world().time();
  t.pullTime = run.pullTime();
  if (std::isfinite(t.pullTime)) t.dh = run.pullDisplacement();
  return t;
}

/// The run from the cached deposited bed of this configuration, if there is one. A
/// damaged entry (or one from an older polydem) is removed, so that this run's bed
/// replaces it.
std::optional<Pullout> loadDepositedBed(const PulloutConfig& config, int threads, RunDirectory& dir,
                                        const RunnerDisplay& display) {
  const BedCache cache;
  const std::uint64_t key = pulloutBedKey(config);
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

}  // namespace

RunSummary pulloutSummary(const Pullout& run, const PulloutConfig& config, int threads) {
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
  for (const auto& [name, dh] : PulloutMeasurements(config, {}).fieldSteps()) s.fieldSteps.push_back(name);
  s.meanRadius = config.grains.meanRadius;
  s.boxWidth = config.box.width;
  return s;
}

PulloutJob::PulloutJob(const PulloutConfig& config, Pullout run, int threads, PulloutFigures figures,
                       bool fresh)
    : config_(config), run_(std::move(run)), threads_(threads), figures_(std::move(figures)), fresh_(fresh) {}

std::unique_ptr<PulloutJob> PulloutJob::start(const PulloutConfig& config, RunDirectory& dir, int threads,
                                              PulloutFigures figures, const RunnerDisplay& display) {
  dir.writeConfig(writeConfig(config));
  dir.log("polydem run: preset " + config.run.preset + ", " + counted(threads, "thread"));
  RecordTables::create(dir);
  std::optional<Pullout> cached = loadDepositedBed(config, threads, dir, display);
  Pullout run = cached ? std::move(*cached) : Pullout(config, threads);
  return std::unique_ptr<PulloutJob>(
      new PulloutJob(config, std::move(run), threads, std::move(figures), true));
}

std::unique_ptr<PulloutJob> PulloutJob::resume(const PulloutConfig& config, Pullout run, int threads,
                                               PulloutFigures figures) {
  return std::unique_ptr<PulloutJob>(
      new PulloutJob(config, std::move(run), threads, std::move(figures), false));
}

LoadedPullout loadNewestPullout(const RunDirectory& dir, const PulloutConfig& config, int threads) {
  std::optional<Pullout> loaded;
  std::filesystem::path file = chooseNewestCheckpoint(dir, [&](const std::vector<char>& bytes, bool keep) {
    Pullout run = Pullout::deserialize(config, bytes.data(), bytes.size(), keep ? threads : 1);
    const long step = run.world().stepCount();
    if (keep) loaded.emplace(std::move(run));
    return step;
  });
  return {std::move(*loaded), std::move(file)};
}

std::string PulloutJob::logPrefix() const {
  char prefix[48];
  std::snprintf(prefix, sizeof(prefix), "[t = %.5f s] ", run_.world().time());
  return prefix;
}

bool PulloutJob::begin(RunDirectory& dir) {
  dir_ = &dir;
  tables_.emplace(config_, dir, run_.records());
  // The run fills its reference when the pull starts; the reference stays where it is.
  tables_->measurements().setRotationReference(&run_.rotationReference());
  tables_->drawFiguresOfSteps(figures_, run_.rotationReference(), dir.root() / "figures");
  run_.setRecordObserver(tables_->observer());
  // A first checkpoint before any step: a run killed at any moment can be resumed.
  return fresh_;
}

long PulloutJob::stepsToNextEvent() const {
  const long step = run_.world().stepCount();
  const long checkpointEvery = stepsFor(config_.output.checkpointInterval, config_.time.dt);
  const long snapshotEvery = stepsFor(config_.output.snapshotInterval, config_.time.dt);
  return std::min(checkpointEvery - step % checkpointEvery, snapshotEvery - step % snapshotEvery);
}

void PulloutJob::cacheDepositedBed() {
  // A cache that cannot be written costs time later, never the run: logged and skipped.
  if (run_.settingsChangedOnResume()) {
    dir_->log("deposited bed not cached: the time step or contact law changed during its deposition");
    return;
  }
  const BedCache cache;
  const std::uint64_t key = pulloutBedKey(config_);
  std::error_code error;
  if (std::filesystem::exists(cache.pathOf(kBedKind, key), error)) return;
  try {
    cache.store(kBedKind, key, run_.serialize());
    dir_->log("deposited bed cached as " + cache.pathOf(kBedKind, key).string());
  } catch (const std::exception& e) {
    dir_->log(std::string("could not cache the deposited bed: ") + e.what());
  }
}

void PulloutJob::advance(long maxSteps) {
  if (run_.atDepositedBed()) cacheDepositedBed();
  run_.advance(maxSteps);
}

std::string PulloutJob::heldReason() const {
  return run_.unsettledStop().empty() ? std::string() : "stopped before the pull: " + run_.unsettledStop();
}

std::vector<std::string> PulloutJob::heldAdvice(const RunDirectory& dir) const {
  const std::string root = dir.root().string();
  return {"polydem: stopped before the pull: " + run_.unsettledStop(),
          "  a bed that is still moving would load the plate with the grains' motion, not their weight",
          "  checkpoint written: " + newestCheckpointName(dir),
          "  to settle longer:   polydem resume " + root + " --set deposition.max_settle_time=SECONDS",
          "  to pull it anyway:  polydem resume " + root + " --set deposition.allow_unsettled=true"};
}

void PulloutJob::writeTables(RunDirectory& dir) { tables_->write(dir, run_.records()); }

void PulloutJob::writeSnapshots(RunDirectory& dir) {
  // Besides the periodic ones: the pull's first state (dh = 0) and its last.
  const long now = run_.world().stepCount();
  if (now % stepsFor(config_.output.snapshotInterval, config_.time.dt) == 0 || run_.atPullStart() ||
      run_.done())
    dir.writeSnapshot(now, snapshotTimeOf(run_), run_.world(), config_.output.vtkFormat,
                      &run_.rotationReference());
}

bool PulloutJob::checkpointDue() const {
  return run_.world().stepCount() % stepsFor(config_.output.checkpointInterval, config_.time.dt) == 0;
}

std::vector<char> PulloutJob::checkpoint(double sessionSeconds) const {
  Pullout copy = run_;  // wall time so far goes into the copy, not the running total
  copy.addWallSeconds(sessionSeconds);
  return copy.serialize();
}

RunSummary PulloutJob::summaryOf(const SessionClock* session, bool finished) const {
  // As the checkpoint would report it, but with this session's wall time and speed.
  RunSummary s = pulloutSummary(run_, config_, threads_);
  if (session != nullptr) {
    s.wallSeconds = run_.wallSeconds() + session->elapsed();
    s.particleStepsPerSecond = session->particleStepsPerSecond(run_.world().stepCount(), run_.grainCount());
  }
  s.finished = finished;
  return s;
}

void PulloutJob::writeSummary(RunDirectory& dir, const SessionClock& session, bool finished) const {
  dir.writeSummary(summaryOf(&session, finished), run_.records());
}

FinishReport PulloutJob::finish(RunDirectory& dir, const SessionClock& session) {
  const ForceCurveReport report =
      analyseRecords(run_.records(), config_.plate.width, config_.analysis.smoothingWindowFraction);
  dir.writeSummary(summaryOf(&session, true), run_.records(), &report);
  if (figures_.end)
    figures_.end(run_.records(), report, config_, dir.root() / "boxes.csv", dir.root() / "fields",
                 dir.root() / "figures");
  FinishReport finished;
  finished.warnings = fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv"));
  return finished;
}

RunProgress PulloutJob::progress(const SessionClock& /*session*/) const {
  const WorkEstimate work = pulloutWork(run_, config_);
  RunProgress state;
  state.stage = stageName(run_.stage());
  state.workDone = work.done;
  state.workTotal = work.total;
  state.totalIsBound = work.totalIsBound;
  state.simulatedSeconds = run_.world().time();
  if (run_.stage() == PulloutStage::Pull || run_.done()) {
    state.dh = run_.pullDisplacement();
    if (!run_.records().empty()) state.forceN = run_.records().back().forceY;
  }
  return state;
}

bool PulloutJob::completeFinishedOutputs(RunDirectory& dir) {
  // Killed after its last checkpoint but before summary.json: complete the outputs.
  std::string summaryText;
  try {
    const std::vector<char> summaryBytes = readFile(dir.root() / "summary.json");
    summaryText.assign(summaryBytes.begin(), summaryBytes.end());
  } catch (const FileError&) {
  }
  if (summaryText.find("\"finished\": true") != std::string::npos) return false;
  dir.rewritePullout(run_.records());
  const ForceCurveReport report =
      analyseRecords(run_.records(), config_.plate.width, config_.analysis.smoothingWindowFraction);
  dir.writeSummary(summaryOf(nullptr, true), run_.records(), &report);
  dir.log("polydem resume: the run was finished; summary.json completed");
  dir.log("finished");
  return true;
}

}  // namespace polydem
