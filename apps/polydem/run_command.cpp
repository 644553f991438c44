// `polydem run` and `polydem resume` (of a pullout or a scene): what to run resolved,
// checked and driven by run/launch.hpp, with the figures composed here and the progress
// on the console; and the commands that print presets, configurations and scenes.
#include "commands.hpp"
#include "progress.hpp"
#include "run_figures.hpp"

#include "io/config_toml.hpp"
#include "io/key_table.hpp"
#include "io/presets.hpp"
#include "io/scene_toml.hpp"
#include "run/launch.hpp"
#include "world/thread_pool.hpp"

#include <cstdio>

namespace polydem::app {

PulloutFigures pulloutFigures() {
  PulloutFigures figures;
  figures.step = drawStepFigures;
  figures.pullStart = drawPullStartFigures;
  figures.end = [](const std::vector<DrivenBodyRecord>& records, const ForceCurveReport& report,
                   const RecordSettings& settings, const std::filesystem::path& boxesCsv,
                   const std::filesystem::path& fields, const std::filesystem::path& figuresFolder,
                   bool writeReport) {
    drawRunFigures(records, report, settings, boxesCsv, fields, figuresFolder);
    if (writeReport) writeReportOrWarn(figuresFolder.parent_path());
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

int runCommand(const RunArguments& args) {
  ConsoleDisplay console;
  return runRequested(args, pulloutFigures(), console.display());
}

int resumeCommand(const ResumeArguments& args) {
  ConsoleDisplay console;
  return resumeRequested(args, pulloutFigures(), console.display());
}

int presetsCommand(const std::string& show) {
  if (show.empty()) {
    for (const PresetInfo& p : presets()) std::printf("%-8s %s\n", p.name.c_str(), p.summary.c_str());
    return kExitOk;
  }
  for (const PresetInfo& p : presets())
    if (p.name == show) {
      std::fputs(p.overrides.c_str(), stdout);
      return kExitOk;
    }
  throw ConfigError("presets --show: unknown preset '" + show + "'; `polydem presets` lists them");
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
