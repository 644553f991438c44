#include "run/launch.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/key_table.hpp"
#include "io/presets.hpp"
#include "io/scene_keys.hpp"
#include "io/scene_toml.hpp"
#include "parallel/communicator.hpp"
#include "run/scenario_job.hpp"
#include "version/version.hpp"
#include "world/thread_pool.hpp"

#include <polydem/counted.hpp>

#include <cstdio>
#include <optional>

namespace polydem {
namespace {

int threadsOf(int requested) { return requested > 0 ? requested : hardwareThreads(); }

/// run.log's count of processes: "mpi_ranks R, threads_per_rank T" (one rank without mpirun).
std::string ranksAndThreads(int threads) {
  return "mpi_ranks " + std::to_string(Communicator::instance().size()) + ", threads_per_rank " +
         std::to_string(threads);
}

/// The keys of a scene that `polydem resume --set` may change: how it is integrated,
/// checked and written. The bodies, materials, deposits, gravity and duration shape the
/// state already in the checkpoint.
/// A new run of `config` in `dir`: run.toml, the first line of run.log, the job's run.
int runNew(RunDirectory& dir, const std::string& runToml, const std::string& what, const JobConfig& config,
           int threads, const PulloutFigures& figures, const RunnerDisplay& display,
           const RunWatchers& watchers) {
  dir.writeConfig(runToml);
  dir.log("polydem run: " + what + ", " + counted(threads, "thread") + "; " + ranksAndThreads(threads));
  std::unique_ptr<ScenarioJob> job = ScenarioJob::start(config, dir, threads, figures, display);
  if (watchers.record) job->watchRecords(watchers.record);
  return runExperiment(*job, dir, display, watchers.profile);
}

int runScene(const RunRequest& request, const PulloutFigures& figures, const RunnerDisplay& display,
             const RunWatchers& watchers) {
  if (!request.preset.empty())
    throw ConfigError(request.configFile +
                      ": is a scene file ([scene]); --preset applies to pullout configurations, a scene file "
                      "holds all its settings (change one with --set, e.g. --set scene.dt=1e-6)");
  // The overrides are recorded in the run.toml written below: it is the scene as run.
  const SceneConfig config = loadSceneFile(request.configFile, request.overrides);
  const int threads = threadsOf(request.threads);
  std::string out = request.out;
  if (out.empty()) out = "out/" + std::filesystem::path(request.configFile).stem().string();
  RunDirectory dir = RunDirectory::create(out, request.force);
  std::string origin = request.configFile;
  for (const std::string& o : request.overrides) origin += " --set " + o;
  return runNew(dir, writeScene(config), "scene " + origin, config, threads, figures, display, watchers);
}

/// run.toml of a run to resume, with the `resume --set` assignments: the settings to go
/// on with, and run.toml's new text when the assignments change it.
struct ResumedConfig {
  JobConfig config;
  std::optional<std::string> rewritten;
};

/// The refusal of a --set that resume may not change; `changeable` lists those it may.
ConfigError notOnResume(const std::string& assignment, const std::string& key,
                        const std::string& changeable) {
  return ConfigError("resume --set " + assignment + ": '" + key +
                     "' shapes the state already in the checkpoint and cannot change on resume; only " +
                     changeable + " can (start a new run for the others)");
}

/// A pullout's run.toml: each key says in the key table whether it may change
/// (resumableKey); every assignment is applied in turn, unknown keys and bad values
/// refused with their own message first; run.toml is rewritten when its text changes.
ResumedConfig pulloutToResume(const std::string& path, const std::vector<std::string>& overrides) {
  PulloutConfig config = loadResolvedConfigFile(path);
  const std::string before = writeConfig(config);
  for (const std::string& assignment : overrides) {
    const std::string key = keyOfAssignment(assignment);
    applyOverride(config, assignment);
    if (!resumableKey(key))
      throw notOnResume(assignment, key,
                        "time.*, contact.*, health.*, output.*, analysis.*, deposition.max_settle_time and "
                        "deposition.allow_unsettled");
  }
  if (!overrides.empty()) {
    try {
      validateConfig(config);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("resume --set: ") + e.what());
    }
  }
  std::string after = writeConfig(config);
  ResumedConfig resumed{std::move(config), std::nullopt};
  if (after != before) resumed.rewritten = std::move(after);
  return resumed;
}

/// A scene's run.toml: the keys the key table marks resumable (sceneKeyResumable), read
/// with the scene file (an unknown key or bad value of another refused with its own
/// message first); run.toml is rewritten after any assignment.
ResumedConfig sceneToResume(const std::string& path, const std::vector<std::string>& overrides) {
  if (!overrides.empty()) {
    const SceneConfig asRun = loadSceneFile(path, {});
    for (const std::string& assignment : overrides) {
      const std::string key = keyOfAssignment(assignment);
      if (!sceneKeyResumable(asRun, key)) {
        (void)loadSceneFile(path, {assignment});
        throw notOnResume(assignment, key, sceneResumableKeys());
      }
    }
  }
  SceneConfig config;
  try {
    config = loadSceneFile(path, overrides);
  } catch (const ConfigError& e) {
    if (overrides.empty()) throw;
    throw ConfigError(std::string("resume --set: ") + e.what());
  }
  ResumedConfig resumed{config, std::nullopt};
  if (!overrides.empty()) resumed.rewritten = writeScene(config);
  return resumed;
}

}  // namespace

