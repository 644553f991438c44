// `polydem run` and `polydem resume`: the pullout driven to its end with checkpoints,
// snapshots, progress, and a clean stop on SIGINT/SIGTERM.
#include "checkpoint_choice.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "run_figures.hpp"
#include "stop_signal.hpp"

#include "io/config_toml.hpp"
#include "io/figures.hpp"
#include "io/files.hpp"
#include "io/pullout_measurements.hpp"
#include "io/run_directory.hpp"
#include "io/scene_toml.hpp"
#include "scenario/presets.hpp"
#include "scenario/pullout.hpp"
#include "version/version.hpp"
#include "world/byte_stream.hpp"
#include "world/thread_pool.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

namespace polydem::app {
namespace {

/// The newest checkpoint's path, for messages.
std::string newestCheckpointName(const RunDirectory& dir) {
  const std::vector<std::filesystem::path> files = dir.checkpoints();
  return files.empty() ? std::string("(none)") : files.back().string();
}

constexpr long kChunkSteps = 2000;  // steps between checks for signals and output

std::filesystem::path bedCachePath(const RunConfig& config) {
  char name[64];
  std::snprintf(name, sizeof(name), "pullout-bed-%016llx.pdc",
                static_cast<unsigned long long>(Pullout::depositionKey(config)));
  return cacheDirectory() / "beds" / name;
}

/// Keeps the deposited bed for runs that differ only after deposition. A cache that
/// cannot be written costs time later, never the run: it is logged and skipped.
void cacheDepositedBed(const Pullout& run, const RunConfig& config, RunDirectory& dir) {
  if (run.settingsChangedOnResume()) {
    dir.log("deposited bed not cached: the time step or contact law changed during its deposition");
    return;
  }
  const std::filesystem::path path = bedCachePath(config);
  std::error_code error;
  if (std::filesystem::exists(path, error)) return;
  try {
    std::filesystem::create_directories(path.parent_path());
    writeFileAtomically(path, run.serialize());
    dir.log("deposited bed cached as " + path.string());
  } catch (const std::exception& e) {
    dir.log(std::string("could not cache the deposited bed: ") + e.what());
  }
}

/// The run from the cached deposited bed of this configuration, if there is one.
std::optional<Pullout> loadDepositedBed(const RunConfig& config, int threads, RunDirectory& dir) {
  const std::filesystem::path path = bedCachePath(config);
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return std::nullopt;
  try {
    const std::vector<char> bytes = readFile(path);
    Pullout run = Pullout::fromDepositedBed(config, bytes.data(), bytes.size(), threads);
    dir.log("deposited bed loaded from the cache: " + path.string());
    const BedReport& bed = run.bed();
    char line[320];
    std::snprintf(
        line, sizeof(line),
        "deposit (cached bed): %lld grains, %.4g m high (mean surface), packing fraction %.4g; plate "
        "%.4g m below the surface at %.4g %% of the bed height; %s",
        static_cast<long long>(bed.grains), bed.bedHeight, bed.packingFraction, bed.plateDepth,
        100.0 * bed.plateHeightFraction, bed.settled() ? "settled" : "NOT settled");
    dir.log(line);
    std::fprintf(stderr, "polydem: deposited bed loaded from the cache %s\n", path.c_str());
    return run;
  } catch (const std::exception& e) {
    // Damaged (or from an older polydem): remove it, so that this run's bed replaces it.
    std::filesystem::remove(path, error);
    dir.log(std::string("cached bed ignored and removed (") + e.what() + "); depositing");
    return std::nullopt;
  }
}

/// The blow-up report on stderr: what, the setting at fault, and how to go on.
void reportBlowUp(const BlowUp& blowUp, const RunDirectory& dir) {
  const std::string root = dir.root().string();
  std::string next;
  if (blowUp.changeableOnResume) {
    next = "polydem resume " + root + " --set " + blowUp.setting + "=" + blowUp.suggestedValue +
           "   (continues from the last good checkpoint; the key is updated in run.toml)";
  } else {
    next = "polydem run " + (dir.configPath()).string() + " --set " + blowUp.setting + "=" +
           blowUp.suggestedValue + " --out NEW_DIRECTORY   (" + blowUp.setting +
           " shapes the run from its start)";
  }
  std::fprintf(stderr,
               "polydem: numerical blow-up, run stopped at step %ld (t = %.6g s)\n"
               "  what: %s\n"
               "  most likely at fault: %s = %s: %s\n"
               "  last good checkpoint, kept: %s\n"
               "  to go on: %s\n",
               blowUp.step, blowUp.time, blowUp.what.c_str(), blowUp.setting.c_str(),
               blowUp.settingValue.c_str(), blowUp.reason.c_str(), newestCheckpointName(dir).c_str(),
               next.c_str());
}

int driveLoop(Pullout& run, RunDirectory& dir, const RunConfig& config, int threads);

/// The snapshot's times: the pull's clock and dh are those of pullout.csv.
SnapshotTime snapshotTimeOf(const Pullout& run) {
  SnapshotTime t;
  t.time = run.world().time();
  t.pullTime = run.pullTime();
  if (std::isfinite(t.pullTime)) t.dh = run.pullDisplacement();
  return t;
}

/// Drives `run` to its end (or to a stop signal or a blow-up), writing everything into
/// `dir`. A file that cannot be written (disk full, quota, permissions) stops the run
/// with exit status 1; the newest checkpoint is then whole (written atomically), so
/// the run goes on with `polydem resume` once there is room.
int drive(Pullout& run, RunDirectory& dir, const RunConfig& config, int threads) {
  try {
    return driveLoop(run, dir, config, threads);
  } catch (const std::exception& e) {
    const bool io =
        dynamic_cast<const FileError*>(&e) != nullptr || dynamic_cast<const FigureError*>(&e) != nullptr;
    if (!io) throw;
    std::fprintf(stderr,
                 "polydem: error: %s\n"
                 "polydem: run stopped at step %ld; the last checkpoint is intact: %s\n"
                 "  to go on: make room (or fix the permissions), then: polydem resume %s\n",
                 e.what(), run.world().stepCount(), newestCheckpointName(dir).c_str(), dir.root().c_str());
    dir.log(std::string("stopped: ") + e.what());
    return kExitFailure;
  }
}

int driveLoop(Pullout& run, RunDirectory& dir, const RunConfig& config, int threads) {
  installStopHandlers();
  ProgressReporter progress(pulloutWork(run, config).done);
  PulloutMeasurements measurements(config, dir.root() / "fields",
                                   run.records().empty() ? -1.0 : run.records().back().dh);
  // The run fills its reference when the pull starts; the pointer stays valid.
  measurements.setRotationReference(&run.rotationReference());
  measurements.setFieldStepHook([&config, &dir, &run](const World& world, std::uint32_t plate,
                                                      const PulloutMeasurements::FieldStep& step) {
    drawStepFigures(world, plate, config, step, run.rotationReference(), dir.root() / "figures");
  });
  measurements.setPullStartHook(
      [&config, &dir](const World& world, std::uint32_t plate, const PulloutMeasurements::FieldStep& step) {
        drawPullStartFigures(world, plate, config, step, dir.root() / "figures");
      });
  run.setRecordObserver([&measurements](const World& world, std::uint32_t plate, PulloutRecord& record) {
    measurements.measure(world, plate, record);
  });
  const auto start = std::chrono::steady_clock::now();
  const long startStep = run.world().stepCount();
  const long checkpointEvery = stepsFor(config.output.checkpointInterval, config.time.dt);
  const long snapshotEvery = stepsFor(config.output.snapshotInterval, config.time.dt);
  std::size_t recordsWritten = run.records().size();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto summary = [&](bool finished) {
    // As the checkpoint would report it, but with this session's wall time and speed.
    RunSummary s = finishedSummary(run, config, threads);
    s.wallSeconds = run.wallSeconds() + elapsed();
    const double sessionSteps = static_cast<double>(run.world().stepCount() - startStep);
    s.particleStepsPerSecond =
        elapsed() > 0 ? sessionSteps * static_cast<double>(run.grainCount()) / elapsed() : 0;
    s.finished = finished;
    return s;
  };
  auto checkpoint = [&] {
    Pullout copy = run;  // wall time so far goes into the copy, not the running total
    copy.addWallSeconds(elapsed());
    dir.writeCheckpoint(run.world().stepCount(), copy.serialize());
  };
  while (!run.done()) {
    if (run.atDepositedBed()) cacheDepositedBed(run, config, dir);
    const long step = run.world().stepCount();
    const long toCheckpoint = checkpointEvery - step % checkpointEvery;
    const long toSnapshot = snapshotEvery - step % snapshotEvery;
    run.advance(std::min({kChunkSteps, toCheckpoint, toSnapshot}));
    for (const std::string& line : run.takeLog()) {
      progress.finish();
      char prefix[48];
      std::snprintf(prefix, sizeof(prefix), "[t = %.5f s] ", run.world().time());
      dir.log(prefix + line);
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    if (!run.unsettledStop().empty()) {
      progress.finish();
      checkpoint();
      dir.writeSummary(summary(false), run.records());
      dir.log("stopped before the pull: " + run.unsettledStop());
      std::fprintf(
          stderr,
          "polydem: stopped before the pull: %s\n"
          "  a bed that is still moving would load the plate with the grains' motion, not their weight\n"
          "  checkpoint written: %s\n"
          "  to settle longer:   polydem resume %s --set deposition.max_settle_time=SECONDS\n"
          "  to pull it anyway:  polydem resume %s --set deposition.allow_unsettled=true\n",
          run.unsettledStop().c_str(), newestCheckpointName(dir).c_str(), dir.root().c_str(),
          dir.root().c_str());
      return kExitFailure;
    }
    if (run.records().size() > recordsWritten) {
      dir.appendPullout(run.records(), recordsWritten);
      dir.appendBoxes(measurements.takeBoxRows());
      recordsWritten = run.records().size();
    }
    const long now = run.world().stepCount();
    // Before any checkpoint of this step: the checkpoint of a blown-up state is never
    // written, so the newest one on disk is the last good one.
    if (const BlowUp blowUp = run.findBlowUp()) {
      progress.finish();
      dir.log("numerical blow-up: " + blowUp.what + "; most likely at fault: " + blowUp.setting + " = " +
              blowUp.settingValue + " (" + blowUp.reason + ")");
      dir.writeSummary(summary(false), run.records());
      reportBlowUp(blowUp, dir);
      return kExitFailure;
    }
    // Besides the periodic ones: the pull's first state (dh = 0) and its last.
    if (now % snapshotEvery == 0 || run.atPullStart() || run.done())
      dir.writeSnapshot(now, snapshotTimeOf(run), run.world(), &run.rotationReference());
    if (now % checkpointEvery == 0) checkpoint();
    {
      const WorkEstimate work = pulloutWork(run, config);
      ProgressState state;
      state.stage = stageName(run.stage());
      state.workDone = work.done;
      state.workTotal = work.total;
      state.totalIsBound = work.totalIsBound;
      state.simulatedSeconds = run.world().time();
      if (run.stage() == PulloutStage::Pull || run.done()) {
        state.dh = run.pullDisplacement();
        if (!run.records().empty()) state.forceN = run.records().back().forceY;
      }
      progress.update(state);
    }
    if (stopRequested() != 0) {
      progress.finish();
      checkpoint();
      dir.writeSummary(summary(false), run.records());
      const int signal = stopRequested();
      dir.log("stopped by signal " + std::to_string(signal) + " at step " + std::to_string(now) +
              "; checkpoint written");
      std::fprintf(stderr, "polydem: stopped by %s; checkpoint written. Continue with: polydem resume %s\n",
                   signalName(signal), dir.root().c_str());
      return 128 + signal;
    }
  }
  progress.finish();
  checkpoint();
  const ForceCurveReport report =
      analyseRecords(run.records(), config.plate.width, config.analysis.smoothingWindowFraction);
  dir.writeSummary(summary(true), run.records(), &report);
  drawRunFigures(run.records(), report, config, dir.root() / "boxes.csv", dir.root() / "fields",
                 dir.root() / "figures");
  for (const std::string& line : fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv"))) {
    dir.log(line);
    std::fprintf(stderr, "polydem: %s\n", line.c_str());
  }
  dir.log("finished");
  std::fprintf(stderr, "polydem: finished; results in %s\n", dir.root().c_str());
  return kExitOk;
}

}  // namespace

RunSummary finishedSummary(const Pullout& run, const RunConfig& config, int threads) {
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
  return s;
}

int defaultThreads() { return hardwareThreads(); }

std::string readConfigText(const std::string& path) {
  try {
    const std::vector<char> bytes = readFile(path);
    return std::string(bytes.begin(), bytes.end());
  } catch (const FileError& e) {
    throw ConfigError(std::string(e.what()));
  }
}

RunConfig resolveConfig(const RunArguments& args) {
  if (!args.preset.empty() && !args.configFile.empty())
    throw ConfigError(
        "give either --preset or a configuration file, not both (a file can name its preset in "
        "[run] preset)");
  RunConfig config;
  if (!args.configFile.empty()) {
    const std::string text = readConfigText(args.configFile);
    std::string base = presetNamedIn(text, args.configFile);
    if (base.empty()) base = "default";
    const auto preset = presetConfig(base);
    if (!preset) throw ConfigError(args.configFile + ": unknown preset '" + base + "' in [run] preset");
    config = parseConfig(text, args.configFile, *preset);
  } else {
    const std::string name = args.preset.empty() ? "default" : args.preset;
    const auto preset = presetConfig(name);
    if (!preset) throw ConfigError("unknown preset '" + name + "'; `polydem presets` lists them");
    config = *preset;
  }
  for (const std::string& assignment : args.overrides) applyOverride(config, assignment);
  validateConfig(config);
  return config;
}

int runCommand(const RunArguments& args) {
  if (!args.configFile.empty()) {
    const std::string text = readConfigText(args.configFile);
    if (isSceneText(text, args.configFile)) return runSceneCommand(args);
  }
  const RunConfig config = resolveConfig(args);
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  const std::string out = args.out.empty() ? "out/" + config.run.preset : args.out;
  RunDirectory dir = RunDirectory::create(out, args.force);
  dir.writeConfig(writeConfig(config));
  dir.log("polydem run: preset " + config.run.preset + ", " + std::to_string(threads) + " threads");
  dir.rewritePullout({});
  dir.rewriteBoxes(0);
  std::optional<Pullout> cached = loadDepositedBed(config, threads, dir);
  Pullout run = cached ? std::move(*cached) : Pullout(config, threads);
  // A first checkpoint before any step: a run killed at any moment can be resumed.
  dir.writeCheckpoint(run.world().stepCount(), run.serialize());
  return drive(run, dir, config, threads);
}

/// The tables `polydem resume --set` may change: how the run is integrated, checked,
/// written and analysed. The others (grains, box, plate, deposition, pull, seed) shape
/// the state already in the checkpoint; changing them takes a new run.
bool changeableOnResume(const std::string& key) {
  for (const char* table : {"time.", "contact.", "health.", "output.", "analysis."})
    if (key.starts_with(table)) return true;
  // A run held at an unsettled deposition stage goes on from where it stopped: settling
  // longer gives the bed a longer limit would have given from the start.
  return key == "deposition.max_settle_time" || key == "deposition.allow_unsettled";
}

namespace {

std::string keyOf(const std::string& assignment) {
  std::string key = assignment.substr(0, assignment.find('='));
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  return key;
}

}  // namespace

int resumeCommand(const ResumeArguments& args) {
  RunDirectory dir = RunDirectory::open(args.directory);
  {
    const std::string text = readConfigText(dir.configPath().string());
    if (isSceneText(text, dir.configPath().string())) {
      if (!args.overrides.empty())
        throw ConfigError("resume --set: " + dir.configPath().string() +
                          " is a scene; a scene resumes with the settings it was started with");
      return resumeSceneCommand(dir, args.threads);
    }
  }
  RunConfig config = loadRunConfig(dir);
  const std::string configBefore = writeConfig(config);
  for (const std::string& assignment : args.overrides) {
    const std::string key = keyOf(assignment);
    applyOverride(config, assignment);  // unknown keys and bad values first, with their own message
    if (!changeableOnResume(key))
      throw ConfigError(
          "resume --set " + assignment + ": '" + key +
          "' shapes the state already in the checkpoint and cannot change on resume; only time.*, "
          "contact.*, health.*, output.*, analysis.*, deposition.max_settle_time and "
          "deposition.allow_unsettled can (start a new run for the others)");
  }
  if (!args.overrides.empty()) {
    try {
      validateConfig(config);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("resume --set: ") + e.what());
    }
  }
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  LoadedCheckpoint loaded = loadNewestCheckpoint(dir, config, threads);
  Pullout& run = loaded.run;
  // Everything is read and checked: from here on the run directory may change.
  if (const std::string configAfter = writeConfig(config); configAfter != configBefore) {
    dir.writeConfig(configAfter);
    for (const std::string& assignment : args.overrides)
      dir.log("polydem resume --set " + assignment + ": run.toml updated");
  }
  if (const std::size_t removed = dir.prepareForWriting(); removed > 0)
    dir.log("removed " + std::to_string(removed) + " temporary file(s) left by an interrupted write");
  if (run.done()) {
    // Killed after its last checkpoint but before summary.json: complete the outputs.
    std::string summaryText;
    try {
      const std::vector<char> summaryBytes = readFile(dir.root() / "summary.json");
      summaryText.assign(summaryBytes.begin(), summaryBytes.end());
    } catch (const FileError&) {
    }
    if (summaryText.find("\"finished\": true") == std::string::npos) {
      dir.rewritePullout(run.records());
      const ForceCurveReport report =
          analyseRecords(run.records(), config.plate.width, config.analysis.smoothingWindowFraction);
      dir.writeSummary(finishedSummary(run, config, threads), run.records(), &report);
      dir.log("polydem resume: the run was finished; summary.json completed");
      dir.log("finished");
    }
    std::fprintf(stderr, "polydem: %s is finished already\n", args.directory.c_str());
    return kExitOk;
  }
  dir.rewritePullout(run.records());
  dir.rewriteBoxes(run.records().size() * PulloutMeasurements::kBoxCount);
  dir.log("polydem resume from " + loaded.file.filename().string() + ", " + std::to_string(threads) +
          " threads, by " + polydemProvenance());
  return drive(run, dir, config, threads);
}

int presetsCommand() {
  for (const PresetInfo& p : presets()) std::printf("%-8s %s\n", p.name.c_str(), p.summary.c_str());
  return kExitOk;
}

int configCommand(const std::string& preset, const std::vector<std::string>& overrides, bool reference) {
  if (reference) {
    if (!preset.empty() || !overrides.empty())
      throw ConfigError("config --reference lists every key; it takes no --preset or --set");
    std::fputs(configReference().c_str(), stdout);
    return kExitOk;
  }
  const std::string name = preset.empty() ? "default" : preset;
  auto config = presetConfig(name);
  if (!config) throw ConfigError("unknown preset '" + name + "'; `polydem presets` lists them");
  for (const std::string& assignment : overrides) applyOverride(*config, assignment);
  validateConfig(*config);
  std::fputs(writeConfig(*config).c_str(), stdout);
  return kExitOk;
}

}  // namespace polydem::app
