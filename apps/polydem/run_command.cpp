// `polydem run` and `polydem resume`: the pullout driven to its end with checkpoints,
// snapshots, progress, and a clean stop on SIGINT/SIGTERM.
#include "commands.hpp"
#include "progress.hpp"
#include "run_figures.hpp"
#include "stop_signal.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/pullout_measurements.hpp"
#include "io/run_directory.hpp"
#include "io/scene_toml.hpp"
#include "scenario/presets.hpp"
#include "scenario/pullout.hpp"
#include "world/byte_stream.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#ifdef POLYDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace polydem::app {
namespace {

constexpr long kChunkSteps = 2000;  // steps between checks for signals and output

std::string readText(const std::string& path) {
  const std::vector<char> bytes = readFile(path);
  return std::string(bytes.begin(), bytes.end());
}

std::filesystem::path bedCachePath(const RunConfig& config) {
  char name[64];
  std::snprintf(name, sizeof(name), "pullout-bed-%016llx.pdc",
                static_cast<unsigned long long>(Pullout::depositionKey(config)));
  return cacheDirectory() / "beds" / name;
}

/// Keeps the deposited bed for runs that differ only after deposition. A cache that
/// cannot be written costs time later, never the run: it is logged and skipped.
void cacheDepositedBed(const Pullout& run, const RunConfig& config, RunDirectory& dir) {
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
    std::fprintf(stderr, "polydem: deposited bed loaded from the cache %s\n", path.c_str());
    return run;
  } catch (const std::exception& e) {
    dir.log(std::string("cached bed ignored (") + e.what() + "); depositing");
    return std::nullopt;
  }
}

/// Drives `run` to its end (or to a stop signal), writing everything into `dir`.
int drive(Pullout& run, RunDirectory& dir, const RunConfig& config, int threads) {
  installStopHandlers();
  ProgressReporter progress;
  PulloutMeasurements measurements(config, dir.root() / "fields",
                                   run.records().empty() ? -1.0 : run.records().back().dh);
  measurements.setFieldStepHook(
      [&config, &dir](const World& world, std::uint32_t plate, const std::string& step, double dh) {
        drawStepFigures(world, plate, config, step, dh, dir.root() / "figures");
      });
  run.setRecordObserver([&measurements](const World& world, std::uint32_t plate, PulloutRecord& record) {
    measurements.measure(world, plate, record);
  });
  const auto start = std::chrono::steady_clock::now();
  const long startStep = run.world().stepCount();
  const long checkpointEvery = stepsFor(config.output.checkpointInterval, config.time.dt);
  const long snapshotEvery = stepsFor(config.output.snapshotInterval, config.time.dt);
  std::size_t recordsWritten = run.records().size();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto summary = [&](bool finished) {
    // As the checkpoint would report it, but with this session's wall time and speed.
    RunSummary s = finishedSummary(run, config, threads);
    s.wallSeconds = run.wallSeconds() + elapsed();
    const double sessionSteps = static_cast<double>(run.world().stepCount() - startStep);
    s.particleStepsPerSecond = elapsed() > 0 ? sessionSteps * static_cast<double>(run.grainCount()) / elapsed() : 0;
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
    if (run.records().size() > recordsWritten) {
      dir.appendPullout(run.records(), recordsWritten);
      dir.appendBoxes(measurements.takeBoxRows());
      recordsWritten = run.records().size();
    }
    const long now = run.world().stepCount();
    if (const std::string problem = run.findBlowUp(); !problem.empty()) {
      progress.finish();
      dir.log("numerical blow-up: " + problem);
      dir.writeSummary(summary(false), run.records());
      std::fprintf(stderr, "polydem: numerical blow-up, run stopped (the last good checkpoint is kept): %s\n",
                   problem.c_str());
      return kExitFailure;
    }
    if (now % snapshotEvery == 0) dir.writeSnapshot(now, run.world().time(), run.world());
    if (now % checkpointEvery == 0) checkpoint();
    const double sessionSteps = static_cast<double>(now - startStep);
    progress.update(stageName(run.stage()), run.progress(), run.world().time(), run.pullDisplacement(),
                    elapsed() > 0 ? sessionSteps * static_cast<double>(run.grainCount()) / elapsed() : 0.0);
    if (stopRequested() != 0) {
      progress.finish();
      checkpoint();
      dir.writeSummary(summary(false), run.records());
      const int signal = stopRequested();
      dir.log("stopped by signal " + std::to_string(signal) + " at step " + std::to_string(now) +
              "; checkpoint written");
      std::fprintf(stderr, "polydem: stopped by %s; checkpoint written. Continue with: polydem resume %s\n",
                   signal == SIGINT ? "SIGINT" : "SIGTERM", dir.root().c_str());
      return 128 + signal;
    }
  }
  progress.finish();
  checkpoint();
  const ForceCurveReport report = analyseRecords(run.records(), config.plate.width, config.analysis.smoothingWindowFraction);
  dir.writeSummary(summary(true), run.records(), &report);
  drawRunFigures(run.records(), report, dir.root() / "boxes.csv", dir.root() / "figures");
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
  return s;
}