std::string readConfigText(const std::string& path) {
  try {
    const std::vector<char> bytes = readFile(path);
    return std::string(bytes.begin(), bytes.end());
  } catch (const FileError& e) {
    throw ConfigError(std::string(e.what()));
  }
}

PulloutConfig resolveConfig(const RunRequest& request) {
  if (!request.preset.empty() && !request.configFile.empty())
    throw ConfigError(
        "give either --preset or a configuration file, not both (a file can name its preset in "
        "[run] preset)");
  PulloutConfig config;
  if (!request.configFile.empty()) {
    const std::string text = readConfigText(request.configFile);
    std::string base = presetNamedIn(text, request.configFile);
    if (base.empty()) base = "default";
    const auto preset = presetConfig(base);
    if (!preset) throw ConfigError(request.configFile + ": unknown preset '" + base + "' in [run] preset");
    config = parseConfig(text, request.configFile, *preset);
  } else {
    const std::string name = request.preset.empty() ? "default" : request.preset;
    const auto preset = presetConfig(name);
    if (!preset) throw ConfigError("unknown preset '" + name + "'; `polydem presets` lists them");
    config = *preset;
  }
  for (const std::string& assignment : request.overrides) applyOverride(config, assignment);
  validateConfig(config);
  return config;
}

int runRequested(const RunRequest& request, const PulloutFigures& figures, const RunnerDisplay& display,
                 const RunWatchers& watchers) {
  if (!request.configFile.empty()) {
    const std::string text = readConfigText(request.configFile);
    if (isSceneText(text, request.configFile)) return runScene(request, figures, display, watchers);
  }
  const PulloutConfig config = resolveConfig(request);
  const int threads = threadsOf(request.threads);
  const std::string out = request.out.empty() ? "out/" + config.run.preset : request.out;
  RunDirectory dir = RunDirectory::create(out, request.force);
  return runNew(dir, writeConfig(config), "preset " + config.run.preset, config, threads, figures, display,
                watchers);
}

std::string keyOfAssignment(const std::string& assignment) { return parseOverride(assignment).name; }

void prepareForResume(RunDirectory& dir) {
  if (const std::size_t removed = dir.prepareForWriting(); removed > 0)
    dir.log("removed " + std::to_string(removed) + " temporary file(s) left by an interrupted write");
}

void logResume(RunDirectory& dir, const std::filesystem::path& checkpoint, int threads, const World& world) {
  dir.log("polydem resume from " + checkpoint.filename().string() + ", " + counted(threads, "thread") +
          ", by " + polydemProvenance() + "; " + ranksAndThreads(threads));
  std::fprintf(stderr, "polydem: resuming %s from %s: step %ld, t = %.6g s, %s\n", dir.root().c_str(),
               (std::filesystem::path(checkpoint.parent_path().filename()) / checkpoint.filename()).c_str(),
               world.stepCount(), world.time(), counted(threads, "thread").c_str());
}

int resumeRequested(const ResumeRequest& request, const PulloutFigures& figures, const RunnerDisplay& display,
                    const RunWatchers& watchers) {
  RunDirectory dir = RunDirectory::open(request.directory);
  const std::string path = dir.configPath().string();
  const ResumedConfig resumed = isSceneText(readConfigText(path), path)
                                    ? sceneToResume(path, request.overrides)
                                    : pulloutToResume(path, request.overrides);
  const int threads = threadsOf(request.threads);
  std::filesystem::path checkpoint;
  std::unique_ptr<ScenarioJob> job = ScenarioJob::resume(resumed.config, dir, threads, figures, &checkpoint);
  // Everything is read and checked: from here on the run directory may change.
  if (resumed.rewritten) {
    dir.writeConfig(*resumed.rewritten);
    for (const std::string& assignment : request.overrides)
      dir.log("polydem resume --set " + assignment + ": run.toml updated");
  }
  prepareForResume(dir);
  if (job->done()) {
    job->completeFinishedOutputs(dir);
    std::fprintf(stderr, "polydem: %s is finished already\n", dir.root().c_str());
    return kExitOk;
  }
  job->resumeRecordTables(dir);
  if (watchers.record) job->watchRecords(watchers.record);
  logResume(dir, checkpoint, threads, job->world());
  return runExperiment(*job, dir, display, watchers.profile);
}

}  // namespace polydem
