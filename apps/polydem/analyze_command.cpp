// `polydem analyze`: the force-curve analysis, on a run directory or on a measured
// force-displacement record (a load cell's), by the same code.
#include "commands.hpp"
#include "run_figures.hpp"

#include "analysis/force_curve.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "world/byte_stream.hpp"

#include <cstdio>

namespace polydem::app {

int analyzeCommand(const std::string& directory, const std::vector<std::string>& overrides) {
  RunDirectory dir = RunDirectory::open(directory);
  RunConfig config = loadConfigFile(dir.configPath().string(), RunConfig{});
  for (const std::string& assignment : overrides) {
    if (!assignment.starts_with("analysis."))
      throw ConfigError("analyze --set " + assignment + ": only analysis.* keys can change after the run");
    applyOverride(config, assignment);
  }
  validateConfig(config);
  const auto checkpoint = dir.newestCheckpoint();
  if (!checkpoint) throw FileError(directory + ": no checkpoint holds the run's records");
  const std::vector<char> bytes = readFile(*checkpoint);
  std::optional<Pullout> run;
  try {
    run.emplace(Pullout::deserialize(config, bytes.data(), bytes.size(), 1));
  } catch (const FormatError& e) {
    throw FileError(checkpoint->string() + ": " + e.what());
  }
  if (run->records().size() < 2) throw FileError(directory + ": the pull has not started; nothing to analyse");
  const ForceCurveReport report = analyseRecords(run->records(), config.plate.width, config.analysis.smoothingWindowFraction);
  dir.writeSummary(finishedSummary(*run, config, 1), run->records(), &report);
  drawRunFigures(run->records(), report, dir.root() / "boxes.csv", dir.root() / "figures");
  std::printf("%s\n", forceCurveJson(report, 0).c_str());
  return kExitOk;
}

int analyzeForceCsvCommand(const std::string& file, double plateWidth) {
  ForceCurve curve;
  try {
    curve = readForceCsv(file);
  } catch (const AnalysisInputError& e) {
    throw FileError(e.what());
  }
  if (curve.dh.size() < 2) throw FileError(file + ": fewer than two samples");
  const ForceCurveReport report = analyseForceCurve(curve.dh, curve.force, paperLinearFitRange(plateWidth));
  std::printf("%s\n", forceCurveJson(report, 0).c_str());
  return kExitOk;
}

}  // namespace polydem::app
