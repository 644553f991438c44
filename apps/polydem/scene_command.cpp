// `polydem run SCENE.toml` and `polydem resume DIR` of a scene: the scene file read and
// checked, then the scene driven by the runner (run/runner.hpp) as a SceneJob, in the
// same run directory layout, with the same stop, resume, damaged-checkpoint and --set
// behaviour as the pullout, and the pullout's figures of its body records (pulloutFigures).
#include "commands.hpp"
#include "progress.hpp"

#include "io/config_toml.hpp"
#include "io/run_directory.hpp"
#include "io/scene_toml.hpp"
#include "run/runner.hpp"
#include "run/scene_job.hpp"

#include <cstdio>

namespace polydem::app {
namespace {

/// The keys of a scene that `polydem resume --set` may change: how it is integrated,
/// checked and written. The bodies, materials, deposits, gravity and duration shape the
/// state already in the checkpoint.
bool sceneKeyChangeableOnResume(const std::string& key) {
  // A held deposit goes on with a longer settle limit or when allowed unsettled.
  const bool settling =
      key.starts_with("stage[") && (key.ends_with(".max_settle_time") || key.ends_with(".allow_unsettled"));
  return key == "scene.dt" || key == "scene.max_overlap_fraction" || key.starts_with("output.") ||
         key.starts_with("contact[") || key.starts_with("analysis.") || settling;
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
  std::string origin = args.configFile;
  for (const std::string& o : args.overrides) origin += " --set " + o;
  std::unique_ptr<SceneJob> job = SceneJob::start(config, dir, threads, origin, pulloutFigures());
  ConsoleDisplay console;
  return runExperiment(*job, dir, console.display());
}

int resumeSceneCommand(RunDirectory& dir, const ResumeArguments& args) {
  const std::string path = dir.configPath().string();
  for (const std::string& assignment : args.overrides) {
    const std::string key = keyOfAssignment(assignment);
    if (!sceneKeyChangeableOnResume(key)) {
      (void)loadSceneFile(path, {assignment});  // unknown keys and bad values first, with their own message
      throw ConfigError("resume --set " + assignment + ": '" + key +
                        "' shapes the state already in the checkpoint and cannot change on resume; only "
                        "scene.dt, scene.max_overlap_fraction, output.*, contact[N].*, analysis.* and a "
                        "deposit stage's max_settle_time and allow_unsettled can (start a new run for the "
                        "others)");
    }
  }
  SceneConfig config;
  try {
    config = loadSceneFile(path, args.overrides);
  } catch (const ConfigError& e) {
    if (args.overrides.empty()) throw;
    throw ConfigError(std::string("resume --set: ") + e.what());
  }
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  std::filesystem::path checkpoint;
  std::unique_ptr<SceneJob> job = SceneJob::resume(config, dir, threads, &checkpoint, pulloutFigures());
  // Everything is read and checked: from here on the run directory may change.
  if (!args.overrides.empty()) {
    dir.writeConfig(writeScene(config));
    for (const std::string& assignment : args.overrides)
      dir.log("polydem resume --set " + assignment + ": run.toml updated");
  }
  prepareForResume(dir);
  if (job->done()) {
    job->writeFinishedSummary(dir);
    std::fprintf(stderr, "polydem: %s is finished already\n", dir.root().c_str());
    return kExitOk;
  }
  logResume(dir, checkpoint, threads, job->world());
  ConsoleDisplay console;
  return runExperiment(*job, dir, console.display());
}

}  // namespace polydem::app