int defaultThreads() {
#ifdef POLYDEM_HAVE_OPENMP
  return std::max(1, omp_get_num_procs());
#else
  return std::max(1U, std::thread::hardware_concurrency());
#endif
}

RunConfig resolveConfig(const RunArguments& args) {
  if (!args.preset.empty() && !args.configFile.empty())
    throw ConfigError("give either --preset or a configuration file, not both (a file can name its preset in "
                      "[run] preset)");
  RunConfig config;
  if (!args.configFile.empty()) {
    std::string text;
    try {
      text = readText(args.configFile);
    } catch (const FileError& e) {
      throw ConfigError(std::string(e.what()));
    }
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
    std::string text;
    try {
      text = readText(args.configFile);
    } catch (const FileError& e) {
      throw ConfigError(std::string(e.what()));
    }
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

int resumeCommand(const std::string& directory, int threadsArgument) {
  RunDirectory dir = RunDirectory::open(directory);
  {
    std::string text;
    try {
      text = readText(dir.configPath().string());
    } catch (const FileError& e) {
      throw ConfigError(std::string(e.what()));
    }
    if (isSceneText(text, dir.configPath().string())) return resumeSceneCommand(dir, threadsArgument);
  }
  RunConfig config = loadConfigFile(dir.configPath().string(), RunConfig{});
  validateConfig(config);
  const auto checkpointPath = dir.newestCheckpoint();
  if (!checkpointPath) throw FileError(directory + ": no checkpoint to resume from in checkpoints/");
  const std::vector<char> bytes = readFile(*checkpointPath);
  const int threads = threadsArgument > 0 ? threadsArgument : defaultThreads();
  std::optional<Pullout> run;
  try {
    run.emplace(Pullout::deserialize(config, bytes.data(), bytes.size(), threads));
  } catch (const FormatError& e) {
    throw FileError(checkpointPath->string() + ": cannot resume from this checkpoint: " + e.what());
  }
  if (run->done()) {
    // Killed after its last checkpoint but before summary.json: complete the outputs.
    std::string summaryText;
    try {
      const std::vector<char> summaryBytes = readFile(dir.root() / "summary.json");
      summaryText.assign(summaryBytes.begin(), summaryBytes.end());
    } catch (const FileError&) {
    }
    if (summaryText.find("\"finished\": true") == std::string::npos) {
      dir.rewritePullout(run->records());
      const ForceCurveReport report = analyseRecords(run->records(), config.plate.width, config.analysis.smoothingWindowFraction);
      dir.writeSummary(finishedSummary(*run, config, threads), run->records(), &report);
      dir.log("polydem resume: the run was finished; summary.json completed");
      dir.log("finished");
    }
    std::fprintf(stderr, "polydem: %s is finished already\n", directory.c_str());
    return kExitOk;
  }
  dir.rewritePullout(run->records());
  dir.rewriteBoxes(run->records().size() * PulloutMeasurements::kBoxCount);
  dir.log("polydem resume from " + checkpointPath->filename().string() + ", " + std::to_string(threads) + " threads");
  return drive(*run, dir, config, threads);
}

int presetsCommand() {
  for (const PresetInfo& p : presets()) std::printf("%-8s %s\n", p.name.c_str(), p.summary.c_str());
  return kExitOk;
}

}  // namespace polydem::app
