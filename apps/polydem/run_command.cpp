// `polydem run` and `polydem resume` of a pullout: the configuration resolved and
// checked, then the run driven by the runner (run/runner.hpp) as a PulloutJob, with its
// figures composed here (a scene's body records get the same). Scenes: scene_command.cpp.
#include "commands.hpp"
#include "progress.hpp"
#include "run_figures.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/key_table.hpp"
#include "io/run_directory.hpp"
#include "io/scene_toml.hpp"
#include "run/pullout_job.hpp"
#include "run/record_tables.hpp"
#include "run/runner.hpp"
#include "scenario/presets.hpp"
#include "version/version.hpp"
#include "world/thread_pool.hpp"

#include <polydem/counted.hpp>

#include <cstdio>

namespace polydem::app {

PulloutFigures pulloutFigures() {
  PulloutFigures figures;
  figures.step = drawStepFigures;
  figures.pullStart = drawPullStartFigures;
  figures.end = [](const std::vector<PulloutRecord>& records, const ForceCurveReport& report,
                   const RunConfig& config, const std::filesystem::path& boxesCsv,
                   const std::filesystem::path& fields, const std::filesystem::path& figuresFolder) {
    drawRunFigures(records, report, config, boxesCsv, fields, figuresFolder);
    if (config.output.report) writeReportOrWarn(figuresFolder.parent_path());
  };
  return figures;
}

int defaultThreads() { return hardwareThreads(); }

void writeReportOrWarn(const std::filesystem::path& root) {
  // The report is a view of results already on disk: one that cannot be made (no ffmpeg
  // codec, a full disk) costs the page, never the run.
  try {
    writeReport({root.string()}, "", ReportArguments{});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polydem: warning: report.html not written: %s\n", e.what());
  }
}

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
  ConsoleDisplay console;
  std::unique_ptr<PulloutJob> job =
      PulloutJob::start(config, dir, threads, pulloutFigures(), console.display());
  return runExperiment(*job, dir, console.display());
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

std::string keyOfAssignment(const std::string& assignment) { return parseOverride(assignment).name; }

void prepareForResume(RunDirectory& dir) {
  if (const std::size_t removed = dir.prepareForWriting(); removed > 0)
    dir.log("removed " + std::to_string(removed) + " temporary file(s) left by an interrupted write");
}

void logResume(RunDirectory& dir, const std::filesystem::path& checkpoint, int threads, const World& world) {
  dir.log("polydem resume from " + checkpoint.filename().string() + ", " + counted(threads, "thread") +
          ", by " + polydemProvenance());
  std::fprintf(stderr, "polydem: resuming %s from %s: step %ld, t = %.6g s, %s\n", dir.root().c_str(),
               (std::filesystem::path(checkpoint.parent_path().filename()) / checkpoint.filename()).c_str(),
               world.stepCount(), world.time(), counted(threads, "thread").c_str());
}

int resumeCommand(const ResumeArguments& args) {
  RunDirectory dir = RunDirectory::open(args.directory);
  {
    const std::string text = readConfigText(dir.configPath().string());
    if (isSceneText(text, dir.configPath().string())) return resumeSceneCommand(dir, args);
  }
  RunConfig config = loadResolvedConfigFile(dir.configPath().string());
  const std::string configBefore = writeConfig(config);
  for (const std::string& assignment : args.overrides) {
    const std::string key = keyOfAssignment(assignment);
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
  LoadedPullout loaded = loadNewestPullout(dir, config, threads);
  std::unique_ptr<PulloutJob> job =
      PulloutJob::resume(config, std::move(loaded.run), threads, pulloutFigures());
  // Everything is read and checked: from here on the run directory may change.
  if (const std::string configAfter = writeConfig(config); configAfter != configBefore) {
    dir.writeConfig(configAfter);
    for (const std::string& assignment : args.overrides)
      dir.log("polydem resume --set " + assignment + ": run.toml updated");
  }
  prepareForResume(dir);
  if (job->done()) {
    job->completeFinishedOutputs(dir);
    std::fprintf(stderr, "polydem: %s is finished already\n", args.directory.c_str());
    return kExitOk;
  }
  RecordTables::resume(dir, job->run().records());
  logResume(dir, loaded.file, threads, job->world());
  ConsoleDisplay console;
  return runExperiment(*job, dir, console.display());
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

int sceneCommand(const std::string& preset, const std::vector<std::string>& overrides) {
  const std::string name = preset.empty() ? "default" : preset;
  auto config = presetConfig(name);
  if (!config) throw ConfigError("unknown preset '" + name + "'; `polydem presets` lists them");
  for (const std::string& assignment : overrides) applyOverride(*config, assignment);
  validateConfig(*config);
  std::fputs(writeScene(pulloutAsScene(*config)).c_str(), stdout);
  return kExitOk;
}

}  // namespace polydem::app
