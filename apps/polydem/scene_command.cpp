// `polydem run SCENE.toml` and `polydem resume DIR` of a scene: the scene driven to its
// end with its tables, snapshots, checkpoints, progress, and a clean stop on
// SIGINT/SIGTERM, in the same run directory layout as the pullout.
#include "commands.hpp"
#include "progress.hpp"
#include "stop_signal.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/run_directory.hpp"
#include "io/scene_output.hpp"
#include "io/scene_toml.hpp"
#include "scenario/scene.hpp"
#include "version/version.hpp"
#include "world/byte_stream.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>

namespace polydem::app {
namespace {

constexpr long kChunkSteps = 2000;  // steps between checks for signals and progress

/// Steps from `step` to the next multiple of `interval`.
long toNext(long step, long interval) { return interval - step % interval; }

int driveScene(Scene& scene, RunDirectory& dir, SceneOutputs& outputs, int threads) {
  installStopHandlers();
  ProgressReporter progress(scene.progress());
  const SceneOutputSteps every = scene.config().outputSteps();
  const auto start = std::chrono::steady_clock::now();
  const long startStep = scene.world().stepCount();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto checkpoint = [&] {
    Scene copy = scene;  // this session's wall time goes into the copy, not the running total
    copy.addWallSeconds(elapsed());
    copy.setOutputMarks(outputs.marks());
    dir.writeCheckpoint(scene.world().stepCount(), copy.serialize());
  };
  auto log = [&] {
    for (const std::string& line : scene.takeLog()) {
      progress.finish();
      char prefix[48];
      std::snprintf(prefix, sizeof(prefix), "[t = %.6g s] ", scene.sceneTime());
      dir.log(prefix + line);
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  };
  // The scene's clock at 0: bodies.csv, the first rows, a snapshot and a checkpoint.
  auto clockStarted = [&] {
    outputs.writeBodies(scene);
    outputs.writeDue(scene);
    dir.writeSnapshot(scene.world().stepCount(), SnapshotTime{scene.sceneTime()}, scene.world());
    checkpoint();
  };
  log();
  if (scene.running() && scene.sceneSteps() == 0) clockStarted();
  while (!scene.done()) {
    long chunk = kChunkSteps;
    if (scene.running()) {
      const long step = scene.sceneSteps();
      for (long interval :
           {every.trajectory, every.contact, every.energy, every.driven, every.snapshot, every.checkpoint})
        chunk = std::min(chunk, toNext(step, interval));
      chunk = std::min(chunk, scene.totalSteps() - step);
    } else {
      chunk = std::min(chunk, toNext(scene.world().stepCount(), every.checkpoint));
    }
    const bool wasDepositing = !scene.running();
    scene.advance(chunk);
    log();
    if (const std::string problem = scene.findBlowUp(); !problem.empty()) {
      progress.finish();
      dir.log("numerical blow-up: " + problem);
      writeSceneSummary(dir.root(), scene, threads, scene.wallSeconds() + elapsed(), false);
      std::fprintf(stderr, "polydem: numerical blow-up, run stopped (the last good checkpoint is kept): %s\n",
                   problem.c_str());
      return kExitFailure;
    }
    if (wasDepositing && scene.running()) {
      clockStarted();
    } else if (scene.running() || scene.done()) {
      outputs.writeDue(scene);
      const long step = scene.sceneSteps();
      if (step % every.snapshot == 0 || scene.done())
        dir.writeSnapshot(scene.world().stepCount(), SnapshotTime{scene.sceneTime()}, scene.world());
      if (step % every.checkpoint == 0 && !scene.done()) checkpoint();
    } else if (scene.world().stepCount() % every.checkpoint == 0) {
      checkpoint();
    }
    const double sessionSteps = static_cast<double>(scene.world().stepCount() - startStep);
    ProgressState state;
    state.stage = scene.running() ? "scene" : scene.done() ? "done" : "deposit";
    state.workDone = scene.progress();  // a fraction: the time left follows its smoothed rate
    state.workTotal = 1.0;
    // Scene::progress counts steps, its deposits at a quarter of their cap: no bound, and
    // not yet particle-steps (the pullout's estimate is; see progress.hpp).
    state.simulatedSeconds = scene.sceneTime();
    state.particleStepsPerSecond =
        elapsed() > 0 ? sessionSteps * static_cast<double>(scene.grainCount()) / elapsed() : 0.0;
    progress.update(state);
    if (const int signal = stopRequested(); signal != 0 && !scene.done()) {
      progress.finish();
      checkpoint();
      writeSceneSummary(dir.root(), scene, threads, scene.wallSeconds() + elapsed(), false);
      dir.log("stopped by signal " + std::to_string(signal) + " at step " +
              std::to_string(scene.world().stepCount()) + "; checkpoint written");
      std::fprintf(stderr, "polydem: stopped by %s; checkpoint written. Continue with: polydem resume %s\n",
                   signal == SIGINT ? "SIGINT" : "SIGTERM", dir.root().c_str());
      return 128 + signal;
    }
  }
  progress.finish();
  checkpoint();
  writeSceneSummary(dir.root(), scene, threads, scene.wallSeconds() + elapsed(), true);
  const EnergyBalance e = scene.world().energyBalance();
  char line[200];
  std::snprintf(line, sizeof(line),
                "finished; energy balance %.3g J (initial %.6g J, work of gravity %.6g J, "
                "of driven bodies %.6g J)",
                e.balance(), e.initial, e.workGravity, e.workDriven);
  dir.log(line);
  std::fprintf(stderr, "polydem: finished; results in %s\n", dir.root().c_str());
  return kExitOk;
}

}  // namespace

int runSceneCommand(const RunArguments& args) {
  if (!args.preset.empty())
    throw ConfigError(args.configFile +
                      ": is a scene file ([scene]); --preset applies to pullout configurations, a scene file "
                      "holds all its settings (change one with --set, e.g. --set scene.dt=1e-6)");
  // The overrides are recorded in the run.toml written below: it is the scene as run.
  const SceneConfig config = loadSceneFile(args.configFile, args.overrides);
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  std::string out = args.out;
  if (out.empty()) out = "out/" + std::filesystem::path(args.configFile).stem().string();
  RunDirectory dir = RunDirectory::create(out, args.force);
  dir.writeConfig(writeScene(config));
  std::string sets;
  for (const std::string& o : args.overrides) sets += " --set " + o;
  dir.log("polydem run: scene " + args.configFile + sets + ", " + std::to_string(threads) + " threads");
  SceneOutputs outputs = SceneOutputs::create(dir.root());
  Scene scene(config, threads);
  if (!scene.running()) {
    // A first checkpoint before any step: a run killed at any moment can be resumed.
    Scene copy = scene;
    copy.setOutputMarks(outputs.marks());
    dir.writeCheckpoint(scene.world().stepCount(), copy.serialize());
  }
  return driveScene(scene, dir, outputs, threads);
}

int resumeSceneCommand(RunDirectory& dir, int threadsArgument) {
  const SceneConfig config = loadSceneFile(dir.configPath().string());
  const std::vector<std::filesystem::path> checkpoints = dir.checkpoints();
  if (checkpoints.empty())
    throw FileError(dir.root().string() + ": no checkpoint to resume from in checkpoints/");
  const std::filesystem::path* checkpointPath = &checkpoints.back();
  const std::vector<char> bytes = readFile(*checkpointPath);
  const int threads = threadsArgument > 0 ? threadsArgument : defaultThreads();
  std::optional<Scene> scene;
  try {
    scene.emplace(Scene::deserialize(config, bytes.data(), bytes.size(), threads));
  } catch (const FormatError& e) {
    throw FileError(checkpointPath->string() + ": cannot resume from this checkpoint: " + e.what());
  }
  SceneOutputs outputs = SceneOutputs::resume(
      dir.root(), scene->outputMarks(), scene->stage() == SceneStage::Deposit ? -1 : scene->sceneSteps());
  if (scene->done()) {
    writeSceneSummary(dir.root(), *scene, threads, scene->wallSeconds(), true);
    std::fprintf(stderr, "polydem: %s is finished already\n", dir.root().c_str());
    return kExitOk;
  }
  dir.log("polydem resume from " + checkpointPath->filename().string() + ", " + std::to_string(threads) +
          " threads, by " + polydemProvenance());
  return driveScene(*scene, dir, outputs, threads);
}

}  // namespace polydem::app
